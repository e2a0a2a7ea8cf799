// MCAP files (https://mcap.dev/spec), written and read from the published
// specification: the container rosbag2 records to by default. Chunked,
// indexed writing with zstd or lz4 (frame) compression; streaming reading of
// every record, chunks expanded, with CRCs checked; the summary for indexed
// reading. No MCAP library is packaged in Debian, hence this one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace confgate::io::mcap {

enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0a,
  kStatistics = 0x0b,
  kMetadata = 0x0c,
  kMetadataIndex = 0x0d,
  kSummaryOffset = 0x0e,
  kDataEnd = 0x0f,
};

using Bytes = std::vector<std::uint8_t>;
using StringMap = std::map<std::string, std::string>;

struct Header {
  std::string profile, library;
};
struct Footer {
  std::uint64_t summary_start = 0, summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
};
struct Schema {
  std::uint16_t id = 0;
  std::string name, encoding;
  Bytes data;
};
struct Channel {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  StringMap metadata;
};
struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;
  Bytes data;
};
struct Chunk {
  std::uint64_t message_start_time = 0, message_end_time = 0, uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;
  std::string compression;
  Bytes records;  // as stored (compressed)
};
struct MessageIndex {
  std::uint16_t channel_id = 0;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> records;
};
struct ChunkIndex {
  std::uint64_t message_start_time = 0, message_end_time = 0, chunk_start_offset = 0, chunk_length = 0;
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
};
struct Attachment {
  std::uint64_t log_time = 0, create_time = 0;
  std::string name, media_type;
  Bytes data;
  std::uint32_t crc = 0;
};
struct AttachmentIndex {
  std::uint64_t offset = 0, length = 0, log_time = 0, create_time = 0, data_size = 0;
  std::string name, media_type;
};
struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  std::uint64_t message_start_time = 0, message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};
struct Metadata {
  std::string name;
  StringMap metadata;
};
struct MetadataIndex {
  std::uint64_t offset = 0, length = 0;
  std::string name;
};
struct SummaryOffset {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0, group_length = 0;
};
struct DataEnd {
  std::uint32_t data_section_crc = 0;
};
/// A record of an opcode this reader does not know (the spec lets writers add them).
struct Unknown {
  std::uint8_t opcode = 0;
  Bytes content;
};

using Record = std::variant<Header, Footer, Schema, Channel, Message, Chunk, MessageIndex, ChunkIndex, Attachment,
                            AttachmentIndex, Statistics, Metadata, MetadataIndex, SummaryOffset, DataEnd, Unknown>;

/// Name of a record type as the specification spells it ("Header", "ChunkIndex", ...).
const char* record_name(const Record& r);

/// One record as it is stored: opcode, u64 length, content (no padding).
/// A Chunk is stored with its records as given.
Bytes encode(const Record& r);

/// CRC-32 (ISO-HDLC, as zlib), continued from `crc`.
std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0) noexcept;

/// A file that is not valid MCAP: says where and what.
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
/// The file ends early (a recording killed before it closed the file): what
/// precedes the cut may still be read (ReaderOptions::read_cut_files).
class TruncatedError : public FormatError {
 public:
  using FormatError::FormatError;
};

struct WriterOptions {
  std::string profile = "ros2";
  std::string library = "confgate";
  std::string compression = "zstd";  // "", "zstd" or "lz4"
  std::size_t chunk_size = 1 << 20;  // uncompressed bytes of records per chunk
};

/// Writes a chunked, indexed file: Header, chunks each followed by their
/// MessageIndex records, Metadata, DataEnd, then a summary (schemas,
/// channels, statistics, chunk and metadata indexes) with SummaryOffset
/// records, and the Footer. Not thread safe; close() (or the destructor)
/// finishes the file. Throws std::runtime_error on I/O errors.
class Writer {
 public:
  Writer(const std::filesystem::path& path, WriterOptions options = {});
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Returns the schema id (ids start at 1; 0 means "no schema"). Channel ids start at 1 too.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const Bytes& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                            const StringMap& metadata);
  void write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time, std::uint64_t publish_time,
             const std::uint8_t* data, std::size_t size);
  void add_metadata(const std::string& name, const StringMap& metadata);
  /// Closes the open chunk (if any) and hands the file's bytes so far to the
  /// kernel: a process killed after this leaves a readable prefix.
  void close_chunk();
  void close();
  std::uint64_t message_count() const noexcept { return statistics_.message_count; }

 private:
  void write_out(const Bytes& bytes);

  std::ofstream out_;
  std::filesystem::path path_;
  WriterOptions options_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  Bytes chunk_;  // uncompressed records of the open chunk
  std::uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
  std::vector<Metadata> pending_metadata_;
  Statistics statistics_;
  bool closed_ = false;
};

struct ReaderOptions {
  bool expand_chunks = true;       // yield a chunk's records instead of the Chunk itself
  bool check_crcs = true;          // chunk, data section and summary CRCs (0 = not computed: not checked)
  bool skip_message_index = true;  // MessageIndex records are for seeking, not content
  /// A file cut short (no footer; a record or chunk runs past its end): the
  /// records before the cut are read, then next() ends and cut() says where,
  /// as `mcap recover` does. false: a TruncatedError.
  bool read_cut_files = false;
};

/// Reads every record in file order (streaming). Throws FormatError naming
/// the offset on anything malformed: bad magic, a length past the end, a
/// CRC mismatch, an unknown compression.
class Reader {
 public:
  explicit Reader(const std::filesystem::path& path, ReaderOptions options = {});
  /// The next record; nullopt after the Footer and closing magic.
  std::optional<Record> next();
  /// Empty, or (read_cut_files) why the file ended early and where.
  const std::string& cut() const noexcept { return cut_; }

 private:
  bool read_record(std::istream& in, std::uint64_t base, std::uint64_t end, Record& out, bool in_chunk);
  std::ifstream file_;
  std::filesystem::path path_;
  ReaderOptions options_;
  std::uint64_t offset_ = 0, file_size_ = 0;
  std::uint64_t chunk_at_ = 0;  // the file offset of the chunk being expanded, for messages
  std::uint32_t data_crc_ = 0;
  bool data_end_seen_ = false, done_ = false;
  std::vector<Record> pending_;  // records of an expanded chunk
  std::string cut_;
  std::size_t pending_at_ = 0;
};

/// What a file's summary says (the Footer's summary section), read without
/// scanning the data. Empty when the file has no summary.
struct Summary {
  std::optional<Statistics> statistics;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<AttachmentIndex> attachment_indexes;
  std::vector<MetadataIndex> metadata_indexes;
};
Summary read_summary(const std::filesystem::path& path);

/// Every message of a file with its channel and schema, in file order
/// (streaming, so files without a summary work too).
struct MessageView {
  const Channel& channel;
  const Schema* schema;  // null for schemaless channels (schema id 0)
  const Message& message;
};
/// cut: when not null, a file cut short is read up to its cut and *cut says
/// where (ReaderOptions::read_cut_files); when null, a cut is an error.
template <typename F>
void for_each_message(const std::filesystem::path& path, F&& on_message, std::string* cut = nullptr);

}  // namespace confgate::io::mcap

#include "confgate/io/mcap_impl.hpp"
