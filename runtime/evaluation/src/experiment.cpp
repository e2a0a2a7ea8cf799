#include "confgate/evaluation/experiment.hpp"
#include "confgate/presets/paper_gate.hpp"

#include "confgate/io/csv.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <set>

#include "confgate/core/input_error.hpp"
#include "confgate/core/plugin_config_yaml.hpp"
#include "confgate/core/yaml_file.hpp"

namespace confgate::runtime {
namespace fs = std::filesystem;

namespace {

template <typename T>
T scalar(const fs::path& file, const YAML::Node& n, const std::string& key, const char* expected) {
  if (!n.IsScalar()) throw InputError(file, yaml_line(n), key, std::string("expected ") + expected);
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(file, yaml_line(n), key, std::string("expected ") + expected + ", got " + quote_field(n.Scalar()));
  }
}

std::vector<double> levels(const fs::path& file, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence()) throw InputError(file, yaml_line(n), key, "expected a list of noise levels, e.g. [0.01, 0.02]");
  std::vector<double> out;
  for (const auto& v : n)
    out.push_back(yaml_number(file, v, key, 0.0, 1.0, true, "(a fraction of the image or of the area)"));
  return out;
}

// Parameter values of a baseline (the plugin checks their range when it is built).
std::vector<double> values(const fs::path& file, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence()) throw InputError(file, yaml_line(n), key, "expected a list of values, e.g. [0, 0.1, 0.2]");
  std::vector<double> out;
  for (const auto& v : n) out.push_back(yaml_number(file, v, key, -1e300, 1e300));
  return out;
}

void only_keys(const fs::path& file, const YAML::Node& map, const std::string& where,
               const std::set<std::string>& keys) {
  for (const auto& item : map) {
    const std::string k = item.first.as<std::string>();
    if (keys.count(k) == 0) {
      std::string list;
      for (const auto& x : keys) list += (list.empty() ? "" : ", ") + x;
      throw InputError(file, yaml_line(item.first), where + k, "unknown key; expected one of: " + list);
    }
  }
}

// Ids name columns, files and figures (results.csv, centroid_<id>.png): a
// word of [A-Za-z0-9_.-], never a path or a control byte.
std::string checked_id(const fs::path& file, const YAML::Node& n, const std::string& key, std::string id) {
  const bool ok =
      !id.empty() && id.size() <= 64 && id != "." && id != ".." && std::all_of(id.begin(), id.end(), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.' || ch == '-';
      });
  if (!ok)
    throw InputError(file, yaml_line(n), key,
                     quote_field(id) + " is not an id: use 1 to 64 of A-Z a-z 0-9 _ . - (it names files and columns)");
  return id;
}

PluginConfig builtin(const char* id, const char* cls) { return PluginConfig{id, cls, {}, "built-in default"}; }

GateSpec builtin_gate(const char* id, std::vector<std::string> proxies) {
  return GateSpec{id, std::move(proxies), 1, "built-in default"};
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& x : v) out += (out.empty() ? "" : ", ") + x;
  return out.empty() ? "none" : out;
}

}  // namespace

std::vector<BaselineSpec> default_baselines() {
  // Grids from no smoothing to far more than the gate's: 30 Hz frames.
  BaselineSpec ema{builtin("ema", "confgate/LowPassHold"),
                   "time_constant_s",
                   {0, 0.01, 0.02, 0.03, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3, 0.5, 0.75, 1, 1.5, 2, 3}};
  BaselineSpec rate{builtin("rate_limit", "confgate/RateLimitHold"),
                    "max_rate_deg_s",
                    {3600, 1800, 900, 600, 360, 240, 180, 120, 90, 60, 45, 30, 20, 15, 10, 5}};
  BaselineSpec median{
      builtin("median", "confgate/MedianHold"), "window", {1, 2, 3, 5, 7, 9, 11, 15, 21, 31, 45, 61, 81, 101}};
  return {ema, rate, median};
}

