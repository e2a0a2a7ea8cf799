#include "confgate/evaluation/experiment.hpp"
#include "confgate/presets/paper_gate.hpp"

#include "confgate/io/csv.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <ostream>
#include <set>

#include "confgate/core/config_table.hpp"
#include "confgate/core/input_error.hpp"
#include "confgate/core/plugin_config_yaml.hpp"
#include "confgate/core/yaml_file.hpp"

namespace confgate::evaluation {

using namespace confgate::core;
using namespace confgate::presets;
namespace fs = std::filesystem;

namespace {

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

// Ids name columns, files and figures (results.csv, centroid_<id>.png): a
// word of [A-Za-z0-9_.-], never a path or a control byte.
std::string checked_id(const fs::path& file, std::size_t line, const std::string& key, std::string id) {
  const bool ok =
      !id.empty() && id.size() <= 64 && id != "." && id != ".." && std::all_of(id.begin(), id.end(), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '.' || ch == '-';
      });
  if (!ok)
    throw InputError(file, line, key,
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

namespace {

// What the reader builds: the config and the list entry being read.
struct ExperimentReading {
  ExperimentConfig c = default_experiment();
  std::optional<int> legacy_area_points, legacy_sigma_points;
  std::vector<std::pair<std::string, std::size_t>> fixed_where;  // "id.param", line
  bool seen_kind[kFailureKinds] = {};
  FailureModel model;
  std::string model_name;
  GateSpec gate;
  std::set<std::string> gate_ids;
  PluginConfig policy;
  std::set<std::string> policy_ids;
  BaselineSpec baseline;
  std::set<std::string> baseline_ids;
  GridAxis axis;
};
using Section = ConfigSection<ExperimentReading>;
using Key = ConfigKey<ExperimentReading>;
using Shown = std::function<std::string(const ExperimentReading&)>;
using Setter = std::function<void(ExperimentReading&, const ConfigValue&)>;

template <typename Field>
Key number(std::string name, double lo, double hi, bool lo_open, const char* unit, std::string description,
           Field field) {
  return number_key<ExperimentReading>(std::move(name), lo, hi, lo_open, unit, std::move(description), field);
}
template <typename Field>
Key integer(std::string name, std::int64_t lo, std::int64_t hi, std::string description, Field field) {
  return integer_key<ExperimentReading>(std::move(name), lo, hi, std::move(description), field);
}
Key custom(std::string name, std::string type, std::string range, std::string description, Setter set,
           Shown shown = {}) {
  return custom_key<ExperimentReading>(std::move(name), std::move(type), std::move(range), std::move(description),
                                       std::move(set), std::move(shown));
}
Shown shows(std::string text) {
  return [text](const ExperimentReading&) { return text; };
}
std::string list_text(const std::vector<double>& values) {
  std::string out;
  for (const double v : values) out += (out.empty() ? "" : ", ") + format_double(v);
  return "[" + out + "]";
}
std::uint64_t unsigned_value(const ConfigValue& v) { return v.scalar<std::uint64_t>("a non-negative integer"); }
ParameterInput parameter_of(const ConfigValue& v, const std::string& where) {
  if (!v.node.IsScalar()) v.fail("expected a single value");
  return ParameterInput{v.node.Scalar(), v.file.string() + ":" + std::to_string(v.line()) + " (" + where + ")"};
}

fs::path data_file(const ConfigValue& v) { return v.path(); }

Section data_section() {
  Section s;
  s.begin = [](ExperimentReading&, const ConfigValue& v) {
    if (!v.node["calibration"] || !v.node["test"])
      v.fail("two recordings need both: {calibration: day1.csv, test: day2.csv}");
    if (const YAML::Node f = v.parent["calibration_fraction"])
      v.fail_at(f, "experiment.calibration_fraction",
                "splits one data file: with separate calibration and test files there is nothing to split");
  };
  s.keys = {custom("calibration", "file", "a replay CSV", "the recording the thresholds are chosen on",
                   [](ExperimentReading& r, const ConfigValue& v) { r.c.data = data_file(v); }),
            custom("test", "file", "a replay CSV", "the recording they are tested on",
                   [](ExperimentReading& r, const ConfigValue& v) { r.c.test_data = data_file(v); })};
  return s;
}

Section perturbation_item() {
  Section s;
  s.begin = [](ExperimentReading& r, const ConfigValue& v) {
    if (!v.node.IsMap() || !v.node["kind"] || !v.node["levels"])
      v.fail("each entry needs kind and levels, e.g. {kind: flip, levels: [0.05, 0.2], mean_frames: 8}");
    r.model = FailureModel{};
  };
  s.keys = {
      custom("kind", "text", "outlier_burst, flip, dropout, occlusion", "the failure model (each kind once)",
             [](ExperimentReading& r, const ConfigValue& v) {
               const std::string name = v.text("a name");
               const auto kind = parse_failure_kind(name);
               if (!kind) v.fail("'" + name + "' is not one of outlier_burst, flip, dropout, occlusion");
               if (r.seen_kind[static_cast<int>(*kind)])
                 v.fail("'" + name + "' is listed twice: give one entry with all its levels");
               r.seen_kind[static_cast<int>(*kind)] = true;
               for (const FailureModel& d : default_failure_models())
                 if (d.kind == *kind) r.model = d;
               r.model_name = name;
             }),
      custom("levels", "list of numbers", "(0, 30] bursts per second", "the rates swept",
             [](ExperimentReading& r, const ConfigValue& v) {
               const std::string key = "experiment.perturbations." + r.model_name + ".levels";
               if (!v.node.IsSequence())
                 v.fail_at(v.node, key, "expected a list of rates, e.g. [0.05, 0.2, 1.0] (bursts per second)");
               r.model.levels.clear();
               for (const auto& level : v.node)
                 r.model.levels.push_back(yaml_number(v.file, level, key, 0.0, 30.0, true, "bursts per second"));
             }),
      custom("mean_frames", "number", "[1, 100000] frames", "the mean burst length (geometric); default: the kind's",
             [](ExperimentReading& r, const ConfigValue& v) {
               r.model.mean_frames =
                   yaml_number(v.file, v.node, "experiment.perturbations." + r.model_name + ".mean_frames", 1, 1e5,
                               false, "frames");
             }),
  };
  s.finish = [](ExperimentReading& r, const ConfigValue& v) {
    r.model.where = v.file.string() + ":" + std::to_string(v.line());
    r.c.perturbations.push_back(r.model);
  };
  return s;
}

Section predictor_section() {
  Section s;
  s.keys = {
      custom(
          "name", "text", "ann, onnx, pinhole or a class name", "the heading predictor",
          [](ExperimentReading& r, const ConfigValue& v) { r.c.predictor = v.text("a predictor name"); },
          [](const ExperimentReading& r) { return r.c.predictor; }),
      custom("model", "file", "", "its model file; default: trained on the calibration part (ann)",
             [](ExperimentReading& r, const ConfigValue& v) { r.c.predictor_model = v.path().string(); }),
      custom("params", "mapping", "NAME: VALUE", "the predictor's parameters (`confgate plugins describe CLASS`)",
             [](ExperimentReading& r, const ConfigValue& v) {
               if (!v.node.IsMap()) v.fail("expected a mapping");
               for (const auto& kv : v.node)
                 r.c.predictor_params.push_back(kv.first.as<std::string>() + "=" + kv.second.as<std::string>());
             }),
  };
  return s;
}

// The paper's two by name, any proxy's parameter as id.param (checked against the proxies at the end).
Section thresholds_section() {
  Section s;
  s.begin = [](ExperimentReading&, const ConfigValue& v) {
    if (v.node.size() == 0) v.fail("expected {tau_area: X, tau_sigma: Y} or {proxy_id.parameter: value, ...}");
  };
  s.keys = {
      custom("tau_area", "number", "[0, 1]", "fixes every AreaProxy's tau_area (not calibrated)",
             [](ExperimentReading& r, const ConfigValue& v) { r.c.tau_area = v.number(0.0, 1.0); }),
      custom("tau_sigma", "number", "[0, 360] deg", "fixes every StabilityProxy's tau_sigma (not calibrated)",
             [](ExperimentReading& r, const ConfigValue& v) { r.c.tau_sigma = v.number(0.0, 360.0, false, "deg"); })};
  s.other = custom(
      "<proxy id>.<parameter>", "scalar", "", "fixes that parameter of that proxy (not calibrated)",
      [](ExperimentReading& r, const ConfigValue& v) {
        const std::string& key = v.name;
        const std::size_t dot = key.find('.');
        if (dot == std::string::npos || dot == 0 || dot + 1 == key.size())
          v.fail("is neither tau_area, tau_sigma nor proxy_id.parameter (e.g. innovation.max_nis)");
        if (!v.node.IsScalar()) v.fail("expected a single value");
        r.c.fixed_parameters.push_back(
            {key.substr(0, dot), key.substr(dot + 1),
             ParameterInput{v.node.Scalar(), v.file.string() + ":" + std::to_string(v.line()) + " (" + v.key + ")"}});
        r.fixed_where.emplace_back(key, v.line());
      });
  return s;
}

Section proxies_section() {
  Section s;
  s.begin = [](ExperimentReading& r, const ConfigValue& v) {
    if (v.node.size() == 0) v.fail("expected a mapping of proxy ids, e.g. {area: {plugin: confgate/AreaProxy}}");
    r.c.proxies.clear();
  };
  s.other = custom("<proxy id>", "mapping", "{plugin: CLASS, PARAMETER: VALUE, ...}",
                   "a proxy: its class and parameters (`confgate plugins describe CLASS`)",
                   [](ExperimentReading& r, const ConfigValue& v) {
                     const std::string id = checked_id(v.file, v.key_line, "experiment.proxies", v.name);
                     r.c.proxies.push_back(read_plugin_config(v.file, id, "experiment.proxies." + id, v.node));
                   });
  return s;
}

Section grid_axis_section() {
  Section s;
  s.begin = [](ExperimentReading& r, const ConfigValue&) { r.axis = GridAxis{}; };
  s.keys = {
      custom(
          "from", "number", "[0, 1] (a quantile)", "the grid's first quantile",
          [](ExperimentReading& r, const ConfigValue& v) { r.axis.from = v.number(0.0, 1.0, false, "(a quantile)"); }),
      custom("to", "number", "[0, 1] (a quantile)", "the grid's last quantile",
             [](ExperimentReading& r, const ConfigValue& v) { r.axis.to = v.number(0.0, 1.0, false, "(a quantile)"); }),
      custom(
          "points", "integer", "[2, 10000]", "grid points; default: calibration.points",
          [](ExperimentReading& r, const ConfigValue& v) { r.axis.points = static_cast<int>(v.integer(2, 10000)); })};
  s.finish = [](ExperimentReading& r, const ConfigValue& v) {
    if (r.axis.from && r.axis.to && *r.axis.from > *r.axis.to) v.fail("from must not exceed to");
    r.c.calibration.grid[v.name] = r.axis;
  };
  return s;
}

Section grid_section() {
  Section s;
  s.other = section_key<ExperimentReading>(
      "<proxy id>", "the quantile range of that proxy's calibration values its thresholds span", grid_axis_section(),
      [](ExperimentReading&, const ConfigValue& v) { v.fail("expected {from: Q, to: Q, points: N}"); });
  return s;
}

Key risk_only(Key k) {
  auto set = k.set;
  k.set = [set](ExperimentReading& r, const ConfigValue& v) {
    if (r.c.calibration.method != "risk") v.fail("only means something with method: risk");
    set(r, v);
  };
  return k;
}

Section calibration_section() {
  Section s;
  const auto points = [](const ConfigValue& v) { return static_cast<int>(v.integer(2, 10000)); };
  s.keys = {
      integer("points", 2, 10000, "grid points per free threshold",
              [](ExperimentReading& r) -> int& { return r.c.calibration.points; }),
      // The paper's two axes by their first names (StabilityProxy's sigma, AreaProxy's area).
      custom("area_quantiles", "integer", "[2, 10000]", "grid points of AreaProxy thresholds (grid.ID.points wins)",
             [points](ExperimentReading& r, const ConfigValue& v) { r.legacy_area_points = points(v); }),
      custom("sigma_quantiles", "integer", "[2, 10000]",
             "grid points of StabilityProxy thresholds (grid.ID.points wins)",
             [points](ExperimentReading& r, const ConfigValue& v) { r.legacy_sigma_points = points(v); }),
      section_key<ExperimentReading>(
          "grid", "per proxy id: the quantile range its thresholds span", grid_section(),
          [](ExperimentReading&, const ConfigValue& v) { v.fail("expected {proxy id: {from, to, points}}"); }),
      custom("gate", "text", "a gate id",
             "the gate calibrated (joint mode); default: the one with most free thresholds",
             [](ExperimentReading& r, const ConfigValue& v) { r.c.calibration.gate = v.text("a gate id"); }),
      custom(
          "mode", "text", "staged, joint",
          "staged: the paper's two thresholds on its full gate, then each gate's other free thresholds on that gate; "
          "joint: one gate sweeps all",
          [](ExperimentReading& r, const ConfigValue& v) {
            r.c.calibration.mode = v.text("staged or joint");
            if (r.c.calibration.mode != "staged" && r.c.calibration.mode != "joint") v.fail("must be staged or joint");
          },
          [](const ExperimentReading& r) { return r.c.calibration.mode; }),
      custom(
          "policy", "text", "a policy id", "the HOLD policy the thresholds are chosen with",
          [](ExperimentReading& r, const ConfigValue& v) { r.c.calibration.policy = v.text("a policy id"); },
          [](const ExperimentReading& r) { return r.c.calibration.policy; }),
      custom(
          "rule", "text", "max_exec, knee", "pareto: which point of the front",
          [](ExperimentReading& r, const ConfigValue& v) {
            r.c.calibration.rule = v.text("max_exec or knee");
            if (r.c.calibration.rule != "max_exec" && r.c.calibration.rule != "knee")
              v.fail("must be max_exec or knee");
          },
          [](const ExperimentReading& r) { return r.c.calibration.rule; }),
      number("mae_ratio", 0.0, 1e6, true, "", "max_exec: the executed MAE must be at most this times always-execute's",
             [](ExperimentReading& r) -> double& { return r.c.calibration.mae_ratio; }),
      custom(
          "method", "text", "pareto, risk",
          "pareto: the paper's selection; risk: certified selective risk (Learn-then-Test)",
          [](ExperimentReading& r, const ConfigValue& v) {
            r.c.calibration.method = v.text("pareto or risk");
            if (r.c.calibration.method != "pareto" && r.c.calibration.method != "risk")
              v.fail("must be pareto or risk");
          },
          [](const ExperimentReading& r) { return r.c.calibration.method; }),
      risk_only(number("error_deg", 0.0, 180.0, true, "deg", "risk: an executed frame further off than this is wrong",
                       [](ExperimentReading& r) -> double& { return r.c.calibration.risk.error_deg; })),
      risk_only(number("alpha", 0.0, 1.0, true, "", "risk: the selective risk allowed",
                       [](ExperimentReading& r) -> double& { return r.c.calibration.risk.alpha; })),
      risk_only(number("delta", 0.0, 1.0, true, "", "risk: the probability that the bound fails",
                       [](ExperimentReading& r) -> double& { return r.c.calibration.risk.delta; })),
      risk_only(custom(
          "path", "text", "last, diagonal",
          "risk: thresholds tested strict to loose: the last free one (others loosest) or all together",
          [](ExperimentReading& r, const ConfigValue& v) {
            r.c.calibration.risk.path = v.text("last or diagonal");
            if (r.c.calibration.risk.path != "last" && r.c.calibration.risk.path != "diagonal")
              v.fail("must be last or diagonal");
          },
          [](const ExperimentReading& r) { return r.c.calibration.risk.path; })),
      risk_only(integer("block_frames", 1, 1000000,
                        "risk: one executed frame per block of this many enters the test (frames are not independent)",
                        [](ExperimentReading& r) -> int& { return r.c.calibration.risk.block_frames; })),
  };
  s.finish = [](ExperimentReading& r, const ConfigValue&) {
    auto& c = r.c;
    for (const auto& p : c.proxies) {
      if (p.class_name == kAreaProxyClass && r.legacy_area_points && !c.calibration.grid[p.id].points)
        c.calibration.grid[p.id].points = r.legacy_area_points;
      if (p.class_name == kStabilityProxyClass && r.legacy_sigma_points && !c.calibration.grid[p.id].points)
        c.calibration.grid[p.id].points = r.legacy_sigma_points;
    }
  };
  return s;
}

std::vector<std::string> proxy_ids_of(const ExperimentConfig& c) {
  std::vector<std::string> ids;
  for (const auto& p : c.proxies) ids.push_back(p.id);
  return ids;
}

Section gate_item() {
  Section s;
  s.begin = [](ExperimentReading& r, const ConfigValue& v) {
    if (!v.node.IsMap() || !v.node["id"] || !v.node["proxies"])
      v.fail("each entry needs id and proxies, e.g. {id: full, proxies: [area, stability]}");
    r.gate = GateSpec{};
    r.gate.where = v.file.string() + ":" + std::to_string(v.line());
  };
  s.keys = {
      custom("id", "text", "1 to 64 of A-Z a-z 0-9 _ . -",
             "names the gate's rows, files and figures; `always` "
             "means always-execute",
             [](ExperimentReading& r, const ConfigValue& v) {
               r.gate.id = checked_id(v.file, v.line(), v.key, v.text("a name"));
               if (!r.gate_ids.insert(r.gate.id).second)
                 v.fail_at(v.parent, "experiment.gates", "gate id '" + r.gate.id + "' twice");
             }),
      custom("proxies", "list of text", "proxy ids of experiment.proxies", "all must pass for EXECUTE",
             [](ExperimentReading& r, const ConfigValue& v) {
               const std::string key = "experiment.gates." + r.gate.id + ".proxies";
               if (!v.node.IsSequence()) v.fail_at(v.node, key, "expected a list of proxy ids");
               const auto proxy_ids = proxy_ids_of(r.c);
               for (const auto& id : v.node) {
                 const std::string name = ConfigValue{v.file, id, v.node, key, "proxies"}.text("a proxy id");
                 if (std::find(proxy_ids.begin(), proxy_ids.end(), name) == proxy_ids.end())
                   v.fail_at(id, key, "'" + name + "' is not in experiment.proxies (" + join(proxy_ids) + ")");
                 if (std::find(r.gate.proxies.begin(), r.gate.proxies.end(), name) != r.gate.proxies.end())
                   v.fail_at(id, key, "'" + name + "' is listed twice");
                 r.gate.proxies.push_back(name);
               }
               // Reports call the gate 'always' the paper's always-execute gate: it must be one.
               if (r.gate.id == "always" && !r.gate.proxies.empty())
                 v.fail_at(v.node, key,
                           "the gate id 'always' means always-execute (no proxies) in every report; give a gate "
                           "with proxies another id");
             }),
      custom(
          "debounce_frames", "integer", "[1, " + std::to_string(kMaxDebounceFrames) + "]",
          "consecutive passing frames needed before EXECUTE",
          [](ExperimentReading& r, const ConfigValue& v) {
            r.gate.debounce_frames = static_cast<std::uint32_t>(yaml_integer(
                v.file, v.node, "experiment.gates." + r.gate.id + ".debounce_frames", 1, kMaxDebounceFrames));
          },
          shows("1")),
  };
  s.finish = [](ExperimentReading& r, const ConfigValue&) { r.c.gates.push_back(r.gate); };
  return s;
}

Section policy_item() {
  Section s;
  s.begin = [](ExperimentReading& r, const ConfigValue& v) {
    if (!v.node.IsMap() || !v.node["id"] || !v.node["plugin"])
      v.fail("each entry needs id and plugin, e.g. {id: blend, plugin: confgate/BoundedBlendHold}");
    r.policy = PluginConfig{};
    r.policy.where = v.file.string() + ":" + std::to_string(v.line());
  };
  s.keys = {custom("id", "text", "1 to 64 of A-Z a-z 0-9 _ . -", "names the policy's columns",
                   [](ExperimentReading& r, const ConfigValue& v) {
                     r.policy.id = checked_id(v.file, v.line(), v.key, v.text("a name"));
                   }),
            custom("plugin", "text", "a HOLD policy class", "what is issued on HOLD",
                   [](ExperimentReading& r, const ConfigValue& v) {
                     r.policy.class_name = v.text("a class name");
                     if (!r.policy_ids.insert(r.policy.id).second)
                       v.fail_at(v.parent, "experiment.policies", "policy id '" + r.policy.id + "' twice");
                   })};
  s.other =
      custom("<parameter>", "scalar", "", "a parameter of the policy", [](ExperimentReading& r, const ConfigValue& v) {
        if (!v.node.IsScalar()) v.fail_at(v.node, "experiment.policies." + v.name, "expected a single value");
        r.policy.parameters[v.name] = parameter_of(v, "policies." + r.policy.id + "." + v.name);
      });
  s.finish = [](ExperimentReading& r, const ConfigValue&) { r.c.policies.push_back(r.policy); };
  return s;
}

Section baseline_item() {
  Section s;
  s.begin = [](ExperimentReading& r, const ConfigValue& v) {
    if (!v.node.IsMap() || !v.node["id"] || !v.node["plugin"] || !v.node["parameter"] || !v.node["values"])
      v.fail(
          "each entry needs id, plugin, parameter and values, e.g. {id: ema, plugin: "
          "confgate/LowPassHold, parameter: time_constant_s, values: [0, 0.1, 0.2]}");
    r.baseline = BaselineSpec{};
    r.baseline.policy.where = v.file.string() + ":" + std::to_string(v.line());
  };
  s.keys = {
      custom("id", "text", "not a policy's id", "names the baseline's rows (gate always, policy ID)",
             [](ExperimentReading& r, const ConfigValue& v) {
               r.baseline.policy.id = v.text("a name");
               if (!r.baseline_ids.insert(r.baseline.policy.id).second)
                 v.fail_at(v.parent, "experiment.baselines",
                           "id '" + r.baseline.policy.id + "' is already a policy's or baseline's");
             }),
      custom("plugin", "text", "a HOLD policy class", "the filter, run on every frame",
             [](ExperimentReading& r, const ConfigValue& v) { r.baseline.policy.class_name = v.text("a class name"); }),
      custom("parameter", "text", "a parameter of the class", "the smoothing parameter swept",
             [](ExperimentReading& r, const ConfigValue& v) {
               r.baseline.parameter = ConfigValue{v.file, v.node, v.parent,
                                                  "experiment.baselines." + r.baseline.policy.id + ".parameter", v.name}
                                          .text("a parameter name");
             }),
      custom("values", "list of numbers", "least smoothing first", "the grid; the calibration part picks one",
             [](ExperimentReading& r, const ConfigValue& v) {
               const std::string key = "experiment.baselines." + r.baseline.policy.id + ".values";
               r.baseline.values = values(v.file, v.node, key);
               if (r.baseline.values.empty()) v.fail_at(v.node, key, "needs a value");
             }),
  };
  s.other = custom("<parameter>", "scalar", "", "another parameter of the filter, fixed",
                   [](ExperimentReading& r, const ConfigValue& v) {
                     const std::string key = "experiment.baselines." + r.baseline.policy.id + "." + v.name;
                     if (!v.node.IsScalar()) v.fail_at(v.node, key, "expected a single value");
                     r.baseline.policy.parameters[v.name] =
                         parameter_of(v, "baselines." + r.baseline.policy.id + "." + v.name);
                   });
  s.finish = [](ExperimentReading& r, const ConfigValue&) { r.c.baselines.push_back(r.baseline); };
  return s;
}

Section vehicle_section() {
  Section s;
  s.keys = {number("yaw_time_constant_s", 0.0, 60.0, true, "s", "first-order lag of the yaw towards the command",
                   [](ExperimentReading& r) -> double& { return r.c.closed_loop.vehicle.yaw_time_constant_s; }),
            number("max_yaw_rate_deg_s", 0.0, 3600.0, true, "deg/s", "the steering's rate bound",
                   [](ExperimentReading& r) -> double& { return r.c.closed_loop.vehicle.max_yaw_rate_deg_s; })};
  return s;
}

Section path_section() {
  Section s;
  s.keys = {custom(
                "kind", "string", "turns, straight",
                "turns: the UAV flies to hold the UGV at a target bearing that turns; straight: it hovers",
                [](ExperimentReading& r, const ConfigValue& v) {
                  r.c.closed_loop.path.kind = v.one_of({"turns", "straight"});
                },
                [](const ExperimentReading& r) { return r.c.closed_loop.path.kind; }),
            number("turn_every_s", 0.0, 390.0, true, "s", "a new target bearing this often",
                   [](ExperimentReading& r) -> double& { return r.c.closed_loop.path.turn_every_s; }),
            number("max_offset_deg", 0.0, 30.0, false, "deg",
                   "largest target offset from the camera's axis (the image's half-width is 32.6 deg)",
                   [](ExperimentReading& r) -> double& { return r.c.closed_loop.path.max_offset_deg; }),
            number("turn_rate_deg_s", 0.0, 360.0, true, "deg/s", "the target bearing's slew rate",
                   [](ExperimentReading& r) -> double& { return r.c.closed_loop.path.turn_rate_deg_s; }),
            number("follow_time_constant_s", 0.0, 60.0, true, "s", "the UAV's position lag towards its set point",
                   [](ExperimentReading& r) -> double& { return r.c.closed_loop.path.follow_time_constant_s; })};
  return s;
}

Section closed_loop_section() {
  Section s;
  s.keys = {
      custom("enabled", "boolean", "true, false", "default: on for the embedded data, off for experiment.data",
             [](ExperimentReading& r, const ConfigValue& v) { r.c.closed_loop.enabled = v.boolean(); }),
      integer("trials", 1, 100000, "trials per condition and level",
              [](ExperimentReading& r) -> int& { return r.c.closed_loop.trials; }),
      number("duration_s", 1.0, 390.0, false, "s", "each trial's length",
             [](ExperimentReading& r) -> double& { return r.c.closed_loop.duration_s; }),
      number("realign_deg", 0.0, 180.0, true, "deg", "re-aligned once the heading is within this of the truth",
             [](ExperimentReading& r) -> double& { return r.c.closed_loop.realign_deg; }),
      section_key<ExperimentReading>("vehicle", "the simulated UGV's steering", vehicle_section()),
      section_key<ExperimentReading>("path", "the UAV's flight, which sets the target bearing", path_section()),
  };
  return s;
}

fs::path folder_of(const ConfigValue& v) {
  fs::path p = v.text("a folder name");
  if (p.string().rfind("~/", 0) == 0)
    if (const char* home = std::getenv("HOME")) p = fs::path(home) / p.string().substr(2);
  return p.is_relative() ? v.file.parent_path() / p : p;
}

Section vision_section() {
  Section s;
  s.begin = [](ExperimentReading& r, const ConfigValue&) { r.c.sources.vision.enabled = true; };
  s.keys = {
      custom("enabled", "boolean", "true, false", "a mapping without it means true",
             [](ExperimentReading& r, const ConfigValue& v) { r.c.sources.vision.enabled = v.boolean(); }),
      integer("frames", 10, 10000000, "frames of the rendered test tour",
              [](ExperimentReading& r) -> int& { return r.c.sources.vision.frames; }),
      custom(
          "seed", "integer", "[0, 2^64), not training_seed", "the test tour's seed",
          [](ExperimentReading& r, const ConfigValue& v) { r.c.sources.vision.seed = unsigned_value(v); },
          [](const ExperimentReading& r) { return std::to_string(r.c.sources.vision.seed); }),
      integer("training_frames", 10, 10000000, "frames of the tour the predictor is trained on",
              [](ExperimentReading& r) -> int& { return r.c.sources.vision.training_frames; }),
      custom(
          "training_seed", "integer", "[0, 2^64)", "the training tour's seed",
          [](ExperimentReading& r, const ConfigValue& v) { r.c.sources.vision.training_seed = unsigned_value(v); },
          [](const ExperimentReading& r) { return std::to_string(r.c.sources.vision.training_seed); }),
  };
  s.finish = [](ExperimentReading& r, const ConfigValue& v) {
    if (r.c.sources.vision.seed == r.c.sources.vision.training_seed)
      v.fail("seed and training_seed must differ: the predictor would be trained on the evaluated tour");
  };
  return s;
}

Section experiment_section() {
  Section s;
  s.keys = {
      section_key<ExperimentReading>(
          "data", "a replay CSV split by calibration_fraction, or {calibration: FILE, test: FILE}", data_section(),
          [](ExperimentReading& r, const ConfigValue& v) { r.c.data = data_file(v); }, "file or mapping"),
      custom(
          "calibration_fraction", "number", "(0, 1)", "the first part of each stream calibrates, the rest tests",
          [](ExperimentReading& r, const ConfigValue& v) {
            r.c.calibration_fraction = v.number(0.0, 1.0, true);
            if (r.c.calibration_fraction == 1.0) v.fail("must be below 1 (no test part left)");
          },
          [](const ExperimentReading& r) { return format_double(r.c.calibration_fraction); }),
      custom(
          "seed", "integer", "[0, 2^64)", "the seed of the noise and failure trials",
          [](ExperimentReading& r, const ConfigValue& v) { r.c.seed = unsigned_value(v); },
          [](const ExperimentReading& r) { return std::to_string(r.c.seed); }),
      integer("trials", 1, 1000000, "trials per perturbed level",
              [](ExperimentReading& r) -> int& { return r.c.trials; }),
      custom(
          "centroid_levels", "list of numbers", "(0, 1] of the image", "the centroid noise sweep (sd)",
          [](ExperimentReading& r, const ConfigValue& v) { r.c.centroid_levels = levels(v.file, v.node, v.key); },
          [](const ExperimentReading& r) { return list_text(r.c.centroid_levels); }),
      custom(
          "area_levels", "list of numbers", "(0, 1] of the area", "the area noise sweep (relative sd)",
          [](ExperimentReading& r, const ConfigValue& v) { r.c.area_levels = levels(v.file, v.node, v.key); },
          [](const ExperimentReading& r) { return list_text(r.c.area_levels); }),
      list_key<ExperimentReading>("perturbations",
                                  "failure models, each kind once ([] for none); default: "
                                  "the four kinds at their built-in levels",
                                  perturbation_item(),
                                  [](ExperimentReading& r, const ConfigValue& v) {
                                    if (!v.node.IsSequence())
                                      v.fail("expected a list of {kind, levels: [...], mean_frames} ([] for none)");
                                    r.c.perturbations.clear();
                                  }),
      integer("window", 2, 100000, "the stability window k of StabilityProxy proxies that set none",
              [](ExperimentReading& r) -> int& { return r.c.window; }),
      section_key<ExperimentReading>(
          "predictor", "{name, model, params}, or none: the data's theta_hat column", predictor_section(),
          [](ExperimentReading& r, const ConfigValue& v) {
            if (v.node.IsScalar() && v.node.Scalar() == "none")
              r.c.predictor.clear();
            else
              v.fail("expected {name: ann, model: FILE} or none");
          },
          "mapping or none"),
      section_key<ExperimentReading>("thresholds", "fixed thresholds (not calibrated)", thresholds_section(),
                                     [](ExperimentReading&, const ConfigValue& v) {
                                       v.fail(
                                           "expected {tau_area: X, tau_sigma: Y} or {proxy_id.parameter: value, ...}");
                                     }),
      section_key<ExperimentReading>(
          "proxies", "the proxies by id; default: area (AreaProxy), stability (StabilityProxy)", proxies_section(),
          [](ExperimentReading&, const ConfigValue& v) {
            v.fail("expected a mapping of proxy ids, e.g. {area: {plugin: confgate/AreaProxy}}");
          }),
      section_key<ExperimentReading>("calibration", "how the free thresholds are chosen", calibration_section()),
      list_key<ExperimentReading>(
          "gates", "the gates evaluated; default: always, area, stability, full (own proxies: always and all)",
          gate_item(),
          [](ExperimentReading& r, const ConfigValue& v) {
            if (!v.node.IsSequence() || v.node.size() == 0)
              v.fail("expected a non-empty list of {id, proxies: [...], debounce_frames}");
            r.c.gates.clear();
          }),
      list_key<ExperimentReading>("policies", "the HOLD policies evaluated with every gate; default: freeze, blend",
                                  policy_item(),
                                  [](ExperimentReading& r, const ConfigValue& v) {
                                    if (!v.node.IsSequence() || v.node.size() == 0)
                                      v.fail("expected a non-empty list of {id, plugin, ...}");
                                    r.c.policies.clear();
                                  }),
      list_key<ExperimentReading>(
          "baselines",
          "always-execute + a filter, smoothing chosen on the calibration part ([] for none); default: "
          "ema, rate_limit, median",
          baseline_item(),
          [](ExperimentReading& r, const ConfigValue& v) {
            if (!v.node.IsSequence()) v.fail("expected a list of {id, plugin, parameter, values: [...]} ([] for none)");
            r.c.baselines.clear();
            for (const auto& p : r.c.policies) r.baseline_ids.insert(p.id);
          }),
      section_key<ExperimentReading>("closed_loop", "the simulated UGV steered by the issued commands",
                                     closed_loop_section()),
      section_key<ExperimentReading>(
          "vision", "true, false or a mapping: the rendered-image source beside the default data", vision_section(),
          [](ExperimentReading& r, const ConfigValue& v) {
            r.c.sources.vision.enabled = v.scalar<bool>("true, false or a mapping");
          },
          "boolean or mapping"),
      custom("dut", "folder", "an imported DUT folder", "run the protocol on real drone tracks too",
             [](ExperimentReading& r, const ConfigValue& v) { r.c.sources.dut = folder_of(v); }),
      integer("training_iterations", 1, 10000000, "training iterations of the sources' predictors",
              [](ExperimentReading& r) -> int& { return r.c.sources.training_iterations; }),
      custom("cache", "folder", "", "where prepared sources are kept; default: the user's cache folder",
             [](ExperimentReading& r, const ConfigValue& v) { r.c.sources.cache = folder_of(v); }),
      custom(
          "baseline_reference", "text", "a policy id", "the policy the baselines are compared with",
          [](ExperimentReading& r, const ConfigValue& v) { r.c.baseline_reference = v.text("a policy id"); },
          [](const ExperimentReading& r) { return r.c.baseline_reference; }),
  };
  s.finish = [](ExperimentReading& r, const ConfigValue& v) {
    auto& c = r.c;
    const auto proxy_ids = proxy_ids_of(c);
    for (const auto& [id, axis] : c.calibration.grid)
      if (std::find(proxy_ids.begin(), proxy_ids.end(), id) == proxy_ids.end())
        throw InputError(v.file, 0, "experiment.calibration.grid." + id,
                         "is not a proxy id (proxies: " + join(proxy_ids) + ")");
    // Own proxies, no gates listed: always-execute and every proxy together.
    if (!v.node["gates"] && v.node["proxies"]) c.gates = {builtin_gate("always", {}), builtin_gate("all", proxy_ids)};
    for (const auto& g : c.gates)
      for (const auto& id : g.proxies)
        if (std::find(proxy_ids.begin(), proxy_ids.end(), id) == proxy_ids.end())
          throw InputError(v.file, 0, "experiment.gates." + g.id,
                           "uses proxy '" + id + "', which experiment.proxies does not define");
    if (!c.calibration.gate.empty()) {
      bool known = false;
      for (const auto& g : c.gates) known |= g.id == c.calibration.gate;
      if (!known)
        throw InputError(v.file, 0, "experiment.calibration.gate",
                         "'" + c.calibration.gate + "' is not one of the gates' ids");
    }
    bool found = false;
    for (const auto& p : c.policies) found |= p.id == c.calibration.policy;
    if (!found && !(c.tau_area && c.tau_sigma))
      throw InputError(v.file, 0, "experiment.calibration.policy",
                       "'" + c.calibration.policy + "' is not one of the policies' ids");
    for (std::size_t i = 0; i < c.fixed_parameters.size(); ++i) {
      const auto& f = c.fixed_parameters[i];
      if (std::find(proxy_ids.begin(), proxy_ids.end(), f.proxy) == proxy_ids.end())
        throw InputError(v.file, r.fixed_where[i].second, "experiment.thresholds." + r.fixed_where[i].first,
                         "'" + f.proxy + "' is not a proxy id of experiment.proxies");
    }
  };
  return s;
}

const Section& experiment_file() {
  static const Section root = [] {
    Section s;
    s.keys = {section_key<ExperimentReading>("experiment", "one evaluation", experiment_section())};
    return s;
  }();
  return root;
}

}  // namespace

ExperimentConfig read_experiment_config(const fs::path& file) {
  return with_yaml_errors(file, [&]() -> ExperimentConfig {
    const YAML::Node root = load_yaml_file(file);
    if (!root.IsMap() || !root["experiment"] || !root["experiment"].IsMap())
      throw InputError(file, 1, "experiment", "expected a top-level mapping 'experiment:'");
    ExperimentReading reading;
    read_config_section(reading, experiment_file(), file, root, "");
    return reading.c;
  });
}

void write_experiment_config_reference(std::ostream& out) {
  const ExperimentReading defaults;
  write_config_reference(experiment_file(), defaults, out);
}

std::vector<std::string> experiment_config_keys() {
  std::vector<std::string> keys;
  list_config_keys(experiment_file(), "", keys);
  return keys;
}

}  // namespace confgate::evaluation
