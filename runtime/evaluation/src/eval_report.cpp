#include "confgate/evaluation/eval_report.hpp"

#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "confgate/core/paths.hpp"
#include "confgate/io/csv.hpp"

namespace confgate::evaluation {

using namespace confgate::core;
using namespace confgate::io;
namespace fs = std::filesystem;

namespace {

// calibration.method risk: the certificate and how the test part kept it; null otherwise.
nlohmann::ordered_json risk_json(const CalibrationResult& c) {
  if (!c.risk) return nullptr;
  const RiskCertificate& r = *c.risk;
  nlohmann::ordered_json j{{"error_deg", r.error_deg},
                           {"alpha", r.alpha},
                           {"delta", r.delta},
                           {"block_frames", r.block_frames},
                           {"certified", r.certified},
                           {"calibration_blocks", r.calibration_blocks},
                           {"calibration_errors", r.calibration_errors},
                           {"p_value", r.p_value},
                           {"bound", r.bound},
                           {"calibration_frames", c.frames},
                           {"test_exec_frac", r.test_exec_frac}};
  j["test_risk"] = r.test_risk ? nlohmann::ordered_json(*r.test_risk) : nlohmann::ordered_json(nullptr);
  return j;
}

std::string num(const std::optional<double>& v) { return v ? format_double(*v) : std::string(); }

const ResultRow* find(const ExperimentResult& r, const std::string& condition, double level, const std::string& gate,
                      const std::string& policy) {
  for (const auto& row : r.rows)
    if (row.condition == condition && row.gate == gate && row.policy == policy &&
        (condition == "clean" || std::fabs(row.level - level) < 1e-12))
      return &row;
  return nullptr;
}

double max_level(const ExperimentResult& r, const std::string& condition) {
  double m = 0;
  for (const auto& row : r.rows)
    if (row.condition == condition) m = std::max(m, row.level);
  return m;
}

std::string fixed(const std::optional<double>& v, int digits) {
  if (!v) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, *v);
  return b;
}

// The paper's names for its four gates; any other gate by its id.
std::string mode_name(const std::string& gate) {
  if (gate == "always") return "Always-execute";
  if (gate == "area") return "Area-only";
  if (gate == "stability") return "Stability-only";
  if (gate == "full") return "Full gate";
  return "`" + gate + "`";
}

bool has_gate(const ExperimentResult& r, const std::string& gate) {
  return std::find(r.gates.begin(), r.gates.end(), gate) != r.gates.end();
}

// "mean [lo, hi]": the 95% interval over trials; one trial has none.
std::string with_interval(const Summary& s, int digits, double scale = 1.0) {
  if (!s.mean) return "n/a";
  const auto f = [&](double v) { return fixed(v * scale, digits); };
  if (s.defined < 2 || !s.ci_lo || !s.ci_hi) return f(*s.mean);
  return f(*s.mean) + " [" + f(*s.ci_lo) + ", " + f(*s.ci_hi) + "]";
}

std::string baseline_name(const BaselineResult& b, const std::string& condition, double level) {
  const BaselineChoice* c = b.at(condition, level);
  return "Always + " + b.id + (c ? " (" + b.parameter + " = " + format_double(c->value) + ")" : "");
}

// How the calibration of `gate` chose its thresholds.
std::string stage_how(const ExperimentResult& r, const std::string& gate) {
  for (const auto& st : r.calibration.stages)
    if (st.gate == gate) return st.how;
  return r.calibration.how;
}

// gates/<id>.yaml: each gate as `confgate replay --config` and a gate node's
// node.gate.config read it, with where its numbers come from.
void write_field_gates(const ExperimentResult& r, const ExperimentConfig& cfg, const fs::path& dir) {
  fs::create_directories(dir);
  for (const FieldGate& f : r.field_gates) {
    std::ostringstream comment;
    comment << "Gate '" << f.gate << "' as confgate eval ran it on " << r.data << "\n"
            << "(" << r.calibration_frames << " calibration frames, " << r.test_frames << " test frames, seed "
            << cfg.seed << ").\n"
            << "Policy '" << f.policy << "': of the configured policies, the lowest issued MAE on the clean test part ("
            << fixed(f.clean_mae_issued, 4) << " deg, " << fixed(f.clean_exec_frac.value_or(0) * 100, 1)
            << "% executed).\n";
    for (const auto& t : r.calibration.thresholds) {
      bool used = false;
      for (const auto& p : f.config.proxies) used = used || p.id == t.proxy;
      if (used)
        comment << t.proxy << "." << t.parameter << " = " << format_double(t.value)
                << (t.calibrated
                        ? " (calibrated on gate " + t.calibrated_on + ": " + stage_how(r, t.calibrated_on) + ")"
                        : " (fixed by the experiment)")
                << "\n";
    }
    if (const auto& risk = r.calibration.risk; risk && f.gate == r.calibration.gate) {
      comment << "Risk certificate (" << cfg.calibration.policy << " policy): P(|error| > "
              << format_double(risk->error_deg) << " deg | EXECUTE) <= " << format_double(risk->alpha)
              << " with probability >= " << format_double(1 - risk->delta) << ": "
              << (risk->certified ? "certified" : "NOT certified (the gate holds every frame)") << ", "
              << risk->calibration_blocks << " calibration blocks of " << risk->block_frames << " frames, "
              << risk->calibration_errors << " errors, upper bound " << format_double(risk->bound)
              << (risk->test_risk ? ", test risk " + format_double(*risk->test_risk) : std::string()) << ".\n";
    }
    comment << "Run it: confgate replay DATA --config " << f.gate << ".yaml, or as node.gate.config.";
    OutputFile w(dir / (f.gate + ".yaml"));
    write_gate_config(f.config, comment.str(), w.stream());
    w.commit();
  }
}

// Per failure model and level: the gated composition with the lowest p95
// issued error beside the best always-execute + filter baseline.
// Of `rows` at one failure condition and level, the gated composition (a
// gate with a proxy) and the always-execute baseline lowest on `metric`.
template <typename Row>
std::pair<const Row*, const Row*> best_gated_and_baseline(const ExperimentResult& r, const std::vector<Row>& rows,
                                                          const std::string& condition, double level,
                                                          Summary Row::*metric) {
  const Row *gated = nullptr, *baseline = nullptr;
  for (const auto& row : rows) {
    if (row.condition != condition || std::fabs(row.level - level) > 1e-12 || !(row.*metric).mean) continue;
    const bool is_baseline = row.gate == r.baseline_gate;
    bool has_proxy = false;
    for (const auto& [gate, proxies] : r.gate_proxies) has_proxy = has_proxy || (gate == row.gate && !proxies.empty());
    if (!is_baseline && !has_proxy) continue;
    const Row*& best = is_baseline ? baseline : gated;
    if (!best || *(row.*metric).mean < *(best->*metric).mean) best = &row;
  }
  return {gated, baseline};
}

std::string verdict(const Summary& gated, const Summary& baseline) {
  if (gated.ci_hi && baseline.ci_lo && *gated.ci_hi < *baseline.ci_lo) return "**gate better**";
  if (gated.ci_lo && baseline.ci_hi && *baseline.ci_hi < *gated.ci_lo) return "**baseline better**";
  return "no difference at 95%";
}

// Trial-by-trial differences gated - baseline (the trials are paired: the
// same noise, episodes and bursts for both): their mean and 95% interval.
Summary paired_difference(const std::vector<double>& gated, const std::vector<double>& baseline) {
  std::vector<std::optional<double>> d;
  for (std::size_t i = 0; i < gated.size() && i < baseline.size(); ++i) d.push_back(gated[i] - baseline[i]);
  return summarize(d);
}

std::string baseline_label(const ExperimentResult& r, const std::string& policy) {
  const bool plain = std::find(r.policies.begin(), r.policies.end(), policy) != r.policies.end();
  return plain ? std::string("Always-execute, no filter") : "Always + " + policy;
}

// The failure conditions' levels in `rows`, by kind.
template <typename Row>
std::vector<std::pair<std::string, double>> failure_levels(const std::vector<Row>& rows) {
  std::vector<std::pair<std::string, double>> out;
  for (const char* condition : {"outlier_burst", "flip", "dropout", "occlusion"})
    for (const auto& row : rows)
      if (row.condition == condition &&
          std::find(out.begin(), out.end(), std::pair<std::string, double>{condition, row.level}) == out.end())
        out.emplace_back(condition, row.level);
  return out;
}

// Per failure model and level: the gated composition with the lowest p95
// issued error beside the best always-execute + filter baseline, open loop;
// then the closed loop's time more than 10 deg off.
std::string failure_table(const ExperimentResult& r) {
  std::ostringstream out;
  const auto open = failure_levels(r.rows);
  if (open.empty()) return {};
  out << "Bursts per second of each failure model (`experiment.perturbations`). The gated composition "
         "(any gate with a proxy, any policy) with the lowest p95 issued error against the always-execute "
         "+ filter baseline with the lowest; 95% intervals over trials. `results.csv` has every row.\n\n"
         "| Failure | Bursts/s | Best gated | p95 issued (deg) | MAE issued (deg) | Exec. (%) | Best baseline "
         "| p95 issued (deg) | MAE issued (deg) | Verdict |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [condition, level] : open) {
    const auto [gated, baseline] = best_gated_and_baseline(r, r.rows, condition, level, &ResultRow::p95_issued);
    if (!gated) continue;
    out << "| " << condition << " | " << format_double(level) << " | " << mode_name(gated->gate) << " + "
        << gated->policy << " | " << with_interval(gated->p95_issued, 3) << " | " << with_interval(gated->mae_issued, 3)
        << " | " << fixed(gated->exec_frac.mean.value_or(0) * 100, 1) << " | ";
    if (!baseline) {
      out << "n/a | | | |\n";
      continue;
    }
    out << baseline_label(r, baseline->policy) << " | " << with_interval(baseline->p95_issued, 3) << " | "
        << with_interval(baseline->mae_issued, 3) << " | " << verdict(gated->p95_issued, baseline->p95_issued)
        << " |\n";
  }
  const auto closed = failure_levels(r.closed_loop.rows);
  if (!closed.empty()) {
    out << "\nIn the closed loop (the vehicle steered by the command, the bursts drawn as the frames come): "
           "seconds per trial more than 10 deg off, the lowest gated composition against the lowest baseline "
           "(`closed_loop.csv` has align_max, time_over_20_s and the rest). Verdict: by the two intervals. "
           "Paired: the trial-by-trial difference from the best baseline [95%], and its verdict against every "
           "baseline (gate better: its difference from each is below 0 at 95%; the trials' own detours and "
           "occlusions, common to all, cancel).\n\n"
           "| Failure | Bursts/s | Best gated | > 10 deg (s) | max (deg) | Best baseline | > 10 deg (s) | max (deg) "
           "| Verdict | Paired difference (s) | Paired verdict |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& [condition, level] : closed) {
      const auto [gated, baseline] =
          best_gated_and_baseline(r, r.closed_loop.rows, condition, level, &ClosedLoopRow::time_over_10_s);
      if (!gated || !baseline) continue;
      const Summary difference = paired_difference(gated->time_over_10_s_by_trial, baseline->time_over_10_s_by_trial);
      bool better_than_each = true, worse_than_one = false;
      for (const auto& row : r.closed_loop.rows) {
        if (row.condition != condition || std::fabs(row.level - level) > 1e-12 || row.gate != r.baseline_gate) continue;
        const Summary d = paired_difference(gated->time_over_10_s_by_trial, row.time_over_10_s_by_trial);
        better_than_each = better_than_each && d.ci_hi && *d.ci_hi < 0.0;
        worse_than_one = worse_than_one || (d.ci_lo && *d.ci_lo > 0.0);
      }
      out << "| " << condition << " | " << format_double(level) << " | " << mode_name(gated->gate) << " + "
          << gated->policy << " | " << with_interval(gated->time_over_10_s, 2) << " | "
          << with_interval(gated->align_max, 1) << " | " << baseline_label(r, baseline->policy) << " | "
          << with_interval(baseline->time_over_10_s, 2) << " | " << with_interval(baseline->align_max, 1) << " | "
          << verdict(gated->time_over_10_s, baseline->time_over_10_s) << " | " << with_interval(difference, 2) << " | "
          << (better_than_each ? "**gate better**"
              : worse_than_one ? "**a baseline better**"
                               : "no difference at 95%")
          << " |\n";
    }
  }
  return out.str() + "\n";
}

