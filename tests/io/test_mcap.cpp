// The MCAP reader and writer against the format's conformance vectors (each
// file's expected record sequence, written by the reference writer), real
// rosbag2 bags (topics and counts from their metadata.yaml), and round trips.
#include "confgate/io/mcap.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "test_support.hpp"

namespace {
namespace mcap = confgate::io::mcap;
namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kShared = confgate::test::shared_dir();

json bytes_json(const mcap::Bytes& b) {
  json a = json::array();
  for (auto v : b) a.push_back(std::to_string(v));
  return a;
}
json map_json(const mcap::StringMap& m) {
  json o = json::object();
  for (const auto& [k, v] : m) o[k] = v;
  return o;
}
template <typename K>
json u64_map_json(const std::map<K, std::uint64_t>& m) {
  json o = json::object();
  for (const auto& [k, v] : m) o[std::to_string(k)] = std::to_string(v);
  return o;
}
std::string n(std::uint64_t v) { return std::to_string(v); }

// A record as the conformance files write it: fields sorted by name, numbers as strings.
json record_json(const mcap::Record& r) {
  std::map<std::string, json> f;
  std::visit(
      [&](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, mcap::Header>) {
          f = {{"profile", x.profile}, {"library", x.library}};
        } else if constexpr (std::is_same_v<T, mcap::Footer>) {
          f = {{"summary_start", n(x.summary_start)},
               {"summary_offset_start", n(x.summary_offset_start)},
               {"summary_crc", n(x.summary_crc)}};
        } else if constexpr (std::is_same_v<T, mcap::Schema>) {
          f = {{"id", n(x.id)}, {"name", x.name}, {"encoding", x.encoding}, {"data", bytes_json(x.data)}};
        } else if constexpr (std::is_same_v<T, mcap::Channel>) {
          f = {{"id", n(x.id)},
               {"schema_id", n(x.schema_id)},
               {"topic", x.topic},
               {"message_encoding", x.message_encoding},
               {"metadata", map_json(x.metadata)}};
        } else if constexpr (std::is_same_v<T, mcap::Message>) {
          f = {{"channel_id", n(x.channel_id)},
               {"sequence", n(x.sequence)},
               {"log_time", n(x.log_time)},
               {"publish_time", n(x.publish_time)},
               {"data", bytes_json(x.data)}};
        } else if constexpr (std::is_same_v<T, mcap::ChunkIndex>) {
          f = {{"message_start_time", n(x.message_start_time)},
               {"message_end_time", n(x.message_end_time)},
               {"chunk_start_offset", n(x.chunk_start_offset)},
               {"chunk_length", n(x.chunk_length)},
               {"message_index_offsets", u64_map_json(x.message_index_offsets)},
               {"message_index_length", n(x.message_index_length)},
               {"compression", x.compression},
               {"compressed_size", n(x.compressed_size)},
               {"uncompressed_size", n(x.uncompressed_size)}};
        } else if constexpr (std::is_same_v<T, mcap::Attachment>) {
          f = {{"log_time", n(x.log_time)},
               {"create_time", n(x.create_time)},
               {"name", x.name},
               {"media_type", x.media_type},
               {"data", bytes_json(x.data)}};
        } else if constexpr (std::is_same_v<T, mcap::AttachmentIndex>) {
          f = {{"offset", n(x.offset)},           {"length", n(x.length)},       {"log_time", n(x.log_time)},
               {"create_time", n(x.create_time)}, {"data_size", n(x.data_size)}, {"name", x.name},
               {"media_type", x.media_type}};
        } else if constexpr (std::is_same_v<T, mcap::Statistics>) {
          f = {{"message_count", n(x.message_count)},
               {"schema_count", n(x.schema_count)},
               {"channel_count", n(x.channel_count)},
               {"attachment_count", n(x.attachment_count)},
               {"metadata_count", n(x.metadata_count)},
               {"chunk_count", n(x.chunk_count)},
               {"message_start_time", n(x.message_start_time)},
               {"message_end_time", n(x.message_end_time)},
               {"channel_message_counts", u64_map_json(x.channel_message_counts)}};
        } else if constexpr (std::is_same_v<T, mcap::Metadata>) {
          f = {{"name", x.name}, {"metadata", map_json(x.metadata)}};
        } else if constexpr (std::is_same_v<T, mcap::MetadataIndex>) {
          f = {{"offset", n(x.offset)}, {"length", n(x.length)}, {"name", x.name}};
        } else if constexpr (std::is_same_v<T, mcap::SummaryOffset>) {
          f = {{"group_opcode", n(x.group_opcode)},
               {"group_start", n(x.group_start)},
               {"group_length", n(x.group_length)}};
        } else if constexpr (std::is_same_v<T, mcap::DataEnd>) {
          f = {{"data_section_crc", n(x.data_section_crc)}};
        }
      },
      r);
  json fields = json::array();
  for (const auto& [k, v] : f) fields.push_back(json::array({k, v}));  // std::map: sorted by name
  return {{"type", mcap::record_name(r)}, {"fields", fields}};
}

