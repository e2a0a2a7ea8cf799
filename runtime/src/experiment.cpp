#include "confgate/runtime/experiment.hpp"

#include "confgate/runtime/csv.hpp"

#include <yaml-cpp/yaml.h>

#include <set>

#include "confgate/runtime/input_error.hpp"
#include "confgate/runtime/yaml_file.hpp"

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
  for (const auto& v : n) out.push_back(yaml_number(file, v, key, 0.0, 1.0, true, "(a fraction of the image or of the area)"));
  return out;
}

void only_keys(const fs::path& file, const YAML::Node& map, const std::string& where, const std::set<std::string>& keys) {
  for (const auto& item : map) {
    const std::string k = item.first.as<std::string>();
    if (keys.count(k) == 0) {
      std::string list;
      for (const auto& x : keys) list += (list.empty() ? "" : ", ") + x;
      throw InputError(file, yaml_line(item.first), where + k, "unknown key; expected one of: " + list);
    }
  }
}

PluginConfig builtin(const char* id, const char* cls) { return PluginConfig{id, cls, {}, "built-in default"}; }

}  // namespace

ExperimentConfig default_experiment() {
  ExperimentConfig c;
  c.policies = {builtin("freeze", kFreezeHoldClass), builtin("blend", kBlendHoldClass)};
  return c;
}

