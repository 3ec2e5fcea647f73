#include "logs/mcap.h"

#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace roost::logs {
namespace {

// ---- little-endian encoding -------------------------------------------------------------------

void U8(std::string* o, uint8_t v) { o->push_back(static_cast<char>(v)); }
void U16(std::string* o, uint16_t v) {
  for (int i = 0; i < 2; ++i) o->push_back(static_cast<char>(v >> (8 * i)));
}
void U32(std::string* o, uint32_t v) {
  for (int i = 0; i < 4; ++i) o->push_back(static_cast<char>(v >> (8 * i)));
}
void U64(std::string* o, uint64_t v) {
  for (int i = 0; i < 8; ++i) o->push_back(static_cast<char>(v >> (8 * i)));
}
void Str(std::string* o, const std::string& s) {
  U32(o, static_cast<uint32_t>(s.size()));
  o->append(s);
}
void Map(std::string* o, const StringMap& m) {
  std::string body;
  for (const auto& [k, v] : m) {
    Str(&body, k);
    Str(&body, v);
  }
  U32(o, static_cast<uint32_t>(body.size()));
  o->append(body);
}
std::string Record(Op op, const std::string& body) {
  std::string r;
  r.reserve(body.size() + 9);
  U8(&r, static_cast<uint8_t>(op));
  U64(&r, body.size());
  r.append(body);
  return r;
}
uint32_t Crc(uint32_t crc, const char* p, size_t n) {
  // zlib's crc32 takes uInt lengths; feed large buffers in pieces.
  while (n > 0) {
    const uInt step = static_cast<uInt>(std::min<size_t>(n, 1u << 30));
    crc = static_cast<uint32_t>(crc32(crc, reinterpret_cast<const Bytef*>(p), step));
    p += step;
    n -= step;
  }
  return crc;
}

// ---- bounds-checked decoding ------------------------------------------------------------------

class Cursor {
 public:
  Cursor(const char* p, size_t n) : p_(p), end_(p + n) {}
  bool ok() const { return ok_; }
  size_t left() const { return static_cast<size_t>(end_ - p_); }
  uint64_t Uint(int bytes) {
    if (!ok_ || left() < static_cast<size_t>(bytes)) {
      ok_ = false;
      return 0;
    }
    uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(p_[i])) << (8 * i);
    p_ += bytes;
    return v;
  }
  std::string_view Bytes(uint64_t n) {
    if (!ok_ || left() < n) {
      ok_ = false;
      return {};
    }
    std::string_view s(p_, n);
    p_ += n;
    return s;
  }
  std::string String() { return std::string(Bytes(Uint(4))); }
  StringMap Map() {
    StringMap m;
    Cursor c = Sub(Uint(4));
    while (ok_ && c.ok() && c.left() > 0) {
      std::string k = c.String();
      std::string v = c.String();
      if (c.ok()) m[k] = v;
    }
    if (!c.ok()) ok_ = false;
    return m;
  }
  Cursor Sub(uint64_t n) {
    std::string_view s = Bytes(n);
    return Cursor(s.data(), ok_ ? s.size() : 0);
  }
  std::string_view Rest() { return Bytes(left()); }

 private:
  const char* p_;
  const char* end_;
  bool ok_ = true;
};

const char* OpName(uint8_t op) {
  static const char* kNames[] = {"?",          "header",        "footer",     "schema",
                                 "channel",    "message",       "chunk",      "message index",
                                 "chunk index", "attachment",   "attachment index",
                                 "statistics", "metadata",      "metadata index",
                                 "summary offset", "data end"};
  return op < 16 ? kNames[op] : "unknown";
}

std::string At(uint64_t offset, const std::string& what) {
  return "offset " + std::to_string(offset) + ": " + what;
}

}  // namespace

// ---- writer -------------------------------------------------------------------------------------

McapWriter::~McapWriter() {
  if (file_) {
    std::string ignored;
    Close(&ignored);
  }
}

void McapWriter::Append(const std::string& bytes) {
  if (!file_) return;
  if (opt_.fail_after_bytes > 0 && offset_ + bytes.size() > opt_.fail_after_bytes) {
    io_error_ = true;  // as ENOSPC: nothing more reaches the file
    return;
  }
  if (io_error_) return;  // a short write leaves the file unusable past it
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) io_error_ = true;
  data_crc_ = Crc(data_crc_, bytes.data(), bytes.size());
  offset_ += bytes.size();
}