std::string condition_table(const ExperimentResult& r, const std::string& condition, double level,
                            const std::string& policy, const std::string& title) {
  std::ostringstream out;
  out << "**" << title
      << "**\n\n| Mode | Execution Rate (%) | MAE Executed (deg) | MAE Issued (deg) | Mean Jerk (deg/step^2) |\n"
      << "|---|---|---|---|---|\n";
  const auto line = [&](const std::string& name, const ResultRow& row) {
    out << "| " << name << " | " << with_interval(row.exec_frac, 2, 100.0) << " | " << with_interval(row.mae_exec, 4)
        << " | " << with_interval(row.mae_issued, 4) << " | " << with_interval(row.mean_jerk, 4) << " |\n";
  };
  for (const auto& g : r.gates)
    if (const ResultRow* row = find(r, condition, level, g, policy)) line(mode_name(g), *row);
  for (const auto& b : r.baselines)
    if (const ResultRow* row = find(r, condition, level, r.baseline_gate, b.id))
      line(baseline_name(b, condition, level), *row);
  const ResultRow* any = find(r, condition, level, r.gates.front(), policy);
  if (any && any->trials > 1) out << "\nMean over " << any->trials << " trials [95% interval of the mean].\n";
  return out.str() + "\n";
}

const ClosedLoopRow* find_closed(const ExperimentResult& r, const std::string& condition, double level,
                                 const std::string& gate, const std::string& policy) {
  for (const auto& row : r.closed_loop.rows)
    if (row.condition == condition && row.gate == gate && row.policy == policy &&
        (condition == "clean" || std::fabs(row.level - level) < 1e-12))
      return &row;
  return nullptr;
}

