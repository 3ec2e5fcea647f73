// A Roost log file read whole: its scan report, metadata and messages in file (= tick) order.
// Works on truncated or damaged files too: it holds what the scan could verify.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "logs/log_types.h"
#include "logs/mcap.h"

namespace roost::logs {

struct LogMessage {
  int64_t tick;
  uint16_t channel_id;
  const char* data;  // into the reader's file bytes or kept chunks
  size_t size;
};

class LogFile {
 public:
  // False only when the file cannot be read at all or holds no Roost metadata; a damaged tail is
  // reported in report() and the complete part stays usable.
  bool Open(const std::string& path, std::string* error);

  const std::string& path() const { return path_; }
  const McapScanReport& report() const { return report_; }
  // A file cut before its first chunk was complete (the process stopped within the file's first
  // second): nothing in it is usable, and nothing was lost that a later file holds.
  bool cut_before_first_chunk() const { return messages_.empty() && !report_.clean; }
  const LogMeta& meta() const { return meta_; }
  const McapReader& mcap() const { return reader_; }
  const std::vector<LogMessage>& messages() const { return messages_; }
  std::string_view data(const LogMessage& m) const { return std::string_view(m.data, m.size); }
  // Channel id with this kind and source ("input", "accel"), or 0.
  uint16_t FindChannel(const std::string& kind, const std::string& source = "") const;
  const McapChannel* channel(uint16_t id) const;
  std::string Kind(uint16_t id) const;

 private:
  std::string path_;
  McapReader reader_;
  McapScanReport report_;
  LogMeta meta_;
  std::vector<LogMessage> messages_;
};

}  // namespace roost::logs
