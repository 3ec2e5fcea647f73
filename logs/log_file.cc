#include "logs/log_file.h"

#include <algorithm>

#include "runtime/wire.h"

namespace roost::logs {

bool LogFile::Open(const std::string& path, std::string* error) {
  path_ = path;
  if (!reader_.Open(path, error)) return false;
  report_ = reader_.Scan(
      [&](const McapMessage& m) {
        messages_.push_back({static_cast<int64_t>(m.log_time / 1'000'000ULL), m.channel_id,
                             m.data.data(), m.data.size()});
      },
      /*keep_chunks=*/true);
  // Batched channels: one LogMessage per sample, at its own tick; then tick order again.
  std::vector<bool> batched(reader_.channels().empty() ? 1 : reader_.channels().rbegin()->first + 1);
  for (const auto& [id, c] : reader_.channels()) batched[id] = c.metadata.count("roost.batch") > 0;
  std::vector<LogMessage> expanded;
  expanded.reserve(messages_.size());
  for (const auto& m : messages_) {
    if (m.channel_id >= batched.size() || !batched[m.channel_id]) {
      expanded.push_back(m);
      continue;
    }
    std::vector<wire::RawField> fields;
    std::vector<int64_t> ticks;
    bool ok = wire::SplitFields(data(m), &fields);
    for (const auto& f : fields) {
      if (!ok || f.number != 1) continue;
      wire::Reader rd(f.data);
      while (ok && !rd.done()) {
        uint64_t v;
        ok = rd.Varint(&v);
        ticks.push_back(wire::UnZigZag(v));
      }
    }
    size_t k = 0;
    for (const auto& f : fields) {
      if (!ok || f.number != 2) continue;
      if (k >= ticks.size()) {
        ok = false;
        break;
      }
      expanded.push_back({ticks[k++], m.channel_id, f.data.data(), f.data.size()});
    }
    if (!ok || k != ticks.size()) {
      report_.problems.push_back("batch on channel " + std::to_string(m.channel_id) + " at tick " +
                                 std::to_string(m.tick) + " is malformed");
    }
  }
  // Stable counting sort by tick: O(n + ticks), the file order kept within a tick.
  messages_.clear();
  if (!expanded.empty()) {
    int64_t lo = expanded.front().tick, hi = lo;
    for (const auto& m : expanded) {
      lo = std::min(lo, m.tick);
      hi = std::max(hi, m.tick);
    }
    std::vector<uint32_t> start(static_cast<size_t>(hi - lo + 2), 0);
    for (const auto& m : expanded) ++start[m.tick - lo + 1];
    for (size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
    messages_.resize(expanded.size());
    for (const auto& m : expanded) messages_[start[m.tick - lo]++] = m;
  }

  const uint16_t meta_id = FindChannel("meta");
  for (const auto& m : messages_) {
    if (m.channel_id != meta_id || meta_id == 0) continue;
    if (!wire::Decode(data(m), &meta_)) {
      *error = path + ": the log metadata does not decode";
      return false;
    }
    return true;
  }
  *error = path + ": no Roost metadata (" +
           (report_.problems.empty() ? std::string("not a Roost log") : report_.problems.front()) +
           ")";
  return false;
}

uint16_t LogFile::FindChannel(const std::string& kind, const std::string& source) const {
  for (const auto& [id, c] : reader_.channels()) {
    auto k = c.metadata.find("roost.kind");
    if (k == c.metadata.end() || k->second != kind) continue;
    if (source.empty()) return id;
    auto s = c.metadata.find("roost.source");
    if (s != c.metadata.end() && s->second == source) return id;
  }
  return 0;
}

const McapChannel* LogFile::channel(uint16_t id) const {
  auto it = reader_.channels().find(id);
  return it == reader_.channels().end() ? nullptr : &it->second;
}

std::string LogFile::Kind(uint16_t id) const {
  const McapChannel* c = channel(id);
  if (!c) return "";
  auto k = c->metadata.find("roost.kind");
  return k == c->metadata.end() ? "" : k->second;
}

}  // namespace roost::logs
