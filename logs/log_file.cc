#include "logs/log_file.h"

#include "runtime/wire.h"

namespace roost::logs {

bool LogFile::Open(const std::string& path, std::string* error) {
  path_ = path;
  if (!reader_.Open(path, error)) return false;
  report_ = reader_.Scan([&](const McapMessage& m) {
    messages_.push_back({static_cast<int64_t>(m.log_time / 1'000'000ULL), m.channel_id,
                         arena_.size(), m.data.size()});
    arena_.append(m.data);
  });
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