bool McapWriter::Open(const std::string& path, std::string* error) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) {
    *error = path + ": cannot create: " + std::strerror(errno);
    return false;
  }
  Append(std::string(kMcapMagic, 8));
  std::string h;
  Str(&h, opt_.profile);
  Str(&h, opt_.library);
  Append(Record(Op::kHeader, h));
  std::fflush(file_);
  return true;
}

uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding,
                               const std::string& data) {
  const uint16_t id = next_schema_++;
  std::string b;
  U16(&b, id);
  Str(&b, name);
  Str(&b, encoding);
  Str(&b, data);
  const std::string r = Record(Op::kSchema, b);
  Append(r);
  schema_records_ += r;
  ++schema_count_;
  return id;
}

uint16_t McapWriter::AddChannel(uint16_t schema_id, const std::string& topic,
                                const std::string& encoding, const StringMap& metadata) {
  const uint16_t id = next_channel_++;
  std::string b;
  U16(&b, id);
  U16(&b, schema_id);
  Str(&b, topic);
  Str(&b, encoding);
  Map(&b, metadata);
  const std::string r = Record(Op::kChannel, b);
  Append(r);
  channel_records_ += r;
  ++channel_count_;
  channel_counts_[id] = 0;
  if (file_) std::fflush(file_);
  return id;
}

void McapWriter::AddMetadata(const std::string& name, const StringMap& values) {
  FlushChunk();  // metadata sits between chunks, never inside one
  std::string b;
  Str(&b, name);
  Map(&b, values);
  const std::string r = Record(Op::kMetadata, b);
  metadata_offsets_.push_back({offset_, r.size()});
  metadata_names_.push_back(name);
  Append(r);
  if (file_) std::fflush(file_);
}

void McapWriter::WriteMessage(uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                              uint64_t publish_time, const char* data, size_t size) {
  if (chunk_has_messages_ &&
      (log_time >= chunk_start_ + static_cast<uint64_t>(opt_.chunk_duration_ns) ||
       chunk_.size() + size > opt_.chunk_max_bytes)) {
    FlushChunk();
  }
  if (!chunk_has_messages_) {
    chunk_start_ = log_time;
    chunk_end_ = log_time;
    chunk_has_messages_ = true;
  }
  chunk_index_[channel_id].push_back({log_time, chunk_.size()});
  U8(&chunk_, static_cast<uint8_t>(Op::kMessage));
  U64(&chunk_, 2 + 4 + 8 + 8 + size);
  U16(&chunk_, channel_id);
  U32(&chunk_, sequence);
  U64(&chunk_, log_time);
  U64(&chunk_, publish_time);
  chunk_.append(data, size);
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  ++channel_counts_[channel_id];
  ++message_count_;
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
}

void McapWriter::FlushChunk() {
  if (!chunk_has_messages_ || !file_) return;
  std::string compressed(ZSTD_compressBound(chunk_.size()), '\0');
  const size_t n = ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(),
                                 chunk_.size(), opt_.zstd_level);
  std::string compression = "zstd";
  if (ZSTD_isError(n)) {
    compressed = chunk_;  // store uncompressed rather than lose the data
    compression = "";
  } else {
    compressed.resize(n);
  }
  std::string b;
  U64(&b, chunk_start_);
  U64(&b, chunk_end_);
  U64(&b, chunk_.size());
  U32(&b, Crc(0, chunk_.data(), chunk_.size()));
  Str(&b, compression);
  U64(&b, compressed.size());
  b.append(compressed);
  const std::string rec = Record(Op::kChunk, b);

  ChunkIndexEntry e{chunk_start_, chunk_end_, offset_, rec.size(), {}, 0, compressed.size(),
                    chunk_.size()};
  // Chunk and its message indexes are one write: a reader never sees one without the other
  // unless the file was cut inside that write, which the scan treats as an incomplete chunk.
  std::string out = rec;
  const uint64_t index_start = offset_ + rec.size();
  for (const auto& [ch, entries] : chunk_index_) {
    if (entries.size() > opt_.max_indexed_per_chunk) continue;
    std::string mi;
    U16(&mi, ch);
    U32(&mi, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      U64(&mi, t);
      U64(&mi, off);
    }
    e.index_offsets[ch] = index_start + (out.size() - rec.size());
    out += Record(Op::kMessageIndex, mi);
  }
  e.index_length = out.size() - rec.size();
  Append(out);
  std::fflush(file_);
  if (opt_.sync_each_chunk) fdatasync(fileno(file_));
  chunk_indexes_.push_back(e);
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

