#include "confgate/node/bag_input.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <string_view>

#include "confgate/core/input_error.hpp"
#include "confgate/core/stamp.hpp"
#include "confgate/core/text.hpp"
#include "confgate/io/mcap.hpp"
#include "confgate/node/detection_sample.hpp"
#include "confgate/ros/cdr_decode.hpp"
#include "confgate/ros/message_definition.hpp"
#include "confgate_msgs/msg/Detection.h"
#include "vision_msgs/msg/Detection2DArray.h"

namespace confgate::node {
namespace {
namespace mcap = io::mcap;
constexpr const char* kDetection = "confgate_msgs/msg/Detection";
constexpr const char* kDetection2DArray = "vision_msgs/msg/Detection2DArray";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Fast CDR alone (ros/cdr_decode.hpp): reading a bag needs no DDS library.
// scratch: the XCDR2 rewrite's buffer, reused from message to message.
template <typename T>
bool decode(const mcap::Bytes& data, const char* message_name, T& out, std::vector<std::uint8_t>& scratch) {
  static const ros::MessageDefinition* const definition = ros::MessageRegistry::builtin().find(message_name);
  return ros::decode_cdr(std::span<const std::uint8_t>(data.data(), data.size()), definition, out, scratch).ok;
}

std::string type_of(const mcap::MessageView& m) {
  return m.schema ? ros::full_message_name(m.schema->name) : std::string();
}
}  // namespace

bool is_mcap_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  return in.gcount() == 8 && std::memcmp(magic, "\x89MCAP0\r\n", 8) == 0;
}

void check_named_mcap_is_mcap(const std::filesystem::path& file) {
  std::string extension = file.extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension != ".mcap" || is_mcap_file(file)) return;
  std::ifstream in(file, std::ios::binary);
  if (!in) return;  // missing or unreadable: the reader that opens it says so
  char start[48] = {};
  in.read(start, sizeof start);
  const auto n = static_cast<std::size_t>(in.gcount());
  std::string message = file.string() + " is not an MCAP file: ";
  if (n == 0) {
    message += "it is empty";
  } else {
    message += "it starts with " + core::quote_field(std::string_view(start, n), 48) + ", not the MCAP magic";
    if (std::string_view(start, n).starts_with("version https://git-lfs"))
      message += " (a git-lfs pointer: fetch the file itself with `git lfs pull`)";
  }
  throw std::invalid_argument(message);
}

namespace {
// A number a confgate recording wrote into the channel metadata; absent or not a number: 0.
double metadata_number(const mcap::StringMap& metadata, const char* key) {
  const auto it = metadata.find(key);
  if (it == metadata.end()) return 0.0;
  double v = 0.0;
  const auto r = std::from_chars(it->second.data(), it->second.data() + it->second.size(), v);
  return r.ec == std::errc() && r.ptr == it->second.data() + it->second.size() && std::isfinite(v) ? v : 0.0;
}
}  // namespace

VisionInput vision_input_of(const std::filesystem::path& file, const std::string& topic, const mcap::Channel& channel,
                            const VisionInput& flags) {
  VisionInput v = flags;
  const double width = metadata_number(channel.metadata, "confgate.image_width");
  const double height = metadata_number(channel.metadata, "confgate.image_height");
  if (!(v.image_width > 0) && width > 0 && width <= 1e6) v.image_width = width;
  if (!(v.image_height > 0) && height > 0 && height <= 1e6) v.image_height = height;
  if (v.class_id.empty()) {
    const auto it = channel.metadata.find("confgate.class_id");
    if (it != channel.metadata.end()) v.class_id = it->second;
  }
  const double min_score = metadata_number(channel.metadata, "confgate.min_score");
  if (!(v.min_score > 0) && min_score > 0 && min_score <= 1) v.min_score = min_score;
  std::vector<std::string> missing;
  if (!(v.image_width > 0)) missing.push_back("--image-width PX");
  if (!(v.image_height > 0)) missing.push_back("--image-height PX");
  if (!missing.empty()) {
    std::string flags_text;
    for (const auto& f : missing) flags_text += (flags_text.empty() ? "" : " and ") + f;
    throw std::invalid_argument(file.string() + ": " + topic + " carries " + kDetection2DArray +
                                " (boxes in pixels) and the bag does not record the camera's image size: give " +
                                flags_text);
  }
  return v;
}