TEST(McapRosbag2, TopicsAndCountsMatchEachBagsMetadata) {
  for (const auto& bag : fs::directory_iterator(kShared / "datasets/mcap/rosbag2")) {
    if (!bag.is_directory()) continue;
    SCOPED_TRACE(bag.path().filename().string());
    const YAML::Node info = YAML::LoadFile((bag.path() / "metadata.yaml").string())["rosbag2_bagfile_information"];
    std::map<std::string, std::uint64_t> counts;
    std::map<std::string, std::string> types;
    std::uint64_t total = 0;
    for (const auto& file : info["relative_file_paths"])
      mcap::for_each_message(bag.path() / file.as<std::string>(), [&](const mcap::MessageView& m) {
        ++counts[m.channel.topic];
        ++total;
        if (m.schema) types[m.channel.topic] = m.schema->name;
      });
    EXPECT_EQ(total, info["message_count"].as<std::uint64_t>());
    for (const auto& t : info["topics_with_message_count"]) {
      const std::string topic = t["topic_metadata"]["name"].as<std::string>();
      EXPECT_EQ(counts[topic], t["message_count"].as<std::uint64_t>()) << topic;
      if (counts[topic] > 0) {
        EXPECT_EQ(types[topic], t["topic_metadata"]["type"].as<std::string>()) << topic;
      }
    }
  }
}

class McapRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(McapRoundTrip, WhatIsWrittenReadsBackStreamingAndThroughTheSummary) {
  const fs::path path =
      fs::temp_directory_path() / ("confgate_mcap_" + GetParam() + std::to_string(getpid()) + ".mcap");
  {
    mcap::WriterOptions o;
    o.compression = GetParam();
    o.chunk_size = 4096;  // several chunks
    mcap::Writer w(path, o);
    const auto schema = w.add_schema("pkg/msg/T", "ros2msg", {'i', 'n', 't', '8', ' ', 'x'});
    const auto a = w.add_channel(schema, "/a", "cdr", {{"offered_qos_profiles", "- depth: 5"}});
    const auto b = w.add_channel(0, "/b", "json", {});
    for (std::uint32_t i = 0; i < 1000; ++i) {
      const std::uint8_t payload[5] = {0, 1, 0, 0, static_cast<std::uint8_t>(i)};
      w.write(i % 3 ? a : b, i, 1000 + i, 900 + i, payload, sizeof payload);
    }
    w.add_metadata("rosbag2", {{"serialized_metadata", "x: 1"}});
    w.close();
  }
  std::map<std::string, std::uint64_t> counts;
  std::uint32_t next = 0;
  mcap::for_each_message(path, [&](const mcap::MessageView& m) {
    EXPECT_EQ(m.message.sequence, next);
    EXPECT_EQ(m.message.log_time, 1000u + next);
    EXPECT_EQ(m.message.publish_time, 900u + next);
    EXPECT_EQ(m.message.data.back(), static_cast<std::uint8_t>(next));
    EXPECT_EQ(m.channel.topic, next % 3 ? "/a" : "/b");
    EXPECT_EQ(m.schema != nullptr, next % 3 != 0);
    ++counts[m.channel.topic];
    ++next;
  });
  EXPECT_EQ(next, 1000u);
  const mcap::Summary s = mcap::read_summary(path);
  ASSERT_TRUE(s.statistics);
  EXPECT_EQ(s.statistics->message_count, 1000u);
  EXPECT_EQ(s.statistics->message_start_time, 1000u);
  EXPECT_EQ(s.statistics->message_end_time, 1999u);
  EXPECT_EQ(s.statistics->channel_message_counts.at(1), counts["/a"]);
  EXPECT_GT(s.chunk_indexes.size(), 1u);
  EXPECT_EQ(s.chunk_indexes.size(), s.statistics->chunk_count);
  EXPECT_EQ(s.channels.at(1).metadata.at("offered_qos_profiles"), "- depth: 5");
  EXPECT_EQ(s.metadata_indexes.size(), 1u);
  for (const auto& k : s.chunk_indexes) EXPECT_EQ(k.compression, GetParam());
  fs::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip, ::testing::Values("", "zstd", "lz4"),
                         [](const auto& p) { return p.param.empty() ? std::string("none") : p.param; });

