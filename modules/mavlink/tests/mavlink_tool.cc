// The C++ side of tests/interop/: prints the message table, writes sample frames, decodes a
// file of frames, all as JSON for the node-mavlink side to compare.
//   mavlink_tool table
//   mavlink_tool encode OUT.bin KEY_HEX      frames of every message: unsigned, signed, no
//   extensions mavlink_tool decode IN.bin KEY_HEX       every frame the parser accepts, and its
//   counters
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "modules/mavlink/core/codec.h"
#include "modules/mavlink/tests/sample.h"

using namespace roost::mavlink;

namespace {

template <class M>
std::string Json(const M& m) {
  std::string s = "{";
  M copy = m;
  bool first = true;
  auto num = [](auto v) {
    char b[64];
    using T = decltype(v);
    if constexpr (std::is_floating_point_v<T>)
      std::snprintf(b, sizeof b, "%.9g", static_cast<double>(v));
    else if constexpr (std::is_signed_v<T>)
      std::snprintf(b, sizeof b, "%" PRId64, static_cast<int64_t>(v));
    else
      std::snprintf(b, sizeof b, "\"%" PRIu64 "\"", static_cast<uint64_t>(v));  // u64 as text
    return std::string(b);
  };
  M::Fields(copy, [&](const char* name, const char*, auto& f, bool) {
    s += std::string(first ? "" : ",") + "\"" + name + "\":";
    first = false;
    using F = std::remove_cvref_t<decltype(f)>;
    if constexpr (std::is_arithmetic_v<F>) {
      s += num(f);
    } else {
      s += "[";
      for (size_t i = 0; i < f.size(); ++i) s += (i ? "," : "") + num(f[i]);
      s += "]";
    }
  });
  return s + "}";
}

bool ParseKey(const std::string& hex, SigningKey* k) {
  if (hex.size() != 64) return false;
  for (size_t i = 0; i < 32; ++i)
    k->secret[i] = static_cast<uint8_t>(std::stoi(hex.substr(2 * i, 2), nullptr, 16));
  k->link_id = 7;
  return true;
}

template <class F>
void ForEachMessage(F&& f) {
  f(Heartbeat{});
  f(CommandLong{});
  f(CommandAck{});
  f(SetAttitudeTarget{});
  f(AttitudeTarget{});
  f(SetPositionTargetLocalNed{});
  f(HilActuatorControls{});
  f(HilSensor{});
  f(HilGps{});
  f(HilStateQuaternion{});
}

const uint64_t kTimestamp = SigningTimestamp(1'766'300'000'000'000'000LL);

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "table") {
    size_t n = 0;
    const MessageInfo* t = Messages(&n);
    std::printf("[");
    for (size_t i = 0; i < n; ++i) {
      std::printf(
          "%s{\"id\":%u,\"name\":\"%s\",\"crc_extra\":%u,\"base_length\":%u,\"max_length\":%u}",
          i ? "," : "", t[i].id, t[i].name, t[i].crc_extra, t[i].base_length, t[i].max_length);
    }
    std::printf("]\n");
    return 0;
  }
  SigningKey key;
  if (argc != 4 || !ParseKey(argv[3], &key)) {
    std::fprintf(stderr, "usage: mavlink_tool table | encode OUT KEY_HEX | decode IN KEY_HEX\n");
    return 2;
  }
  if (cmd == "encode") {
    std::ofstream out(argv[2], std::ios::binary);
    uint8_t seq = 0;
    uint64_t ts = kTimestamp;
    std::string json = "[";
    auto write = [&](auto m, bool sign, bool ext) {
      uint8_t buf[kMaxFrame];
      const size_t n = Pack(m, seq, 1, 191, buf, sign ? &key : nullptr, ++ts);
      out.write(reinterpret_cast<const char*>(buf), static_cast<std::streamsize>(n));
      json += std::string(json.size() > 1 ? "," : "") +
              "{\"msgid\":" + std::to_string(decltype(m)::kId) + ",\"seq\":" + std::to_string(seq) +
              ",\"signed\":" + (sign ? "true" : "false") + ",\"timestamp\":" + std::to_string(ts) +
              ",\"extensions\":" + (ext ? "true" : "false") + ",\"fields\":" + Json(m) + "}";
      ++seq;
    };
    ForEachMessage([&](auto proto) {
      using M = decltype(proto);
      write(testing::Sample<M>(true), false, true);
      write(testing::Sample<M>(true), true, true);
      write(testing::Sample<M>(false), false, false);
    });
    std::printf("%s]\n", json.c_str());
    return 0;
  }
  if (cmd == "decode") {
    std::ifstream in(argv[2], std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    Parser::Options o;
    o.key = &key;
    Parser p(o);
    std::string json = "{\"frames\":[";
    bool first = true;
    p.Feed(bytes.data(), bytes.size(), kTimestamp, [&](const Frame& f) {
      std::string fields = "null";
      ForEachMessage([&](auto proto) {
        using M = decltype(proto);
        M m{};
        if (f.Decode(&m)) fields = Json(m);
      });
      json += std::string(first ? "" : ",") + "{\"msgid\":" + std::to_string(f.header.msgid) +
              ",\"seq\":" + std::to_string(f.header.seq) +
              ",\"sysid\":" + std::to_string(f.header.sysid) +
              ",\"compid\":" + std::to_string(f.header.compid) +
              ",\"signed\":" + (f.is_signed ? "true" : "false") +
              ",\"link_id\":" + std::to_string(f.link_id) + ",\"fields\":" + fields + "}";
      first = false;
    });
    const ParserStats& s = p.stats();
    std::printf("%s],\"stats\":{\"frames\":%" PRIu64 ",\"crc_errors\":%" PRIu64
                ",\"bad_signature\":%" PRIu64 ",\"replayed\":%" PRIu64 ",\"bytes_skipped\":%" PRIu64
                "}}\n",
                json.c_str(), s.frames, s.crc_errors, s.bad_signature, s.replayed, s.bytes_skipped);
    return 0;
  }
  std::fprintf(stderr, "mavlink_tool: unknown command '%s'\n", cmd.c_str());
  return 2;
}