std::string closed_loop_table(const ExperimentResult& r, const std::string& condition, double level,
                              const std::string& title) {
  std::ostringstream out;
  out << "**" << title << "**\n\n| Gate | Policy | Align MAE (deg) | Align RMSE (deg) | Align p95 (deg) | "
      << "Yaw rate RMS (deg/s) | Reversals | Re-align (s) |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : r.closed_loop.rows) {
    if (row.condition != condition || (condition != "clean" && std::fabs(row.level - level) > 1e-12)) continue;
    std::string policy = row.policy;
    for (const auto& b : r.baselines)
      if (b.id == row.policy)
        if (const BaselineChoice* c = b.at(condition, level))
          policy += " (" + b.parameter + " = " + format_double(c->value) + ")";
    out << "| " << mode_name(row.gate) << " | " << policy << " | " << with_interval(row.align_mae, 3) << " | "
        << with_interval(row.align_rmse, 3) << " | " << with_interval(row.align_p95, 3) << " | "
        << with_interval(row.yaw_rate_rms, 2) << " | " << with_interval(row.reversals, 1) << " | "
        << with_interval(row.realign_s, 2) << " |\n";
  }
  return out.str() + "\n";
}

}  // namespace

std::vector<std::string> protocol_findings(const ExperimentResult& r) {
  std::vector<std::string> out;
  char b[768];
  const TrainingOverlap& t = r.training;
  if (t.predictor.empty()) {
    out.push_back(
        "Predictor: theta_hat comes from the data; which rows trained its predictor is unknown, so "
        "overlap with calibration and test was not checked.");
  } else if (t.model.empty()) {
    out.push_back("Predictor `" + t.predictor +
                  "` has no model file (nothing fitted to data here): no training overlap to check.");
  } else if (!t.known) {
    out.push_back("Predictor model `" + t.model +
                  "` records no training data (not trained by `confgate train`?): overlap with calibration and "
                  "test was not checked.");
  } else if (t.calibration == 0 && t.test == 0) {
    std::snprintf(b, sizeof b,
                  "Predictor trained on `%s` (%llu rows), disjoint from this data: no calibration or test row is a "
                  "training row.",
                  t.data.c_str(), static_cast<unsigned long long>(t.rows));
    out.push_back(b);
  } else {
    std::snprintf(b, sizeof b,
                  "**WARNING: the predictor was trained on rows evaluated here**: %zu of %zu calibration rows and "
                  "%zu of %zu test rows are rows of its training data `%s`. Thresholds are then chosen, and results "
                  "measured, on predictions better than the predictor gives on unseen data; train on data disjoint "
                  "from both parts.",
                  t.calibration, r.calibration_frames, t.test, r.test_frames, t.data.c_str());
    out.push_back(b);
  }
  for (const auto& a : r.activity) {
    if (a.ready == 0 || a.failed > 0) continue;
    std::string users;
    for (const auto& g : r.gate_proxies)
      if (std::find(g.second.begin(), g.second.end(), a.proxy) != g.second.end())
        users += (users.empty() ? "" : ", ") + mode_name(g.first);
    std::string threshold;
    if (const auto v = r.calibration.value(a.proxy)) threshold = " (threshold " + format_double(*v) + ")";
    out.push_back("**Inactive proxy**: `" + a.proxy + "`" + threshold + " never fails on the clean test part (" +
                  std::to_string(a.ready) + " ready frames): it holds nothing there, in " +
                  (users.empty() ? std::string("no gate") : users) + ".");
  }
  for (const auto& group : r.identical_gates) {
    std::string names;
    for (const auto& g : group) names += (names.empty() ? "" : " = ") + mode_name(g);
    out.push_back("**Identical decisions**: " + names +
                  " EXECUTE and HOLD on exactly the same frames in every test run (clean and every perturbed "
                  "trial); their rows and lines coincide.");
  }
  if (!r.baselines.empty()) {
    std::string list, unmatched;
    for (const auto& x : r.baselines) {
      const BaselineChoice* clean = x.at("clean", 0);
      list += (list.empty() ? "" : "; ") + x.id + " " + x.parameter + " = " +
              (clean ? format_double(clean->value) : std::string("n/a")) + " clean";
      for (const auto& c : x.choices)
        if (!c.matched)
          unmatched += (unmatched.empty() ? "" : ", ") + x.id + " at " + c.condition + " " + format_double(c.level);
    }
    out.push_back(
        "Baselines (always-execute, then a filter on every frame): at each condition and level, each "
        "parameter is the least smoothing of its grid whose mean jerk on the calibration part, perturbed "
        "alike (one trial with a seed of its own), is at most that of " +
        r.baseline_reference + " there (results.json: baselines); " + list + "." +
        (unmatched.empty() ? "" : " Smoothness not reached within the grid (its strongest used): " + unmatched + "."));
  }
  return out;
}