TEST(McapReader, CorruptFilesFailWithWhereAndWhat) {
  const fs::path path = fs::temp_directory_path() / ("confgate_mcap_bad" + std::to_string(getpid()) + ".mcap");
  {
    mcap::Writer w(path, {});
    const auto c = w.add_channel(0, "/x", "cdr", {});
    const std::uint8_t p[4] = {0, 1, 0, 0};
    w.write(c, 0, 1, 1, p, 4);
  }
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto read_all = [&](const std::string& content) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << content;
    mcap::Reader r(path);
    while (r.next()) {
    }
  };
  EXPECT_NO_THROW(read_all(bytes));
  EXPECT_THROW(read_all("not an mcap file"), mcap::FormatError);
  EXPECT_THROW(read_all(bytes.substr(0, bytes.size() - 20)), mcap::FormatError);  // truncated
  std::string huge = bytes;
  huge[8 + 1 + 7] = '\x7f';  // the Header record's length, far past the end
  EXPECT_THROW(read_all(huge), mcap::FormatError);
  for (std::size_t i = 8; i < bytes.size();
       i += 3) {  // any single flipped byte: an error or a valid file, never a crash
    std::string flipped = bytes;
    flipped[i] = static_cast<char>(flipped[i] ^ 0x5a);
    try {
      read_all(flipped);
    } catch (const mcap::FormatError&) {
    } catch (const std::invalid_argument&) {
    }
  }
  fs::remove(path);
}