io::ReplayInput read_bag_replay_input(const std::filesystem::path& file, const BagInputOptions& options) {
  // Which topic: the one asked for, or the only one of a detection type.
  std::set<std::string> candidates, all;
  std::string topic = options.topic, type;
  std::string cut;
  mcap::for_each_message(
      file,
      [&](const mcap::MessageView& m) {
        all.insert(m.channel.topic);
        const std::string t = type_of(m);
        if (t == kDetection || t == kDetection2DArray) candidates.insert(m.channel.topic);
      },
      &cut);
  const auto listing = [](const std::set<std::string>& s) {
    std::string out;
    for (const auto& x : s) out += (out.empty() ? "" : ", ") + x;
    return out.empty() ? std::string("none") : out;
  };
  if (topic.empty()) {
    if (candidates.size() != 1)
      throw core::InputError(file, 0, "--topic",
                             candidates.empty()
                                 ? "no topic of type " + std::string(kDetection) + " or " + kDetection2DArray +
                                       " in the bag (its topics: " + listing(all) + ")"
                                 : "several detection topics (" + listing(candidates) + "): choose one with --topic");
    topic = *candidates.begin();
  } else if (!candidates.count(topic)) {
    throw core::InputError(file, 0, "--topic",
                           "'" + topic + "' has no " + kDetection + " or " + kDetection2DArray +
                               " messages (detection topics: " + listing(candidates) + "; all topics: " + listing(all) +
                               ")");
  }

  io::ReplayInput input;
  input.file = file;
  input.has_stamp = true;
  bool every_prediction = true;
  std::size_t index = 0;
  std::map<std::string, std::uint32_t> stream_index;
  const auto stream_of = [&](const std::string& name) {
    auto it = stream_index.find(name);
    if (it == stream_index.end()) {
      // A gate each: made-up stream ids must not grow memory without bound.
      if (input.streams.size() >= io::kMaxReplayStreams)
        throw core::InputError(file, index, "stream_id",
                               core::quote_field(name) + " would be stream number " +
                                   std::to_string(io::kMaxReplayStreams + 1) + ": a replay holds at most " +
                                   std::to_string(io::kMaxReplayStreams) + " streams (a gate each)");
      it = stream_index.emplace(name, static_cast<std::uint32_t>(input.streams.size())).first;
      input.streams.push_back(name);
    }
    return it->second;
  };
  std::vector<std::uint8_t> scratch;
  std::size_t floods = 0;
  std::optional<VisionInput> vision;  // a Detection2DArray topic's, from its first message on
  mcap::for_each_message(
      file,
      [&](const mcap::MessageView& m) {
        if (m.channel.topic != topic) return;
        ++index;
        const std::string t = type_of(m);
        sdk::Observation o;
        double gt = kNaN;
        bool empty_frame = false;
        std::int64_t stamp_ns_of_row = core::kNoStamp;
        std::string stream = topic;
        if (t == kDetection) {
          confgate_msgs::msg::Detection d;
          if (!decode(m.message.data, kDetection, d, scratch))
            throw core::InputError(file, index, topic, "message does not decode as " + std::string(kDetection));
          const core::Sample s = sample_of_detection(d);
          o = core::observation_of_sample(s, s.prediction, kNaN, core::FieldNaming::kDetectionMessage);
          stamp_ns_of_row = s.stamp_ns;
          every_prediction = every_prediction && d.has_prediction();
          gt = s.ground_truth;
          if (!d.stream_id().empty()) stream = d.stream_id();
        } else {
          if (!vision) vision = vision_input_of(file, topic, m.channel, options.vision);
          vision_msgs::msg::Detection2DArray a;
          if (!decode(m.message.data, kDetection2DArray, a, scratch))
            throw core::InputError(file, index, topic, "message does not decode as " + std::string(kDetection2DArray));
          core::Sample s;
          const bool found = select_detection(a, *vision, index, s);
          if (s.detections_in_frame > 0) ++floods;  // more detections than max_detections: none looked at
          if (!found || s.detections_in_frame > 0) {
            empty_frame = true;
            s.sequence = index;
            s.stamp = a.header().stamp().sec() + a.header().stamp().nanosec() * 1e-9;
            s.cx = s.cy = 0.5;  // placeholders: the gate reads only stamp and sequence
            s.area = 0.5;
            s.aspect_ratio = 1.0;
          }
          stamp_ns_of_row = core::stamp_from_ros(a.header().stamp().sec(), a.header().stamp().nanosec());
          o = core::observation_of_sample(s, kNaN, kNaN, core::FieldNaming::kDetectionMessage);
          o.frame = static_cast<std::int64_t>(index);
          every_prediction = false;
        }
        input.rows.push_back(o);
        input.theta_gt.push_back(gt);
        input.has_ground_truth = input.has_ground_truth || std::isfinite(gt);
        input.line_of_row.push_back(index);
        input.stamp_ns.push_back(stamp_ns_of_row);
        input.stream_of_row.push_back(stream_of(stream));
        input.no_detection.push_back(empty_frame ? 1 : 0);
      },
      &cut);
  if (!cut.empty()) input.warning = cut + ": read the complete chunks before the cut (as `mcap recover` does)";
  if (floods > 0)
    input.warning += (input.warning.empty() ? "" : "; ") + std::to_string(floods) +
                     " Detection2DArray frames held more than " + std::to_string(options.vision.max_detections) +
                     " detections: gated as frames without the object (NO_DETECTION)";
  if (input.rows.empty()) throw core::InputError(file, 0, topic, "no messages on this topic");
  input.has_theta_hat = every_prediction;
  return input;
}

}  // namespace confgate::node
