#include "logs/recorder.h"

#include <algorithm>
#include <tuple>

#include <cmath>
#include <filesystem>

#include "logs/writer_thread.h"
#include "runtime/config_error.h"
#include "runtime/wire.h"

namespace roost::logs {
namespace {

struct LeafSearch {
  std::string want;
  int index = 0;
  int found = -1;
};

// "instance.port.field" of a stack output → (channel, numeric leaf index); errors name the key.
std::pair<int, int> ResolveLeaf(const Schedule& s, const Graph& stack, const std::string& spec, int line,
                                const std::string& key) {
  const size_t dot = spec.find('.', spec.find('.') + 1);
  const std::string ch_name = dot == std::string::npos ? spec : spec.substr(0, dot);
  const std::string field = dot == std::string::npos ? "" : spec.substr(dot + 1);
  const int channel = stack.ChannelIndex(ch_name);
  if (channel < 0 || field.empty()) {
    throw ConfigError(s.At(line) + key + ": '" + spec + "' must be instance.port.field of a module output");
  }
  const Channel& ch = stack.channel(channel);
  LeafSearch search{field};
  ch.type().for_each_leaf(ch.data(), &search,
                          [](void* ctx, const std::string& path, const std::string&, double, bool numeric) {
                            auto* ls = static_cast<LeafSearch*>(ctx);
                            if (numeric && path == ls->want && ls->found < 0) ls->found = ls->index;
                            ++ls->index;
                          });
  if (search.found < 0) {
    throw ConfigError(s.At(line) + key + ": " + ch_name + " (" + std::string(ch.type().name) +
                      ") has no numeric field '" + field + "'");
  }
  return {channel, search.found};
}

}  // namespace

SchemaDef BatchSchemaOf(const MessageType& sample) {
  SchemaDef inner = sample.schema();
  SchemaDef s;
  s.root = inner.root + "Batch";
  MessageDef batch{s.root, {}};
  batch.fields.push_back({"tick", 1, "sint64", false, true, "tick", "base tick of each sample"});
  batch.fields.push_back({"sample", 2, inner.root, true, true, "", "the samples, in tick order"});
  s.messages.push_back(batch);
  for (auto& m : inner.messages) s.messages.push_back(std::move(m));
  return s;
}

std::vector<LogChannelSpec> Recorder::ChannelsFor(const Graph& stack, const Graph* world) {
  std::vector<LogChannelSpec> c;
  auto plain = [](std::string topic, const MessageType* t, std::string kind, std::string source) {
    return LogChannelSpec{std::move(topic), t, std::move(kind), std::move(source), false, t->schema()};
  };
  auto batched = [](std::string topic, const MessageType* t, std::string kind, std::string source) {
    return LogChannelSpec{std::move(topic), t, std::move(kind), std::move(source), true, BatchSchemaOf(*t)};
  };
  c.push_back(plain("/roost/meta", &MessageTypeOf<LogMeta>(), "meta", ""));
  for (size_t i = 0; i < stack.input_names().size(); ++i) {
    c.push_back(batched("/roost/input/" + stack.input_names()[i],
                        &stack.input_channel_type(static_cast<int>(i)), "input",
                        stack.input_names()[i]));
  }
  for (size_t i = 0; i < stack.output_names().size(); ++i) {
    c.push_back(batched("/roost/sink/" + stack.output_names()[i],
                        &stack.output_channel(static_cast<int>(i)).type(), "sink",
                        stack.output_names()[i]));
  }
  const Schedule& s = stack.schedule();
  for (const auto& r : s.log.record) {
    const int ch = stack.ChannelIndex(r.channel);
    if (ch < 0 || r.channel.rfind("input.", 0) == 0) {
      throw ConfigError(s.At(r.line) + "log.record: no module output channel '" + r.channel + "'");
    }
    c.push_back(plain("/roost/output/" + r.channel, &stack.channel(ch).type(), "output", r.channel));
  }
  if (world) {
    for (size_t i = 0; i < world->output_names().size(); ++i) {
      const std::string& name = world->output_names()[i];
      if (stack.InputIndex(name) >= 0) continue;  // crosses the boundary: already an input
      c.push_back(batched("/roost/world/" + name, &world->output_channel(static_cast<int>(i)).type(),
                          "truth", name));
    }
  }
  c.push_back(plain("/roost/digest", &MessageTypeOf<FrameDigest>(), "digest", ""));
  c.push_back(plain("/roost/snapshot", &MessageTypeOf<SnapshotRecord>(), "snapshot", ""));
  c.push_back(plain("/roost/log/drops", &MessageTypeOf<LogDrop>(), "drop", ""));
  c.push_back(plain("/roost/log/overruns", &MessageTypeOf<LogOverrun>(), "overrun", ""));
  c.push_back(plain("/roost/log/invalid_inputs", &MessageTypeOf<LogInvalidInput>(), "invalid", ""));
  // Real time: LET jobs published after their deadline, a runtime input that replay applies.
  c.push_back(plain("/roost/runtime/let_events", &MessageTypeOf<LetEvent>(), "let", ""));
  return c;
}

Recorder::Recorder(System& system, LogMeta meta, RecorderOptions options)
    : system_(system), meta_(std::move(meta)), opt_(std::move(options)),
      ring_(opt_.queue_bytes), frames_(system.stack().channel_count()) {
  const Graph& stack = system_.stack();
  channels_ = ChannelsFor(stack, opt_.world);
  for (size_t i = 0; i < channels_.size(); ++i) {
    const auto& c = channels_[i];
    const int id = static_cast<int>(i);
    if (c.kind == "meta") meta_channel_ = id;
    if (c.kind == "input") input_channel_.push_back(id);
    if (c.kind == "sink") sink_channel_.push_back(id);
    if (c.kind == "digest") digest_channel_ = id;
    if (c.kind == "snapshot") snapshot_channel_ = id;
    if (c.kind == "drop") drop_channel_ = id;
    if (c.kind == "overrun") overrun_channel_ = id;
    if (c.kind == "invalid") invalid_channel_ = id;
    if (c.kind == "let") let_channel_ = id;
    if (c.kind == "truth") {
      truth_.push_back({&opt_.world->output_channel(opt_.world->OutputIndex(c.source)), id});
    }
  }
  const Schedule& s = stack.schedule();
  int out_index = 0;
  for (size_t i = 0; i < channels_.size(); ++i) {
    if (channels_[i].kind != "output") continue;
    recorded_.push_back({stack.ChannelIndex(channels_[i].source), static_cast<int>(i),
                         s.log.record[out_index++].every_ticks});
  }
  meta_.digest_period_ticks = 50;
  meta_.snapshot_every_ticks = s.log.snapshot_every_ticks;
  rotate_every_ticks_ = s.log.rotate_every_ticks;
  meta_.stack_channels = stack.channel_names();
  pending_drops_.assign(channels_.size(), 0);
  batches_.resize(channels_.size());
  for (size_t i = 0; i < channels_.size(); ++i) {
    if (!channels_[i].batched) continue;
    batches_[i].ticks.reserve(50 * 10);
    batches_[i].samples.reserve(64 << 10);
  }
  first_drop_tick_.assign(channels_.size(), 0);

  if (!s.log.rotate_on.empty()) {
    std::tie(rotate_channel_, rotate_leaf_) = ResolveLeaf(s, stack, s.log.rotate_on, s.log.rotate_line, "log.rotate_on");
    const Channel& ch = stack.channel(rotate_channel_);
    rotate_last_ = ch.type().leaf_value(ch.data(), rotate_leaf_);
  }
  if (!s.log.keep_if.empty()) {
    std::tie(keep_channel_, keep_leaf_) = ResolveLeaf(s, stack, s.log.keep_if, s.log.keep_if_line, "log.keep_if.field");
  }
  system_.boundary().AddObserver(this);
  system_.AddSink(this);
  system_.AddTickObserver(this);
}

Recorder::~Recorder() {
  if (writer_) Finish();
}

bool Recorder::Start(int64_t first_tick, std::string* error) {
  std::error_code ec;
  std::filesystem::create_directories(opt_.dir, ec);
  if (ec) {
    *error = opt_.dir + ": cannot create log directory: " + ec.message();
    return false;
  }
  writer_ = std::make_unique<WriterThread>(&ring_, channels_, opt_);
  if (!writer_->Start(error)) {
    writer_.reset();
    return false;
  }
  Rotate(first_tick);
  return true;
}

bool Recorder::Write(int channel, int64_t tick, uint8_t kind, const MessageType& type,
                     const void* data) {
  const size_t payload = type.encoded_size(data);
  char* p = ring_.Reserve(sizeof(RingEntry) + payload);
  if (!p) return false;
  RingEntry h{static_cast<uint32_t>(sizeof(RingEntry) + payload), kind, {0},
              static_cast<uint16_t>(channel), tick};
  std::memcpy(p, &h, sizeof h);
  type.encode_fixed(data, p + sizeof h, payload);
  ring_.Commit();
  ++enqueued_;
  return true;
}

bool Recorder::ReportDrops(int channel, int64_t tick) {
  // Earlier drops on this channel are reported before anything else of it is logged, so the log
  // says where its gap is; until that record fits, the channel's messages keep being dropped
  // (the gap stays one interval).
  if (pending_drops_[channel] == 0) return true;
  const LogDrop d{first_drop_tick_[channel], tick - 1, static_cast<uint32_t>(channel + 1),
                  static_cast<uint64_t>(pending_drops_[channel])};
  if (!Write(drop_channel_, tick, kEntryMessage, MessageTypeOf<LogDrop>(), &d)) return false;
  pending_drops_[channel] = 0;
  return true;
}

bool Recorder::Enqueue(int channel, int64_t tick, uint8_t kind, const MessageType& type,
                       const void* data) {
  if (ReportDrops(channel, tick) && Write(channel, tick, kind, type, data)) return true;
  if (opt_.lossless && sizeof(RingEntry) + type.encoded_size(data) <= ring_.capacity() / 2) {
    while (!(ReportDrops(channel, tick) && Write(channel, tick, kind, type, data))) writer_->WaitForSpace();
    return true;
  }
  if (pending_drops_[channel]++ == 0) first_drop_tick_[channel] = tick;
  ++dropped_;
  return false;
}

template <class T>
void Recorder::EnqueueValue(int channel, int64_t tick, const T& value) {
  Enqueue(channel, tick, kEntryMessage, MessageTypeOf<T>(), &value);
}

void Recorder::OnInput(int64_t tick, int stream, const Channel& value) {
  AddToBatch(input_channel_[stream], tick, value.type(), value.data());
}

void Recorder::OnInvalidInput(int64_t tick, int stream, const std::string& field) {
  const LogInvalidInput e{tick, static_cast<uint32_t>(input_channel_[stream] + 1), field};
  EnqueueValue(invalid_channel_, tick, e);
}

void Recorder::OnOutput(int64_t tick, int sink, const Channel& value) {
  AddToBatch(sink_channel_[sink], tick, value.type(), value.data());
}

void Recorder::AddToBatch(int channel, int64_t tick, const MessageType& type, const void* data) {
  Batch& b = batches_[channel];
  const size_t n = type.encoded_size(data);
  // A batch that would outgrow its reserved buffer is sent now (e.g. camera frames).
  if (b.count > 0 && b.samples.size() + n + 16 > b.samples.capacity()) FlushBatches();
  if (b.count == 0) b.first_tick = tick;
  wire::StringSink ticks(&b.ticks);
  wire::PutVarint(wire::ZigZag(tick), ticks);
  wire::StringSink samples(&b.samples);
  wire::PutVarint(wire::Tag(2, 2), samples);
  wire::PutVarint(n, samples);
  const size_t at = b.samples.size();
  b.samples.resize(at + n);  // within the reserved capacity except for oversized samples
  type.encode_fixed(data, b.samples.data() + at, n);
  ++b.count;
}

void Recorder::FlushBatches() {
  for (size_t c = 0; c < batches_.size(); ++c) {
    Batch& b = batches_[c];
    if (b.count == 0) continue;
    // Batch message: field 1 (packed ticks), then the samples as field 2.
    char head[24];
    wire::FixedSink hs(head, sizeof head);
    wire::PutVarint(wire::Tag(1, 2), hs);
    wire::PutVarint(b.ticks.size(), hs);
    const size_t payload = hs.size() + b.ticks.size() + b.samples.size();
    char* p = ReportDrops(static_cast<int>(c), b.first_tick)
                  ? ring_.Reserve(sizeof(RingEntry) + payload)
                  : nullptr;
    // Lossless (lockstep): wait for the writer while the batch can fit the ring at all.
    while (!p && opt_.lossless && sizeof(RingEntry) + payload <= ring_.capacity() / 2) {
      writer_->WaitForSpace();
      p = ReportDrops(static_cast<int>(c), b.first_tick) ? ring_.Reserve(sizeof(RingEntry) + payload) : nullptr;
    }
    if (p) {
      RingEntry h{static_cast<uint32_t>(sizeof(RingEntry) + payload), kEntryMessage, {0},
                  static_cast<uint16_t>(c), b.first_tick};
      std::memcpy(p, &h, sizeof h);
      char* q = p + sizeof h;
      std::memcpy(q, head, hs.size());
      std::memcpy(q + hs.size(), b.ticks.data(), b.ticks.size());
      std::memcpy(q + hs.size() + b.ticks.size(), b.samples.data(), b.samples.size());
      ring_.Commit();
      ++enqueued_;
    } else {
      if (pending_drops_[c] == 0) first_drop_tick_[c] = b.first_tick;
      pending_drops_[c] += b.count;
      dropped_ += b.count;
    }
    b.ticks.clear();
    b.samples.clear();
    b.count = 0;
  }
}

void Recorder::OnTickEnd(int64_t tick, const Graph& stack) {
  if (tick % opt_.truth_every_ticks == 0) {
    for (const auto& [ch, log_channel] : truth_) {
      if (ch->last_write_tick() == tick) AddToBatch(log_channel, tick, ch->type(), ch->data());
    }
  }
  frames_.AddTick(tick, stack);
  for (const LetEvent& e : stack.let_events()) EnqueueValue(let_channel_, tick, e);
  for (auto& r : recorded_) {
    const Channel& ch = stack.channel(r.stack_channel);
    if (ch.last_write_tick() != tick) continue;
    if (r.writes++ % r.every == 0) {
      Enqueue(r.log_channel, tick, kEntryMessage, ch.type(), ch.data());
    }
  }
  if (rotate_channel_ >= 0) {
    const Channel& ch = stack.channel(rotate_channel_);
    if (ch.last_write_tick() == tick) {
      const double v = ch.type().leaf_value(ch.data(), rotate_leaf_);
      if (!(v == rotate_last_)) {
        rotate_last_ = v;
        rotate_pending_ = true;
      }
    }
  }
  if (keep_channel_ >= 0 && !keep_sent_) CheckKeep(tick, stack);
  if (FrameDigester::IsFrameEnd(tick, meta_.digest_period_ticks)) {
    FlushBatches();
    EnqueueValue(digest_channel_, tick, frames_.Close(tick, meta_.digest_period_ticks));
    // Files and snapshots start on frame boundaries, so every file replays whole frames.
    if (rotate_every_ticks_ > 0 && tick + 1 - file_first_tick_ >= rotate_every_ticks_) rotate_pending_ = true;
    if (rotate_pending_) {
      rotate_pending_ = false;
      Rotate(tick + 1);
    } else if ((tick + 1) % meta_.snapshot_every_ticks == 0) {
      Snapshot(tick + 1, /*must_write=*/false);
    }
  }
}

void Recorder::RecordOverrun(int64_t tick, int32_t rate_hz, int64_t exec_ns, int64_t budget_ns) {
  const LogOverrun o{tick, rate_hz, exec_ns, budget_ns};
  EnqueueValue(overrun_channel_, tick, o);
}

void Recorder::Snapshot(int64_t next_tick, bool must_write) {
  // Allocates (once per snapshot period, not per tick): the graph state is variable-sized.
  const SnapshotRecord r =
      ToRecord(system_.stack().Snapshot(next_tick), system_.stack().StateDigest());
  if (!must_write) {
    EnqueueValue(snapshot_channel_, next_tick, r);
    return;
  }
  // A file's first snapshot is what makes it replayable alone: never dropped (unless it can
  // never fit the ring, which is a configuration error, counted as a drop).
  if (sizeof(RingEntry) + wire::MessageSize(r) > ring_.capacity() / 2) {
    Enqueue(snapshot_channel_, next_tick, kEntryMessage, MessageTypeOf<SnapshotRecord>(), &r);
    return;
  }
  while (!Write(snapshot_channel_, next_tick, kEntryMessage, MessageTypeOf<SnapshotRecord>(), &r)) {
    writer_->WaitForSpace();
  }
}

void Recorder::CheckKeep(int64_t tick, const Graph& stack) {
  const Channel& ch = stack.channel(keep_channel_);
  if (ch.last_write_tick() != tick) return;
  const double v = ch.type().leaf_value(ch.data(), keep_leaf_);
  const auto& want = system_.stack().schedule().log.keep_if_values;
  if (std::find(want.begin(), want.end(), v) == want.end()) return;
  keep_sent_ = true;
  // Rare (once per flagged file) and must not be lost: wait for room like a rotation.
  const LogMeta empty;
  while (!Write(meta_channel_, tick, kEntryKeep, MessageTypeOf<LogMeta>(), &empty)) writer_->WaitForSpace();
}

void Recorder::Rotate(int64_t next_tick) {
  keep_sent_ = false;
  meta_.file_index = file_index_++;
  meta_.first_tick = next_tick;
  file_first_tick_ = next_tick;
  // The rotate entry must not be dropped: wait for room (a full ring here means the disk is
  // far behind; the tick thread pauses at most until the writer frees space).
  while (!Write(meta_channel_, next_tick, kEntryRotate, MessageTypeOf<LogMeta>(), &meta_)) {
    writer_->WaitForSpace();
  }
  Snapshot(next_tick, /*must_write=*/true);
}

RecorderStats Recorder::Finish() {
  RecorderStats st;
  if (!writer_) return st;
  FlushBatches();
  // Drops not yet reported get their record now, waiting for space if needed.
  for (size_t c = 0; c < pending_drops_.size(); ++c) {
    if (pending_drops_[c] == 0) continue;
    const LogDrop d{first_drop_tick_[c], first_drop_tick_[c], static_cast<uint32_t>(c + 1),
                    static_cast<uint64_t>(pending_drops_[c])};
    while (!Write(drop_channel_, first_drop_tick_[c], kEntryMessage, MessageTypeOf<LogDrop>(), &d)) {
      writer_->WaitForSpace();
    }
    pending_drops_[c] = 0;
  }
  const WriterStats ws = writer_->Stop();
  writer_.reset();
  st.enqueued = enqueued_;
  st.dropped = dropped_;
  st.queue_high_water = ring_.high_water();
  st.files = ws.files;
  st.bytes = ws.bytes;
  st.messages = ws.messages;
  st.error = ws.error;
  st.files_deleted = ws.files_deleted;
  st.bytes_deleted = ws.bytes_deleted;
  st.messages_lost_io = ws.messages_lost_io;
  return st;
}

}  // namespace roost::logs
