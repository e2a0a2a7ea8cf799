#include "confgate/node/node_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <limits>
#include <set>

#include "confgate/core/gate_config.hpp"
#include "confgate/core/input_error.hpp"
#include "confgate/core/text.hpp"
#include "confgate/core/yaml_file.hpp"
#include "confgate/dds/participant.hpp"
#include "confgate/io/output_file.hpp"

namespace confgate::node {
namespace fs = std::filesystem;
using runtime::InputError;
using runtime::load_yaml_file;
using runtime::with_yaml_errors;
using runtime::yaml_integer;
using runtime::yaml_line;
using runtime::yaml_number;

namespace {

void only(const fs::path& f, const YAML::Node& m, const std::string& where, const std::set<std::string>& keys) {
  if (!m.IsMap()) throw InputError(f, yaml_line(m), where, "expected a mapping");
  for (const auto& kv : m) {
    const std::string k = kv.first.as<std::string>();
    if (!keys.count(k)) {
      std::string list;
      for (const auto& x : keys) list += (list.empty() ? "" : ", ") + x;
      throw InputError(f, yaml_line(kv.first), where + "." + k, "unknown key; expected one of: " + list);
    }
  }
}

template <typename T>
T get(const fs::path& f, const YAML::Node& n, const std::string& key, const char* what) {
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(f, yaml_line(n), key, std::string("expected ") + what);
  }
}

std::string ros_namespace(const fs::path& f, const YAML::Node& n, const std::string& key) {
  const std::string ns = get<std::string>(f, n, key, "a ROS 2 namespace, e.g. uav1");
  const std::string problem = dds::ros_namespace_problem(ns);
  if (!problem.empty()) throw InputError(f, yaml_line(n), key, "'" + ns + "' " + problem);
  return ns;
}

std::string one_of(const fs::path& f, const YAML::Node& n, const std::string& key,
                   const std::set<std::string>& values) {
  std::string list;
  for (const auto& v : values) list += (list.empty() ? "" : ", ") + v;
  const std::string v = get<std::string>(f, n, key, list.c_str());
  if (!values.count(v)) throw InputError(f, yaml_line(n), key, "is '" + v + "'; must be one of: " + list);
  return v;
}

PredictorSpec predictor(const fs::path& f, const YAML::Node& n, const std::string& where) {
  only(f, n, where, {"name", "model", "params"});
  PredictorSpec p;
  if (!n["name"]) throw InputError(f, yaml_line(n), where + ".name", "is missing (ann, onnx, pinhole or a class)");
  p.name = get<std::string>(f, n["name"], where + ".name", "a predictor name");
  if (n["model"]) {
    p.model = get<std::string>(f, n["model"], where + ".model", "a file name");
    if (p.model != "default" && fs::path(p.model).is_relative()) p.model = (f.parent_path() / p.model).string();
    std::error_code ec;
    const auto status = fs::status(p.model, ec);
    if (p.model != "default" && !ec && fs::exists(status) && !fs::is_regular_file(status))
      throw InputError(f, yaml_line(n["model"]), where + ".model",
                       p.model + " is not a regular file (a FIFO, device or directory would block the load)");
  } else if (p.name == "ann") {
    p.model = "default";
  }
  if (n["params"])
    for (const auto& kv : n["params"])
      p.params.push_back(kv.first.as<std::string>() + "=" + kv.second.as<std::string>());
  return p;
}

}  // namespace