bool McapWriter::Close(std::string* error) {
  if (!file_) return true;
  FlushChunk();
  std::string de;
  U32(&de, data_crc_);
  Append(Record(Op::kDataEnd, de));

  const uint64_t summary_start = offset_;
  std::string summary;
  std::vector<std::tuple<Op, uint64_t, uint64_t>> groups;
  auto group = [&](Op op, const std::string& records) {
    if (records.empty()) return;
    groups.push_back({op, summary_start + summary.size(), records.size()});
    summary += records;
  };
  group(Op::kSchema, schema_records_);
  group(Op::kChannel, channel_records_);
  {
    std::string st;
    U64(&st, message_count_);
    U16(&st, static_cast<uint16_t>(schema_count_));
    U32(&st, channel_count_);
    U32(&st, 0);  // attachments
    U32(&st, static_cast<uint32_t>(metadata_offsets_.size()));
    U32(&st, static_cast<uint32_t>(chunk_indexes_.size()));
    U64(&st, message_count_ ? first_time_ : 0);
    U64(&st, message_count_ ? last_time_ : 0);
    std::string counts;
    for (const auto& [ch, c] : channel_counts_) {
      U16(&counts, ch);
      U64(&counts, c);
    }
    U32(&st, static_cast<uint32_t>(counts.size()));
    st += counts;
    group(Op::kStatistics, Record(Op::kStatistics, st));
  }
  {
    std::string recs;
    for (const auto& e : chunk_indexes_) {
      std::string b;
      U64(&b, e.start_time);
      U64(&b, e.end_time);
      U64(&b, e.offset);
      U64(&b, e.length);
      std::string m;
      for (const auto& [ch, off] : e.index_offsets) {
        U16(&m, ch);
        U64(&m, off);
      }
      U32(&b, static_cast<uint32_t>(m.size()));
      b += m;
      U64(&b, e.index_length);
      Str(&b, "zstd");
      U64(&b, e.compressed_size);
      U64(&b, e.uncompressed_size);
      recs += Record(Op::kChunkIndex, b);
    }
    group(Op::kChunkIndex, recs);
  }
  {
    std::string recs;
    for (size_t i = 0; i < metadata_offsets_.size(); ++i) {
      std::string b;
      U64(&b, metadata_offsets_[i].first);
      U64(&b, metadata_offsets_[i].second);
      Str(&b, metadata_names_[i]);
      recs += Record(Op::kMetadataIndex, b);
    }
    group(Op::kMetadataIndex, recs);
  }
  const uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& [op, start, len] : groups) {
    std::string b;
    U8(&b, static_cast<uint8_t>(op));
    U64(&b, start);
    U64(&b, len);
    summary += Record(Op::kSummaryOffset, b);
  }
  // The footer's CRC covers the summary, the summary offsets and the footer up to the CRC.
  std::string footer;
  U8(&footer, static_cast<uint8_t>(Op::kFooter));
  U64(&footer, 8 + 8 + 4);
  U64(&footer, summary_start);
  U64(&footer, summary_offset_start);
  uint32_t crc = Crc(0, summary.data(), summary.size());
  crc = Crc(crc, footer.data(), footer.size());
  U32(&footer, crc);
  Append(summary);
  Append(footer);
  Append(std::string(kMcapMagic, 8));
  bool ok = std::fflush(file_) == 0 && !io_error_;
  ok = (std::fclose(file_) == 0) && ok;
  file_ = nullptr;
  if (!ok) *error = "write error while closing the log";
  return ok;
}

// ---- reader -------------------------------------------------------------------------------------

