#include "confgate/node/node_config.hpp"

#include <yaml-cpp/yaml.h>

#include <set>

#include "confgate/runtime/input_error.hpp"
#include "confgate/runtime/yaml_file.hpp"

namespace confgate::node {
namespace fs = std::filesystem;
using runtime::InputError;
using runtime::load_yaml_file;
using runtime::with_yaml_errors;
using runtime::yaml_line;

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

PredictorSpec predictor(const fs::path& f, const YAML::Node& n, const std::string& where) {
  only(f, n, where, {"name", "model", "params"});
  PredictorSpec p;
  if (!n["name"]) throw InputError(f, yaml_line(n), where + ".name", "is missing (ann, onnx, pinhole or a class)");
  p.name = get<std::string>(f, n["name"], where + ".name", "a predictor name");
  if (n["model"]) {
    p.model = get<std::string>(f, n["model"], where + ".model", "a file name");
    if (p.model != "default" && fs::path(p.model).is_relative()) p.model = (f.parent_path() / p.model).string();
  } else if (p.name == "ann") {
    p.model = "default";
  }
  if (n["params"])
    for (const auto& kv : n["params"]) p.params.push_back(kv.first.as<std::string>() + "=" + kv.second.as<std::string>());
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
          "duration_s", "report", "impairment", "security", "camera", "gate", "consumer"});
    NodeConfig c;
    if (n["name"]) c.name = get<std::string>(file, n["name"], "node.name", "a name");
    if (n["domain"]) c.dds.domain = get<int>(file, n["domain"], "node.domain", "a domain id (0-232)");
    if (c.dds.domain < 0 || c.dds.domain > 232) throw InputError(file, yaml_line(n["domain"]), "node.domain", "must be 0-232");
    if (n["transport"]) c.dds.transport = get<std::string>(file, n["transport"], "node.transport", "default or udp");
    if (c.dds.transport != "default" && c.dds.transport != "udp")
      throw InputError(file, yaml_line(n["transport"]), "node.transport", "must be default or udp");
    if (n["discovery_server"]) c.dds.discovery_server = get<std::string>(file, n["discovery_server"], "node.discovery_server", "IP:PORT");
    if (const YAML::Node i = n["interfaces"]) {
      if (!i.IsSequence()) throw InputError(file, yaml_line(i), "node.interfaces", "expected a list of addresses, e.g. [127.0.0.1]");
      for (const auto& a : i) c.dds.interfaces.push_back(get<std::string>(file, a, "node.interfaces", "an IPv4 address"));
    }
    if (n["profiles"]) {
      fs::path xml = get<std::string>(file, n["profiles"], "node.profiles", "a Fast DDS XML file");
      if (xml.is_relative()) xml = file.parent_path() / xml;
      if (!fs::exists(xml)) throw InputError(file, yaml_line(n["profiles"]), "node.profiles", xml.string() + " does not exist");
      c.dds.profiles_file = xml.string();
      if (!n["participant_profile"])
        throw InputError(file, yaml_line(n["profiles"]), "node.participant_profile", "is needed with node.profiles");
      c.dds.participant_profile = get<std::string>(file, n["participant_profile"], "node.participant_profile", "a profile name");
    }
    if (const YAML::Node i = n["impairment"]) {
      only(file, i, "node.impairment", {"loss_percent", "reorder_percent", "seed"});
      auto& m = c.dds.impairment;
      if (i["loss_percent"]) m.loss_percent = get<double>(file, i["loss_percent"], "node.impairment.loss_percent", "a percentage");
      if (!(m.loss_percent >= 0 && m.loss_percent < 100))
        throw InputError(file, yaml_line(i["loss_percent"]), "node.impairment.loss_percent", "must be in [0, 100)");
      if (i["reorder_percent"])
        m.reorder_percent = get<double>(file, i["reorder_percent"], "node.impairment.reorder_percent", "a percentage");
      if (!(m.reorder_percent >= 0 && m.reorder_percent <= 100))
        throw InputError(file, yaml_line(i["reorder_percent"]), "node.impairment.reorder_percent", "must be in [0, 100]");
      if (i["seed"]) m.seed = get<std::uint64_t>(file, i["seed"], "node.impairment.seed", "an unsigned integer");
    }
    if (const YAML::Node sec = n["security"]) {
      only(file, sec, "node.security", {"keystore", "identity"});
      if (!sec["keystore"])
        throw InputError(file, yaml_line(sec), "node.security.keystore", "is missing (a directory made by `confgate security init`)");
      fs::path ks = get<std::string>(file, sec["keystore"], "node.security.keystore", "a directory");
      if (ks.is_relative()) ks = file.parent_path() / ks;
      if (!fs::is_directory(ks / "enclaves"))
        throw InputError(file, yaml_line(sec["keystore"]), "node.security.keystore",
                         ks.string() + " is not a keystore (no enclaves/); make one with `confgate security init " + ks.string() + "`");
      c.dds.security.keystore = ks;
      c.dds.security.identity = sec["identity"] ? get<std::string>(file, sec["identity"], "node.security.identity", "an enclave name")
                                                : c.name;
      if (!fs::is_directory(ks / "enclaves" / c.dds.security.identity))
        throw InputError(file, yaml_line(sec["identity"] ? sec["identity"] : sec), "node.security.identity",
                         "no enclave '" + c.dds.security.identity + "' in " + ks.string() +
                             "; add it with `confgate security init " + ks.string() + " --participant " +
                             c.dds.security.identity + ":ROLE`");
    }
    if (n["duration_s"]) c.duration_s = get<double>(file, n["duration_s"], "node.duration_s", "seconds");
    if (n["report"]) {
      c.report = get<std::string>(file, n["report"], "node.report", "a file name");
      if (c.report.is_relative()) c.report = file.parent_path() / c.report;
    }
    if (const YAML::Node s = n["camera"]) {
      only(file, s, "node.camera", {"namespace", "rate_hz", "source", "predictor", "wait_for_subscribers_s"});
      CameraStage cam;
      if (s["namespace"]) cam.ns = get<std::string>(file, s["namespace"], "node.camera.namespace", "a namespace");
      if (s["rate_hz"]) cam.rate_hz = get<double>(file, s["rate_hz"], "node.camera.rate_hz", "a rate in Hz");
      if (!(cam.rate_hz > 0 && cam.rate_hz <= 10000)) throw InputError(file, yaml_line(s["rate_hz"]), "node.camera.rate_hz", "must be in (0, 10000]");
      if (const YAML::Node src = s["source"]) {
        if (!src.IsMap()) throw InputError(file, yaml_line(src), "node.camera.source", "expected {plugin: ..., params}");
        for (const auto& kv : src) {
          const std::string k = kv.first.as<std::string>();
          if (k == "plugin") cam.source = get<std::string>(file, kv.second, "node.camera.source.plugin", "a class name");
          else cam.source_params[k] = runtime::ParameterInput{kv.second.as<std::string>(),
                                                               file.string() + ":" + std::to_string(yaml_line(kv.second)) + " (node.camera.source." + k + ")"};
        }
      }
      if (s["predictor"]) cam.predictor = predictor(file, s["predictor"], "node.camera.predictor");
      if (s["wait_for_subscribers_s"]) {
        cam.wait_for_subscribers_s =
            get<double>(file, s["wait_for_subscribers_s"], "node.camera.wait_for_subscribers_s", "seconds");
        if (!(cam.wait_for_subscribers_s >= 0 && cam.wait_for_subscribers_s <= 3600))
          throw InputError(file, yaml_line(s["wait_for_subscribers_s"]), "node.camera.wait_for_subscribers_s", "must be in [0, 3600]");
      }
      c.camera = cam;
    }
    if (const YAML::Node s = n["gate"]) {
      only(file, s, "node.gate", {"namespaces", "config", "predictor", "stale_timeout_s", "status_period_s", "plugin_budget_ms",
                           "max_clock_skew_s", "isolation"});
      GateStage g;
      if (s["namespaces"]) {
        if (!s["namespaces"].IsSequence() || s["namespaces"].size() == 0)
          throw InputError(file, yaml_line(s["namespaces"]), "node.gate.namespaces", "expected a non-empty list");
        g.namespaces.clear();
        for (const auto& v : s["namespaces"]) g.namespaces.push_back(get<std::string>(file, v, "node.gate.namespaces", "a namespace"));
      }
      if (s["config"]) {
        g.config = get<std::string>(file, s["config"], "node.gate.config", "a file name");
        if (g.config.is_relative()) g.config = file.parent_path() / g.config;
      }
      if (s["predictor"]) g.predictor = predictor(file, s["predictor"], "node.gate.predictor");
      if (s["stale_timeout_s"]) g.stale_timeout_s = get<double>(file, s["stale_timeout_s"], "node.gate.stale_timeout_s", "seconds");
      if (s["status_period_s"]) g.status_period_s = get<double>(file, s["status_period_s"], "node.gate.status_period_s", "seconds");
      const auto positive = [&](const char* key, double& value, const char* unit) {
        if (!s[key]) return;
        value = get<double>(file, s[key], std::string("node.gate.") + key, unit);
        if (!(value > 0 && value < 1e6)) throw InputError(file, yaml_line(s[key]), std::string("node.gate.") + key, "must be positive");
      };
      positive("plugin_budget_ms", g.plugin_budget_ms, "milliseconds");
      positive("max_clock_skew_s", g.max_clock_skew_s, "seconds");
      positive("stale_timeout_s", g.stale_timeout_s, "seconds");
      positive("status_period_s", g.status_period_s, "seconds");
      if (s["isolation"]) {
        g.isolation = get<std::string>(file, s["isolation"], "node.gate.isolation", "auto, thread or inline");
        if (g.isolation != "auto" && g.isolation != "thread" && g.isolation != "inline")
          throw InputError(file, yaml_line(s["isolation"]), "node.gate.isolation", "must be auto, thread or inline");
      }
      c.gate = g;
    }
    if (const YAML::Node s = n["consumer"]) {
      only(file, s, "node.consumer", {"namespace", "deadline_s", "max_yaw_rate_deg_s", "command_log"});
      ConsumerStage k;
      if (s["namespace"]) k.ns = get<std::string>(file, s["namespace"], "node.consumer.namespace", "a namespace");
      if (s["deadline_s"]) k.deadline_s = get<double>(file, s["deadline_s"], "node.consumer.deadline_s", "seconds");
      if (s["max_yaw_rate_deg_s"])
        k.max_yaw_rate_deg_s = get<double>(file, s["max_yaw_rate_deg_s"], "node.consumer.max_yaw_rate_deg_s", "deg/s");
      if (s["command_log"]) {
        k.command_log = get<std::string>(file, s["command_log"], "node.consumer.command_log", "a file name");
        if (k.command_log.is_relative()) k.command_log = file.parent_path() / k.command_log;
      }
      c.consumer = k;
    }
    if (!c.camera && !c.gate && !c.consumer)
      throw InputError(file, yaml_line(n), "node", "runs nothing: add a camera, gate or consumer section");
    return c;
  });
}

}  // namespace confgate::node