// A chunk's claimed size is checked against its compressed bytes before
// anything is allocated: a small file never inflates to gigabytes.
TEST(McapReader, DecompressionBombsAreRefusedBeforeTheyInflate) {
  const fs::path path = fs::temp_directory_path() / ("confgate_mcap_bomb" + std::to_string(getpid()) + ".mcap");
  {
    mcap::WriterOptions o;
    o.compression = "zstd";
    mcap::Writer w(path, o);
    const auto c = w.add_channel(0, "/x", "cdr", {});
    const std::vector<std::uint8_t> zeros(4096, 0);
    w.write(c, 0, 1, 1, zeros.data(), zeros.size());
  }
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  // The first Chunk record (opcode 0x06) after the magic.
  std::size_t at = 8;
  while (at + 9 <= bytes.size() && static_cast<std::uint8_t>(bytes[at]) != 0x06) {
    std::uint64_t length = 0;
    for (int k = 0; k < 8; ++k) length |= std::uint64_t{static_cast<std::uint8_t>(bytes[at + 1 + k])} << (8 * k);
    at += 9 + length;
  }
  ASSERT_LT(at + 9 + 24, bytes.size());
  const auto claim = [&](std::uint64_t uncompressed) {
    std::string patched = bytes;
    for (int k = 0; k < 8; ++k) patched[at + 9 + 16 + k] = static_cast<char>((uncompressed >> (8 * k)) & 0xff);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << patched;
    try {
      mcap::Reader r(path);
      while (r.next()) {
      }
    } catch (const mcap::FormatError& e) {
      return std::string(e.what());
    }
    return std::string("(read)");
  };
  EXPECT_NE(claim(std::uint64_t{1} << 30).find("more than 128 MiB"), std::string::npos);
  EXPECT_NE(claim(std::uint64_t{100} << 20).find("decompression bomb"), std::string::npos);
  // Records that end early inside a chunk are said to be the chunk's, with the chunk's offset (not "file ends").
  {
    const auto u32 = [](std::string& o, std::uint32_t v) {
      for (int k = 0; k < 4; ++k) o += static_cast<char>((v >> (8 * k)) & 0xff);
    };
    const auto u64 = [](std::string& o, std::uint64_t v) {
      for (int k = 0; k < 8; ++k) o += static_cast<char>((v >> (8 * k)) & 0xff);
    };
    const auto record = [&](std::uint8_t op, const std::string& content) {
      std::string r(1, static_cast<char>(op));
      u64(r, content.size());
      return r + content;
    };
    std::string header, chunk;
    u32(header, 4);
    header += "ros2";
    u32(header, 0);
    u64(chunk, 0);
    u64(chunk, 0);
    u64(chunk, 3);  // uncompressed size
    u32(chunk, 0);  // no CRC
    u32(chunk, 0);  // no compression
    u64(chunk, 3);
    chunk += std::string("\x03\x01\x00", 3);  // 3 bytes: less than a record header
    const std::string magic("\x89MCAP0\r\n", 8);
    const std::string file = magic + record(0x01, header) + record(0x06, chunk);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << file;
    std::string message;
    try {
      mcap::Reader r(path);
      while (r.next()) {
      }
    } catch (const mcap::FormatError& e) {
      message = e.what();
    }
    EXPECT_NE(message.find("the records of the chunk at offset 29 end inside a record header, 0 bytes into the chunk"),
              std::string::npos)
        << message;
  }
  // Within the bound, a false size is still caught by zstd.
  EXPECT_NE(claim(8192).find("does not inflate"), std::string::npos);
  fs::remove(path);
}

}  // namespace