NodeConfig read_node_config(const fs::path& file) {
  return with_yaml_errors(file, [&]() -> NodeConfig {
    const YAML::Node root = load_yaml_file(file);
    if (!root.IsMap() || !root["node"]) throw InputError(file, 1, "node", "expected a top-level mapping 'node:'");
    only(file, root, "", {"node"});
    const YAML::Node n = root["node"];
    only(file, n, "node",
         {"name", "domain", "transport", "discovery_server", "interfaces", "profiles", "participant_profile",
          "duration_s", "report", "impairment", "security", "camera", "gate", "consumer", "record", "ros_graph",
          "xcdr2_readers", "offer_deadlines"});
    NodeConfig c;
    if (n["name"]) c.name = get<std::string>(file, n["name"], "node.name", "a name");
    if (n["domain"]) c.dds.domain = static_cast<int>(yaml_integer(file, n["domain"], "node.domain", 0, 232));
    if (n["transport"]) {
      const auto name = get<std::string>(file, n["transport"], "node.transport", "udp or udp+shm");
      c.dds.transport = dds::canonical_transport(name);
      if (c.dds.transport.empty())
        throw InputError(file, yaml_line(n["transport"]), "node.transport",
                         "must be udp or udp+shm (UDP + shared memory), got '" + name + "'");
    }
    if (n["offer_deadlines"])
      c.dds.offer_deadlines = get<bool>(file, n["offer_deadlines"], "node.offer_deadlines", "true or false");
    if (n["discovery_server"])
      c.dds.discovery_server = get<std::string>(file, n["discovery_server"], "node.discovery_server", "IP:PORT");
    if (const YAML::Node i = n["interfaces"]) {
      if (!i.IsSequence())
        throw InputError(file, yaml_line(i), "node.interfaces", "expected a list of addresses, e.g. [127.0.0.1]");
      for (const auto& a : i) {
        const std::string address = get<std::string>(file, a, "node.interfaces", "an IPv4 address");
        const std::string problem = dds::local_interface_problem(address);
        if (!problem.empty()) throw InputError(file, yaml_line(a), "node.interfaces", address + " " + problem);
        c.dds.interfaces.push_back(address);
      }
    }
    if (n["profiles"]) {
      fs::path xml = get<std::string>(file, n["profiles"], "node.profiles", "a Fast DDS XML file");
      if (xml.is_relative()) xml = file.parent_path() / xml;
      if (!fs::exists(xml))
        throw InputError(file, yaml_line(n["profiles"]), "node.profiles", xml.string() + " does not exist");
      c.dds.profiles_file = xml.string();
      if (!n["participant_profile"])
        throw InputError(file, yaml_line(n["profiles"]), "node.participant_profile", "is needed with node.profiles");
      c.dds.participant_profile =
          get<std::string>(file, n["participant_profile"], "node.participant_profile", "a profile name");
    }
    if (const YAML::Node i = n["impairment"]) {
      only(file, i, "node.impairment", {"loss_percent", "reorder_percent", "seed"});
      auto& m = c.dds.impairment;
      if (i["loss_percent"])
        m.loss_percent = yaml_number(file, i["loss_percent"], "node.impairment.loss_percent", 0, 99.999, false, "%");
      if (i["reorder_percent"])
        m.reorder_percent =
            yaml_number(file, i["reorder_percent"], "node.impairment.reorder_percent", 0, 100, false, "%");
      if (i["seed"]) m.seed = get<std::uint64_t>(file, i["seed"], "node.impairment.seed", "an unsigned integer");
    }
    if (const YAML::Node sec = n["security"]) {
      only(file, sec, "node.security", {"keystore", "identity"});
      if (!sec["keystore"])
        throw InputError(file, yaml_line(sec), "node.security.keystore",
                         "is missing (a directory made by `confgate security init`)");
      fs::path ks = get<std::string>(file, sec["keystore"], "node.security.keystore", "a directory");
      if (ks.is_relative()) ks = file.parent_path() / ks;
      if (!fs::is_directory(ks / "enclaves"))
        throw InputError(file, yaml_line(sec["keystore"]), "node.security.keystore",
                         ks.string() + " is not a keystore (no enclaves/); make one with `confgate security init " +
                             ks.string() + "`");
      c.dds.security.keystore = ks;
      c.dds.security.identity =
          sec["identity"] ? get<std::string>(file, sec["identity"], "node.security.identity", "an enclave name")
                          : c.name;
      if (!fs::is_directory(ks / "enclaves" / c.dds.security.identity))
        throw InputError(file, yaml_line(sec["identity"] ? sec["identity"] : sec), "node.security.identity",
                         "no enclave '" + c.dds.security.identity + "' in " + ks.string() +
                             "; add it with `confgate security init " + ks.string() + " --participant " +
                             c.dds.security.identity + ":ROLE`");
    }
    if (n["duration_s"])
      c.duration_s = yaml_number(file, n["duration_s"], "node.duration_s", 0, 1e7, false, "s (0 = until stopped)");
    if (n["xcdr2_readers"])
      c.xcdr2_readers = get<bool>(file, n["xcdr2_readers"], "node.xcdr2_readers", "true or false");
    if (const YAML::Node g = n["ros_graph"]) {
      // ros_graph: false, or ros_graph: {distro: humble}
      if (g.IsScalar()) {
        c.ros_graph = get<bool>(file, g, "node.ros_graph", "true, false or {distro: humble|iron|jazzy|kilted|rolling}");
      } else {
        only(file, g, "node.ros_graph", {"enabled", "distro"});
        if (g["enabled"]) c.ros_graph = get<bool>(file, g["enabled"], "node.ros_graph.enabled", "true or false");
        if (g["distro"])
          c.ros_distro =
              one_of(file, g["distro"], "node.ros_graph.distro", {"humble", "iron", "jazzy", "kilted", "rolling"});
      }
    }
    if (const YAML::Node r = n["record"]) {
      // record: run.mcap, or record: {file: run.mcap, compression: zstd|lz4|none}
      // (yaml-cpp: assigning one Node to another writes through; hence no reassignment here.)
      const YAML::Node f = r.IsMap() ? r["file"] : r;
      if (r.IsMap()) {
        only(file, r, "node.record", {"file", "compression"});
        if (!f) throw InputError(file, yaml_line(r), "node.record.file", "missing: the MCAP file to write");
        if (r["compression"]) {
          const std::string comp = one_of(file, r["compression"], "node.record.compression", {"zstd", "lz4", "none"});
          c.record_compression = comp == "none" ? "" : comp;
        }
      }
      c.record = get<std::string>(file, f, "node.record", "an MCAP file name (e.g. run.mcap)");
      if (c.record.is_relative()) c.record = file.parent_path() / c.record;
    }
    if (n["report"]) {
      c.report = get<std::string>(file, n["report"], "node.report", "a file name");
      if (c.report.is_relative()) c.report = file.parent_path() / c.report;
    }
    if (const YAML::Node s = n["camera"]) {
      only(file, s, "node.camera",
           {"namespace", "rate_hz", "source", "predictor", "wait_for_subscribers_s", "output", "class_id"});
      CameraStage cam;
      if (s["namespace"]) cam.ns = ros_namespace(file, s["namespace"], "node.camera.namespace");
      if (s["rate_hz"]) cam.rate_hz = yaml_number(file, s["rate_hz"], "node.camera.rate_hz", 0, 10000, true, "Hz");
      if (const YAML::Node src = s["source"]) {
        if (!src.IsMap())
          throw InputError(file, yaml_line(src), "node.camera.source", "expected {plugin: ..., params}");
        for (const auto& kv : src) {
          const std::string k = kv.first.as<std::string>();
          if (k == "plugin")
            cam.source = get<std::string>(file, kv.second, "node.camera.source.plugin", "a class name");
          else
            cam.source_params[k] = runtime::ParameterInput{
                kv.second.as<std::string>(),
                file.string() + ":" + std::to_string(yaml_line(kv.second)) + " (node.camera.source." + k + ")"};
        }
      }
      if (s["predictor"]) cam.predictor = predictor(file, s["predictor"], "node.camera.predictor");
      if (s["wait_for_subscribers_s"])
        cam.wait_for_subscribers_s =
            yaml_number(file, s["wait_for_subscribers_s"], "node.camera.wait_for_subscribers_s", 0, 3600, false, "s");
      if (s["output"]) {
        const std::string output = get<std::string>(file, s["output"], "node.camera.output", "confgate or vision_msgs");
        if (output == "vision_msgs")
          cam.output = CameraStage::Output::kVisionMsgs;
        else if (output != "confgate")
          throw InputError(file, yaml_line(s["output"]), "node.camera.output",
                           "'" + runtime::printable(output) + "': expected confgate or vision_msgs");
      }
      if (s["class_id"]) {
        if (cam.output != CameraStage::Output::kVisionMsgs)
          throw InputError(file, yaml_line(s["class_id"]), "node.camera.class_id",
                           "only means something with output: vision_msgs");
        cam.class_id = get<std::string>(file, s["class_id"], "node.camera.class_id", "a class name");
        if (cam.class_id.empty() || cam.class_id.size() > 256)
          throw InputError(file, yaml_line(s["class_id"]), "node.camera.class_id", "expected 1 to 256 characters");
      }
      if (cam.output == CameraStage::Output::kVisionMsgs && cam.predictor)
        throw InputError(file, yaml_line(s["predictor"]), "node.camera.predictor",
                         "output: vision_msgs carries no prediction: drop it (the gate predicts: node.gate.predictor)");
      c.camera = cam;
    }
    // Exclusive ownership hands the commands to the strongest live writer on
    // the topic: without DDS Security, any process on the domain can be it
    // (a forged writer of strength 100 took 150 of 155 commands). Refused
    // unless the config accepts that in words.
    const auto exclusive_ownership = [&](const YAML::Node& s, const std::string& section) {
      const YAML::Node risk = s["unsecured_ownership"];
      const bool exclusive =
          s["command_ownership"] &&
          one_of(file, s["command_ownership"], section + ".command_ownership", {"shared", "exclusive"}) == "exclusive";
      const bool secured = !c.dds.security.keystore.empty();
      if (risk && (!exclusive || secured))
        throw InputError(file, yaml_line(risk), section + ".unsecured_ownership",
                         "only goes with command_ownership: exclusive and no node.security");
      if (exclusive && !secured &&
          (!risk || get<std::string>(file, risk, section + ".unsecured_ownership", "a word") != "accept_takeover_risk"))
        throw InputError(file, yaml_line(s["command_ownership"]), section + ".command_ownership",
                         "exclusive without node.security lets any writer on the domain with a higher "
                         "ownership_strength take over the commands; configure node.security (confgate security "
                         "init), or accept the risk in words: unsecured_ownership: accept_takeover_risk");
      return exclusive;
    };
    if (const YAML::Node s = n["gate"]) {
      only(file, s, "node.gate",
           {"namespaces",
            "config",
            "debounce_frames",
            "predictor",
            "stale_timeout_s",
            "status_period_s",
            "plugin_budget_ms",
            "max_clock_skew_s",
            "max_sample_age_s",
            "isolation",
            "prediction_limit_deg",
            "max_sequence_jump",
            "escalation",
            "command_ownership",
            "ownership_strength",
            "unsecured_ownership",
            "input",
            "vision_msgs",
            "workers",
            "shard",
            "namespaces_per_receive_port"});
      GateStage g;
      if (s["input"])
        g.input = one_of(file, s["input"], "node.gate.input", {"confgate", "vision_msgs"}) == "vision_msgs"
                      ? GateStage::Input::kVisionMsgs
                      : GateStage::Input::kConfgate;
      if (const YAML::Node v = s["vision_msgs"]) {
        if (g.input != GateStage::Input::kVisionMsgs)
          throw InputError(file, yaml_line(v), "node.gate.vision_msgs", "only means something with input: vision_msgs");
        only(file, v, "node.gate.vision_msgs",
             {"image_width", "image_height", "class_id", "min_score", "max_detections"});
        if (v["image_width"])
          g.vision.image_width =
              yaml_number(file, v["image_width"], "node.gate.vision_msgs.image_width", 0, 1e6, true, "px");
        if (v["image_height"])
          g.vision.image_height =
              yaml_number(file, v["image_height"], "node.gate.vision_msgs.image_height", 0, 1e6, true, "px");
        if (v["class_id"])
          g.vision.class_id = get<std::string>(file, v["class_id"], "node.gate.vision_msgs.class_id", "a class name");
        if (v["min_score"])
          g.vision.min_score = yaml_number(file, v["min_score"], "node.gate.vision_msgs.min_score", 0, 1, false, "");
        if (v["max_detections"])
          g.vision.max_detections = static_cast<std::size_t>(
              yaml_integer(file, v["max_detections"], "node.gate.vision_msgs.max_detections", 1, 65536));
      }
      if (g.input == GateStage::Input::kVisionMsgs) {
        // Detection2DArray carries boxes in pixels but not the image size.
        if (!(g.vision.image_width > 0 && g.vision.image_height > 0))
          throw InputError(file, yaml_line(s["input"]), "node.gate.vision_msgs",
                           "input: vision_msgs needs vision_msgs: {image_width: PX, image_height: PX} (the camera's "
                           "image size, to normalise the boxes)");
        if (!s["predictor"])
          throw InputError(file, yaml_line(s["input"]), "node.gate.predictor",
                           "input: vision_msgs carries no heading prediction: set node.gate.predictor (e.g. {name: "
                           "ann, model: default})");
      }
      if (s["namespaces"]) {
        if (!s["namespaces"].IsSequence() || s["namespaces"].size() == 0)
          throw InputError(file, yaml_line(s["namespaces"]), "node.gate.namespaces", "expected a non-empty list");
        g.namespaces.clear();
        for (const auto& v : s["namespaces"]) {
          const std::string ns = ros_namespace(file, v, "node.gate.namespaces");
          // Two engines on one topic would each publish commands for the same vehicle.
          if (std::find(g.namespaces.begin(), g.namespaces.end(), ns) != g.namespaces.end())
            throw InputError(file, yaml_line(v), "node.gate.namespaces", "'" + ns + "' is listed twice");
          g.namespaces.push_back(ns);
        }
      }
      if (s["config"]) {
        g.config = get<std::string>(file, s["config"], "node.gate.config", "a file name");
        if (g.config.is_relative()) g.config = file.parent_path() / g.config;
      }
      if (s["predictor"]) g.predictor = predictor(file, s["predictor"], "node.gate.predictor");
      if (s["debounce_frames"])
        g.debounce_frames = static_cast<std::uint32_t>(
            yaml_integer(file, s["debounce_frames"], "node.gate.debounce_frames", 1, runtime::kMaxDebounceFrames));
      const auto number = [&](const char* key, double& value, double lo, double hi, const char* unit) {
        if (s[key]) value = yaml_number(file, s[key], std::string("node.gate.") + key, lo, hi, true, unit);
      };
      number("plugin_budget_ms", g.plugin_budget_ms, 0, 60000, "ms");
      number("max_clock_skew_s", g.max_clock_skew_s, 0, 3600, "s");
      number("max_sample_age_s", g.max_sample_age_s, 0, 3600, "s");
      number("stale_timeout_s", g.stale_timeout_s, 0, 3600, "s");
      // The gate offers a 0.5 s command deadline and publishes at least once per status period.
      number("status_period_s", g.status_period_s, 0, 0.5, "s");
      if (s["max_sequence_jump"])
        g.max_sequence_jump = static_cast<std::uint64_t>(
            yaml_integer(file, s["max_sequence_jump"], "node.gate.max_sequence_jump", 1, std::int64_t{1} << 62));
      if (s["prediction_limit_deg"])
        g.prediction_limit_deg =
            yaml_number(file, s["prediction_limit_deg"], "node.gate.prediction_limit_deg", 180, 1e6, false, "deg");
      if (const YAML::Node e = s["escalation"]) {
        only(file, e, "node.gate.escalation", {"after_s", "action", "resume_frames"});
        if (e["after_s"])
          g.escalation.after_s = yaml_number(file, e["after_s"], "node.gate.escalation.after_s", 0, 3600, true, "s");
        if (e["action"]) {
          const std::string a = one_of(file, e["action"], "node.gate.escalation.action", {"safe", "warn", "off"});
          g.escalation.publish_safe = a == "safe";
          if (a == "off") g.escalation.after_s = std::numeric_limits<double>::infinity();
        }
        if (e["resume_frames"])
          g.escalation.resume_frames = static_cast<std::uint32_t>(
              yaml_integer(file, e["resume_frames"], "node.gate.escalation.resume_frames", 1, 1000000));
      }
      g.exclusive_ownership = exclusive_ownership(s, "node.gate");
      if (s["ownership_strength"]) {
        if (!g.exclusive_ownership)
          throw InputError(file, yaml_line(s["ownership_strength"]), "node.gate.ownership_strength",
                           "only means something with command_ownership: exclusive");
        g.ownership_strength = static_cast<std::int32_t>(
            yaml_integer(file, s["ownership_strength"], "node.gate.ownership_strength", 0, 2147483647));
      }
      if (s["isolation"]) {
        g.isolation = get<std::string>(file, s["isolation"], "node.gate.isolation", "auto, thread or inline");
        if (g.isolation != "auto" && g.isolation != "thread" && g.isolation != "inline")
          throw InputError(file, yaml_line(s["isolation"]), "node.gate.isolation", "must be auto, thread or inline");
      }
      if (s["namespaces_per_receive_port"])
        g.namespaces_per_receive_port = static_cast<std::size_t>(
            yaml_integer(file, s["namespaces_per_receive_port"], "node.gate.namespaces_per_receive_port", 0, 100000));
      if (s["workers"])
        g.workers = static_cast<std::size_t>(yaml_integer(file, s["workers"], "node.gate.workers", 0, 1024));
      g.fleet_namespaces = g.namespaces.size();
      if (const YAML::Node sh = s["shard"]) {
        only(file, sh, "node.gate.shard", {"index", "count"});
        if (!sh["index"] || !sh["count"])
          throw InputError(file, yaml_line(sh), "node.gate.shard",
                           "needs both index and count, e.g. {index: 0, count: 2}");
        g.shard_count = static_cast<std::size_t>(yaml_integer(file, sh["count"], "node.gate.shard.count", 1, 100000));
        g.shard_index = static_cast<std::size_t>(
            yaml_integer(file, sh["index"], "node.gate.shard.index", 0, static_cast<long long>(g.shard_count) - 1));
        if (g.shard_count > g.namespaces.size())
          throw InputError(file, yaml_line(sh["count"]), "node.gate.shard.count",
                           std::to_string(g.shard_count) + " shards for " + std::to_string(g.namespaces.size()) +
                               " namespaces: some shard would gate nothing");
        std::vector<std::string> mine;
        for (std::size_t i = g.shard_index; i < g.namespaces.size(); i += g.shard_count)
          mine.push_back(g.namespaces[i]);
        g.namespaces = std::move(mine);
      }
      c.gate = g;
    }
    if (const YAML::Node s = n["consumer"]) {
      only(file, s, "node.consumer",
           {"namespace", "deadline_s", "max_yaw_rate_deg_s", "command_log", "safe_behaviour", "command_ownership",
            "unsecured_ownership"});
      ConsumerStage k;
      if (s["namespace"]) k.ns = ros_namespace(file, s["namespace"], "node.consumer.namespace");
      // A deadline that never expires would switch the safe behaviour off.
      if (s["deadline_s"])
        k.deadline_s = yaml_number(file, s["deadline_s"], "node.consumer.deadline_s", 0, 60, true, "s");
      if (s["max_yaw_rate_deg_s"])
        k.max_yaw_rate_deg_s =
            yaml_number(file, s["max_yaw_rate_deg_s"], "node.consumer.max_yaw_rate_deg_s", 0, 10000, true, "deg/s");
      if (s["safe_behaviour"])
        k.stop_when_safe =
            one_of(file, s["safe_behaviour"], "node.consumer.safe_behaviour", {"keep_heading", "stop"}) == "stop";
      k.exclusive_ownership = exclusive_ownership(s, "node.consumer");
      if (s["command_log"]) {
        k.command_log = get<std::string>(file, s["command_log"], "node.consumer.command_log", "a file name");
        if (k.command_log.is_relative()) k.command_log = file.parent_path() / k.command_log;
      }
      c.consumer = k;
    }
    if (!c.camera && !c.gate && !c.consumer)
      throw InputError(file, yaml_line(n), "node", "runs nothing: add a camera, gate or consumer section");
    const auto model_of = [](const std::optional<PredictorSpec>& p) {
      return p && p->model != "default" ? fs::path(p->model) : fs::path();
    };
    // Outputs never replace inputs: a recording over the model would truncate it.
    const runtime::NamedPath inputs[] = {
        {"the node config", file},
        {"node.gate.config", c.gate ? c.gate->config : fs::path()},
        {"node.profiles", c.dds.profiles_file},
        {"node.gate.predictor.model", c.gate ? model_of(c.gate->predictor) : fs::path()},
        {"node.camera.predictor.model", c.camera ? model_of(c.camera->predictor) : fs::path()}};
    const runtime::NamedPath outputs[] = {
        {"node.report", c.report},
        {"node.consumer.command_log", c.consumer ? c.consumer->command_log : fs::path()},
        {"node.record", c.record}};
    runtime::check_distinct_paths(inputs, outputs);
    // A FIFO or device would block the node before DDS starts (a recording is
    // written from DDS threads and must never wait on a reader).
    if (!c.record.empty()) {
      std::error_code ec;
      const auto status = fs::status(c.record, ec);
      if (!ec && fs::exists(status) && !fs::is_regular_file(status))
        throw InputError(file, yaml_line(n["record"]), "node.record",
                         c.record.string() +
                             " is not a regular file (a FIFO, device or directory): a recording is "
                             "written to a regular file");
    }
    return c;
  });
}

}  // namespace confgate::node
