#include "modules/link/session.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>

#include <sodium.h>

#include "runtime/config_error.h"
#include "runtime/wire.h"

namespace roost::link {
namespace {

class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

bool SendAll(int fd, const std::string& s) {
  size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    off += static_cast<size_t>(n);
  }
  return true;
}

// Reads what is there within timeout_ms into the parser; false on close, error or silence.
bool ReadSome(int fd, FrameParser* parser, int timeout_ms, std::string* why) {
  pollfd p{fd, POLLIN, 0};
  const int r = ::poll(&p, 1, timeout_ms);
  if (r == 0) {
    *why = "timed out after " + std::to_string(timeout_ms) + " ms of silence";
    return false;
  }
  if (r < 0) {
    *why = std::string("poll: ") + std::strerror(errno);
    return errno == EINTR;
  }
  char buf[65536];
  const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
  if (n == 0) {
    *why = "connection closed by the peer";
    return false;
  }
  if (n < 0) {
    *why = std::string("recv: ") + std::strerror(errno);
    return errno == EINTR;
  }
  parser->Feed(std::string_view(buf, static_cast<size_t>(n)));
  return true;
}

// A whole-session deadline on the caller's clock; without one, waits are the silence timeout.
class Deadline {
 public:
  Deadline(int deadline_ms, NowNs now_ns)
      : ms_(deadline_ms), now_(deadline_ms > 0 ? now_ns : nullptr),
        end_ns_(now_ ? now_() + static_cast<int64_t>(deadline_ms) * 1'000'000 : 0) {}
  // How long the next wait may last: the silence timeout, or less if the deadline is nearer.
  int Wait(int timeout_ms) const {
    if (!now_) return timeout_ms;
    const int64_t left_ns = end_ns_ - now_();
    if (left_ns <= 0) return 0;
    return static_cast<int>(std::min<int64_t>((left_ns + 999'999) / 1'000'000, timeout_ms));
  }
  bool Passed() const { return now_ && now_() >= end_ns_; }
  std::string What() const { return "session deadline of " + std::to_string(ms_) + " ms passed"; }

 private:
  int ms_;
  NowNs now_;
  int64_t end_ns_;
};

std::string U64Payload(uint64_t v) {
  std::string s;
  PutU64(&s, v);
  return s;
}

void AddParse(ParseCounters* to, const ParseCounters& from) {
  to->frames += from.frames;
  to->malformed += from.malformed;
  to->bad_tag += from.bad_tag;
  to->replayed += from.replayed;
  to->skipped_bytes += from.skipped_bytes;
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

Key LoadKeyFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw ConfigError(path + ": key file: " + std::strerror(errno));
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    throw ConfigError(path + ": key file has mode " + mode + "; it must be 0600 (chmod 600 " + path + ")");
  }
  std::ifstream f(path);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  if (text.size() != 2 * kKeySize) {
    throw ConfigError(path + ": key file must hold " + std::to_string(2 * kKeySize) + " hex digits, has " +
                      std::to_string(text.size()) + " characters");
  }
  Key k{};
  for (size_t i = 0; i < kKeySize; ++i) {
    const int hi = HexValue(text[2 * i]), lo = HexValue(text[2 * i + 1]);
    if (hi < 0 || lo < 0) throw ConfigError(path + ": key file: not a hex digit at character " + std::to_string(2 * i + 1));
    k[i] = static_cast<uint8_t>(hi * 16 + lo);
  }
  return k;
}

void WriteNewKeyFile(const std::string& path) {
  if (sodium_init() < 0) throw ConfigError("libsodium cannot initialise");
  Key k{};
  randombytes_buf(k.data(), k.size());
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) throw ConfigError(path + ": cannot create key file: " + std::strerror(errno));
  Fd guard(fd);
  std::string hex;
  for (uint8_t b : k) {
    char h[3];
    std::snprintf(h, sizeof h, "%02x", b);
    hex += h;
  }
  hex += "\n";
  if (::write(fd, hex.data(), hex.size()) != static_cast<ssize_t>(hex.size())) {
    throw ConfigError(path + ": cannot write key file");
  }
}

LinkCounters RunDownlink(VehicleStore* store, const Key& key, uint32_t vehicle_id, int port, int window,
                         int timeout_ms, int deadline_ms, NowNs now_ns) {
  LinkCounters c;
  const Deadline deadline(deadline_ms, now_ns);
  Fd sock(::socket(AF_INET, SOCK_STREAM, 0));
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (sock.get() < 0 || ::connect(sock.get(), reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    c.error = "cannot connect to the base on port " + std::to_string(port) + ": " + std::strerror(errno);
    return c;
  }
  const int one = 1;
  ::setsockopt(sock.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  ReplayGuard guard = store->LoadGuard();
  FrameParser parser(key, &guard);
  auto send = [&](FrameType t, std::string payload) {
    return SendAll(sock.get(), EncodeFrame({t, vehicle_id, store->NextCounter(), std::move(payload)}, key));
  };
  if (!send(FrameType::kHello, U64Payload(static_cast<uint64_t>(store->PendingCount())))) {
    c.error = "send failed";
    return c;
  }
  std::set<uint64_t> in_flight;
  uint64_t last_sent = 0;
  bool done_sent = false;
  int rejects = 0;
  for (;;) {
    // Keep the window full, oldest first.
    if (static_cast<int>(in_flight.size()) < window) {
      for (io::PayloadRecord& r : store->Pending(window - static_cast<int>(in_flight.size()), last_sent)) {
        r.vehicle_id = vehicle_id;
        if (!send(FrameType::kRecord, wire::Encode(r))) {
          c.error = "send failed";
          return c;
        }
        ++c.records_sent;
        in_flight.insert(r.record_id);
        last_sent = r.record_id;
      }
    }
    if (in_flight.empty() && !done_sent) {
      if (store->PendingCount() > 0) {
        last_sent = 0;  // records skipped while in flight elsewhere: start over
        continue;
      }
      if (!send(FrameType::kDone, "")) {
        c.error = "send failed";
        return c;
      }
      done_sent = true;
    }
    std::string why;
    if (!ReadSome(sock.get(), &parser, deadline.Wait(timeout_ms), &why)) {
      AddParse(&c.parse, parser.counters());
      if (deadline.Passed()) why = deadline.What();
      if (!(done_sent && in_flight.empty())) c.error = why;
      return c;
    }
    Frame f;
    for (;;) {
      const FrameParser::Result r = parser.Next(&f, &why);
      if (r == FrameParser::Result::kNeedMore) break;
      if (r == FrameParser::Result::kRejected) {
        if (++rejects > kMaxRejectsPerConnection) {
          AddParse(&c.parse, parser.counters());
          c.error = "too many rejected frames (" + why + ")";
          return c;
        }
        continue;
      }
      uint64_t id = 0;
      switch (f.type) {
        case FrameType::kAck:
          if (!GetU64(f.payload, 0, &id)) break;
          store->Acknowledge(id, f.sender, f.counter);
          if (in_flight.erase(id)) ++c.records_acked;
          break;
        case FrameType::kMissionPlan:
        case FrameType::kMissionEnd:
          if (!GetU64(f.payload, 0, &id)) break;
          if (store->AddCommand({id, f.type, f.payload.substr(8)}, f.sender, f.counter)) ++c.commands;
          if (!send(FrameType::kCommandAck, U64Payload(id))) {
            c.error = "send failed";
            return c;
          }
          break;
        case FrameType::kDone:
          if (done_sent && in_flight.empty()) {
            AddParse(&c.parse, parser.counters());
            return c;
          }
          break;
        default:
          break;  // a type the vehicle does not act on
      }
    }
  }
}

int OpenListener(int port, int* bound_port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw ConfigError(std::string("socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 4) != 0) {
    const std::string e = std::strerror(errno);
    ::close(fd);
    throw ConfigError("base station: cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + e);
  }
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  if (bound_port) *bound_port = ntohs(a.sin_port);
  return fd;
}

LinkCounters RunBaseServer(BaseStore* store, const Key& key, uint32_t base_id, int listen_fd,
                           const std::atomic<bool>* stop, int64_t (*now_unix_s)(), int max_sessions,
                           int session_deadline_ms, NowNs now_ns) {
  LinkCounters c;
  int sessions = 0;
  while (!stop->load() && (max_sessions == 0 || sessions < max_sessions)) {
    pollfd p{listen_fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    Fd conn(::accept(listen_fd, nullptr, nullptr));
    if (conn.get() < 0) continue;
    ++sessions;
    const int one = 1;
    ::setsockopt(conn.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    ReplayGuard guard = store->LoadGuard();
    FrameParser parser(key, &guard);
    auto send = [&](FrameType t, std::string payload) {
      return SendAll(conn.get(), EncodeFrame({t, base_id, store->NextCounter(), std::move(payload)}, key));
    };
    int rejects = 0;
    bool open = true;
    const Deadline deadline(session_deadline_ms, now_ns);
    while (open && !stop->load()) {
      std::string why;
      if (!ReadSome(conn.get(), &parser, deadline.Wait(5000), &why)) {
        if (deadline.Passed()) c.error = deadline.What();
        break;
      }
      Frame f;
      for (;;) {
        const FrameParser::Result r = parser.Next(&f, &why);
        if (r == FrameParser::Result::kNeedMore) break;
        if (r == FrameParser::Result::kRejected) {
          if (++rejects > kMaxRejectsPerConnection) open = false;
          if (!open) break;
          continue;
        }
        if (f.sender == base_id) continue;  // our own frames reflected back: never acted on
        if (f.type == FrameType::kHello) {
          store->SaveGuard(f.sender, f.counter);
          for (const Command& cmd : store->Undelivered()) {
            if (!send(cmd.type, U64Payload(cmd.id) + cmd.payload)) open = false;
          }
        } else if (f.type == FrameType::kRecord) {
          io::PayloadRecord rec;
          if (!wire::Decode(f.payload, &rec) || rec.vehicle_id != f.sender) {
            ++c.parse.malformed;  // authenticated but not a record of this sender
            continue;
          }
          if (store->Add(rec, f.sender, f.counter, now_unix_s())) {
            ++c.records_new;
          } else {
            ++c.records_duplicate;
          }
          if (!send(FrameType::kAck, U64Payload(rec.record_id))) open = false;
          ++c.records_acked;
        } else if (f.type == FrameType::kCommandAck) {
          uint64_t id = 0;
          if (GetU64(f.payload, 0, &id)) {
            store->Delivered(id, f.sender, f.counter);
            ++c.commands;
          }
        } else if (f.type == FrameType::kDone) {
          // Answered, but the vehicle closes: its command acknowledgements may still be coming.
          store->SaveGuard(f.sender, f.counter);
          if (!send(FrameType::kDone, "")) open = false;
        }
      }
    }
    AddParse(&c.parse, parser.counters());
  }
  return c;
}

}  // namespace roost::link
