#include "confgate/node/node_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <limits>
#include <ostream>

#include "confgate/core/config_table.hpp"
#include "confgate/core/gate_config.hpp"
#include "confgate/core/input_error.hpp"
#include "confgate/core/text.hpp"
#include "confgate/core/yaml_file.hpp"
#include "confgate/dds/participant.hpp"
#include "confgate/io/output_file.hpp"

namespace confgate::node {
namespace fs = std::filesystem;
using core::ConfigKey;
using core::ConfigSection;
using core::ConfigValue;
using core::InputError;
using core::yaml_line;

namespace {

// What the reader builds: the config and the stage being read.
struct NodeReading {
  NodeConfig c;
  CameraStage cam;
  GateStage g;
  ConsumerStage k;
  PredictorSpec predictor;
  std::string participant_profile;
};
using Section = ConfigSection<NodeReading>;
using Key = ConfigKey<NodeReading>;

template <typename Field>
Key number(std::string name, double lo, double hi, bool lo_open, const char* unit, std::string description,
           Field field) {
  return core::number_key<NodeReading>(std::move(name), lo, hi, lo_open, unit, std::move(description), field);
}
template <typename Field>
Key integer(std::string name, std::int64_t lo, std::int64_t hi, std::string description, Field field) {
  return core::integer_key<NodeReading>(std::move(name), lo, hi, std::move(description), field);
}
template <typename Field>
Key boolean(std::string name, std::string description, Field field) {
  return core::boolean_key<NodeReading>(std::move(name), std::move(description), field);
}
Key custom(std::string name, std::string type, std::string range, std::string description,
           std::function<void(NodeReading&, const ConfigValue&)> set,
           std::function<std::string(const NodeReading&)> shown = {}) {
  return core::custom_key<NodeReading>(std::move(name), std::move(type), std::move(range), std::move(description),
                                       std::move(set), std::move(shown));
}
std::function<std::string(const NodeReading&)> shows(std::string text) {
  return [text](const NodeReading&) { return text; };
}

std::string ros_namespace(const ConfigValue& v) {
  const std::string ns = v.text("a ROS 2 namespace, e.g. uav1");
  const std::string problem = dds::ros_namespace_problem(ns);
  if (!problem.empty()) v.fail("'" + ns + "' " + problem);
  return ns;
}

// A stage's ROS 2 namespace.
template <typename Field>
Key namespace_key(std::string description, Field field) {
  return custom(
      "namespace", "text", "a ROS 2 namespace", std::move(description),
      [field](NodeReading& r, const ConfigValue& v) { field(r) = ros_namespace(v); },
      [field](const NodeReading& r) {
        NodeReading copy = r;
        return field(copy);
      });
}

// Where a stage's predictor goes once its section is read.
std::optional<PredictorSpec>& predictor_slot(NodeReading& r, const std::string& key) {
  return key == "node.camera.predictor" ? r.cam.predictor : r.g.predictor;
}

Section predictor_section() {
  Section s;
  s.begin = [](NodeReading& r, const ConfigValue& v) {
    r.predictor = PredictorSpec{};
    if (!v.node["name"]) v.fail_at(v.node, v.key + ".name", "is missing (ann, onnx, pinhole or a class)");
  };
  s.keys = {
      custom("name", "text", "ann, onnx, pinhole or a class name", "the heading predictor",
             [](NodeReading& r, const ConfigValue& v) { r.predictor.name = v.text("a predictor name"); }),
      custom("model", "file", "", "its model file; `default` = the embedded model (ann's default)",
             [](NodeReading& r, const ConfigValue& v) {
               r.predictor.model = v.text("a file name");
               if (r.predictor.model != "default" && fs::path(r.predictor.model).is_relative())
                 r.predictor.model = (v.file.parent_path() / r.predictor.model).string();
               std::error_code ec;
               const auto status = fs::status(r.predictor.model, ec);
               if (r.predictor.model != "default" && !ec && fs::exists(status) && !fs::is_regular_file(status))
                 v.fail(r.predictor.model +
                        " is not a regular file (a FIFO, device or directory would block the load)");
             }),
      custom("params", "mapping", "NAME: VALUE", "the predictor's parameters (`confgate plugins describe CLASS`)",
             [](NodeReading& r, const ConfigValue& v) {
               if (!v.node.IsMap()) v.fail("expected a mapping");
               for (const auto& kv : v.node)
                 r.predictor.params.push_back(kv.first.as<std::string>() + "=" + kv.second.as<std::string>());
             }),
  };
  s.finish = [](NodeReading& r, const ConfigValue& v) {
    if (r.predictor.model.empty() && r.predictor.name == "ann") r.predictor.model = "default";
    predictor_slot(r, v.key) = r.predictor;
  };
  return s;
}

Key predictor_key(std::string description) {
  return core::section_key<NodeReading>("predictor", std::move(description), predictor_section(),
                                        [](NodeReading&, const ConfigValue& v) { v.fail("expected a mapping"); });
}

// Exclusive ownership hands the commands to the strongest live writer on
// the topic: without DDS Security, any process on the domain can be it (a
// forged writer of strength 100 took 150 of 155 commands). Refused unless
// the config accepts that in words.
bool exclusive_ownership(const NodeReading& r, const ConfigValue& section) {
  const YAML::Node& s = section.node;
  const YAML::Node risk = s["unsecured_ownership"];
  bool exclusive = false;
  if (const YAML::Node o = s["command_ownership"])
    exclusive = ConfigValue{section.file, o, s, section.key + ".command_ownership", "command_ownership"}.one_of(
                    {"shared", "exclusive"}) == "exclusive";
  const bool secured = !r.c.dds.security.keystore.empty();
  if (risk && (!exclusive || secured))
    section.fail_at(risk, section.key + ".unsecured_ownership",
                    "only goes with command_ownership: exclusive and no node.security");
  if (exclusive && !secured &&
      (!risk || ConfigValue{section.file, risk, s, section.key + ".unsecured_ownership", "unsecured_ownership"}.text(
                    "a word") != "accept_takeover_risk"))
    section.fail_at(s["command_ownership"], section.key + ".command_ownership",
                    "exclusive without node.security lets any writer on the domain with a higher "
                    "ownership_strength take over the commands; configure node.security (confgate security "
                    "init), or accept the risk in words: unsecured_ownership: accept_takeover_risk");
  return exclusive;
}

// Read by exclusive_ownership() when the section finishes (they depend on node.security).
Key command_ownership_key(const char* description) {
  return custom(
      "command_ownership", "text", "shared, exclusive", description, [](NodeReading&, const ConfigValue&) {},
      shows("shared"));
}
Key unsecured_ownership_key() {
  return custom("unsecured_ownership", "text", "accept_takeover_risk",
                "exclusive ownership without node.security is refused unless this says so",
                [](NodeReading&, const ConfigValue&) {});
}

Section impairment_section() {
  Section s;
  s.keys = {
      number("loss_percent", 0, 99.999, false, "%", "UDP datagrams dropped on purpose (fault tests)",
             [](NodeReading& r) -> double& { return r.c.dds.impairment.loss_percent; }),
      number("reorder_percent", 0, 100, false, "%", "UDP datagrams delayed behind the next one",
             [](NodeReading& r) -> double& { return r.c.dds.impairment.reorder_percent; }),
      custom(
          "seed", "integer", "[0, 2^64)", "the impairment's random seed",
          [](NodeReading& r, const ConfigValue& v) {
            r.c.dds.impairment.seed = v.scalar<std::uint64_t>("an unsigned integer");
          },
          [](const NodeReading& r) { return std::to_string(r.c.dds.impairment.seed); }),
  };
  return s;
}

Section security_section() {
  Section s;
  s.begin = [](NodeReading&, const ConfigValue& v) {
    if (!v.node["keystore"])
      v.fail_at(v.node, "node.security.keystore", "is missing (a directory made by `confgate security init`)");
  };
  s.keys = {
      custom("keystore", "folder", "", "a keystore made by `confgate security init`",
             [](NodeReading& r, const ConfigValue& v) {
               const fs::path ks = v.path("a directory");
               if (!fs::is_directory(ks / "enclaves"))
                 v.fail(ks.string() + " is not a keystore (no enclaves/); make one with `confgate security init " +
                        ks.string() + "`");
               r.c.dds.security.keystore = ks;
               r.c.dds.security.identity = r.c.name;
             }),
      custom("identity", "text", "an enclave of the keystore", "this node's enclave; default: node.name",
             [](NodeReading& r, const ConfigValue& v) { r.c.dds.security.identity = v.text("an enclave name"); }),
  };
  s.finish = [](NodeReading& r, const ConfigValue& v) {
    const fs::path& ks = r.c.dds.security.keystore;
    if (!fs::is_directory(ks / "enclaves" / r.c.dds.security.identity))
      v.fail_at(v.node["identity"] ? v.node["identity"] : v.node, "node.security.identity",
                "no enclave '" + r.c.dds.security.identity + "' in " + ks.string() +
                    "; add it with `confgate security init " + ks.string() + " --participant " +
                    r.c.dds.security.identity + ":ROLE`");
  };
  return s;
}

Section ros_graph_section() {
  Section s;
  s.keys = {
      boolean("enabled", "publish ros_discovery_info so that `ros2 node list` shows this node",
              [](NodeReading& r) -> bool& { return r.c.ros_graph; }),
      custom(
          "distro", "text", "humble, iron, jazzy, kilted, rolling",
          "the ROS 2 distribution of the peers (it sets rmw_dds_common's GID size)",
          [](NodeReading& r, const ConfigValue& v) {
            r.c.ros_distro = v.one_of({"humble", "iron", "jazzy", "kilted", "rolling"});
          },
          [](const NodeReading& r) { return r.c.ros_distro; }),
  };
  return s;
}

void set_record_file(NodeReading& r, const ConfigValue& v) {
  r.c.record = v.text("an MCAP file name (e.g. run.mcap)");
  if (r.c.record.is_relative()) r.c.record = v.file.parent_path() / r.c.record;
}

Section record_section() {
  Section s;
  s.begin = [](NodeReading&, const ConfigValue& v) {
    if (!v.node["file"]) v.fail_at(v.node, "node.record.file", "missing: the MCAP file to write");
  };
  s.keys = {
      custom("file", "file", "", "the MCAP file to write",
             [](NodeReading& r, const ConfigValue& v) {
               set_record_file(r, ConfigValue{v.file, v.node, v.parent, "node.record", "record"});
             }),
      custom(
          "compression", "text", "zstd, lz4, none", "chunk compression",
          [](NodeReading& r, const ConfigValue& v) {
            const std::string comp = v.one_of({"zstd", "lz4", "none"});
            r.c.record_compression = comp == "none" ? "" : comp;
          },
          [](const NodeReading& r) { return r.c.record_compression; }),
  };
  return s;
}

Section camera_source_section() {
  Section s;
  s.keys = {custom(
      "plugin", "text", "a source class (`confgate plugins list`)", "where the frames come from",
      [](NodeReading& r, const ConfigValue& v) { r.cam.source = v.text("a class name"); },
      [](const NodeReading& r) { return r.cam.source; })};
  s.other = custom("<parameter>", "scalar", "", "a parameter of the source (`confgate plugins describe CLASS`)",
                   [](NodeReading& r, const ConfigValue& v) {
                     r.cam.source_params[v.name] =
                         core::ParameterInput{v.node.as<std::string>(),
                                              v.file.string() + ":" + std::to_string(v.line()) + " (" + v.key + ")"};
                   });
  return s;
}

Section camera_section() {
  Section s;
  s.keys = {
      namespace_key("the detections go to rt/NAMESPACE/detections",
                    [](NodeReading& r) -> std::string& { return r.cam.ns; }),
      number("rate_hz", 0, 10000, true, "Hz", "frames per second",
             [](NodeReading& r) -> double& { return r.cam.rate_hz; }),
      core::section_key<NodeReading>(
          "source", "the frame source plugin and its parameters", camera_source_section(),
          [](NodeReading&, const ConfigValue& v) { v.fail("expected {plugin: ..., params}"); }),
      predictor_key("a heading predicted on the UAV and sent with each detection (optional)"),
      number("wait_for_subscribers_s", 0, 3600, false, "s",
             "wait up to this long for a matched reader before the first frame",
             [](NodeReading& r) -> double& { return r.cam.wait_for_subscribers_s; }),
      custom(
          "output", "text", "confgate, vision_msgs",
          "confgate: confgate_msgs/Detection on detections; vision_msgs: vision_msgs/Detection2DArray on "
          "detections_2d (boxes in pixels, no prediction)",
          [](NodeReading& r, const ConfigValue& v) {
            const std::string output = v.text("confgate or vision_msgs");
            if (output == "vision_msgs")
              r.cam.output = CameraStage::Output::kVisionMsgs;
            else if (output != "confgate")
              v.fail("'" + core::printable(output) + "': expected confgate or vision_msgs");
          },
          shows("confgate")),
      custom(
          "class_id", "text", "1 to 256 characters", "the class id of the boxes (output: vision_msgs)",
          [](NodeReading& r, const ConfigValue& v) {
            if (r.cam.output != CameraStage::Output::kVisionMsgs)
              v.fail("only means something with output: vision_msgs");
            r.cam.class_id = v.text("a class name");
            if (r.cam.class_id.empty() || r.cam.class_id.size() > 256) v.fail("expected 1 to 256 characters");
          },
          [](const NodeReading& r) { return r.cam.class_id; }),
  };
  s.finish = [](NodeReading& r, const ConfigValue& v) {
    if (r.cam.output == CameraStage::Output::kVisionMsgs && r.cam.predictor)
      v.fail_at(v.node["predictor"], "node.camera.predictor",
                "output: vision_msgs carries no prediction: drop it (the gate predicts: node.gate.predictor)");
    r.c.camera = r.cam;
  };
  return s;
}

Section vision_msgs_section() {
  Section s;
  s.begin = [](NodeReading& r, const ConfigValue& v) {
    if (r.g.input != GateStage::Input::kVisionMsgs) v.fail("only means something with input: vision_msgs");
  };
  s.keys = {
      number("image_width", 0, 1e6, true, "px", "the camera's image width (Detection2DArray does not carry it)",
             [](NodeReading& r) -> double& { return r.g.vision.image_width; }),
      number("image_height", 0, 1e6, true, "px", "the camera's image height",
             [](NodeReading& r) -> double& { return r.g.vision.image_height; }),
      custom(
          "class_id", "text", "", "the tracked object's class; empty: any class",
          [](NodeReading& r, const ConfigValue& v) { r.g.vision.class_id = v.text("a class name"); },
          [](const NodeReading& r) { return r.g.vision.class_id; }),
      number("min_score", 0, 1, false, "", "hypotheses scored below this do not count",
             [](NodeReading& r) -> double& { return r.g.vision.min_score; }),
      integer("max_detections", 1, 65536, "a frame with more boxes is a flood: rejected whole",
              [](NodeReading& r) -> std::size_t& { return r.g.vision.max_detections; }),
  };
  return s;
}

Section escalation_section() {
  Section s;
  s.keys = {
      number("after_s", 0, 3600, true, "s", "a HOLD or stale spell longer than this escalates",
             [](NodeReading& r) -> double& { return r.g.escalation.after_s; }),
      custom(
          "action", "text", "safe, warn, off", "safe: publish SAFE; warn: count and report only; off: never escalate",
          [](NodeReading& r, const ConfigValue& v) {
            const std::string a = v.one_of({"safe", "warn", "off"});
            r.g.escalation.publish_safe = a == "safe";
            if (a == "off") r.g.escalation.after_s = std::numeric_limits<double>::infinity();
          },
          shows("safe")),
      integer("resume_frames", 1, 1000000, "consecutive EXECUTE frames that end SAFE",
              [](NodeReading& r) -> std::uint32_t& { return r.g.escalation.resume_frames; }),
  };
  return s;
}

Section shard_section() {
  Section s;
  s.begin = [](NodeReading&, const ConfigValue& v) {
    if (!v.node["index"] || !v.node["count"]) v.fail("needs both index and count, e.g. {index: 0, count: 2}");
  };
  // count first: index is checked against it.
  s.keys = {
      custom("count", "integer", "[1, 100000], at most the namespaces", "processes sharing the namespaces",
             [](NodeReading& r, const ConfigValue& v) {
               r.g.shard_count = static_cast<std::size_t>(v.integer(1, 100000));
               if (r.g.shard_count > r.g.namespaces.size())
                 v.fail(std::to_string(r.g.shard_count) + " shards for " + std::to_string(r.g.namespaces.size()) +
                        " namespaces: some shard would gate nothing");
             }),
      custom("index", "integer", "[0, count)", "this process gates namespaces index, index + count, ...",
             [](NodeReading& r, const ConfigValue& v) {
               r.g.shard_index = static_cast<std::size_t>(v.integer(0, static_cast<long long>(r.g.shard_count) - 1));
             }),
  };
  s.finish = [](NodeReading& r, const ConfigValue&) {
    std::vector<std::string> mine;
    for (std::size_t i = r.g.shard_index; i < r.g.namespaces.size(); i += r.g.shard_count)
      mine.push_back(r.g.namespaces[i]);
    r.g.namespaces = std::move(mine);
  };
  return s;
}

Section gate_section() {
  Section s;
  // A section appears once (duplicate keys are refused): the stage starts as its defaults.
  s.begin = [](NodeReading& r, const ConfigValue&) { r.g.fleet_namespaces = r.g.namespaces.size(); };
  const auto positive = [](std::string name, double hi, const char* unit, std::string description, auto field) {
    return number(std::move(name), 0, hi, true, unit, std::move(description), field);
  };
  s.keys = {
      custom(
          "input", "text", "confgate, vision_msgs",
          "confgate: confgate_msgs/Detection on detections; vision_msgs: vision_msgs/Detection2DArray on "
          "detections_2d (needs vision_msgs and predictor)",
          [](NodeReading& r, const ConfigValue& v) {
            r.g.input = v.one_of({"confgate", "vision_msgs"}) == "vision_msgs" ? GateStage::Input::kVisionMsgs
                                                                               : GateStage::Input::kConfgate;
          },
          shows("confgate")),
      core::section_key<NodeReading>("vision_msgs", "how Detection2DArray boxes are read (input: vision_msgs)",
                                     vision_msgs_section()),
      custom(
          "namespaces", "list of text", "ROS 2 namespaces, each once", "the vehicles gated: one engine per namespace",
          [](NodeReading& r, const ConfigValue& v) {
            if (!v.node.IsSequence() || v.node.size() == 0) v.fail("expected a non-empty list");
            r.g.namespaces.clear();
            for (const auto& item : v.node) {
              const std::string ns = ros_namespace(ConfigValue{v.file, item, v.node, v.key, v.name});
              // Two engines on one topic would each publish commands for the same vehicle.
              if (std::find(r.g.namespaces.begin(), r.g.namespaces.end(), ns) != r.g.namespaces.end())
                v.fail_at(item, v.key, "'" + ns + "' is listed twice");
              r.g.namespaces.push_back(ns);
            }
            r.g.fleet_namespaces = r.g.namespaces.size();  // the fleet: the list before sharding
          },
          [](const NodeReading& r) { return "[" + r.g.namespaces.front() + "]"; }),
      custom("config", "file", "a gate config (see Gate config)", "proxies and HOLD policy; default: the paper gate",
             [](NodeReading& r, const ConfigValue& v) { r.g.config = v.path(); }),
      predictor_key("predicts a heading for detections that carry none"),
      custom("debounce_frames", "integer", "[1, " + std::to_string(core::kMaxDebounceFrames) + "]",
             "overrides the gate config's debounce",
             [](NodeReading& r, const ConfigValue& v) {
               r.g.debounce_frames = static_cast<std::uint32_t>(v.integer(1, core::kMaxDebounceFrames));
             }),
      positive("plugin_budget_ms", 60000, "ms", "a plugin call longer than this is a hang (freeze HOLDs, health ERROR)",
               [](NodeReading& r) -> double& { return r.g.plugin_budget_ms; }),
      positive("max_clock_skew_s", 3600, "s", "detections stamped further in the future are rejected",
               [](NodeReading& r) -> double& { return r.g.max_clock_skew_s; }),
      positive("max_sample_age_s", 3600, "s", "detections captured longer ago are rejected (stale perception)",
               [](NodeReading& r) -> double& { return r.g.max_sample_age_s; }),
      positive("stale_timeout_s", 3600, "s", "no detection for this long: HOLD with reason STALE",
               [](NodeReading& r) -> double& { return r.g.stale_timeout_s; }),
      // The gate offers a 0.5 s command deadline and publishes at least once per status period.
      positive("status_period_s", 0.5, "s", "status and the stale check run at least this often",
               [](NodeReading& r) -> double& { return r.g.status_period_s; }),
      integer("max_sequence_jump", 1, std::int64_t{1} << 62,
              "a sequence number further ahead of the stream's last is forged or corrupt: rejected",
              [](NodeReading& r) -> std::uint64_t& { return r.g.max_sequence_jump; }),
      number("prediction_limit_deg", 180, 1e6, false, "deg", "|prediction| beyond this is rejected input (not wrapped)",
             [](NodeReading& r) -> double& { return r.g.prediction_limit_deg; }),
      core::section_key<NodeReading>("escalation", "what a long HOLD or stale spell does", escalation_section()),
      command_ownership_key("exclusive: DDS OWNERSHIP EXCLUSIVE, the strongest live gate owns the command topic"),
      custom(
          "ownership_strength", "integer", "[0, 2147483647]", "this gate's strength (command_ownership: exclusive)",
          [](NodeReading& r, const ConfigValue& v) {
            r.g.ownership_strength = static_cast<std::int32_t>(v.integer(0, 2147483647));
          },
          shows("0")),
      unsecured_ownership_key(),
      custom(
          "isolation", "text", "auto, thread, inline",
          "thread: plugins on a worker pool (a hang stalls one namespace); inline: on the DDS thread; auto: inline "
          "for one namespace and no camera",
          [](NodeReading& r, const ConfigValue& v) {
            r.g.isolation = v.text("auto, thread or inline");
            if (r.g.isolation != "auto" && r.g.isolation != "thread" && r.g.isolation != "inline")
              v.fail("must be auto, thread or inline");
          },
          [](const NodeReading& r) { return r.g.isolation; }),
      integer("namespaces_per_receive_port", 0, 100000,
              "input readers share a UDP port per this many namespaces (0: all on one port)",
              [](NodeReading& r) -> std::size_t& { return r.g.namespaces_per_receive_port; }),
      integer("workers", 0, 1024, "the worker pool's threads (isolation: thread), 0 = one per core",
              [](NodeReading& r) -> std::size_t& { return r.g.workers; }),
      core::section_key<NodeReading>("shard", "split one namespace list over several gate processes", shard_section()),
  };
  s.finish = [](NodeReading& r, const ConfigValue& v) {
    const YAML::Node& n = v.node;
    if (r.g.input == GateStage::Input::kVisionMsgs) {
      // Detection2DArray carries boxes in pixels but not the image size.
      if (!(r.g.vision.image_width > 0 && r.g.vision.image_height > 0))
        v.fail_at(n["input"], "node.gate.vision_msgs",
                  "input: vision_msgs needs vision_msgs: {image_width: PX, image_height: PX} (the camera's "
                  "image size, to normalise the boxes)");
      if (!n["predictor"])
        v.fail_at(n["input"], "node.gate.predictor",
                  "input: vision_msgs carries no heading prediction: set node.gate.predictor (e.g. {name: "
                  "ann, model: default})");
    }
    r.g.exclusive_ownership = exclusive_ownership(r, v);
    if (n["ownership_strength"] && !r.g.exclusive_ownership)
      v.fail_at(n["ownership_strength"], "node.gate.ownership_strength",
                "only means something with command_ownership: exclusive");
    r.c.gate = r.g;
  };
  return s;
}

Section consumer_section() {
  Section s;
  s.keys = {
      namespace_key("commands are read from rt/NAMESPACE/heading_command",
                    [](NodeReading& r) -> std::string& { return r.k.ns; }),
      // A deadline that never expires would switch the safe behaviour off.
      number("deadline_s", 0, 60, true, "s", "no command for this long: safe behaviour",
             [](NodeReading& r) -> double& { return r.k.deadline_s; }),
      number("max_yaw_rate_deg_s", 0, 10000, true, "deg/s", "the simulated vehicle turns towards the command this fast",
             [](NodeReading& r) -> double& { return r.k.max_yaw_rate_deg_s; }),
      custom(
          "safe_behaviour", "text", "keep_heading, stop",
          "on a missed deadline or SAFE: keep_heading (yaw rate 0) or stop (speed 0 too)",
          [](NodeReading& r, const ConfigValue& v) {
            r.k.stop_when_safe = v.one_of({"keep_heading", "stop"}) == "stop";
          },
          shows("keep_heading")),
      command_ownership_key("exclusive: take commands only from the strongest live gate"),
      unsecured_ownership_key(),
      custom("command_log", "file", "", "a CSV of every command received, written at the end",
             [](NodeReading& r, const ConfigValue& v) { r.k.command_log = v.path(); }),
  };
  s.finish = [](NodeReading& r, const ConfigValue& v) {
    r.k.exclusive_ownership = exclusive_ownership(r, v);
    r.c.consumer = r.k;
  };
  return s;
}

Section node_section() {
  Section s;
  s.keys = {
      custom(
          "name", "text", "", "the node's name (and its default security identity)",
          [](NodeReading& r, const ConfigValue& v) { r.c.name = v.text("a name"); },
          [](const NodeReading& r) { return r.c.name; }),
      integer("domain", 0, 232, "the DDS domain id", [](NodeReading& r) -> int& { return r.c.dds.domain; }),
      custom(
          "transport", "text", "udp, udp+shm",
          "udp: UDPv4 only (what ROS 2 peers reach); udp+shm: Fast DDS's UDP + shared memory",
          [](NodeReading& r, const ConfigValue& v) {
            const auto name = v.text("udp or udp+shm");
            r.c.dds.transport = dds::canonical_transport(name);
            if (r.c.dds.transport.empty()) v.fail("must be udp or udp+shm (UDP + shared memory), got '" + name + "'");
          },
          [](const NodeReading& r) { return r.c.dds.transport; }),
      boolean("offer_deadlines", "writers offer a finite deadline, so readers that request one still match",
              [](NodeReading& r) -> bool& { return r.c.dds.offer_deadlines; }),
      number("nack_suppression_s", 0, 1, false, "s",
             "reliable writers repair a lost sample no sooner than this after sending it; more costs less CPU "
             "with many writers",
             [](NodeReading& r) -> double& { return r.c.dds.nack_suppression_s; }),
      custom("discovery_server", "text", "IP:PORT", "a Fast DDS discovery server instead of multicast discovery",
             [](NodeReading& r, const ConfigValue& v) { r.c.dds.discovery_server = v.text("IP:PORT"); }),
      custom("interfaces", "list of text", "local IPv4 addresses", "UDP only on these addresses; default: all",
             [](NodeReading& r, const ConfigValue& v) {
               if (!v.node.IsSequence()) v.fail("expected a list of addresses, e.g. [127.0.0.1]");
               for (const auto& a : v.node) {
                 const std::string address = ConfigValue{v.file, a, v.node, v.key, v.name}.text("an IPv4 address");
                 const std::string problem = dds::local_interface_problem(address);
                 if (!problem.empty()) v.fail_at(a, v.key, address + " " + problem);
                 r.c.dds.interfaces.push_back(address);
               }
             }),
      custom("profiles", "file", "a Fast DDS XML file", "XML profiles to start from (needs participant_profile)",
             [](NodeReading& r, const ConfigValue& v) {
               const fs::path xml = v.path("a Fast DDS XML file");
               if (!fs::exists(xml)) v.fail(xml.string() + " does not exist");
               r.c.dds.profiles_file = xml.string();
               if (!v.parent["participant_profile"])
                 v.fail_at(v.node, "node.participant_profile", "is needed with node.profiles");
             }),
      custom("participant_profile", "text", "a profile of node.profiles", "the participant profile to start from",
             [](NodeReading& r, const ConfigValue& v) { r.participant_profile = v.text("a profile name"); }),
      core::section_key<NodeReading>("impairment", "a lossy UDP link, for fault tests", impairment_section()),
      core::section_key<NodeReading>("security", "DDS Security (authentication, access control, encryption)",
                                     security_section()),
      number("duration_s", 0, 1e7, false, "s (0 = until stopped)", "how long the node runs",
             [](NodeReading& r) -> double& { return r.c.duration_s; }),
      boolean("xcdr2_readers", "Cyclone DDS readers beside Fast DDS's for writers that offer XCDR2 only",
              [](NodeReading& r) -> bool& { return r.c.xcdr2_readers; }),
      core::section_key<NodeReading>(
          "ros_graph", "true, false or a mapping: show this node in the ROS 2 graph", ros_graph_section(),
          [](NodeReading& r, const ConfigValue& v) {
            r.c.ros_graph = v.scalar<bool>("true, false or {distro: humble|iron|jazzy|kilted|rolling}");
          },
          "boolean or mapping"),
      core::section_key<NodeReading>("record",
                                     "a file name or a mapping: record every message published and received "
                                     "(MCAP, rosbag2 layout)",
                                     record_section(), set_record_file, "file or mapping"),
      custom("report", "file", "", "a JSON report written at the end",
             [](NodeReading& r, const ConfigValue& v) { r.c.report = v.path(); }),
      core::section_key<NodeReading>("camera", "the UAV side: detections (and a prediction) out", camera_section()),
      core::section_key<NodeReading>("gate", "proxies, gate and HOLD policy: detections in, commands out",
                                     gate_section()),
      core::section_key<NodeReading>("consumer", "the UGV side: commands in", consumer_section()),
  };
  s.finish = [](NodeReading& r, const ConfigValue& v) {
    if (!r.c.dds.profiles_file.empty()) r.c.dds.participant_profile = r.participant_profile;
    if (!r.c.camera && !r.c.gate && !r.c.consumer) v.fail("runs nothing: add a camera, gate or consumer section");
  };
  return s;
}

const Section& node_file() {
  static const Section root = [] {
    Section s;
    s.keys = {core::section_key<NodeReading>("node", "one confgate process", node_section())};
    return s;
  }();
  return root;
}

}  // namespace

NodeConfig read_node_config(const fs::path& file) {
  return core::with_yaml_errors(file, [&]() -> NodeConfig {
    const YAML::Node root = core::load_yaml_file(file);
    if (!root.IsMap() || !root["node"]) throw InputError(file, 1, "node", "expected a top-level mapping 'node:'");
    NodeReading reading;
    core::read_config_section(reading, node_file(), file, root, "");
    NodeConfig& c = reading.c;
    const auto model_of = [](const std::optional<PredictorSpec>& p) {
      return p && p->model != "default" ? fs::path(p->model) : fs::path();
    };
    // Outputs never replace inputs: a recording over the model would truncate it.
    const io::NamedPath inputs[] = {
        {"the node config", file},
        {"node.gate.config", c.gate ? c.gate->config : fs::path()},
        {"node.profiles", c.dds.profiles_file},
        {"node.gate.predictor.model", c.gate ? model_of(c.gate->predictor) : fs::path()},
        {"node.camera.predictor.model", c.camera ? model_of(c.camera->predictor) : fs::path()}};
    const io::NamedPath outputs[] = {{"node.report", c.report},
                                     {"node.consumer.command_log", c.consumer ? c.consumer->command_log : fs::path()},
                                     {"node.record", c.record}};
    io::check_distinct_paths(inputs, outputs);
    // A FIFO or device would block the node before DDS starts (a recording is
    // written from DDS threads and must never wait on a reader).
    if (!c.record.empty()) {
      std::error_code ec;
      const auto status = fs::status(c.record, ec);
      if (!ec && fs::exists(status) && !fs::is_regular_file(status))
        throw InputError(file, yaml_line(root["node"]["record"]), "node.record",
                         c.record.string() +
                             " is not a regular file (a FIFO, device or directory): a recording is "
                             "written to a regular file");
    }
    return c;
  });
}

void write_node_config_reference(std::ostream& out) {
  const NodeReading defaults;
  core::write_config_reference(node_file(), defaults, out);
}

std::vector<std::string> node_config_keys() {
  std::vector<std::string> keys;
  core::list_config_keys(node_file(), "", keys);
  return keys;
}

}  // namespace confgate::node