ExperimentConfig default_experiment() {
  ExperimentConfig c;
  c.proxies = {builtin("area", kAreaProxyClass), builtin("stability", kStabilityProxyClass)};
  c.gates = {builtin_gate("always", {}), builtin_gate("area", {"area"}), builtin_gate("stability", {"stability"}),
             builtin_gate("full", {"area", "stability"})};
  c.policies = {builtin("freeze", kFreezeHoldClass), builtin("blend", kBlendHoldClass)};
  return c;
}

std::vector<PluginConfig> resolved_proxies(const ExperimentConfig& config) {
  std::vector<PluginConfig> out = config.proxies;
  const auto set = [](PluginConfig& p, const char* key, const std::string& text, const char* where, bool keep) {
    if (keep && p.parameters.count(key)) return;
    p.parameters[key] = ParameterInput{text, where};
  };
  for (auto& p : out) {
    if (p.class_name == kStabilityProxyClass)
      set(p, "window", std::to_string(config.window), "experiment.window", true);
    if (p.class_name == kAreaProxyClass && config.tau_area)
      set(p, "tau_area", format_double(*config.tau_area), "experiment.thresholds.tau_area", false);
    if (p.class_name == kStabilityProxyClass && config.tau_sigma)
      set(p, "tau_sigma", format_double(*config.tau_sigma), "experiment.thresholds.tau_sigma", false);
    for (const auto& f : config.fixed_parameters)
      if (f.proxy == p.id) p.parameters[f.parameter] = f.value;
  }
  return out;
}

