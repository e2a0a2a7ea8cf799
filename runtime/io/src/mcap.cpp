#include "confgate/io/mcap.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <array>
#include <cstring>
#include <limits>
#include <sstream>

#include "confgate/core/text.hpp"

namespace confgate::io::mcap {
namespace {

constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
// Memory is bounded by one chunk: a record is read whole, a chunk inflated
// whole. A chunk inflates to at most 128 MiB (rosbag2 writes ~1-4 MiB ones;
// a chunk holds at least one message) and to at most 1 MiB + 256 times its
// compressed bytes (real CDR compresses 2-20x; a 33 KB zstd chunk of zeros
// would otherwise claim 1 GiB).
constexpr std::uint64_t kMaxChunk = std::uint64_t{128} << 20;
constexpr std::uint64_t kMaxInflation = 256;
constexpr std::uint64_t kMaxRecord = kMaxChunk + 4096;  // a chunk record's header beside its records

// --- encoding -----------------------------------------------------------------
struct Out {
  Bytes b;
  void u8(std::uint8_t v) { b.push_back(v); }
  void u16(std::uint16_t v) { le(v, 2); }
  void u32(std::uint32_t v) { le(v, 4); }
  void u64(std::uint64_t v) { le(v, 8); }
  void le(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void raw(const std::uint8_t* p, std::size_t n) { b.insert(b.end(), p, p + n); }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  }
  void string_map(const StringMap& m) {
    Out inner;
    for (const auto& [k, v] : m) {
      inner.str(k);
      inner.str(v);
    }
    u32(static_cast<std::uint32_t>(inner.b.size()));
    raw(inner.b.data(), inner.b.size());
  }
  template <typename K>
  void u64_map(const std::map<K, std::uint64_t>& m) {
    u32(static_cast<std::uint32_t>(m.size() * (sizeof(K) + 8)));
    for (const auto& [k, v] : m) {
      le(k, sizeof(K));
      u64(v);
    }
  }
};

Bytes record(Opcode op, const Bytes& content) {
  Out o;
  o.u8(static_cast<std::uint8_t>(op));
  o.u64(content.size());
  o.raw(content.data(), content.size());
  return std::move(o.b);
}

Bytes encode_schema(const Schema& s) {
  Out o;
  o.u16(s.id);
  o.str(s.name);
  o.str(s.encoding);
  o.u32(static_cast<std::uint32_t>(s.data.size()));
  o.raw(s.data.data(), s.data.size());
  return record(Opcode::kSchema, o.b);
}

Bytes encode_channel(const Channel& c) {
  Out o;
  o.u16(c.id);
  o.u16(c.schema_id);
  o.str(c.topic);
  o.str(c.message_encoding);
  o.string_map(c.metadata);
  return record(Opcode::kChannel, o.b);
}

// --- decoding -----------------------------------------------------------------
class Cursor {
 public:
  Cursor(const std::uint8_t* p, std::size_t n, const char* what, std::uint64_t at)
      : p_(p), n_(n), what_(what), at_(at) {}
  std::uint8_t u8() { return static_cast<std::uint8_t>(le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() { return le(8); }
  std::string str() {
    const std::uint32_t n = u32();
    need(n);
    std::string s(reinterpret_cast<const char*>(p_ + i_), n);
    i_ += n;
    return s;
  }
  Bytes bytes(std::uint64_t n) {
    need(n);
    Bytes b(p_ + i_, p_ + i_ + n);
    i_ += n;
    return b;
  }
  Bytes rest() { return bytes(n_ - i_); }
  StringMap string_map() {
    const std::uint32_t n = u32();
    need(n);
    Cursor inner(p_ + i_, n, what_, at_ + i_);
    i_ += n;
    StringMap m;
    while (!inner.done()) {
      std::string k = inner.str();
      m[std::move(k)] = inner.str();
    }
    return m;
  }
  template <typename K>
  std::map<K, std::uint64_t> u64_map() {
    const std::uint32_t n = u32();
    need(n);
    Cursor inner(p_ + i_, n, what_, at_ + i_);
    i_ += n;
    std::map<K, std::uint64_t> m;
    while (!inner.done()) {
      const K k = static_cast<K>(inner.le(sizeof(K)));
      m[k] = inner.u64();
    }
    return m;
  }
  bool done() const { return i_ == n_; }

 private:
  std::uint64_t le(int n) {
    need(static_cast<std::uint64_t>(n));
    std::uint64_t v = 0;
    for (int k = 0; k < n; ++k) v |= std::uint64_t{p_[i_ + k]} << (8 * k);
    i_ += n;
    return v;
  }
  void need(std::uint64_t n) const {
    if (n > n_ - i_) {
      std::ostringstream o;
      o << what_ << " record at offset " << at_ << " is truncated (needs " << n << " more bytes, has " << (n_ - i_)
        << ")";
      throw FormatError(o.str());
    }
  }
  const std::uint8_t* p_;
  std::size_t n_, i_ = 0;
  const char* what_;
  std::uint64_t at_;
};

Record decode(std::uint8_t opcode, const Bytes& content, std::uint64_t at) {
  static constexpr const char* kNames[] = {"?",          "Header",        "Footer",          "Schema",
                                           "Channel",    "Message",       "Chunk",           "MessageIndex",
                                           "ChunkIndex", "Attachment",    "AttachmentIndex", "Statistics",
                                           "Metadata",   "MetadataIndex", "SummaryOffset",   "DataEnd"};
  Cursor c(content.data(), content.size(), opcode < 16 ? kNames[opcode] : "unknown", at);
  switch (static_cast<Opcode>(opcode)) {
    case Opcode::kHeader: {
      Header h;
      h.profile = c.str();
      h.library = c.str();
      return h;
    }
    case Opcode::kFooter: {
      Footer f;
      f.summary_start = c.u64();
      f.summary_offset_start = c.u64();
      f.summary_crc = c.u32();
      return f;
    }
    case Opcode::kSchema: {
      Schema s;
      s.id = c.u16();
      s.name = c.str();
      s.encoding = c.str();
      s.data = c.bytes(c.u32());
      return s;
    }
    case Opcode::kChannel: {
      Channel ch;
      ch.id = c.u16();
      ch.schema_id = c.u16();
      ch.topic = c.str();
      ch.message_encoding = c.str();
      ch.metadata = c.string_map();
      return ch;
    }
    case Opcode::kMessage: {
      Message m;
      m.channel_id = c.u16();
      m.sequence = c.u32();
      m.log_time = c.u64();
      m.publish_time = c.u64();
      m.data = c.rest();
      return m;
    }
    case Opcode::kChunk: {
      Chunk k;
      k.message_start_time = c.u64();
      k.message_end_time = c.u64();
      k.uncompressed_size = c.u64();
      k.uncompressed_crc = c.u32();
      k.compression = c.str();
      k.records = c.bytes(c.u64());
      return k;
    }
    case Opcode::kMessageIndex: {
      MessageIndex m;
      m.channel_id = c.u16();
      const std::uint32_t n = c.u32();
      if (n % 16 != 0) throw FormatError("MessageIndex record at offset " + std::to_string(at) + ": odd array length");
      for (std::uint32_t i = 0; i < n / 16; ++i) {
        const std::uint64_t t = c.u64();
        m.records.emplace_back(t, c.u64());
      }
      return m;
    }
    case Opcode::kChunkIndex: {
      ChunkIndex k;
      k.message_start_time = c.u64();
      k.message_end_time = c.u64();
      k.chunk_start_offset = c.u64();
      k.chunk_length = c.u64();
      k.message_index_offsets = c.u64_map<std::uint16_t>();
      k.message_index_length = c.u64();
      k.compression = c.str();
      k.compressed_size = c.u64();
      k.uncompressed_size = c.u64();
      return k;
    }
    case Opcode::kAttachment: {
      Attachment a;
      a.log_time = c.u64();
      a.create_time = c.u64();
      a.name = c.str();
      a.media_type = c.str();
      a.data = c.bytes(c.u64());
      a.crc = c.u32();
      // CRC of every field before it (0: not computed).
      if (a.crc != 0 && crc32(content.data(), content.size() >= 4 ? content.size() - 4 : 0) != a.crc && c.done())
        throw FormatError("attachment " + core::quote_field(a.name, 80) + " at offset " + std::to_string(at) +
                          " fails its CRC");
      return a;
    }
    case Opcode::kAttachmentIndex: {
      AttachmentIndex a;
      a.offset = c.u64();
      a.length = c.u64();
      a.log_time = c.u64();
      a.create_time = c.u64();
      a.data_size = c.u64();
      a.name = c.str();
      a.media_type = c.str();
      return a;
    }
    case Opcode::kStatistics: {
      Statistics s;
      s.message_count = c.u64();
      s.schema_count = c.u16();
      s.channel_count = c.u32();
      s.attachment_count = c.u32();
      s.metadata_count = c.u32();
      s.chunk_count = c.u32();
      s.message_start_time = c.u64();
      s.message_end_time = c.u64();
      s.channel_message_counts = c.u64_map<std::uint16_t>();
      return s;
    }
    case Opcode::kMetadata: {
      Metadata m;
      m.name = c.str();
      m.metadata = c.string_map();
      return m;
    }
    case Opcode::kMetadataIndex: {
      MetadataIndex m;
      m.offset = c.u64();
      m.length = c.u64();
      m.name = c.str();
      return m;
    }
    case Opcode::kSummaryOffset: {
      SummaryOffset s;
      s.group_opcode = c.u8();
      s.group_start = c.u64();
      s.group_length = c.u64();
      return s;
    }
    case Opcode::kDataEnd: {
      DataEnd d;
      d.data_section_crc = c.u32();
      return d;
    }
  }
  return Unknown{opcode, content};
}

// An istream over bytes already in memory (tellg works: read_record uses it).
class MemoryBuffer : public std::streambuf {
 public:
  explicit MemoryBuffer(const Bytes& bytes) {
    char* begin = const_cast<char*>(reinterpret_cast<const char*>(bytes.data()));
    setg(begin, begin, begin + bytes.size());
  }

 protected:
  pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override {
    if (!(which & std::ios_base::in)) return pos_type(off_type(-1));
    char* target = dir == std::ios_base::beg ? eback() + off : dir == std::ios_base::cur ? gptr() + off : egptr() + off;
    if (target < eback() || target > egptr()) return pos_type(off_type(-1));
    setg(eback(), target, egptr());
    return pos_type(target - eback());
  }
  pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
    return seekoff(off_type(pos), std::ios_base::beg, which);
  }
};

Bytes decompress(Chunk& k, std::uint64_t at) {
  if (k.uncompressed_size > kMaxChunk)
    throw FormatError("chunk at offset " + std::to_string(at) + " claims " + std::to_string(k.uncompressed_size) +
                      " bytes uncompressed (more than 128 MiB): refused");
  if (!k.compression.empty() && k.uncompressed_size > (std::uint64_t{1} << 20) + kMaxInflation * k.records.size())
    throw FormatError("chunk at offset " + std::to_string(at) + " claims " + std::to_string(k.uncompressed_size) +
                      " bytes from " + std::to_string(k.records.size()) + " compressed (more than 1 MiB + " +
                      std::to_string(kMaxInflation) + "x): refused as a decompression bomb");
  if (k.compression.empty()) {
    if (k.records.size() != k.uncompressed_size)
      throw FormatError("uncompressed chunk at offset " + std::to_string(at) + " has " +
                        std::to_string(k.records.size()) + " bytes, its header says " +
                        std::to_string(k.uncompressed_size));
    return std::move(k.records);
  }
  Bytes out(k.uncompressed_size);
  if (k.compression == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), k.records.data(), k.records.size());
    if (ZSTD_isError(n) || n != out.size())
      throw FormatError("zstd chunk at offset " + std::to_string(at) + " does not inflate to its " +
                        std::to_string(out.size()) + " bytes" +
                        (ZSTD_isError(n) ? std::string(": ") + ZSTD_getErrorName(n) : ""));
    return out;
  }
  if (k.compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw std::bad_alloc();
    std::size_t in_at = 0, out_at = 0;
    std::size_t hint = 1;
    while (hint != 0 && in_at < k.records.size()) {
      std::size_t in_n = k.records.size() - in_at, out_n = out.size() - out_at;
      hint = LZ4F_decompress(ctx, out.data() + out_at, &out_n, k.records.data() + in_at, &in_n, nullptr);
      if (LZ4F_isError(hint)) {
        LZ4F_freeDecompressionContext(ctx);
        throw FormatError("lz4 chunk at offset " + std::to_string(at) + ": " + LZ4F_getErrorName(hint));
      }
      in_at += in_n;
      out_at += out_n;
      if (in_n == 0 && out_n == 0) break;
    }
    LZ4F_freeDecompressionContext(ctx);
    if (out_at != out.size())
      throw FormatError("lz4 chunk at offset " + std::to_string(at) + " inflates to " + std::to_string(out_at) +
                        " bytes, its header says " + std::to_string(out.size()));
    return out;
  }
  throw FormatError("chunk at offset " + std::to_string(at) + " uses compression " + core::quote_field(k.compression) +
                    " (this reader knows '', zstd and lz4)");
}

Bytes compress(const std::string& compression, const Bytes& in) {
  if (compression.empty()) return in;
  if (compression == "zstd") {
    Bytes out(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
    return out;
  }
  if (compression == "lz4") {
    Bytes out(LZ4F_compressFrameBound(in.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
    if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(n));
    out.resize(n);
    return out;
  }
  throw std::invalid_argument("MCAP compression must be '', zstd or lz4, got '" + compression + "'");
}

}  // namespace

Bytes encode(const Record& r) {
  Out o;
  Opcode op = Opcode::kHeader;
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, Header>) {
          op = Opcode::kHeader;
          o.str(x.profile);
          o.str(x.library);
        } else if constexpr (std::is_same_v<T, Footer>) {
          op = Opcode::kFooter;
          o.u64(x.summary_start);
          o.u64(x.summary_offset_start);
          o.u32(x.summary_crc);
        } else if constexpr (std::is_same_v<T, Schema>) {
          op = Opcode::kSchema;
          o.b = encode_schema(x);
        } else if constexpr (std::is_same_v<T, Channel>) {
          op = Opcode::kChannel;
          o.b = encode_channel(x);
        } else if constexpr (std::is_same_v<T, Message>) {
          op = Opcode::kMessage;
          o.u16(x.channel_id);
          o.u32(x.sequence);
          o.u64(x.log_time);
          o.u64(x.publish_time);
          o.raw(x.data.data(), x.data.size());
        } else if constexpr (std::is_same_v<T, Chunk>) {
          op = Opcode::kChunk;
          o.u64(x.message_start_time);
          o.u64(x.message_end_time);
          o.u64(x.uncompressed_size);
          o.u32(x.uncompressed_crc);
          o.str(x.compression);
          o.u64(x.records.size());
          o.raw(x.records.data(), x.records.size());
        } else if constexpr (std::is_same_v<T, MessageIndex>) {
          op = Opcode::kMessageIndex;
          o.u16(x.channel_id);
          o.u32(static_cast<std::uint32_t>(x.records.size() * 16));
          for (const auto& [t, at] : x.records) {
            o.u64(t);
            o.u64(at);
          }
        } else if constexpr (std::is_same_v<T, ChunkIndex>) {
          op = Opcode::kChunkIndex;
          o.u64(x.message_start_time);
          o.u64(x.message_end_time);
          o.u64(x.chunk_start_offset);
          o.u64(x.chunk_length);
          o.u64_map(x.message_index_offsets);
          o.u64(x.message_index_length);
          o.str(x.compression);
          o.u64(x.compressed_size);
          o.u64(x.uncompressed_size);
        } else if constexpr (std::is_same_v<T, Attachment>) {
          op = Opcode::kAttachment;
          o.u64(x.log_time);
          o.u64(x.create_time);
          o.str(x.name);
          o.str(x.media_type);
          o.u64(x.data.size());
          o.raw(x.data.data(), x.data.size());
          o.u32(x.crc);
        } else if constexpr (std::is_same_v<T, AttachmentIndex>) {
          op = Opcode::kAttachmentIndex;
          o.u64(x.offset);
          o.u64(x.length);
          o.u64(x.log_time);
          o.u64(x.create_time);
          o.u64(x.data_size);
          o.str(x.name);
          o.str(x.media_type);
        } else if constexpr (std::is_same_v<T, Statistics>) {
          op = Opcode::kStatistics;
          o.u64(x.message_count);
          o.u16(x.schema_count);
          o.u32(x.channel_count);
          o.u32(x.attachment_count);
          o.u32(x.metadata_count);
          o.u32(x.chunk_count);
          o.u64(x.message_start_time);
          o.u64(x.message_end_time);
          o.u64_map(x.channel_message_counts);
        } else if constexpr (std::is_same_v<T, Metadata>) {
          op = Opcode::kMetadata;
          o.str(x.name);
          o.string_map(x.metadata);
        } else if constexpr (std::is_same_v<T, MetadataIndex>) {
          op = Opcode::kMetadataIndex;
          o.u64(x.offset);
          o.u64(x.length);
          o.str(x.name);
        } else if constexpr (std::is_same_v<T, SummaryOffset>) {
          op = Opcode::kSummaryOffset;
          o.u8(x.group_opcode);
          o.u64(x.group_start);
          o.u64(x.group_length);
        } else if constexpr (std::is_same_v<T, DataEnd>) {
          op = Opcode::kDataEnd;
          o.u32(x.data_section_crc);
        } else {
          op = static_cast<Opcode>(x.opcode);
          o.raw(x.content.data(), x.content.size());
        }
      },
      r);
  if (std::holds_alternative<Schema>(r) || std::holds_alternative<Channel>(r)) return std::move(o.b);  // already framed
  return record(op, o.b);
}

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc) noexcept {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

const char* record_name(const Record& r) {
  static constexpr const char* kNames[] = {"Header",        "Footer",          "Schema",       "Channel",
                                           "Message",       "Chunk",           "MessageIndex", "ChunkIndex",
                                           "Attachment",    "AttachmentIndex", "Statistics",   "Metadata",
                                           "MetadataIndex", "SummaryOffset",   "DataEnd",      "Unknown"};
  return kNames[r.index()];
}

// --- Writer ---------------------------------------------------------------------
Writer::Writer(const std::filesystem::path& path, WriterOptions options)
    : out_(path, std::ios::binary | std::ios::trunc), path_(path), options_(std::move(options)) {
  if (!out_) throw std::runtime_error("cannot write MCAP file " + path.string());
  (void)compress(options_.compression, {});  // an unknown compression fails here, not at the first chunk
  write_out(Bytes(kMagic, kMagic + 8));
  write_out(encode(Header{options_.profile, options_.library}));
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {  // a destructor cannot report it; close() explicitly to see it
  }
}

void Writer::write_out(const Bytes& bytes) {
  out_.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out_) throw std::runtime_error("writing " + path_.string() + " failed (disk full?)");
  data_crc_ = crc32(bytes.data(), bytes.size(), data_crc_);
  offset_ += bytes.size();
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const Bytes& data) {
  Schema s{static_cast<std::uint16_t>(schemas_.size() + 1), name, encoding, data};
  const Bytes r = encode_schema(s);
  chunk_.insert(chunk_.end(), r.begin(), r.end());
  schemas_.push_back(std::move(s));
  ++statistics_.schema_count;
  return schemas_.back().id;
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                  const std::string& message_encoding, const StringMap& metadata) {
  Channel c{static_cast<std::uint16_t>(channels_.size() + 1), schema_id, topic, message_encoding, metadata};
  const Bytes r = encode_channel(c);
  chunk_.insert(chunk_.end(), r.begin(), r.end());
  channels_.push_back(std::move(c));
  ++statistics_.channel_count;
  statistics_.channel_message_counts[channels_.back().id] += 0;
  return channels_.back().id;
}

