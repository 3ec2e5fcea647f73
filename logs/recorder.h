// The log recorder (DESIGN.md §3–4). It observes the input boundary (every input, with its
// tick), the output sinks (every actuator value), the stack's channels (per-frame digests and
// the outputs chosen in the schedule's log.record) and takes periodic snapshots. The tick thread
// only encodes into a lock-free ring (logs/ring.h) and never waits: a writer thread
// (logs/writer_thread.cc) drains it into MCAP files, one per sortie, plus run_index.yaml. When
// the ring is full the message is counted and a LogDrop record is written as soon as there is
// room again: never a silent gap.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "logs/frame_digest.h"
#include "logs/log_types.h"
#include "logs/mcap.h"
#include "logs/ring.h"
#include "runtime/system.h"

namespace roost::logs {

struct RecorderOptions {
  std::string dir;                   // run directory (created)
  // The simulated world, if any: its outputs that the stack does not consume (ground truth) are
  // recorded on /roost/world/<name> for evaluation. They are never inputs in replay.
  const Graph* world = nullptr;
  int64_t truth_every_ticks = 10;  // 100 Hz of the 1 kHz truth (about 3 MB per hour)
  size_t queue_bytes = 32 << 20;     // ring between the tick and writer threads
  // Lockstep simulation has no deadline: a full ring waits for the writer instead of dropping
  // (camera frames at 20 Hz can outrun the compressor on a busy machine). Real time keeps the
  // drop-and-record behaviour: the tick must never wait for the disk.
  bool lossless = false;
  McapWriterOptions mcap;
  // Retention, applied by the writer after each file closes (a week of sorties must fit onboard
  // storage): keep the newest `keep_files` files (0: all) and every file the schedule's
  // log.keep_if flagged; above `budget_bytes` (0: none) delete the oldest unflagged files, then
  // the oldest flagged ones. The open file is never deleted. Deletions stay in run_index.yaml.
  int32_t keep_files = 0;
  uint64_t budget_bytes = 0;
};

// A channel of the log: topic, type and role; index + 1 is its MCAP channel id in every file.
struct LogChannelSpec {
  std::string topic;
  const MessageType* type;
  std::string kind;    // meta, input, sink, output, digest, snapshot, drop, overrun
  std::string source;  // stack channel or stream name
  // Inputs and sinks are logged in batches, one message per 50-tick frame:
  // `<Type>Batch { repeated sint64 tick = 1; repeated <Type> sample = 2; }`. At 1 kHz a
  // message each costs 31 bytes of record header and 16 of index per sample, which alone is
  // over 150 MB per flight hour; a frame batch costs them once per 50 samples.
  bool batched = false;
  SchemaDef schema;    // of what the channel carries (the batch type when batched)
};

// The batch schema of a sample type (see LogChannelSpec::batched).
SchemaDef BatchSchemaOf(const MessageType& sample);

struct RecorderStats {
  int64_t enqueued = 0;
  int64_t dropped = 0;
  size_t queue_high_water = 0;
  int files = 0;
  uint64_t bytes = 0;
  uint64_t messages = 0;
  std::string error;  // first writer error, if any
  int files_deleted = 0;            // by the retention policy
  uint64_t bytes_deleted = 0;
  uint64_t messages_lost_io = 0;    // drained while the file could not be written (disk full)
};

class WriterThread;

class Recorder final : public InputObserver, public OutputSink, public TickObserver {
 public:
  // `meta` carries the build and configuration; the recorder fills in the per-file fields.
  Recorder(System& system, LogMeta meta, RecorderOptions options);
  ~Recorder() override;

  // Creates the directory, starts the writer and opens the first file at `first_tick`.
  bool Start(int64_t first_tick, std::string* error);
  // Drains the ring, closes the last file and writes the run index.
  RecorderStats Finish();

  void OnInput(int64_t tick, int stream, const Channel& value) override;
  void OnInvalidInput(int64_t tick, int stream, const std::string& field) override;
  void OnOutput(int64_t tick, int sink, const Channel& value) override;
  void OnTickEnd(int64_t tick, const Graph& stack) override;
  void RecordOverrun(int64_t tick, int32_t rate_hz, int64_t exec_ns, int64_t budget_ns);

  const std::vector<LogChannelSpec>& channels() const { return channels_; }
  static std::vector<LogChannelSpec> ChannelsFor(const Graph& stack, const Graph* world = nullptr);

 private:
  template <class T>
  void EnqueueValue(int channel, int64_t tick, const T& value);
  // Enqueue: a message that is counted as dropped when the ring is full. Write: one attempt.
  bool Enqueue(int channel, int64_t tick, uint8_t kind, const MessageType& type, const void* data);
  bool Write(int channel, int64_t tick, uint8_t kind, const MessageType& type, const void* data);
  // Writes the pending LogDrop of `channel`, if any; false while it does not fit.
  bool ReportDrops(int channel, int64_t tick);
  void Snapshot(int64_t next_tick, bool must_write);
  void AddToBatch(int channel, int64_t tick, const MessageType& type, const void* data);
  void FlushBatches();
  void Rotate(int64_t next_tick);
  void CheckKeep(int64_t tick, const Graph& stack);

  System& system_;
  LogMeta meta_;
  RecorderOptions opt_;
  std::vector<LogChannelSpec> channels_;
  ByteRing ring_;
  std::unique_ptr<WriterThread> writer_;

  std::vector<int> input_channel_;   // per stack input stream
  std::vector<int> sink_channel_;    // per stack output sink
  struct Recorded {
    int stack_channel;
    int log_channel;
    int64_t every;
    int64_t writes = 0;
  };
  std::vector<Recorded> recorded_;
  std::vector<std::pair<const Channel*, int>> truth_;  // world output → log channel
  int digest_channel_ = -1, snapshot_channel_ = -1, drop_channel_ = -1, overrun_channel_ = -1;
  int meta_channel_ = -1;
  int invalid_channel_ = -1;
  int let_channel_ = -1;

  FrameDigester frames_;
  std::vector<int64_t> pending_drops_;
  std::vector<int64_t> first_drop_tick_;
  int rotate_channel_ = -1;
  int rotate_leaf_ = -1;
  double rotate_last_ = 0.0;
  bool rotate_pending_ = false;
  int64_t rotate_every_ticks_ = 0;  // the schedule's log.rotate_every_s
  int64_t file_first_tick_ = 0;
  int keep_channel_ = -1, keep_leaf_ = -1;
  bool keep_sent_ = false;  // this file is already flagged
  int32_t file_index_ = 0;
  struct Batch {
    std::string ticks;    // packed zigzag varints (capacity reserved: no allocation per tick)
    std::string samples;  // repeated field 2: tag, length, sample bytes
    int64_t first_tick = 0;
    int64_t count = 0;
  };
  std::vector<Batch> batches_;  // per log channel (empty for unbatched ones)
  int64_t enqueued_ = 0, dropped_ = 0;
};

// Entry header in the ring: length, kind, log channel, tick, then the encoded payload.
struct RingEntry {
  uint32_t length;
  uint8_t kind;
  uint8_t pad[1];
  uint16_t channel;
  int64_t tick;
};
inline constexpr uint8_t kEntryMessage = 1;
inline constexpr uint8_t kEntryRotate = 2;  // payload: the new file's LogMeta
inline constexpr uint8_t kEntryKeep = 3;    // the open file is kept by the retention policy
inline constexpr uint8_t kEntryStop = 3;

}  // namespace roost::logs