namespace {
// The conformance .mcap files are Git LFS pointers here; their JSON is the
// reference writer's record list, with its offsets and CRCs. Encoding that
// list again must give the same bytes: the reference's data-section and
// summary CRCs, checked by our reader, then hold for our bytes.
std::uint64_t num(const json& v) { return std::stoull(v.get<std::string>()); }
mcap::Bytes bytes_of(const json& v) {
  mcap::Bytes b;
  for (const auto& x : v) b.push_back(static_cast<std::uint8_t>(std::stoul(x.get<std::string>())));
  return b;
}
mcap::StringMap string_map_of(const json& v) {
  mcap::StringMap m;
  for (const auto& [k, x] : v.items()) m[k] = x.get<std::string>();
  return m;
}
template <typename K>
std::map<K, std::uint64_t> u64_map_of(const json& v) {
  std::map<K, std::uint64_t> m;
  for (const auto& [k, x] : v.items()) m[static_cast<K>(std::stoul(k))] = num(x);
  return m;
}

mcap::Record record_of(const json& r) {
  std::map<std::string, json> f;
  for (const auto& kv : r["fields"]) f[kv[0].get<std::string>()] = kv[1];
  const std::string t = r["type"];
  if (t == "Header") return mcap::Header{f["profile"], f["library"]};
  if (t == "Footer")
    return mcap::Footer{num(f["summary_start"]), num(f["summary_offset_start"]),
                        static_cast<std::uint32_t>(num(f["summary_crc"]))};
  if (t == "Schema")
    return mcap::Schema{static_cast<std::uint16_t>(num(f["id"])), f["name"], f["encoding"], bytes_of(f["data"])};
  if (t == "Channel")
    return mcap::Channel{static_cast<std::uint16_t>(num(f["id"])), static_cast<std::uint16_t>(num(f["schema_id"])),
                         f["topic"], f["message_encoding"], string_map_of(f["metadata"])};
  if (t == "Message")
    return mcap::Message{static_cast<std::uint16_t>(num(f["channel_id"])),
                         static_cast<std::uint32_t>(num(f["sequence"])), num(f["log_time"]), num(f["publish_time"]),
                         bytes_of(f["data"])};
  if (t == "Attachment") {
    // The JSON leaves the CRC out: it is the CRC of the fields before it.
    mcap::Attachment a{num(f["log_time"]), num(f["create_time"]), f["name"], f["media_type"], bytes_of(f["data"]), 0};
    const mcap::Bytes b = mcap::encode(a);
    a.crc = mcap::crc32(b.data() + 9, b.size() - 9 - 4);
    return a;
  }
  if (t == "AttachmentIndex")
    return mcap::AttachmentIndex{num(f["offset"]),    num(f["length"]), num(f["log_time"]), num(f["create_time"]),
                                 num(f["data_size"]), f["name"],        f["media_type"]};
  if (t == "Statistics")
    return mcap::Statistics{num(f["message_count"]),
                            static_cast<std::uint16_t>(num(f["schema_count"])),
                            static_cast<std::uint32_t>(num(f["channel_count"])),
                            static_cast<std::uint32_t>(num(f["attachment_count"])),
                            static_cast<std::uint32_t>(num(f["metadata_count"])),
                            static_cast<std::uint32_t>(num(f["chunk_count"])),
                            num(f["message_start_time"]),
                            num(f["message_end_time"]),
                            u64_map_of<std::uint16_t>(f["channel_message_counts"])};
  if (t == "Metadata") return mcap::Metadata{f["name"], string_map_of(f["metadata"])};
  if (t == "MetadataIndex") return mcap::MetadataIndex{num(f["offset"]), num(f["length"]), f["name"]};
  if (t == "SummaryOffset")
    return mcap::SummaryOffset{static_cast<std::uint8_t>(num(f["group_opcode"])), num(f["group_start"]),
                               num(f["group_length"])};
  if (t == "DataEnd") return mcap::DataEnd{static_cast<std::uint32_t>(num(f["data_section_crc"]))};
  if (t == "ChunkIndex") {
    mcap::ChunkIndex k;
    k.message_start_time = num(f["message_start_time"]);
    k.message_end_time = num(f["message_end_time"]);
    k.chunk_start_offset = num(f["chunk_start_offset"]);
    k.chunk_length = num(f["chunk_length"]);
    k.message_index_offsets = u64_map_of<std::uint16_t>(f["message_index_offsets"]);
    k.message_index_length = num(f["message_index_length"]);
    k.compression = f["compression"];
    k.compressed_size = num(f["compressed_size"]);
    k.uncompressed_size = num(f["uncompressed_size"]);
    return k;
  }
  throw std::runtime_error("record type " + t);
}

TEST(McapConformance, UnchunkedVectorsEncodeToTheReferenceBytes) {
  std::size_t checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(kShared / "datasets/mcap/conformance")) {
    if (e.path().extension() != ".json") continue;
    std::ifstream in(e.path());
    const json doc = json::parse(in);
    const auto features = doc["meta"]["variant"]["features"];
    if (std::find(features.begin(), features.end(), "ch") != features.end() ||
        std::find(features.begin(), features.end(), "pad") != features.end())
      continue;  // chunk boundaries and padding are not in the JSON
    SCOPED_TRACE(e.path().filename().string());
    mcap::Bytes file = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
    for (const auto& r : doc["records"]) {
      const mcap::Bytes b = mcap::encode(record_of(r));
      file.insert(file.end(), b.begin(), b.end());
    }
    file.insert(file.end(), {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'});
    const fs::path path = fs::temp_directory_path() / ("confgate_conf_" + std::to_string(getpid()) + ".mcap");
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(file.data()), static_cast<std::streamsize>(file.size()));
    json got = json::array();
    mcap::Reader reader(path);  // checks the reference's data-section CRC against our bytes
    while (auto r = reader.next()) got.push_back(record_json(*r));
    EXPECT_EQ(got, doc["records"]);
    // The reference's summary CRC and offsets, against our bytes.
    for (const auto& r : doc["records"]) {
      if (r["type"] == "Footer" && std::get<mcap::Footer>(record_of(r)).summary_start != 0) {
        EXPECT_NO_THROW(mcap::read_summary(path));
      }
    }
    fs::remove(path);
    ++checked;
  }
  EXPECT_EQ(checked, 39u);
}
}  // namespace