ExperimentConfig read_experiment_config(const fs::path& file) {
  return with_yaml_errors(file, [&]() -> ExperimentConfig {
    const YAML::Node root = load_yaml_file(file);
    if (!root.IsMap() || !root["experiment"] || !root["experiment"].IsMap())
      throw InputError(file, 1, "experiment", "expected a top-level mapping 'experiment:'");
    only_keys(file, root, "", {"experiment"});
    const YAML::Node e = root["experiment"];
    only_keys(file, e, "experiment.",
              {"data", "calibration_fraction", "seed", "trials", "centroid_levels", "area_levels", "predictor", "window",
               "thresholds", "calibration", "policies"});
    ExperimentConfig c = default_experiment();
    if (e["data"]) {
      c.data = scalar<std::string>(file, e["data"], "experiment.data", "a file name");
      if (c.data.is_relative()) c.data = file.parent_path() / c.data;
    }
    if (e["calibration_fraction"]) {
      c.calibration_fraction = yaml_number(file, e["calibration_fraction"], "experiment.calibration_fraction", 0.0, 1.0, true);
      if (c.calibration_fraction == 1.0)
        throw InputError(file, yaml_line(e["calibration_fraction"]), "experiment.calibration_fraction", "must be below 1 (no test part left)");
    }
    if (e["seed"]) c.seed = scalar<std::uint64_t>(file, e["seed"], "experiment.seed", "a non-negative integer");
    if (e["trials"]) {
      c.trials = static_cast<int>(yaml_integer(file, e["trials"], "experiment.trials", 1, 1000000));
    }
    if (e["centroid_levels"]) c.centroid_levels = levels(file, e["centroid_levels"], "experiment.centroid_levels");
    if (e["area_levels"]) c.area_levels = levels(file, e["area_levels"], "experiment.area_levels");
    if (e["window"]) c.window = static_cast<int>(yaml_integer(file, e["window"], "experiment.window", 2, 100000));
    if (const YAML::Node p = e["predictor"]) {
      if (p.IsScalar() && p.Scalar() == "none") {
        c.predictor.clear();
      } else {
        if (!p.IsMap()) throw InputError(file, yaml_line(p), "experiment.predictor", "expected {name: ann, model: FILE} or none");
        only_keys(file, p, "experiment.predictor.", {"name", "model", "params"});
        if (p["name"]) c.predictor = scalar<std::string>(file, p["name"], "experiment.predictor.name", "a predictor name");
        if (p["model"]) {
          fs::path m = scalar<std::string>(file, p["model"], "experiment.predictor.model", "a file name");
          c.predictor_model = (m.is_relative() ? file.parent_path() / m : m).string();
        }
        if (const YAML::Node params = p["params"]) {
          if (!params.IsMap()) throw InputError(file, yaml_line(params), "experiment.predictor.params", "expected a mapping");
          for (const auto& kv : params)
            c.predictor_params.push_back(kv.first.as<std::string>() + "=" + kv.second.as<std::string>());
        }
      }
    }
    if (const YAML::Node t = e["thresholds"]) {
      if (!t.IsMap() || !t["tau_area"] || !t["tau_sigma"])
        throw InputError(file, yaml_line(t), "experiment.thresholds", "expected {tau_area: X, tau_sigma: Y}");
      only_keys(file, t, "experiment.thresholds.", {"tau_area", "tau_sigma"});
      c.tau_area = yaml_number(file, t["tau_area"], "experiment.thresholds.tau_area", 0.0, 1.0);
      c.tau_sigma = yaml_number(file, t["tau_sigma"], "experiment.thresholds.tau_sigma", 0.0, 360.0, false, "deg");
    }
    if (const YAML::Node cal = e["calibration"]) {
      if (!cal.IsMap()) throw InputError(file, yaml_line(cal), "experiment.calibration", "expected a mapping");
      only_keys(file, cal, "experiment.calibration.", {"area_quantiles", "sigma_quantiles", "policy", "rule", "mae_ratio"});
      auto& s = c.calibration;
      if (cal["area_quantiles"])
        s.area_quantiles = static_cast<int>(yaml_integer(file, cal["area_quantiles"], "experiment.calibration.area_quantiles", 2, 10000));
      if (cal["sigma_quantiles"])
        s.sigma_quantiles = static_cast<int>(yaml_integer(file, cal["sigma_quantiles"], "experiment.calibration.sigma_quantiles", 2, 10000));
      if (cal["policy"]) s.policy = scalar<std::string>(file, cal["policy"], "experiment.calibration.policy", "a policy id");
      if (cal["rule"]) s.rule = scalar<std::string>(file, cal["rule"], "experiment.calibration.rule", "max_exec or knee");
      if (cal["mae_ratio"]) s.mae_ratio = yaml_number(file, cal["mae_ratio"], "experiment.calibration.mae_ratio", 0.0, 1e6, true);
      if (s.rule != "max_exec" && s.rule != "knee")
        throw InputError(file, yaml_line(cal["rule"]), "experiment.calibration.rule", "must be max_exec or knee");
      if (s.area_quantiles < 2 || s.sigma_quantiles < 2)
        throw InputError(file, yaml_line(cal), "experiment.calibration", "grids need at least 2 points per axis");
    }
    if (const YAML::Node list = e["policies"]) {
      if (!list.IsSequence() || list.size() == 0)
        throw InputError(file, yaml_line(list), "experiment.policies", "expected a non-empty list of {id, plugin, ...}");
      c.policies.clear();
      std::set<std::string> ids;
      for (const auto& p : list) {
        if (!p.IsMap() || !p["id"] || !p["plugin"])
          throw InputError(file, yaml_line(p), "experiment.policies", "each entry needs id and plugin, e.g. {id: blend, plugin: confgate/BoundedBlendHold}");
        PluginConfig pc;
        pc.id = scalar<std::string>(file, p["id"], "experiment.policies.id", "a name");
        pc.class_name = scalar<std::string>(file, p["plugin"], "experiment.policies.plugin", "a class name");
        pc.where = file.string() + ":" + std::to_string(yaml_line(p));
        if (!ids.insert(pc.id).second) throw InputError(file, yaml_line(p), "experiment.policies", "policy id '" + pc.id + "' twice");
        for (const auto& kv : p) {
          const std::string k = kv.first.as<std::string>();
          if (k == "id" || k == "plugin") continue;
          if (!kv.second.IsScalar()) throw InputError(file, yaml_line(kv.second), "experiment.policies." + k, "expected a single value");
          pc.parameters[k] = ParameterInput{kv.second.Scalar(),
                                            file.string() + ":" + std::to_string(yaml_line(kv.second)) + " (policies." + pc.id + "." + k + ")"};
        }
        c.policies.push_back(pc);
      }
    }
    bool found = false;
    for (const auto& p : c.policies) found |= p.id == c.calibration.policy;
    if (!found && !(c.tau_area && c.tau_sigma))
      throw InputError(file, 0, "experiment.calibration.policy", "'" + c.calibration.policy + "' is not one of the policies' ids");
    return c;
  });
}

}  // namespace confgate::runtime