std::vector<ClaimCheck> check_paper_claims(const ExperimentResult& r) {
  std::vector<ClaimCheck> out;
  const auto has = [&](const std::string& p) {
    for (const auto& x : r.policies)
      if (x == p) return true;
    return false;
  };
  if (!has("freeze") || !has("blend")) return out;
  char b[512];
  {  // identical gate decisions: the actions compared frame by frame, then what follows from them
    bool same = r.policy_dependent_gates.empty();
    for (const auto& row : r.rows) {
      if (row.policy != "freeze") continue;
      const ResultRow* other = find(r, row.condition, row.level, row.gate, "blend");
      if (!other || row.exec_frac.mean != other->exec_frac.mean || row.mae_exec.mean != other->mae_exec.mean)
        same = false;
    }
    std::string which;
    for (const auto& g : r.policy_dependent_gates) which += (which.empty() ? "" : ", ") + g;
    out.push_back(
        {"Under identical gate decisions, executed fraction and executed-only MAE are the same for freeze "
         "and blend",
         same,
         same            ? "every frame's action the same under every policy, and the two metrics equal in every row"
         : which.empty() ? "the metrics differ in some row"
                         : "actions differ between policies for gate(s) " + which});
  }
  if (has_gate(r, "always") && has_gate(r, "area") && has_gate(r, "stability") && has_gate(r, "full")) {
    // gated variants execute a cleaner subset than always-execute (clean condition)
    const ResultRow* always = find(r, "clean", 0, "always", "freeze");
    bool all = always && always->mae_exec.mean;
    std::string evidence = "clean: always " + fixed(always ? always->mae_exec.mean : std::nullopt, 4);
    for (const char* g : {"area", "stability", "full"}) {
      const ResultRow* row = find(r, "clean", 0, g, "freeze");
      all = all && row && row->mae_exec.mean && *row->mae_exec.mean < *always->mae_exec.mean;
      evidence += std::string(", ") + g + " " + fixed(row ? row->mae_exec.mean : std::nullopt, 4);
    }
    out.push_back({"Gated variants have a lower executed-only MAE than always-execute (clean)", all, evidence});
  }
  const double top = max_level(r, "centroid");
  if (top > 0) {
    const ResultRow* always = find(r, "centroid", top, "always", "freeze");
    for (const char* g : {"stability", "full"}) {
      const ResultRow* fr = find(r, "centroid", top, g, "freeze");
      const ResultRow* bl = find(r, "centroid", top, g, "blend");
      if (!always || !fr || !bl) continue;
      const double e = fr->exec_frac.mean.value_or(1), mf = *fr->mae_issued.mean, mb = *bl->mae_issued.mean,
                   ma = *always->mae_issued.mean;
      std::snprintf(b, sizeof b, "exec_frac %.4f; issued MAE freeze %.4f vs always %.4f; blend %.4f", e, mf, ma, mb);
      out.push_back({std::string("Highest centroid noise, ") + g + ": executes rarely (< 10%)", e < 0.10, b});
      out.push_back(
          {std::string("Highest centroid noise, ") + g + ": freeze's issued MAE far above always-execute's (> 2x)",
           mf > 2.0 * ma, b});
      out.push_back({std::string("Highest centroid noise, ") + g + ": blend's issued MAE far below freeze's (< 0.5x)",
                     mb < 0.5 * mf, b});
      // Not the paper's claim but the question behind it: is blend more than a low-pass filter?
      if (!r.baselines.empty()) {
        bool below_all = true;
        std::string evidence = "blend " + fixed(mb, 4) + " at jerk " + fixed(bl->mean_jerk.mean, 4);
        for (const auto& x : r.baselines) {
          const ResultRow* row = find(r, "centroid", top, r.baseline_gate, x.id);
          if (!row || !row->mae_issued.mean) continue;
          below_all = below_all && mb < *row->mae_issued.mean;
          evidence += "; " + x.id + " " + fixed(row->mae_issued.mean, 4) + " at jerk " + fixed(row->mean_jerk.mean, 4);
        }
        out.push_back({std::string("Highest centroid noise, ") + g +
                           ": blend's issued MAE below every always-execute + filter baseline of equal calibration "
                           "smoothness",
                       below_all, evidence});
      }
    }
  }
  // Closed loop: does the vehicle end up better aligned, not only the command stream?
  if (r.closed_loop.ran && top > 0 && has_gate(r, "always") && has_gate(r, "full")) {
    const ClosedLoopRow* always = find_closed(r, "centroid", top, "always", "freeze");
    const ClosedLoopRow* fr = find_closed(r, "centroid", top, "full", "freeze");
    const ClosedLoopRow* bl = find_closed(r, "centroid", top, "full", "blend");
    if (always && fr && bl && always->align_mae.mean && fr->align_mae.mean && bl->align_mae.mean) {
      std::string evidence = "align MAE: always " + fixed(always->align_mae.mean, 3) + ", full/freeze " +
                             fixed(fr->align_mae.mean, 3) + ", full/blend " + fixed(bl->align_mae.mean, 3);
      bool below_baselines = true;
      for (const auto& x : r.baselines)
        if (const ClosedLoopRow* row = find_closed(r, "centroid", top, r.baseline_gate, x.id);
            row && row->align_mae.mean) {
          below_baselines = below_baselines && *bl->align_mae.mean < *row->align_mae.mean;
          evidence += ", " + x.id + " " + fixed(row->align_mae.mean, 3);
        }
      out.push_back(
          {"Closed loop, highest centroid noise: full gate + blend aligns the vehicle better than "
           "always-execute",
           *bl->align_mae.mean < *always->align_mae.mean, evidence});
      out.push_back({"Closed loop, highest centroid noise: full gate + blend aligns better than full gate + freeze",
                     *bl->align_mae.mean < *fr->align_mae.mean, evidence});
      if (!r.baselines.empty())
        out.push_back(
            {"Closed loop, highest centroid noise: full gate + blend aligns better than every "
             "always-execute + filter baseline",
             below_baselines, evidence});
    }
  }
  return out;
}