void Writer::write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time, std::uint64_t publish_time,
                   const std::uint8_t* data, std::size_t size) {
  if (channel_id == 0 || channel_id > channels_.size())
    throw std::invalid_argument("MCAP: no channel " + std::to_string(channel_id));
  if (chunk_index_.empty() || log_time < chunk_start_time_) chunk_start_time_ = log_time;
  if (chunk_index_.empty() || log_time > chunk_end_time_) chunk_end_time_ = log_time;
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  Out o;
  o.u8(static_cast<std::uint8_t>(Opcode::kMessage));
  o.u64(2 + 4 + 8 + 8 + size);
  o.u16(channel_id);
  o.u32(sequence);
  o.u64(log_time);
  o.u64(publish_time);
  o.raw(data, size);
  chunk_.insert(chunk_.end(), o.b.begin(), o.b.end());
  if (statistics_.message_count == 0 || log_time < statistics_.message_start_time)
    statistics_.message_start_time = log_time;
  if (statistics_.message_count == 0 || log_time > statistics_.message_end_time)
    statistics_.message_end_time = log_time;
  ++statistics_.message_count;
  ++statistics_.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_size) close_chunk();
}

void Writer::close_chunk() {
  if (chunk_.empty()) return;
  const Bytes stored = compress(options_.compression, chunk_);
  ChunkIndex index;
  index.message_start_time = chunk_index_.empty() ? 0 : chunk_start_time_;
  index.message_end_time = chunk_index_.empty() ? 0 : chunk_end_time_;
  index.chunk_start_offset = offset_;
  index.compression = options_.compression;
  index.compressed_size = stored.size();
  index.uncompressed_size = chunk_.size();
  Chunk chunk;
  chunk.message_start_time = index.message_start_time;
  chunk.message_end_time = index.message_end_time;
  chunk.uncompressed_size = chunk_.size();
  chunk.uncompressed_crc = crc32(chunk_.data(), chunk_.size());
  chunk.compression = options_.compression;
  chunk.records = stored;
  write_out(encode(chunk));
  index.chunk_length = offset_ - index.chunk_start_offset;
  const std::uint64_t indexes_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    index.message_index_offsets[channel] = offset_;
    write_out(encode(MessageIndex{channel, entries}));
  }
  index.message_index_length = offset_ - indexes_start;
  chunk_indexes_.push_back(std::move(index));
  ++statistics_.chunk_count;
  chunk_.clear();
  chunk_index_.clear();
  out_.flush();
  if (!out_) throw std::runtime_error("writing " + path_.string() + " failed (disk full?)");
}