bool McapReader::Open(const std::string& path, std::string* error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    // fopen takes a directory and ftell then reports an absurd size.
    *error = path + ": a directory, not an MCAP file (its files are log-000.mcap, ...)";
    return false;
  }
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    *error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  std::string bytes;
  std::fseek(f, 0, SEEK_END);
  const long n = std::ftell(f);
  std::fseek(f, 0, SEEK_SET);
  bytes.resize(n > 0 ? static_cast<size_t>(n) : 0);
  const size_t got = bytes.empty() ? 0 : std::fread(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  bytes.resize(got);
  path_ = path;
  return OpenBytes(std::move(bytes), error);
}

bool McapReader::OpenBytes(std::string bytes, std::string* error) {
  bytes_ = std::move(bytes);
  if (bytes_.size() < 8 || std::memcmp(bytes_.data(), kMcapMagic, 8) != 0) {
    *error = (path_.empty() ? std::string("log") : path_) + ": not an MCAP file (bad magic)";
    return false;
  }
  return true;
}

McapScanReport McapReader::Scan(const std::function<void(const McapMessage&)>& on_message,
                                bool keep_chunks) {
  kept_chunks_.clear();
  McapScanReport rep;
  schemas_.clear();
  channels_.clear();
  metadata_.clear();
  const char* base = bytes_.data();
  const uint64_t size = bytes_.size();
  uint64_t off = 8;
  bool saw_header = false;
  rep.good_bytes = off;

  auto parse_inner = [&](Cursor body, uint8_t op, uint64_t at, McapMessage* msg) -> bool {
    switch (static_cast<Op>(op)) {
      case Op::kSchema: {
        McapSchema s;
        s.id = static_cast<uint16_t>(body.Uint(2));
        s.name = body.String();
        s.encoding = body.String();
        s.data = body.String();
        if (!body.ok()) return false;
        schemas_[s.id] = s;
        return true;
      }
      case Op::kChannel: {
        McapChannel c;
        c.id = static_cast<uint16_t>(body.Uint(2));
        c.schema_id = static_cast<uint16_t>(body.Uint(2));
        c.topic = body.String();
        c.message_encoding = body.String();
        c.metadata = body.Map();
        if (!body.ok()) return false;
        channels_[c.id] = c;
        return true;
      }
      case Op::kMessage: {
        msg->channel_id = static_cast<uint16_t>(body.Uint(2));
        msg->sequence = static_cast<uint32_t>(body.Uint(4));
        msg->log_time = body.Uint(8);
        msg->publish_time = body.Uint(8);
        msg->data = body.Rest();
        if (!body.ok()) return false;
        if (!channels_.count(msg->channel_id)) {
          rep.problems.push_back(At(at, "message on unknown channel " +
                                            std::to_string(msg->channel_id)));
          return false;
        }
        return true;
      }
      default:
        return true;  // other records may appear in chunks in other writers' files
    }
  };

  while (off < size) {
    if (size - off < 9) {
      rep.problems.push_back(At(off, "truncated record header (" + std::to_string(size - off) +
                                         " bytes left)"));
      break;
    }
    const uint8_t op = static_cast<uint8_t>(base[off]);
    uint64_t len = 0;
    for (int i = 0; i < 8; ++i) len |= static_cast<uint64_t>(static_cast<uint8_t>(base[off + 1 + i])) << (8 * i);
    if (len > size - off - 9) {
      rep.problems.push_back(At(off, std::string(OpName(op)) + " record truncated: needs " +
                                         std::to_string(len) + " bytes, " +
                                         std::to_string(size - off - 9) + " present"));
      break;
    }
    Cursor body(base + off + 9, len);
    const uint64_t rec_end = off + 9 + len;
    if (!saw_header) {
      if (op != static_cast<uint8_t>(Op::kHeader)) {
        rep.problems.push_back(At(off, "first record is not a header"));
        break;
      }
      saw_header = true;
    }
    bool stop = false, ok = true;
    switch (static_cast<Op>(op)) {
      case Op::kHeader:
      case Op::kMessageIndex:
      case Op::kChunkIndex:
      case Op::kAttachment:
      case Op::kAttachmentIndex:
      case Op::kStatistics:
      case Op::kMetadataIndex:
      case Op::kSummaryOffset:
        break;
      case Op::kSchema:
      case Op::kChannel: {
        McapMessage unused;
        ok = parse_inner(body, op, off, &unused);
        break;
      }
      case Op::kMessage: {
        McapMessage m;
        ok = parse_inner(body, op, off, &m);
        if (ok) {
          on_message(m);
          ++rep.messages;
        }
        break;
      }
      case Op::kMetadata: {
        std::string name = body.String();
        StringMap m = body.Map();
        ok = body.ok();
        if (ok) metadata_.push_back({name, m});
        break;
      }
      case Op::kChunk: {
        body.Uint(8);
        body.Uint(8);
        const uint64_t usize = body.Uint(8);
        const uint32_t ucrc = static_cast<uint32_t>(body.Uint(4));
        const std::string compression = body.String();
        const std::string_view records = body.Bytes(body.Uint(8));
        if (!body.ok()) {
          rep.problems.push_back(At(off, "chunk header malformed"));
          stop = true;
          break;
        }
        std::string local;
        std::string& plain = keep_chunks ? kept_chunks_.emplace_back() : local;
        if (compression == "zstd") {
          if (usize > (1ull << 32)) {
            rep.problems.push_back(At(off, "chunk claims an implausible size"));
            stop = true;
            break;
          }
          plain.resize(usize);
          const size_t n = ZSTD_decompress(plain.data(), plain.size(), records.data(),
                                           records.size());
          if (ZSTD_isError(n) || n != usize) {
            rep.problems.push_back(At(off, std::string("chunk does not decompress (zstd: ") +
                                               (ZSTD_isError(n) ? ZSTD_getErrorName(n) : "size mismatch") + ")"));
            stop = true;
            break;
          }
        } else if (compression.empty()) {
          plain.assign(records);
        } else {
          rep.problems.push_back(At(off, "unsupported chunk compression '" + compression + "'"));
          stop = true;
          break;
        }
        if (ucrc != 0 && Crc(0, plain.data(), plain.size()) != ucrc) {
          rep.problems.push_back(At(off, "chunk CRC mismatch"));
          stop = true;
          break;
        }
        // Validate every inner record before delivering any message of the chunk.
        std::vector<McapMessage> msgs;
        uint64_t io = 0;
        while (io < plain.size() && !stop) {
          if (plain.size() - io < 9) {
            stop = true;
            break;
          }
          const uint8_t iop = static_cast<uint8_t>(plain[io]);
          uint64_t ilen = 0;
          for (int i = 0; i < 8; ++i) ilen |= static_cast<uint64_t>(static_cast<uint8_t>(plain[io + 1 + i])) << (8 * i);
          if (ilen > plain.size() - io - 9) {
            stop = true;
            break;
          }
          McapMessage m;
          if (!parse_inner(Cursor(plain.data() + io + 9, ilen), iop, off, &m)) {
            stop = true;
            break;
          }
          if (iop == static_cast<uint8_t>(Op::kMessage)) msgs.push_back(m);
          io += 9 + ilen;
        }
        if (stop) {
          rep.problems.push_back(At(off, "chunk holds a malformed record"));
          break;
        }
        for (const auto& m : msgs) on_message(m);
        rep.messages += msgs.size();
        ++rep.chunks;
        break;
      }
      case Op::kDataEnd: {
        const uint32_t crc = static_cast<uint32_t>(body.Uint(4));
        if (crc != 0 && Crc(0, base, off) != crc) {
          rep.problems.push_back(At(off, "data section CRC mismatch"));
        }
        rep.good_bytes = rec_end;
        // Summary: validated through the footer.
        McapStatistics st;
        std::string err;
        if (!ReadStatistics(&st, &err)) {
          rep.problems.push_back(At(rec_end, "summary: " + err + " (all data before it is intact)"));
        } else if (rep.problems.empty()) {
          rep.clean = true;
        }
        return rep;
      }
      case Op::kFooter:
        rep.problems.push_back(At(off, "footer without data end"));
        return rep;
      default:
        break;  // unknown opcodes are skipped, as the spec asks
    }
    if (stop) break;
    if (!ok) {
      rep.problems.push_back(At(off, std::string(OpName(op)) + " record malformed"));
      break;
    }
    off = rec_end;
    rep.good_bytes = off;
  }
  if (rep.problems.empty()) rep.problems.push_back(At(off, "file ends without data end"));
  return rep;
}