void write_experiment(const ExperimentResult& r, const ExperimentConfig& cfg, const fs::path& dir) {
  fs::create_directories(dir);
  const std::vector<std::string> findings = protocol_findings(r);  // results.json and report.md
  static const char* metric_names[] = {"exec_frac", "mae_exec",  "mae_issued", "mean_jerk",
                                       "mae_pred",  "rmse_pred", "p95_issued"};
  const auto summaries = [](const ResultRow& row) {
    return std::array<const Summary*, 7>{&row.exec_frac, &row.mae_exec,  &row.mae_issued, &row.mean_jerk,
                                         &row.mae_pred,  &row.rmse_pred, &row.p95_issued};
  };
  write_field_gates(r, cfg, dir / "gates");
  {
    OutputFile w(dir / "results.csv");
    auto& out = w.stream();
    out << "condition,level,gate,policy,trials";
    for (const char* m : metric_names) out << "," << m;
    for (const char* m : metric_names) out << "," << m << "_ci_lo," << m << "_ci_hi";
    out << ",mae_exec_trials\n";
    for (const auto& row : r.rows) {
      out << row.condition << "," << format_double(row.level) << "," << row.gate << "," << row.policy << ","
          << row.trials;
      for (const Summary* s : summaries(row)) out << "," << num(s->mean);
      for (const Summary* s : summaries(row)) out << "," << num(s->ci_lo) << "," << num(s->ci_hi);
      out << "," << row.mae_exec.defined << "\n";
    }
    w.commit();
  }
  {
    const auto value = [](const std::optional<double>& v) {
      return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json();
    };
    nlohmann::ordered_json thresholds = nlohmann::ordered_json::object();
    for (const auto& t : r.calibration.thresholds)
      thresholds[t.proxy] = {{"parameter", t.parameter},
                             {"value", t.value},
                             {"calibrated", t.calibrated},
                             {"calibrated_on", t.calibrated_on.empty() ? nlohmann::ordered_json()
                                                                       : nlohmann::ordered_json(t.calibrated_on)}};
    nlohmann::ordered_json stages = nlohmann::ordered_json::array();
    for (const auto& st : r.calibration.stages) {
      nlohmann::ordered_json swept = nlohmann::ordered_json::array();
      for (std::size_t i : st.swept) swept.push_back(r.calibration.thresholds[i].proxy);
      stages.push_back({{"gate", st.gate}, {"swept", swept}, {"grid_points", st.grid_points}, {"how", st.how}});
    }
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (const auto& row : r.rows) {
      nlohmann::ordered_json j{{"condition", row.condition},
                               {"level", row.level},
                               {"gate", row.gate},
                               {"policy", row.policy},
                               {"trials", row.trials}};
      const auto s = summaries(row);
      for (int m = 0; m < 7; ++m) {
        j[metric_names[m]] = value(s[m]->mean);
        j[std::string(metric_names[m]) + "_ci"] = {value(s[m]->ci_lo), value(s[m]->ci_hi)};
      }
      rows.push_back(std::move(j));
    }
    nlohmann::ordered_json baselines = nlohmann::ordered_json::array();
    for (const auto& b : r.baselines) {
      nlohmann::ordered_json choices = nlohmann::ordered_json::array();
      for (const auto& c : b.choices)
        choices.push_back({{"condition", c.condition},
                           {"level", c.level},
                           {"value", c.value},
                           {"calibration_jerk", value(c.calibration_jerk)},
                           {"reference_jerk", value(c.reference_jerk)},
                           {"matched", c.matched}});
      baselines.push_back({{"id", b.id}, {"plugin", b.class_name}, {"parameter", b.parameter}, {"choices", choices}});
    }
    nlohmann::ordered_json activity = nlohmann::ordered_json::array();
    for (const auto& a : r.activity)
      activity.push_back({{"proxy", a.proxy}, {"frames", a.frames}, {"ready", a.ready}, {"failed", a.failed}});
    const nlohmann::ordered_json results{{"data", r.data},
                                         {"calibration_frames", r.calibration_frames},
                                         {"streams", r.streams},
                                         {"test_frames", r.test_frames},
                                         {"thresholds", thresholds},
                                         {"calibration_gate", r.calibration.gate},
                                         {"calibration_stages", stages},
                                         {"series_gate", r.series_gate},
                                         {"threshold_selection", r.calibration.how},
                                         {"risk", risk_json(r.calibration)},
                                         {"seed", cfg.seed},
                                         {"gates", r.gates},
                                         {"policies", r.policies},
                                         {"training",
                                          {{"known", r.training.known},
                                           {"model", r.training.model},
                                           {"data", r.training.data},
                                           {"rows", r.training.rows},
                                           {"calibration_rows_in_training", r.training.calibration},
                                           {"test_rows_in_training", r.training.test}}},
                                         {"baselines", baselines},
                                         {"baseline_reference", r.baseline_reference},
                                         {"proxy_activity", activity},
                                         {"identical_gates", r.identical_gates},
                                         {"findings", findings},
                                         {"closed_loop_trajectory_condition", r.closed_loop.trajectory_condition},
                                         {"rows", rows}};
    OutputFile w(dir / "results.json");
    w.stream() << results.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) << "\n";
    w.commit();
  }
  {
    OutputFile w(dir / "calibration.csv");
    auto& out = w.stream();
    // One column per swept threshold: its parameter's name, or proxy.parameter when two share it.
    const auto& c = r.calibration;
    std::vector<double> chosen;
    for (std::size_t i : c.swept) {
      const auto& t = c.thresholds[i];
      bool shared = false;
      for (std::size_t j : c.swept) shared |= j != i && c.thresholds[j].parameter == t.parameter;
      out << (shared ? t.proxy + "." + t.parameter : t.parameter) << ",";
      chosen.push_back(t.value);
    }
    out << "exec_frac,mae_exec,mean_jerk,pareto,chosen\n";
    for (const auto& p : c.grid) {
      for (double v : p.thresholds) out << format_double(v) << ",";
      out << format_double(p.exec_frac) << "," << num(p.mae_exec) << "," << num(p.mean_jerk) << ","
          << (p.pareto ? 1 : 0) << "," << (p.thresholds == chosen ? 1 : 0) << "\n";
    }
    w.commit();
  }
  {
    OutputFile w(dir / "timeseries.csv");
    auto& out = w.stream();
    out << "condition,level,frame,theta_gt,theta_hat,hold";
    for (const auto& p : r.policies) out << ",u_" << p;
    out << "\n";
    for (const auto& ts : r.series)
      for (std::size_t i = 0; i < ts.frame.size(); ++i) {
        out << ts.condition << "," << format_double(ts.level) << "," << ts.frame[i] << ","
            << format_double(ts.theta_gt[i]) << "," << format_double(ts.theta_hat[i]) << "," << ts.hold[i];
        for (const auto& u : ts.command) out << "," << format_double(u[i]);
        out << "\n";
      }
    w.commit();
  }
  if (r.closed_loop.ran) {
    static const char* names[] = {"align_mae", "align_rmse", "align_p95",      "yaw_rate_rms",  "reversals",
                                  "realign_s", "align_max",  "time_over_10_s", "time_over_20_s"};
    OutputFile w(dir / "closed_loop.csv");
    auto& out = w.stream();
    out << "condition,level,gate,policy";
    for (const char* n : names) out << "," << n;
    out << ",trials";
    for (const char* n : names) out << "," << n << "_ci_lo," << n << "_ci_hi";
    out << "\n";
    for (const auto& row : r.closed_loop.rows) {
      const Summary* v[] = {&row.align_mae, &row.align_rmse, &row.align_p95,      &row.yaw_rate_rms,  &row.reversals,
                            &row.realign_s, &row.align_max,  &row.time_over_10_s, &row.time_over_20_s};
      out << row.condition << "," << format_double(row.level) << "," << row.gate << "," << row.policy;
      for (const Summary* x : v) out << "," << num(x->mean);
      out << "," << row.trials;
      for (const Summary* x : v) out << "," << num(x->ci_lo) << "," << num(x->ci_hi);
      out << "\n";
    }
    w.commit();
    OutputFile t(dir / "closed_loop_trajectories.csv");
    auto& tout = t.stream();
    tout << "gate,policy,step,x,y,yaw,truth,command,disturbed\n";
    for (const auto& tr : r.closed_loop.trajectories)
      for (std::size_t i = 0; i < tr.x.size(); ++i)
        tout << tr.gate << "," << tr.policy << "," << i << "," << format_double(tr.x[i]) << ","
             << format_double(tr.y[i]) << "," << format_double(tr.yaw[i]) << "," << format_double(tr.truth[i]) << ","
             << num(std::isfinite(tr.command[i]) ? std::optional<double>(tr.command[i]) : std::nullopt) << ","
             << tr.disturbed[i] << "\n";
    t.commit();
  }
  std::ostringstream tables;
  const double c = max_level(r, "centroid"), a = max_level(r, "area");
  for (const auto& p : r.policies) tables << condition_table(r, "clean", 0, p, "Clean sequence, " + p + " HOLD policy");
  for (const auto& p : r.policies) {
    if (c > 0)
      tables << condition_table(r, "centroid", c, p,
                                p + " at the highest centroid noise (sigma_c = " + format_double(c) + ")");
    if (a > 0)
      tables << condition_table(r, "area", a, p, p + " at the highest area noise (sigma_a = " + format_double(a) + ")");
  }
  if (r.policies.size() >= 2 && (c > 0 || a > 0)) {
    std::string versus;
    for (const auto& p : r.policies) versus += (versus.empty() ? "" : " vs ") + p;
    tables << "**" << versus << " at the highest perturbation levels**\n\n"
           << "| Condition | Mode | Execution Rate (%) | MAE Exec. Only (deg) |";
    for (const auto& p : r.policies) tables << " MAE Issued " << p << " (deg) |";
    tables << "\n|---|---|---|---|";
    for (std::size_t i = 0; i < r.policies.size(); ++i) tables << "---|";
    tables << "\n";
    for (const auto& [cond, level, label] : {std::tuple{std::string("centroid"), c, std::string("sigma_c = ")},
                                             std::tuple{std::string("area"), a, std::string("sigma_a = ")}}) {
      if (level <= 0) continue;
      for (const auto& g : r.gates) {
        if (g == "always") continue;  // nothing is held: every policy issues the same
        const ResultRow* f = find(r, cond, level, g, r.policies.front());
        if (!f) continue;
        tables << "| " << label << format_double(level) << " | " << mode_name(g) << " | "
               << (f->exec_frac.mean ? fixed(*f->exec_frac.mean * 100.0, 2) : "n/a") << " | "
               << fixed(f->mae_exec.mean, 4) << " |";
        for (const auto& p : r.policies) {
          const ResultRow* row = find(r, cond, level, g, p);
          tables << " " << fixed(row ? row->mae_issued.mean : std::nullopt, 4) << " |";
        }
        tables << "\n";
      }
    }
    tables << "\n";
  }
  {
    OutputFile w(dir / "tables.md");
    w.stream() << tables.str();
    w.commit();
  }
  {
    OutputFile w(dir / "report.md");
    auto& out = w.stream();
    char b[512];
    out << "# confgate evaluation report\n\n";
    out << "- data: `" << r.data << "` (" << r.streams << " stream" << (r.streams == 1 ? "" : "s") << ")\n";
    std::snprintf(b, sizeof b,
                  "- ordered split: %zu calibration frames (first %.0f%% of each stream), %zu test frames\n",
                  r.calibration_frames, cfg.calibration_fraction * 100.0, r.test_frames);
    out << b;
    out << "- predictor: " << (cfg.predictor.empty() ? std::string("none (theta_hat from the data)") : cfg.predictor)
        << ", re-run on every perturbed frame\n";
    out << "- gates (every proxy must pass):";
    for (const auto& g : cfg.gates) {
      std::string list;
      for (const auto& id : g.proxies) list += (list.empty() ? "" : " + ") + id;
      out << (&g == &cfg.gates.front() ? " " : "; ") << mode_name(g.id) << " = " << (list.empty() ? "none" : list);
      if (g.debounce_frames != 1) out << ", debounce " << g.debounce_frames << " frames";
    }
    out << "\n- proxies:";
    for (const auto& p : cfg.proxies) out << (&p == &cfg.proxies.front() ? " " : "; ") << p.id << " = " << p.class_name;
    out << "\n- policies:";
    for (const auto& p : cfg.policies)
      out << (&p == &cfg.policies.front() ? " " : "; ") << p.id << " = " << p.class_name;
    out << "\n- thresholds:";
    for (const auto& t : r.calibration.thresholds)
      out << (&t == &r.calibration.thresholds.front() ? " " : ", ") << t.proxy << "." << t.parameter << " = "
          << format_double(t.value)
          << (t.calibrated ? " (calibrated on " + mode_name(t.calibrated_on) + ")" : std::string(" (fixed)"));
    out << " -- " << r.calibration.how;
    if (!r.calibration.gate.empty()) out << ", on gate " << mode_name(r.calibration.gate);
    out << "\n";
    out << "- Monte Carlo: " << cfg.trials << " trials per noise level, seed " << cfg.seed << "; intervals are 95% "
        << "confidence intervals of the mean over trials (results.csv)\n";
    std::snprintf(b, sizeof b, "- run time: %.1f s on %u threads\n\n", r.seconds, r.threads);
    out << b;
    out << "## Protocol checks\n\n";
    for (const auto& f : findings) out << "- " << f << "\n";
    out << "\n";
    out << "## Tables\n\n" << tables.str();
    if (const std::string failures = failure_table(r); !failures.empty()) out << "## Failure models\n\n" << failures;
    out << "## Closed loop\n\n";
    if (!r.closed_loop.ran) {
      out << "Closed loop " << r.closed_loop.note << ".\n\n";
    } else {
      const auto& p = r.closed_loop;
      out << "The UGV is steered by the issued command: its yaw follows the command through a first-order lag "
          << "(tau = " << format_double(cfg.closed_loop.vehicle.yaw_time_constant_s) << " s) at most "
          << format_double(cfg.closed_loop.vehicle.max_yaw_rate_deg_s) << " deg/s, and it drives on along its yaw at "
          << "the scenario's speed; what the camera sees next and the true bearing follow from that. ";
      const PathSettings& path = cfg.closed_loop.path;
      if (path.kind == "turns")
        out << "The UAV flies to hold the UGV at a target bearing that turns every " << format_double(path.turn_every_s)
            << " s to a new offset of up to " << format_double(path.max_offset_deg)
            << " deg on the other side of the camera's axis, at " << format_double(path.turn_rate_deg_s)
            << " deg/s, with a position lag of " << format_double(path.follow_time_constant_s)
            << " s; so the UGV drives a path with turns. ";
      else
        out << "The UAV hovers: the UGV drives along the line of sight. ";
      out << p.note << " (" << p.frames_per_trial << " frames each), aligned at the start; the same detector noise and "
          << "episodes for every composition within a trial. Re-align: seconds from the end of a disturbance "
          << "(occlusion, detour, no box) that left the heading more than "
          << format_double(cfg.closed_loop.realign_deg)
          << " deg off until it is within that again (censored at the trial's end; n/a: no such disturbance). "
          << "Intervals: 95% over trials, which start at different points of the tour (comparisons within a "
          << "trial are paired and tighter). All rows: `closed_loop.csv`.\n\n";
      out << closed_loop_table(r, "clean", 0, "Closed loop, clean");
      if (c > 0) out << closed_loop_table(r, "centroid", c, "Closed loop, sigma_c = " + format_double(c));
      if (a > 0) out << closed_loop_table(r, "area", a, "Closed loop, sigma_a = " + format_double(a));
    }
    out << "## Figures\n\n";
    std::vector<std::pair<std::string, std::string>> figures;
    if (!r.calibration.grid.empty())
      figures.emplace_back("calibration.png",
                           "Calibration grid: executed fraction vs executed-only MAE, Pareto front, chosen point");
    for (const auto& [cond, level] : {std::pair{std::string("centroid"), c}, std::pair{std::string("area"), a}})
      if (level > 0)
        for (const auto& p : r.policies)
          figures.emplace_back(cond + "_" + p + ".png", (cond == "centroid" ? "Centroid" : "Area") +
                                                            std::string(" perturbation, ") + p + " HOLD policy");
    figures.emplace_back("timeseries.png",
                         "Ground truth, prediction and issued command (" + mode_name(r.series_gate) + "), HOLD shaded");
    figures.emplace_back("tradeoff.png",
                         "Issued-command MAE against mean jerk, every gate x policy and baseline, per noise level "
                         "(Pareto front joined)");
    if (r.closed_loop.ran) {
      figures.emplace_back("closed_loop_trajectories.png", "Closed loop, " + r.closed_loop.trajectory_condition +
                                                               ", first trial: paths and heading error");
      figures.emplace_back("closed_loop_sweeps.png", "Closed loop: alignment MAE and yaw-rate effort against noise");
    }
    for (const auto& [file, caption] : figures)
      out << "### " << caption << "\n\n![" << caption << "](" << file << ")\n\n";
    out << "## The paper's claims on this data\n\n| claim | holds | evidence |\n|---|---|---|\n";
    for (const auto& c2 : check_paper_claims(r))
      out << "| " << c2.claim << " | " << (c2.holds ? "yes" : "**no**") << " | " << c2.evidence << " |\n";
    out << "\nCalibration grid: `calibration.csv`; every row with intervals: `results.csv` / `results.json`; the\n"
           "time-series window: `timeseries.csv`.\n";
    w.commit();
  }
}

std::string plot_experiment(const fs::path& dir) {
  fs::path script = data_directory() / "scripts" / "plot_eval.py";
  if (data_directory().empty() || !fs::exists(script))
    return "plot script share/confgate/scripts/plot_eval.py not found";
  // Debian's interpreter has python3-matplotlib; a PATH python3 may not.
  const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string command = python + " '" + script.string() + "' '" + dir.string() + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return "cannot start python3";
  std::string output;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe)) output += buffer;
  const int status = pclose(pipe);
  if (status != 0) {
    // Name matplotlib only when it is what is missing; otherwise the script's own words.
    if (output.find("No module named 'matplotlib'") != std::string::npos)
      return "plotting needs python3-matplotlib (apt install python3-matplotlib): " + output;
    return "plotting failed: " + output;
  }
  return "";
}

}  // namespace confgate::evaluation