void Writer::add_metadata(const std::string& name, const StringMap& metadata) {
  close_chunk();  // metadata lives outside chunks
  MetadataIndex index{offset_, 0, name};
  write_out(encode(Metadata{name, metadata}));
  index.length = offset_ - index.offset;
  metadata_indexes_.push_back(index);
  ++statistics_.metadata_count;
}

void Writer::close() {
  if (closed_) return;
  closed_ = true;
  close_chunk();
  write_out(encode(DataEnd{data_crc_}));
  const std::uint64_t summary_start = offset_;
  std::uint32_t summary_crc = 0;
  const auto put = [&](const Bytes& r) {
    write_out(r);
    summary_crc = crc32(r.data(), r.size(), summary_crc);
  };
  std::vector<SummaryOffset> groups;
  const auto group = [&](Opcode op, const std::vector<Bytes>& records) {
    if (records.empty()) return;
    SummaryOffset g{static_cast<std::uint8_t>(op), offset_, 0};
    for (const auto& r : records) put(r);
    g.group_length = offset_ - g.group_start;
    groups.push_back(g);
  };
  std::vector<Bytes> rs;
  for (const auto& s : schemas_) rs.push_back(encode_schema(s));
  group(Opcode::kSchema, rs);
  rs.clear();
  for (const auto& c : channels_) rs.push_back(encode_channel(c));
  group(Opcode::kChannel, rs);
  group(Opcode::kStatistics, {encode(statistics_)});
  rs.clear();
  for (const auto& k : chunk_indexes_) rs.push_back(encode(k));
  group(Opcode::kChunkIndex, rs);
  rs.clear();
  for (const auto& m : metadata_indexes_) rs.push_back(encode(m));
  group(Opcode::kMetadataIndex, rs);
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) put(encode(g));
  Out f;
  f.u8(static_cast<std::uint8_t>(Opcode::kFooter));
  f.u64(8 + 8 + 4);
  f.u64(summary_start);
  f.u64(summary_offset_start);
  summary_crc = crc32(f.b.data(), f.b.size(), summary_crc);
  f.u32(summary_crc);
  write_out(f.b);
  write_out(Bytes(kMagic, kMagic + 8));
  out_.close();
  if (!out_) throw std::runtime_error("closing " + path_.string() + " failed");
}