ExperimentConfig read_experiment_config(const fs::path& file) {
  return with_yaml_errors(file, [&]() -> ExperimentConfig {
    const YAML::Node root = load_yaml_file(file);
    if (!root.IsMap() || !root["experiment"] || !root["experiment"].IsMap())
      throw InputError(file, 1, "experiment", "expected a top-level mapping 'experiment:'");
    only_keys(file, root, "", {"experiment"});
    const YAML::Node e = root["experiment"];
    only_keys(file, e, "experiment.",
              {"data",
               "calibration_fraction",
               "seed",
               "trials",
               "centroid_levels",
               "area_levels",
               "perturbations",
               "predictor",
               "window",
               "thresholds",
               "calibration",
               "proxies",
               "gates",
               "policies",
               "baselines",
               "baseline_reference",
               "closed_loop",
               "vision",
               "dut",
               "training_iterations",
               "cache"});
    ExperimentConfig c = default_experiment();
    const auto data_file = [&](const YAML::Node& n, const std::string& key) {
      fs::path path = scalar<std::string>(file, n, key, "a file name");
      return path.is_relative() ? file.parent_path() / path : path;
    };
    if (const YAML::Node d = e["data"]; d && d.IsMap()) {
      only_keys(file, d, "experiment.data.", {"calibration", "test"});
      if (!d["calibration"] || !d["test"])
        throw InputError(file, yaml_line(d), "experiment.data",
                         "two recordings need both: {calibration: day1.csv, test: day2.csv}");
      c.data = data_file(d["calibration"], "experiment.data.calibration");
      c.test_data = data_file(d["test"], "experiment.data.test");
      if (e["calibration_fraction"])
        throw InputError(file, yaml_line(e["calibration_fraction"]), "experiment.calibration_fraction",
                         "splits one data file: with separate calibration and test files there is nothing to split");
    } else if (d) {
      c.data = data_file(d, "experiment.data");
    }
    if (e["calibration_fraction"]) {
      c.calibration_fraction =
          yaml_number(file, e["calibration_fraction"], "experiment.calibration_fraction", 0.0, 1.0, true);
      if (c.calibration_fraction == 1.0)
        throw InputError(file, yaml_line(e["calibration_fraction"]), "experiment.calibration_fraction",
                         "must be below 1 (no test part left)");
    }
    if (e["seed"]) c.seed = scalar<std::uint64_t>(file, e["seed"], "experiment.seed", "a non-negative integer");
    if (e["trials"]) {
      c.trials = static_cast<int>(yaml_integer(file, e["trials"], "experiment.trials", 1, 1000000));
    }
    if (e["centroid_levels"]) c.centroid_levels = levels(file, e["centroid_levels"], "experiment.centroid_levels");
    if (e["area_levels"]) c.area_levels = levels(file, e["area_levels"], "experiment.area_levels");
    if (const YAML::Node list = e["perturbations"]) {
      if (!list.IsSequence())
        throw InputError(file, yaml_line(list), "experiment.perturbations",
                         "expected a list of {kind, levels: [...], mean_frames} ([] for none)");
      c.perturbations.clear();
      bool seen[kFailureKinds] = {};
      for (const auto& m : list) {
        if (!m.IsMap() || !m["kind"] || !m["levels"])
          throw InputError(file, yaml_line(m), "experiment.perturbations",
                           "each entry needs kind and levels, e.g. {kind: flip, levels: [0.05, 0.2], mean_frames: 8}");
        only_keys(file, m, "experiment.perturbations.", {"kind", "levels", "mean_frames"});
        const std::string name = scalar<std::string>(file, m["kind"], "experiment.perturbations.kind", "a name");
        const auto kind = parse_failure_kind(name);
        if (!kind)
          throw InputError(file, yaml_line(m["kind"]), "experiment.perturbations.kind",
                           "'" + name + "' is not one of outlier_burst, flip, dropout, occlusion");
        if (seen[static_cast<int>(*kind)])
          throw InputError(file, yaml_line(m["kind"]), "experiment.perturbations.kind",
                           "'" + name + "' is listed twice: give one entry with all its levels");
        seen[static_cast<int>(*kind)] = true;
        FailureModel model;
        for (const FailureModel& d : default_failure_models())
          if (d.kind == *kind) model = d;
        const std::string key = "experiment.perturbations." + name;
        if (!m["levels"].IsSequence())
          throw InputError(file, yaml_line(m["levels"]), key + ".levels",
                           "expected a list of rates, e.g. [0.05, 0.2, 1.0] (bursts per second)");
        model.levels.clear();
        for (const auto& v : m["levels"])
          model.levels.push_back(yaml_number(file, v, key + ".levels", 0.0, 30.0, true, "bursts per second"));
        if (m["mean_frames"])
          model.mean_frames = yaml_number(file, m["mean_frames"], key + ".mean_frames", 1, 1e5, false, "frames");
        model.where = file.string() + ":" + std::to_string(yaml_line(m));
        c.perturbations.push_back(model);
      }
    }
    if (e["window"]) c.window = static_cast<int>(yaml_integer(file, e["window"], "experiment.window", 2, 100000));
    if (const YAML::Node p = e["predictor"]) {
      if (p.IsScalar() && p.Scalar() == "none") {
        c.predictor.clear();
      } else {
        if (!p.IsMap())
          throw InputError(file, yaml_line(p), "experiment.predictor", "expected {name: ann, model: FILE} or none");
        only_keys(file, p, "experiment.predictor.", {"name", "model", "params"});
        if (p["name"])
          c.predictor = scalar<std::string>(file, p["name"], "experiment.predictor.name", "a predictor name");
        if (p["model"]) {
          fs::path m = scalar<std::string>(file, p["model"], "experiment.predictor.model", "a file name");
          c.predictor_model = (m.is_relative() ? file.parent_path() / m : m).string();
        }
        if (const YAML::Node params = p["params"]) {
          if (!params.IsMap())
            throw InputError(file, yaml_line(params), "experiment.predictor.params", "expected a mapping");
          for (const auto& kv : params)
            c.predictor_params.push_back(kv.first.as<std::string>() + "=" + kv.second.as<std::string>());
        }
      }
    }
    // The paper's two by name, any proxy's parameter as id.param (checked against the proxies below).
    std::vector<std::pair<std::string, int>> fixed_where;  // "id.param", line
    if (const YAML::Node t = e["thresholds"]) {
      if (!t.IsMap() || t.size() == 0)
        throw InputError(file, yaml_line(t), "experiment.thresholds",
                         "expected {tau_area: X, tau_sigma: Y} or {proxy_id.parameter: value, ...}");
      for (const auto& item : t) {
        const std::string key = item.first.as<std::string>();
        const std::string where = "experiment.thresholds." + key;
        if (key == "tau_area") {
          c.tau_area = yaml_number(file, item.second, where, 0.0, 1.0);
        } else if (key == "tau_sigma") {
          c.tau_sigma = yaml_number(file, item.second, where, 0.0, 360.0, false, "deg");
        } else {
          const std::size_t dot = key.find('.');
          if (dot == std::string::npos || dot == 0 || dot + 1 == key.size())
            throw InputError(file, yaml_line(item.first), where,
                             "is neither tau_area, tau_sigma nor proxy_id.parameter (e.g. innovation.max_nis)");
          if (!item.second.IsScalar()) throw InputError(file, yaml_line(item.second), where, "expected a single value");
          c.fixed_parameters.push_back(
              {key.substr(0, dot), key.substr(dot + 1),
               ParameterInput{item.second.Scalar(),
                              file.string() + ":" + std::to_string(yaml_line(item.second)) + " (" + where + ")"}});
          fixed_where.emplace_back(key, yaml_line(item.first));
        }
      }
    }
    if (const YAML::Node list = e["proxies"]) {
      if (!list.IsMap() || list.size() == 0)
        throw InputError(file, yaml_line(list), "experiment.proxies",
                         "expected a mapping of proxy ids, e.g. {area: {plugin: confgate/AreaProxy}}");
      c.proxies.clear();
      for (const auto& item : list) {
        const std::string id = checked_id(file, item.first, "experiment.proxies", item.first.as<std::string>());
        c.proxies.push_back(read_plugin_config(file, id, "experiment.proxies." + id, item.second));
      }
    }
    std::optional<int> legacy_area_points, legacy_sigma_points;
    if (const YAML::Node cal = e["calibration"]) {
      if (!cal.IsMap()) throw InputError(file, yaml_line(cal), "experiment.calibration", "expected a mapping");
      only_keys(file, cal, "experiment.calibration.",
                {"gate", "mode", "points", "grid", "area_quantiles", "sigma_quantiles", "policy", "rule", "mae_ratio",
                 "method", "error_deg", "alpha", "delta", "block_frames", "path"});
      auto& s = c.calibration;
      const auto points = [&](const YAML::Node& n, const std::string& key) {
        return static_cast<int>(yaml_integer(file, n, key, 2, 10000));
      };
      if (cal["points"]) s.points = points(cal["points"], "experiment.calibration.points");
      // The paper's two axes by their first names (StabilityProxy's sigma, AreaProxy's area).
      if (cal["area_quantiles"])
        legacy_area_points = points(cal["area_quantiles"], "experiment.calibration.area_quantiles");
      if (cal["sigma_quantiles"])
        legacy_sigma_points = points(cal["sigma_quantiles"], "experiment.calibration.sigma_quantiles");
      if (const YAML::Node grid = cal["grid"]) {
        if (!grid.IsMap())
          throw InputError(file, yaml_line(grid), "experiment.calibration.grid",
                           "expected {proxy id: {from, to, points}}");
        for (const auto& item : grid) {
          const std::string id = item.first.as<std::string>();
          const std::string key = "experiment.calibration.grid." + id;
          if (!item.second.IsMap())
            throw InputError(file, yaml_line(item.second), key, "expected {from: Q, to: Q, points: N}");
          only_keys(file, item.second, key + ".", {"from", "to", "points"});
          GridAxis axis;
          if (item.second["from"])
            axis.from = yaml_number(file, item.second["from"], key + ".from", 0.0, 1.0, false, "(a quantile)");
          if (item.second["to"])
            axis.to = yaml_number(file, item.second["to"], key + ".to", 0.0, 1.0, false, "(a quantile)");
          if (item.second["points"]) axis.points = points(item.second["points"], key + ".points");
          if (axis.from && axis.to && *axis.from > *axis.to)
            throw InputError(file, yaml_line(item.second), key, "from must not exceed to");
          s.grid[id] = axis;
        }
      }
      if (cal["gate"]) s.gate = scalar<std::string>(file, cal["gate"], "experiment.calibration.gate", "a gate id");
      if (cal["mode"]) {
        s.mode = scalar<std::string>(file, cal["mode"], "experiment.calibration.mode", "staged or joint");
        if (s.mode != "staged" && s.mode != "joint")
          throw InputError(file, yaml_line(cal["mode"]), "experiment.calibration.mode", "must be staged or joint");
      }
      if (cal["policy"])
        s.policy = scalar<std::string>(file, cal["policy"], "experiment.calibration.policy", "a policy id");
      if (cal["rule"])
        s.rule = scalar<std::string>(file, cal["rule"], "experiment.calibration.rule", "max_exec or knee");
      if (cal["mae_ratio"])
        s.mae_ratio = yaml_number(file, cal["mae_ratio"], "experiment.calibration.mae_ratio", 0.0, 1e6, true);
      if (s.rule != "max_exec" && s.rule != "knee")
        throw InputError(file, yaml_line(cal["rule"]), "experiment.calibration.rule", "must be max_exec or knee");
      if (cal["method"]) {
        s.method = scalar<std::string>(file, cal["method"], "experiment.calibration.method", "pareto or risk");
        if (s.method != "pareto" && s.method != "risk")
          throw InputError(file, yaml_line(cal["method"]), "experiment.calibration.method", "must be pareto or risk");
      }
      for (const char* key : {"error_deg", "alpha", "delta", "block_frames", "path"})
        if (cal[key] && s.method != "risk")
          throw InputError(file, yaml_line(cal[key]), std::string("experiment.calibration.") + key,
                           "only means something with method: risk");
      if (cal["error_deg"])
        s.risk.error_deg =
            yaml_number(file, cal["error_deg"], "experiment.calibration.error_deg", 0.0, 180.0, true, "deg");
      if (cal["alpha"]) s.risk.alpha = yaml_number(file, cal["alpha"], "experiment.calibration.alpha", 0.0, 1.0, true);
      if (cal["delta"]) s.risk.delta = yaml_number(file, cal["delta"], "experiment.calibration.delta", 0.0, 1.0, true);
      if (cal["path"]) {
        s.risk.path = scalar<std::string>(file, cal["path"], "experiment.calibration.path", "last or diagonal");
        if (s.risk.path != "last" && s.risk.path != "diagonal")
          throw InputError(file, yaml_line(cal["path"]), "experiment.calibration.path", "must be last or diagonal");
      }
      if (cal["block_frames"])
        s.risk.block_frames = static_cast<int>(
            yaml_integer(file, cal["block_frames"], "experiment.calibration.block_frames", 1, 1000000));
    }
    std::vector<std::string> proxy_ids;
    for (const auto& p : c.proxies) proxy_ids.push_back(p.id);
    for (const auto& p : c.proxies) {
      if (p.class_name == kAreaProxyClass && legacy_area_points && !c.calibration.grid[p.id].points)
        c.calibration.grid[p.id].points = legacy_area_points;
      if (p.class_name == kStabilityProxyClass && legacy_sigma_points && !c.calibration.grid[p.id].points)
        c.calibration.grid[p.id].points = legacy_sigma_points;
    }
    for (const auto& [id, axis] : c.calibration.grid)
      if (std::find(proxy_ids.begin(), proxy_ids.end(), id) == proxy_ids.end())
        throw InputError(file, 0, "experiment.calibration.grid." + id,
                         "is not a proxy id (proxies: " + join(proxy_ids) + ")");
    if (const YAML::Node list = e["gates"]) {
      if (!list.IsSequence() || list.size() == 0)
        throw InputError(file, yaml_line(list), "experiment.gates",
                         "expected a non-empty list of {id, proxies: [...], debounce_frames}");
      c.gates.clear();
      std::set<std::string> ids;
      for (const auto& g : list) {
        if (!g.IsMap() || !g["id"] || !g["proxies"])
          throw InputError(file, yaml_line(g), "experiment.gates",
                           "each entry needs id and proxies, e.g. {id: full, proxies: [area, stability]}");
        only_keys(file, g, "experiment.gates.", {"id", "proxies", "debounce_frames"});
        GateSpec gate;
        gate.id = checked_id(file, g["id"], "experiment.gates.id",
                             scalar<std::string>(file, g["id"], "experiment.gates.id", "a name"));
        gate.where = file.string() + ":" + std::to_string(yaml_line(g));
        if (!ids.insert(gate.id).second)
          throw InputError(file, yaml_line(g), "experiment.gates", "gate id '" + gate.id + "' twice");
        const std::string key = "experiment.gates." + gate.id;
        if (!g["proxies"].IsSequence())
          throw InputError(file, yaml_line(g["proxies"]), key + ".proxies", "expected a list of proxy ids");
        for (const auto& id : g["proxies"]) {
          const std::string name = scalar<std::string>(file, id, key + ".proxies", "a proxy id");
          if (std::find(proxy_ids.begin(), proxy_ids.end(), name) == proxy_ids.end())
            throw InputError(file, yaml_line(id), key + ".proxies",
                             "'" + name + "' is not in experiment.proxies (" + join(proxy_ids) + ")");
          if (std::find(gate.proxies.begin(), gate.proxies.end(), name) != gate.proxies.end())
            throw InputError(file, yaml_line(id), key + ".proxies", "'" + name + "' is listed twice");
          gate.proxies.push_back(name);
        }
        // Reports call the gate 'always' the paper's always-execute gate: it must be one.
        if (gate.id == "always" && !gate.proxies.empty())
          throw InputError(file, yaml_line(g["proxies"]), key + ".proxies",
                           "the gate id 'always' means always-execute (no proxies) in every report; give a gate "
                           "with proxies another id");
        if (g["debounce_frames"])
          gate.debounce_frames = static_cast<std::uint32_t>(
              yaml_integer(file, g["debounce_frames"], key + ".debounce_frames", 1, kMaxDebounceFrames));
        c.gates.push_back(gate);
      }
    } else if (e["proxies"]) {
      // Own proxies, no gates listed: always-execute and every proxy together.
      c.gates = {builtin_gate("always", {}), builtin_gate("all", proxy_ids)};
    }
    for (const auto& g : c.gates)
      for (const auto& id : g.proxies)
        if (std::find(proxy_ids.begin(), proxy_ids.end(), id) == proxy_ids.end())
          throw InputError(file, 0, "experiment.gates." + g.id,
                           "uses proxy '" + id + "', which experiment.proxies does not define");
    if (!c.calibration.gate.empty()) {
      bool known = false;
      for (const auto& g : c.gates) known |= g.id == c.calibration.gate;
      if (!known)
        throw InputError(file, 0, "experiment.calibration.gate",
                         "'" + c.calibration.gate + "' is not one of the gates' ids");
    }
    if (const YAML::Node list = e["policies"]) {
      if (!list.IsSequence() || list.size() == 0)
        throw InputError(file, yaml_line(list), "experiment.policies",
                         "expected a non-empty list of {id, plugin, ...}");
      c.policies.clear();
      std::set<std::string> ids;
      for (const auto& p : list) {
        if (!p.IsMap() || !p["id"] || !p["plugin"])
          throw InputError(file, yaml_line(p), "experiment.policies",
                           "each entry needs id and plugin, e.g. {id: blend, plugin: confgate/BoundedBlendHold}");
        PluginConfig pc;
        pc.id = checked_id(file, p["id"], "experiment.policies.id",
                           scalar<std::string>(file, p["id"], "experiment.policies.id", "a name"));
        pc.class_name = scalar<std::string>(file, p["plugin"], "experiment.policies.plugin", "a class name");
        pc.where = file.string() + ":" + std::to_string(yaml_line(p));
        if (!ids.insert(pc.id).second)
          throw InputError(file, yaml_line(p), "experiment.policies", "policy id '" + pc.id + "' twice");
        for (const auto& kv : p) {
          const std::string k = kv.first.as<std::string>();
          if (k == "id" || k == "plugin") continue;
          if (!kv.second.IsScalar())
            throw InputError(file, yaml_line(kv.second), "experiment.policies." + k, "expected a single value");
          pc.parameters[k] =
              ParameterInput{kv.second.Scalar(), file.string() + ":" + std::to_string(yaml_line(kv.second)) +
                                                     " (policies." + pc.id + "." + k + ")"};
        }
        c.policies.push_back(pc);
      }
    }
    if (const YAML::Node list = e["baselines"]) {
      if (!list.IsSequence())
        throw InputError(file, yaml_line(list), "experiment.baselines",
                         "expected a list of {id, plugin, parameter, values: [...]} ([] for none)");
      c.baselines.clear();
      std::set<std::string> ids;
      for (const auto& p : c.policies) ids.insert(p.id);
      for (const auto& b : list) {
        if (!b.IsMap() || !b["id"] || !b["plugin"] || !b["parameter"] || !b["values"])
          throw InputError(file, yaml_line(b), "experiment.baselines",
                           "each entry needs id, plugin, parameter and values, e.g. {id: ema, plugin: "
                           "confgate/LowPassHold, parameter: time_constant_s, values: [0, 0.1, 0.2]}");
        BaselineSpec spec;
        spec.policy.id = scalar<std::string>(file, b["id"], "experiment.baselines.id", "a name");
        spec.policy.class_name = scalar<std::string>(file, b["plugin"], "experiment.baselines.plugin", "a class name");
        spec.policy.where = file.string() + ":" + std::to_string(yaml_line(b));
        const std::string key = "experiment.baselines." + spec.policy.id;
        if (!ids.insert(spec.policy.id).second)
          throw InputError(file, yaml_line(b), "experiment.baselines",
                           "id '" + spec.policy.id + "' is already a policy's or baseline's");
        spec.parameter = scalar<std::string>(file, b["parameter"], key + ".parameter", "a parameter name");
        spec.values = values(file, b["values"], key + ".values");
        if (spec.values.empty()) throw InputError(file, yaml_line(b["values"]), key + ".values", "needs a value");
        for (const auto& kv : b) {
          const std::string k = kv.first.as<std::string>();
          if (k == "id" || k == "plugin" || k == "parameter" || k == "values") continue;
          if (!kv.second.IsScalar())
            throw InputError(file, yaml_line(kv.second), key + "." + k, "expected a single value");
          spec.policy.parameters[k] =
              ParameterInput{kv.second.Scalar(), file.string() + ":" + std::to_string(yaml_line(kv.second)) +
                                                     " (baselines." + spec.policy.id + "." + k + ")"};
        }
        c.baselines.push_back(spec);
      }
    }
    if (const YAML::Node cl = e["closed_loop"]) {
      if (!cl.IsMap()) throw InputError(file, yaml_line(cl), "experiment.closed_loop", "expected a mapping");
      only_keys(file, cl, "experiment.closed_loop.", {"enabled", "trials", "duration_s", "realign_deg", "vehicle"});
      auto& s = c.closed_loop;
      if (cl["enabled"])
        s.enabled = scalar<bool>(file, cl["enabled"], "experiment.closed_loop.enabled", "true or false");
      if (cl["trials"])
        s.trials = static_cast<int>(yaml_integer(file, cl["trials"], "experiment.closed_loop.trials", 1, 100000));
      if (cl["duration_s"])
        s.duration_s = yaml_number(file, cl["duration_s"], "experiment.closed_loop.duration_s", 1.0, 390.0, false, "s");
      if (cl["realign_deg"])
        s.realign_deg =
            yaml_number(file, cl["realign_deg"], "experiment.closed_loop.realign_deg", 0.0, 180.0, true, "deg");
      if (const YAML::Node v = cl["vehicle"]) {
        if (!v.IsMap()) throw InputError(file, yaml_line(v), "experiment.closed_loop.vehicle", "expected a mapping");
        only_keys(file, v, "experiment.closed_loop.vehicle.", {"yaw_time_constant_s", "max_yaw_rate_deg_s"});
        if (v["yaw_time_constant_s"])
          s.vehicle.yaw_time_constant_s =
              yaml_number(file, v["yaw_time_constant_s"], "experiment.closed_loop.vehicle.yaw_time_constant_s", 0.0,
                          60.0, true, "s");
        if (v["max_yaw_rate_deg_s"])
          s.vehicle.max_yaw_rate_deg_s =
              yaml_number(file, v["max_yaw_rate_deg_s"], "experiment.closed_loop.vehicle.max_yaw_rate_deg_s", 0.0,
                          3600.0, true, "deg/s");
      }
    }
    const auto path_of = [&](const YAML::Node& n, const std::string& key) {
      fs::path p = scalar<std::string>(file, n, key, "a folder name");
      if (p.string().rfind("~/", 0) == 0)
        if (const char* home = std::getenv("HOME")) p = fs::path(home) / p.string().substr(2);
      return p.is_relative() ? file.parent_path() / p : p;
    };
    if (const YAML::Node v = e["vision"]) {
      auto& s = c.sources.vision;
      if (v.IsScalar()) {
        s.enabled = scalar<bool>(file, v, "experiment.vision", "true, false or a mapping");
      } else {
        if (!v.IsMap()) throw InputError(file, yaml_line(v), "experiment.vision", "expected true, false or a mapping");
        only_keys(file, v, "experiment.vision.", {"enabled", "frames", "seed", "training_frames", "training_seed"});
        s.enabled =
            v["enabled"] ? scalar<bool>(file, v["enabled"], "experiment.vision.enabled", "true or false") : true;
        if (v["frames"])
          s.frames = static_cast<int>(yaml_integer(file, v["frames"], "experiment.vision.frames", 10, 10000000));
        if (v["training_frames"])
          s.training_frames = static_cast<int>(
              yaml_integer(file, v["training_frames"], "experiment.vision.training_frames", 10, 10000000));
        if (v["seed"])
          s.seed = scalar<std::uint64_t>(file, v["seed"], "experiment.vision.seed", "a non-negative integer");
        if (v["training_seed"])
          s.training_seed = scalar<std::uint64_t>(file, v["training_seed"], "experiment.vision.training_seed",
                                                  "a non-negative integer");
        if (s.seed == s.training_seed)
          throw InputError(file, yaml_line(v), "experiment.vision",
                           "seed and training_seed must differ: the predictor would be trained on the evaluated tour");
      }
    }
    if (e["dut"]) c.sources.dut = path_of(e["dut"], "experiment.dut");
    if (e["cache"]) c.sources.cache = path_of(e["cache"], "experiment.cache");
    if (e["training_iterations"])
      c.sources.training_iterations =
          static_cast<int>(yaml_integer(file, e["training_iterations"], "experiment.training_iterations", 1, 10000000));
    if (e["baseline_reference"])
      c.baseline_reference =
          scalar<std::string>(file, e["baseline_reference"], "experiment.baseline_reference", "a policy id");
    bool found = false;
    for (const auto& p : c.policies) found |= p.id == c.calibration.policy;
    if (!found && !(c.tau_area && c.tau_sigma))
      throw InputError(file, 0, "experiment.calibration.policy",
                       "'" + c.calibration.policy + "' is not one of the policies' ids");
    for (std::size_t i = 0; i < c.fixed_parameters.size(); ++i) {
      const auto& f = c.fixed_parameters[i];
      bool known = false;
      for (const auto& p : c.proxies) known = known || p.id == f.proxy;
      if (!known)
        throw InputError(file, static_cast<std::size_t>(fixed_where[i].second),
                         "experiment.thresholds." + fixed_where[i].first,
                         "'" + f.proxy + "' is not a proxy id of experiment.proxies");
    }
    return c;
  });
}

}  // namespace confgate::runtime