bool McapReader::ReadStatistics(McapStatistics* st, std::string* error) const {
  const uint64_t size = bytes_.size();
  constexpr uint64_t kFooterRecord = 9 + 20;
  if (size < 8 + kFooterRecord + 8 ||
      std::memcmp(bytes_.data() + size - 8, kMcapMagic, 8) != 0) {
    *error = "no trailing magic (file incomplete)";
    return false;
  }
  const uint64_t foff = size - 8 - kFooterRecord;
  Cursor f(bytes_.data() + foff, kFooterRecord);
  if (f.Uint(1) != static_cast<uint8_t>(Op::kFooter) || f.Uint(8) != 20) {
    *error = "no footer before the trailing magic";
    return false;
  }
  const uint64_t sstart = f.Uint(8);
  f.Uint(8);
  const uint32_t crc = static_cast<uint32_t>(f.Uint(4));
  if (sstart == 0) {
    *error = "footer has no summary";
    return false;
  }
  if (sstart > foff) {
    *error = "footer points past itself";
    return false;
  }
  if (crc != 0 && Crc(0, bytes_.data() + sstart, foff + 9 + 16 - sstart) != crc) {
    *error = "summary CRC mismatch";
    return false;
  }
  Cursor s(bytes_.data() + sstart, foff - sstart);
  bool found = false;
  while (s.ok() && s.left() > 0) {
    const uint8_t op = static_cast<uint8_t>(s.Uint(1));
    Cursor b = s.Sub(s.Uint(8));
    if (!s.ok()) break;
    if (op == static_cast<uint8_t>(Op::kStatistics)) {
      st->message_count = b.Uint(8);
      st->schema_count = static_cast<uint16_t>(b.Uint(2));
      st->channel_count = static_cast<uint32_t>(b.Uint(4));
      b.Uint(4);
      st->metadata_count = static_cast<uint32_t>(b.Uint(4));
      st->chunk_count = static_cast<uint32_t>(b.Uint(4));
      st->start_time = b.Uint(8);
      st->end_time = b.Uint(8);
      Cursor m = b.Sub(b.Uint(4));
      while (m.ok() && m.left() > 0) {
        const uint16_t ch = static_cast<uint16_t>(m.Uint(2));
        st->channel_message_counts[ch] = m.Uint(8);
      }
      found = b.ok() && m.ok();
    }
  }
  if (!s.ok()) {
    *error = "summary records malformed";
    return false;
  }
  if (!found) {
    *error = "summary has no statistics";
    return false;
  }
  return true;
}