// --- Reader ---------------------------------------------------------------------
Reader::Reader(const std::filesystem::path& path, ReaderOptions options)
    : file_(path, std::ios::binary), path_(path), options_(options) {
  if (!file_) throw std::runtime_error("cannot read MCAP file " + path.string());
  std::uint8_t magic[8] = {};
  file_.read(reinterpret_cast<char*>(magic), 8);
  if (file_.gcount() != 8 || std::memcmp(magic, kMagic, 8) != 0)
    throw FormatError(path.string() + " is not an MCAP file (no MCAP0 magic at its start)");
  offset_ = 8;
  data_crc_ = crc32(magic, 8);
  file_size_ = std::filesystem::file_size(path);  // once: every record's length is checked against it
}

bool Reader::read_record(std::istream& in, std::uint64_t base, std::uint64_t end, Record& out, bool in_chunk) {
  const std::uint64_t at = base;
  std::uint8_t head[9];
  in.read(reinterpret_cast<char*>(head), 9);
  if (in.gcount() == 0 && in_chunk) return false;
  if (in.gcount() != 9 && !in_chunk)
    throw TruncatedError(path_.string() + ": file ends inside a record header at offset " + std::to_string(at));
  if (in.gcount() != 9)
    throw FormatError(path_.string() +
                      (in_chunk ? ": the records of the chunk at offset " + std::to_string(chunk_at_) +
                                      " end inside a record header, " + std::to_string(at) + " bytes into the chunk"
                                : ": file ends inside a record header at offset " + std::to_string(at)));
  std::uint64_t length = 0;
  for (int k = 0; k < 8; ++k) length |= std::uint64_t{head[1 + k]} << (8 * k);
  // The content must fit what is left: a corrupt length never becomes a huge allocation.
  const auto here = static_cast<std::uint64_t>(in.tellg());
  if (length > end - here && !in_chunk && length <= kMaxRecord)
    throw TruncatedError(path_.string() + ": record at offset " + std::to_string(at) + " claims " +
                         std::to_string(length) + " bytes, past the end (" + std::to_string(end - here) +
                         " bytes are left)");
  if (length > end - here)
    throw FormatError(path_.string() + ": record at offset " + std::to_string(at) +
                      (in_chunk ? " of the chunk at offset " + std::to_string(chunk_at_) : std::string()) + " claims " +
                      std::to_string(length) + " bytes, past the end (" + std::to_string(end - here) +
                      " bytes are left)");
  if (length > kMaxRecord)
    throw FormatError(path_.string() + ": record at offset " + std::to_string(at) + " is " + std::to_string(length) +
                      " bytes, more than this reader takes at once (128 MiB)");
  Bytes content(length);
  in.read(reinterpret_cast<char*>(content.data()), static_cast<std::streamsize>(length));
  if (!in_chunk && !data_end_seen_ && head[0] != static_cast<std::uint8_t>(Opcode::kDataEnd)) {
    data_crc_ = crc32(head, 9, data_crc_);
    data_crc_ = crc32(content.data(), content.size(), data_crc_);
  }
  out = decode(head[0], content, at);
  return true;
}

