#include "logs/writer_thread.h"

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "logs/schema.h"
#include "runtime/wire.h"

namespace roost::logs {

WriterThread::WriterThread(ByteRing* ring, const std::vector<LogChannelSpec>& channels,
                           const RecorderOptions& options)
    : ring_(ring), channels_(channels), opt_(options) {
  for (const auto& c : channels_) {
    const std::string name = c.schema.root;
    int idx = -1;
    for (size_t i = 0; i < schema_names_.size(); ++i) {
      if (schema_names_[i] == name) idx = static_cast<int>(i);
    }
    if (idx < 0) {
      schema_names_.push_back(name);
      schema_data_.push_back(FileDescriptorSetBytes(c.schema));
      idx = static_cast<int>(schema_names_.size() - 1);
    }
    channel_schema_.push_back(idx);
  }
  sequence_.assign(channels_.size(), 0);
}

WriterThread::~WriterThread() {
  if (thread_.joinable()) Stop();
}

bool WriterThread::Start(std::string*) {
  thread_ = std::thread([this] { Run(); });
  return true;
}

void WriterThread::WaitForSpace() { std::this_thread::sleep_for(std::chrono::milliseconds(1)); }

void WriterThread::Run() {
  while (true) {
    const bool worked = Drain();
    if (!worked) {
      if (stop_.load(std::memory_order_acquire)) {
        if (!Drain()) break;  // everything queued before Stop() is written
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  CloseFile();
  ApplyRetention();
  WriteIndex(true);
}

bool WriterThread::Drain() {
  bool any = false;
  while (const char* p = ring_->Peek()) {
    RingEntry h;
    std::memcpy(&h, p, sizeof h);
    const char* payload = p + sizeof h;
    const size_t n = h.length - sizeof h;
    if (h.kind == kEntryRotate) {
      LogMeta meta;
      wire::Decode(std::string_view(payload, n), &meta);
      CloseFile();
      ApplyRetention();  // before the new file: a full disk gets its space back first
      OpenFile(meta, h.tick);
    }
    if (h.kind == kEntryKeep && !files_.empty()) files_.back().keep = true;
    if (writer_ && writer_->io_error() && h.kind == kEntryMessage) ++stats_.messages_lost_io;
    if (writer_ && writer_->is_open() && (h.kind == kEntryMessage || h.kind == kEntryRotate)) {
      const uint64_t t = static_cast<uint64_t>(h.tick) * 1'000'000ULL;
      writer_->WriteMessage(static_cast<uint16_t>(h.channel + 1), sequence_[h.channel]++, t, t,
                           payload, n);
      if (h.tick > last_tick_) last_tick_ = h.tick;
    }
    ring_->Release();
    any = true;
  }
  if (writer_ && writer_->io_error()) NoteIoError();
  return any;
}

void WriterThread::OpenFile(const LogMeta& meta, int64_t tick) {
  char name[32];
  std::snprintf(name, sizeof name, "log-%03d.mcap", meta.file_index);
  const std::string path = (std::filesystem::path(opt_.dir) / name).string();
  std::string err;
  writer_ = std::make_unique<McapWriter>(opt_.mcap);
  if (!writer_->Open(path, &err)) {
    if (stats_.error.empty()) stats_.error = err;
    return;
  }
  run_id_ = meta.run_id;
  std::vector<uint16_t> schema_ids;
  for (size_t i = 0; i < schema_names_.size(); ++i) {
    schema_ids.push_back(writer_->AddSchema(schema_names_[i], "protobuf", schema_data_[i]));
  }
  for (size_t i = 0; i < channels_.size(); ++i) {
    StringMap md{{"roost.kind", channels_[i].kind}};
    if (channels_[i].batched) md["roost.batch"] = "frame";
    if (!channels_[i].source.empty()) md["roost.source"] = channels_[i].source;
    writer_->AddChannel(schema_ids[channel_schema_[i]], channels_[i].topic, "protobuf", md);
  }
  writer_->AddMetadata("roost", {{"run_id", meta.run_id},
                                {"file_index", std::to_string(meta.file_index)},
                                {"first_tick", std::to_string(meta.first_tick)},
                                {"git_hash", meta.git_hash},
                                {"schedule", meta.stack_schedule_file},
                                {"seed", std::to_string(meta.seed)}});
  std::fill(sequence_.begin(), sequence_.end(), 0);
  files_.push_back({name, meta.file_index, tick, tick, 0, 0, false, false, false});
  last_tick_ = tick;
  ++stats_.files;
  WriteIndex(false);
}

void WriterThread::CloseFile() {
  if (!writer_ || !writer_->is_open()) return;
  const uint64_t messages = writer_->message_count();
  std::string err;
  if (!writer_->Close(&err)) NoteIoError();
  writer_.reset();
  FileEntry& f = files_.back();
  f.last_tick = last_tick_;
  f.messages = messages;
  std::error_code ec;
  f.bytes = std::filesystem::file_size(std::filesystem::path(opt_.dir) / f.file, ec);
  f.complete = true;
  stats_.bytes += f.bytes;
  stats_.messages += messages;
}

void WriterThread::WriteIndex(bool complete) {
  const std::filesystem::path dir(opt_.dir);
  const std::string tmp = (dir / "run_index.yaml.tmp").string();
  FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) return;
  std::fprintf(f, "# Roost run index: one MCAP file per sortie, in order.\nrun_id: \"%s\"\ncomplete: %s\nfiles:\n",
               run_id_.c_str(), complete ? "true" : "false");
  for (const auto& e : files_) {
    std::fprintf(f,
                 "  - {file: %s, index: %d, first_tick: %lld, last_tick: %lld, messages: %llu, "
                 "bytes: %llu, closed: %s%s%s}\n",
                 e.file.c_str(), e.index, static_cast<long long>(e.first_tick),
                 static_cast<long long>(e.last_tick), static_cast<unsigned long long>(e.messages),
                 static_cast<unsigned long long>(e.bytes), e.complete ? "true" : "false",
                 e.keep ? ", kept: true" : "", e.deleted ? ", deleted: true" : "");
  }
  std::fclose(f);
  std::filesystem::rename(tmp, dir / "run_index.yaml");
}

void WriterThread::NoteIoError() {
  if (!stats_.error.empty()) return;
  stats_.error = "write error on " + (files_.empty() ? std::string("the log file") : files_.back().file) +
                 " (disk full?): the rest of that file is lost, the flight goes on";
}

void WriterThread::ApplyRetention() {
  if (opt_.keep_files <= 0 && opt_.budget_bytes == 0) return;
  auto remove = [&](FileEntry& e) {
    std::error_code ec;
    std::filesystem::remove(std::filesystem::path(opt_.dir) / e.file, ec);
    e.deleted = true;
    ++stats_.files_deleted;
    stats_.bytes_deleted += e.bytes;
  };
  // Closed, present files, oldest first (the open one is never a candidate).
  auto present = [&](bool flagged) {
    std::vector<FileEntry*> v;
    for (auto& e : files_) {
      if (e.complete && !e.deleted && e.keep == flagged) v.push_back(&e);
    }
    return v;
  };
  if (opt_.keep_files > 0) {
    // The newest keep_files files are kept whatever they are; flagged ones are kept anyway.
    int newer = 0;
    for (auto it = files_.rbegin(); it != files_.rend(); ++it) {
      if (!it->complete || it->deleted) continue;
      if (++newer > opt_.keep_files && !it->keep) remove(*it);
    }
  }
  if (opt_.budget_bytes > 0) {
    auto used = [&] {
      uint64_t b = 0;
      for (const auto& e : files_) {
        if (e.complete && !e.deleted) b += e.bytes;
      }
      return b;
    };
    // The newest closed file is never deleted for the budget: one file larger than the whole
    // budget (a night on the pad) would otherwise take every log of the run with it.
    const FileEntry* newest = nullptr;
    for (auto it = files_.rbegin(); it != files_.rend() && !newest; ++it) {
      if (it->complete && !it->deleted) newest = &*it;
    }
    for (bool flagged : {false, true}) {
      for (FileEntry* e : present(flagged)) {
        if (used() <= opt_.budget_bytes) return;
        if (e != newest) remove(*e);
      }
    }
  }
}

WriterStats WriterThread::Stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  return stats_;
}

}  // namespace roost::logs
