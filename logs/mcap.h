// MCAP container (mcap.dev/spec): a writer and a reader of the records Roost uses — magic,
// Header, Schema, Channel, Message, Chunk (zstd, CRC32 of the uncompressed records from zlib),
// MessageIndex, Metadata, DataEnd (data-section CRC), and the summary: Schema, Channel,
// Statistics, ChunkIndex and MetadataIndex groups, SummaryOffset records, Footer (summary CRC).
//
// Crash safety: the writer only appends. Schemas and channels are written outside chunks at
// open; messages go into chunks of about one second of log time, each written whole with its
// message indexes. A file cut at any byte therefore holds every chunk finished before the cut;
// McapReader::Scan stops at the first incomplete or corrupt record and says where, and
// RecoverMcap rewrites what was complete with a fresh summary.
#pragma once

#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace roost::logs {

inline constexpr char kMcapMagic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum class Op : uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05,
  kChunk = 0x06, kMessageIndex = 0x07, kChunkIndex = 0x08, kAttachment = 0x09,
  kAttachmentIndex = 0x0A, kStatistics = 0x0B, kMetadata = 0x0C, kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

using StringMap = std::map<std::string, std::string>;

struct McapWriterOptions {
  int64_t chunk_duration_ns = 1'000'000'000;  // roll the chunk after this much log time
  size_t chunk_max_bytes = 8 << 20;            // or this many uncompressed bytes
  // Camera frames are mostly sensor noise: level 5 wrote 2.5 % smaller logs than 1 (394 vs 404 MB
  // for a half-hour campaign) and took 18 % more wall time in lockstep.
  int zstd_level = 1;
  bool sync_each_chunk = false;                // fdatasync after each chunk (slow disks: off)
  // A channel with more messages than this in one chunk gets no MessageIndex record. The spec
  // allows it, but @mcap/core's indexed reader (and so Foxglove) then does not see those
  // messages: keep the default (index everything) for logs people open.
  size_t max_indexed_per_chunk = SIZE_MAX;
  std::string profile = "roost";
  std::string library = "roost";
  // Fault injection (tests): writes that would take a file past this many bytes fail as on a
  // full disk. 0: never.
  uint64_t fail_after_bytes = 0;
};

class McapWriter {
 public:
  explicit McapWriter(McapWriterOptions options = {}) : opt_(std::move(options)) {}
  ~McapWriter();
  bool Open(const std::string& path, std::string* error);
  bool is_open() const { return file_ != nullptr; }

  uint16_t AddSchema(const std::string& name, const std::string& encoding,
                     const std::string& data);
  uint16_t AddChannel(uint16_t schema_id, const std::string& topic, const std::string& encoding,
                      const StringMap& metadata);
  void AddMetadata(const std::string& name, const StringMap& values);
  void WriteMessage(uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                    uint64_t publish_time, const char* data, size_t size);
  // Writes the open chunk now (the writer calls it when a chunk is complete).
  void FlushChunk();
  // Finishes the file: last chunk, DataEnd, summary, footer, magic. False on an I/O error.
  bool Close(std::string* error);

  uint64_t bytes_written() const { return offset_; }
  uint64_t message_count() const { return message_count_; }
  bool io_error() const { return io_error_; }

 private:
  struct ChunkIndexEntry {
    uint64_t start_time, end_time, offset, length;
    std::map<uint16_t, uint64_t> index_offsets;
    uint64_t index_length, compressed_size, uncompressed_size;
  };
  void Append(const std::string& bytes);  // to the file, tracking offset and data CRC

  McapWriterOptions opt_;
  FILE* file_ = nullptr;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;
  bool io_error_ = false;
  std::string schema_records_, channel_records_;  // repeated in the summary
  uint16_t next_schema_ = 1, next_channel_ = 1;
  // Open chunk.
  std::string chunk_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  // Summary data.
  std::vector<ChunkIndexEntry> chunk_indexes_;
  std::vector<std::pair<uint64_t, uint64_t>> metadata_offsets_;  // offset, length
  std::vector<std::string> metadata_names_;
  std::map<uint16_t, uint64_t> channel_counts_;
  uint64_t message_count_ = 0, first_time_ = UINT64_MAX, last_time_ = 0;
  uint32_t schema_count_ = 0, channel_count_ = 0;
};

struct McapSchema {
  uint16_t id = 0;
  std::string name, encoding, data;
};
struct McapChannel {
  uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  StringMap metadata;
};
struct McapMessage {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0, publish_time = 0;
  std::string_view data;
};

struct McapScanReport {
  bool clean = false;          // every record good and a valid summary and footer at the end
  uint64_t good_bytes = 0;     // offset just past the last good record of the data section
  uint64_t messages = 0;
  uint64_t chunks = 0;
  std::vector<std::string> problems;  // "offset N: what", in file order
};

struct McapStatistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0, metadata_count = 0, chunk_count = 0;
  uint64_t start_time = 0, end_time = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

class McapReader {
 public:
  bool Open(const std::string& path, std::string* error);
  bool OpenBytes(std::string bytes, std::string* error);

  // Reads the data section in order; calls on_message for every message of every good chunk.
  // Never throws or crashes on bad input: stops at the first damaged record and reports it.
  // With keep_chunks, decompressed chunks stay in memory, so message views stay valid for the
  // reader's lifetime (no copy needed); otherwise a view is valid during the callback only.
  McapScanReport Scan(const std::function<void(const McapMessage&)>& on_message,
                      bool keep_chunks = false);

  // Parses the summary through the footer; false (with the reason) if absent or corrupt.
  bool ReadStatistics(McapStatistics* stats, std::string* error) const;

  const std::map<uint16_t, McapSchema>& schemas() const { return schemas_; }
  const std::map<uint16_t, McapChannel>& channels() const { return channels_; }
  const std::vector<std::pair<std::string, StringMap>>& metadata() const { return metadata_; }
  const std::string& path() const { return path_; }
  size_t size() const { return bytes_.size(); }

 private:
  std::string path_;
  std::string bytes_;
  std::map<uint16_t, McapSchema> schemas_;
  std::map<uint16_t, McapChannel> channels_;
  std::vector<std::pair<std::string, StringMap>> metadata_;
  std::deque<std::string> kept_chunks_;
};

// Rewrites the complete part of a (possibly truncated or damaged) MCAP file as a valid file
// with a fresh summary. Returns the scan report of the input.
McapScanReport RecoverMcap(const std::string& in_path, const std::string& out_path,
                           std::string* error);

}  // namespace roost::logs