std::optional<Record> Reader::next() {
  for (;;) {
    if (pending_at_ < pending_.size()) return std::move(pending_[pending_at_++]);
    pending_.clear();
    pending_at_ = 0;
    if (done_) return std::nullopt;
    Record r;
    const std::uint64_t at = offset_;
    if (options_.read_cut_files && at == file_size_ && !done_) {  // cut exactly between two records
      cut_ = path_.string() + " is cut at offset " + std::to_string(at) + " (no footer)";
      done_ = true;
      return std::nullopt;
    }
    try {
      if (!read_record(file_, at, file_size_, r, false)) return std::nullopt;
    } catch (const TruncatedError& e) {
      if (!options_.read_cut_files) throw;
      cut_ = e.what();
      done_ = true;
      return std::nullopt;
    }
    offset_ = static_cast<std::uint64_t>(file_.tellg());
    if (auto* chunk = std::get_if<Chunk>(&r); chunk && options_.expand_chunks) {
      chunk_at_ = at;
      const Bytes inner = decompress(*chunk, at);
      chunk->records = Bytes();  // one copy of the chunk at a time
      if (options_.check_crcs && chunk->uncompressed_crc != 0 &&
          crc32(inner.data(), inner.size()) != chunk->uncompressed_crc)
        throw FormatError(path_.string() + ": chunk at offset " + std::to_string(at) + " fails its CRC");
      MemoryBuffer buffer(inner);  // read in place, not copied into a string stream
      std::istream s(&buffer);
      Record x;
      std::uint64_t inner_at = 0;
      while (read_record(s, inner_at, inner.size(), x, true)) {
        inner_at = static_cast<std::uint64_t>(s.tellg());
        if (std::holds_alternative<Chunk>(x)) throw FormatError(path_.string() + ": a chunk inside a chunk");
        pending_.push_back(std::move(x));
      }
      continue;
    }
    if (std::holds_alternative<MessageIndex>(r) && options_.skip_message_index) continue;
    if (auto* d = std::get_if<DataEnd>(&r)) {
      data_end_seen_ = true;
      if (options_.check_crcs && d->data_section_crc != 0 && d->data_section_crc != data_crc_)
        throw FormatError(path_.string() + ": the data section fails its CRC");
    }
    if (std::holds_alternative<Footer>(r)) {
      std::uint8_t magic[8] = {};
      file_.read(reinterpret_cast<char*>(magic), 8);
      if (file_.gcount() != 8 || std::memcmp(magic, kMagic, 8) != 0)
        throw FormatError(path_.string() + ": no closing magic after the footer (a truncated file?)");
      done_ = true;
    }
    return r;
  }
}

