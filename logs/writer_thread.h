// The log writer's I/O thread: drains the recorder's ring into MCAP files and keeps the run
// index. The only thread in the tree outside runtime/ (the determinism lint allows this file).
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "logs/log_types.h"
#include "logs/mcap.h"
#include "logs/recorder.h"
#include "logs/ring.h"

namespace roost::logs {

struct WriterStats {
  int files = 0;
  uint64_t bytes = 0;
  uint64_t messages = 0;
  std::string error;
  int files_deleted = 0;
  uint64_t bytes_deleted = 0;
  uint64_t messages_lost_io = 0;
};

class WriterThread {
 public:
  WriterThread(ByteRing* ring, const std::vector<LogChannelSpec>& channels,
               const RecorderOptions& options);
  ~WriterThread();
  bool Start(std::string* error);
  // Called by the tick thread only when it must not drop (file rotation): yields briefly.
  void WaitForSpace();
  // Drains everything queued, closes the file, writes the final run index.
  WriterStats Stop();

 private:
  struct FileEntry {
    std::string file;
    int32_t index;
    int64_t first_tick, last_tick;
    uint64_t messages, bytes;
    bool complete;
    bool keep = false;     // flagged by log.keep_if
    bool deleted = false;  // removed by the retention policy
  };
  void Run();
  bool Drain();  // returns true if it processed anything
  void OpenFile(const LogMeta& meta, int64_t tick);
  void CloseFile();
  void WriteIndex(bool complete);
  // Deletes closed files beyond the retention policy (RecorderOptions::keep_files, budget_bytes).
  void ApplyRetention();
  void NoteIoError();  // the first write error, named, once

  ByteRing* ring_;
  std::vector<LogChannelSpec> channels_;
  RecorderOptions opt_;
  std::vector<std::string> schema_names_;
  std::vector<std::string> schema_data_;
  std::vector<int> channel_schema_;  // per channel: index into schema_names_
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::unique_ptr<McapWriter> writer_;  // one per file
  std::vector<uint32_t> sequence_;
  std::vector<FileEntry> files_;
  std::string run_id_;
  int64_t last_tick_ = 0;
  WriterStats stats_;
};

}  // namespace roost::logs