McapScanReport RecoverMcap(const std::string& in_path, const std::string& out_path,
                           std::string* error) {
  McapReader in;
  McapScanReport rep;
  if (!in.Open(in_path, error)) {
    rep.problems.push_back(*error);
    return rep;
  }
  struct Msg {
    uint16_t ch;
    uint32_t seq;
    uint64_t lt, pt;
    std::string data;
  };
  std::vector<Msg> msgs;
  rep = in.Scan([&](const McapMessage& m) {
    msgs.push_back({m.channel_id, m.sequence, m.log_time, m.publish_time, std::string(m.data)});
  });
  McapWriter out;
  if (!out.Open(out_path, error)) return rep;
  std::map<uint16_t, uint16_t> schema_map, channel_map;
  for (const auto& [id, s] : in.schemas()) schema_map[id] = out.AddSchema(s.name, s.encoding, s.data);
  for (const auto& [id, c] : in.channels()) {
    channel_map[id] = out.AddChannel(schema_map.count(c.schema_id) ? schema_map[c.schema_id] : 0,
                                     c.topic, c.message_encoding, c.metadata);
  }
  for (const auto& [name, m] : in.metadata()) out.AddMetadata(name, m);
  for (const auto& m : msgs) {
    out.WriteMessage(channel_map[m.ch], m.seq, m.lt, m.pt, m.data.data(), m.data.size());
  }
  if (!out.Close(error)) rep.problems.push_back(*error);
  return rep;
}

}  // namespace roost::logs