Summary read_summary(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read MCAP file " + path.string());
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::uint64_t>(in.tellg());
  constexpr std::uint64_t kFooterRecord = 1 + 8 + 20;
  if (size < 8 + kFooterRecord + 8) throw FormatError(path.string() + " is too short for an MCAP file");
  Bytes tail(kFooterRecord + 8);
  in.seekg(static_cast<std::streamoff>(size - tail.size()));
  in.read(reinterpret_cast<char*>(tail.data()), static_cast<std::streamsize>(tail.size()));
  if (std::memcmp(tail.data() + kFooterRecord, kMagic, 8) != 0 || tail[0] != static_cast<std::uint8_t>(Opcode::kFooter))
    throw FormatError(path.string() + ": no footer and closing magic at its end");
  const Footer footer = std::get<Footer>(decode(tail[0], Bytes(tail.begin() + 9, tail.begin() + kFooterRecord), 0));
  Summary s;
  if (footer.summary_start == 0) return s;
  const std::uint64_t footer_at = size - tail.size();
  if (footer.summary_start > footer_at) throw FormatError(path.string() + ": the footer points past itself");
  Bytes summary(footer_at - footer.summary_start);
  in.seekg(static_cast<std::streamoff>(footer.summary_start));
  in.read(reinterpret_cast<char*>(summary.data()), static_cast<std::streamsize>(summary.size()));
  if (footer.summary_crc != 0) {
    std::uint32_t crc = crc32(summary.data(), summary.size());
    crc = crc32(tail.data(), 1 + 8 + 16, crc);
    if (crc != footer.summary_crc) throw FormatError(path.string() + ": the summary fails its CRC");
  }
  std::size_t i = 0;
  while (i < summary.size()) {
    if (summary.size() - i < 9) throw FormatError(path.string() + ": the summary ends inside a record");
    std::uint64_t length = 0;
    for (int k = 0; k < 8; ++k) length |= std::uint64_t{summary[i + 1 + k]} << (8 * k);
    if (length > summary.size() - i - 9) throw FormatError(path.string() + ": a summary record runs past its end");
    const Bytes content(summary.begin() + static_cast<std::ptrdiff_t>(i + 9),
                        summary.begin() + static_cast<std::ptrdiff_t>(i + 9 + length));
    Record r = decode(summary[i], content, footer.summary_start + i);
    if (auto* x = std::get_if<Schema>(&r))
      s.schemas[x->id] = std::move(*x);
    else if (auto* c = std::get_if<Channel>(&r))
      s.channels[c->id] = std::move(*c);
    else if (auto* st = std::get_if<Statistics>(&r))
      s.statistics = std::move(*st);
    else if (auto* ci = std::get_if<ChunkIndex>(&r))
      s.chunk_indexes.push_back(std::move(*ci));
    else if (auto* ai = std::get_if<AttachmentIndex>(&r))
      s.attachment_indexes.push_back(std::move(*ai));
    else if (auto* mi = std::get_if<MetadataIndex>(&r))
      s.metadata_indexes.push_back(std::move(*mi));
    i += 9 + length;
  }
  return s;
}

}  // namespace confgate::io::mcap
