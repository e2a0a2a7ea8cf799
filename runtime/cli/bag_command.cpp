// confgate bag info FILE.mcap: what a recording holds, before replaying it
// (what `ros2 bag info` and `mcap info` show): topics with their types,
// serialization and message counts, start, end and duration, chunks and
// their compression. Reads the file twice, streaming: its records as
// stored (chunks not expanded), then every message (chunks expanded, CRCs
// checked), so a file without a summary is described as well.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "commands.hpp"
#include "confgate/core/stamp.hpp"
#include "confgate/io/mcap.hpp"
#include "confgate/node/bag_input.hpp"

namespace confgate::cli {
namespace {
namespace mcap = io::mcap;

struct TopicInfo {
  std::string type, schema_encoding, serialization;
  std::uint64_t count = 0;
  mcap::StringMap metadata;  // the channel's: rosbag2's offered_qos_profiles, confgate's image size
};

struct BagInfo {
  std::string profile, library;
  std::uintmax_t size_bytes = 0;
  std::uint64_t messages = 0, chunks = 0, start_ns = std::numeric_limits<std::uint64_t>::max(), end_ns = 0;
  std::set<std::string> compressions;  // "" (uncompressed) spelled "none"
  std::map<std::string, TopicInfo> topics;
  std::string cut;  // empty, or where a file cut short ends (its complete chunks are counted)
};

BagInfo read_bag_info(const std::filesystem::path& file) {
  node::check_named_mcap_is_mcap(file);
  if (!node::is_mcap_file(file))
    throw std::invalid_argument(file.string() + " is not an MCAP file (no MCAP magic at its start)");
  BagInfo info;
  info.size_bytes = std::filesystem::file_size(file);
  {
    mcap::Reader stored(file, {.expand_chunks = false, .check_crcs = false, .read_cut_files = true});
    while (auto record = stored.next()) {
      if (const auto* h = std::get_if<mcap::Header>(&*record)) {
        info.profile = h->profile;
        info.library = h->library;
      } else if (const auto* c = std::get_if<mcap::Chunk>(&*record)) {
        ++info.chunks;
        info.compressions.insert(c->compression.empty() ? "none" : c->compression);
      }
    }
  }
  // Every record again with chunks expanded and CRCs checked: channels (with
  // or without messages) and each message's log time.
  mcap::Reader records(file, {.read_cut_files = true});
  std::map<std::uint16_t, mcap::Schema> schemas;
  std::map<std::uint16_t, TopicInfo*> topic_of_channel;
  while (auto record = records.next()) {
    if (auto* s = std::get_if<mcap::Schema>(&*record)) {
      schemas[s->id] = std::move(*s);
    } else if (const auto* c = std::get_if<mcap::Channel>(&*record)) {
      TopicInfo& t = info.topics[c->topic];
      const auto schema = schemas.find(c->schema_id);
      t.type = schema == schemas.end() ? "" : schema->second.name;
      t.schema_encoding = schema == schemas.end() ? "" : schema->second.encoding;
      t.serialization = c->message_encoding;
      t.metadata = c->metadata;
      topic_of_channel[c->id] = &t;
    } else if (const auto* m = std::get_if<mcap::Message>(&*record)) {
      const auto t = topic_of_channel.find(m->channel_id);
      if (t == topic_of_channel.end())
        throw mcap::FormatError(file.string() + ": a message on channel " + std::to_string(m->channel_id) +
                                " before that channel's record");
      ++t->second->count;
      ++info.messages;
      info.start_ns = std::min(info.start_ns, m->log_time);
      info.end_ns = std::max(info.end_ns, m->log_time);
    }
  }
  info.cut = records.cut();
  return info;
}

std::string stamp_text(std::uint64_t ns) {
  char buffer[32];
  return std::string(buffer, core::format_stamp_decimal(static_cast<std::int64_t>(ns), buffer));
}

nlohmann::ordered_json to_json(const std::filesystem::path& file, const BagInfo& info) {
  nlohmann::ordered_json j;
  j["file"] = file.string();
  j["size_bytes"] = info.size_bytes;
  j["profile"] = info.profile;
  j["library"] = info.library;
  j["messages"] = info.messages;
  const bool any = info.messages > 0;
  j["start_ns"] = any ? nlohmann::ordered_json(info.start_ns) : nlohmann::ordered_json();
  j["end_ns"] = any ? nlohmann::ordered_json(info.end_ns) : nlohmann::ordered_json();
  j["duration_s"] = any ? static_cast<double>(info.end_ns - info.start_ns) * 1e-9 : 0.0;
  j["chunks"] = info.chunks;
  j["compressions"] = info.compressions;
  nlohmann::ordered_json topics = nlohmann::ordered_json::object();
  for (const auto& [name, t] : info.topics)
    topics[name] = {{"type", t.type},
                    {"schema_encoding", t.schema_encoding},
                    {"serialization", t.serialization},
                    {"count", t.count},
                    {"metadata", t.metadata}};
  j["topics"] = topics;
  if (!info.cut.empty()) j["cut"] = info.cut;
  return j;
}

void warn_if_cut(const BagInfo& info) {
  if (!info.cut.empty())
    std::fprintf(stderr,
                 "confgate bag info: warning: %s; what it shows is the complete chunks before the cut (as `mcap "
                 "recover` reads it)\n",
                 info.cut.c_str());
}

void print_text(const std::filesystem::path& file, const BagInfo& info) {
  std::printf("File:          %s (%ju bytes; profile '%s', library '%s')\n", file.string().c_str(), info.size_bytes,
              info.profile.c_str(), info.library.c_str());
  if (info.messages > 0) {
    std::printf("Duration:      %s s\n", stamp_text(info.end_ns - info.start_ns).c_str());
    std::printf("Start:         %s\n", stamp_text(info.start_ns).c_str());
    std::printf("End:           %s\n", stamp_text(info.end_ns).c_str());
  }
  std::printf("Messages:      %llu\n", static_cast<unsigned long long>(info.messages));
  std::string compressions;
  for (const auto& c : info.compressions) compressions += (compressions.empty() ? "" : ", ") + c;
  std::printf("Chunks:        %llu%s\n", static_cast<unsigned long long>(info.chunks),
              compressions.empty() ? "" : (" (" + compressions + ")").c_str());
  std::printf("Topics:        %zu\n", info.topics.size());
  for (const auto& [name, t] : info.topics)
    std::printf("  %s | Type: %s | Count: %llu | Serialization Format: %s\n", name.c_str(),
                t.type.empty() ? "(no schema)" : t.type.c_str(), static_cast<unsigned long long>(t.count),
                t.serialization.c_str());
}

}  // namespace

void add_bag_command(CLI::App& app) {
  CLI::App* bag = app.add_subcommand("bag", "inspect MCAP (rosbag2) recordings");
  bag->require_subcommand(1);
  auto file = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* info = bag->add_subcommand(
      "info", "topics, types, serialization, message counts, start, end, duration, chunks and compression");
  info->add_option("file", *file, "an .mcap file")->required()->check(CLI::ExistingFile);
  info->add_flag("--json", *json, "print JSON instead of text");
  info->callback([file, json] {
    const BagInfo b = read_bag_info(*file);
    warn_if_cut(b);
    if (*json)
      std::printf("%s\n", to_json(*file, b).dump(1).c_str());
    else
      print_text(*file, b);
  });
}

}  // namespace confgate::cli
