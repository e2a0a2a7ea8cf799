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

namespace confgate::runtime {
namespace fs = std::filesystem;

namespace {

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

std::string condition_table(const ExperimentResult& r, const std::string& condition, double level,
                            const std::string& policy, const std::string& title) {
  std::ostringstream out;
  out << "**" << title
      << "**\n\n| Mode | Execution Rate (%) | MAE Executed (deg) | MAE Issued (deg) | Mean Jerk (deg/step^2) |\n"
      << "|---|---|---|---|---|\n";
  for (const auto& g : r.gates) {
    const ResultRow* row = find(r, condition, level, g, policy);
    if (!row) continue;
    out << "| " << mode_name(g) << " | " << (row->exec_frac.mean ? fixed(*row->exec_frac.mean * 100.0, 2) : "n/a")
        << " | " << fixed(row->mae_exec.mean, 6) << " | " << fixed(row->mae_issued.mean, 6) << " | "
        << fixed(row->mean_jerk.mean, 6) << " |\n";
  }
  return out.str() + "\n";
}

}  // namespace

std::vector<ClaimCheck> check_paper_claims(const ExperimentResult& r) {
  std::vector<ClaimCheck> out;
  const auto has = [&](const std::string& p) {
    for (const auto& x : r.policies)
      if (x == p) return true;
    return false;
  };
  if (!has("freeze") || !has("blend")) return out;
  char b[512];
  {  // identical gate decisions
    bool same = true;
    for (const auto& row : r.rows) {
      if (row.policy != "freeze") continue;
      const ResultRow* other = find(r, row.condition, row.level, row.gate, "blend");
      if (!other || row.exec_frac.mean != other->exec_frac.mean || row.mae_exec.mean != other->mae_exec.mean)
        same = false;
    }
    out.push_back(
        {"Under identical gate decisions, executed fraction and executed-only MAE are the same for freeze "
         "and blend",
         same, same ? "equal in every row" : "differ in some row"});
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
    }
  }
  return out;
}

void write_experiment(const ExperimentResult& r, const ExperimentConfig& cfg, const fs::path& dir) {
  fs::create_directories(dir);
  static const char* metric_names[] = {"exec_frac", "mae_exec", "mae_issued", "mean_jerk", "mae_pred", "rmse_pred"};
  const auto summaries = [](const ResultRow& row) {
    return std::array<const Summary*, 6>{&row.exec_frac, &row.mae_exec, &row.mae_issued,
                                         &row.mean_jerk, &row.mae_pred, &row.rmse_pred};
  };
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
      thresholds[t.proxy] = {{"parameter", t.parameter}, {"value", t.value}, {"calibrated", t.calibrated}};
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (const auto& row : r.rows) {
      nlohmann::ordered_json j{{"condition", row.condition},
                               {"level", row.level},
                               {"gate", row.gate},
                               {"policy", row.policy},
                               {"trials", row.trials}};
      const auto s = summaries(row);
      for (int m = 0; m < 6; ++m) {
        j[metric_names[m]] = value(s[m]->mean);
        j[std::string(metric_names[m]) + "_ci"] = {value(s[m]->ci_lo), value(s[m]->ci_hi)};
      }
      rows.push_back(std::move(j));
    }
    const nlohmann::ordered_json results{{"data", r.data},
                                         {"calibration_frames", r.calibration_frames},
                                         {"test_frames", r.test_frames},
                                         {"thresholds", thresholds},
                                         {"calibration_gate", r.calibration.gate},
                                         {"series_gate", r.series_gate},
                                         {"threshold_selection", r.calibration.how},
                                         {"seed", cfg.seed},
                                         {"gates", r.gates},
                                         {"policies", r.policies},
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
          << format_double(t.value) << (t.calibrated ? " (calibrated)" : " (fixed)");
    out << " -- " << r.calibration.how;
    if (!r.calibration.gate.empty()) out << ", on gate " << mode_name(r.calibration.gate);
    out << "\n";
    out << "- Monte Carlo: " << cfg.trials << " trials per noise level, seed " << cfg.seed << "; intervals are 95% "
        << "confidence intervals of the mean over trials (results.csv)\n";
    std::snprintf(b, sizeof b, "- run time: %.1f s on %u threads\n\n", r.seconds, r.threads);
    out << b;
    out << "## Tables\n\n" << tables.str();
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
  if (status != 0) return "plotting failed (python3 with python3-matplotlib needed): " + output;
  return "";
}

}  // namespace confgate::runtime
