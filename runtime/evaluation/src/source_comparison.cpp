#include "confgate/evaluation/source_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>

#include "confgate/evaluation/eval_report.hpp"
#include "confgate/io/csv.hpp"
#include "confgate/io/output_file.hpp"

namespace confgate::evaluation {

using namespace confgate::core;
using namespace confgate::io;
namespace fs = std::filesystem;

namespace {

using RowKey = std::tuple<std::string, double, std::string, std::string>;  // condition, level, gate, policy

std::map<RowKey, const ResultRow*> index_rows(const ExperimentResult& r) {
  std::map<RowKey, const ResultRow*> out;
  for (const auto& row : r.rows)
    out[{row.condition, row.condition == "clean" ? 0.0 : row.level, row.gate, row.policy}] = &row;
  return out;
}

std::string cell(const std::optional<double>& v, int digits, double scale = 1.0) {
  if (!v) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, *v * scale);
  return b;
}

std::string csv_field(const std::string& text) {
  std::string out;
  append_csv_field(out, text);
  return out;
}

std::string csv_value(const std::optional<double>& v) { return v ? format_double(*v) : std::string(); }

double top_level(const ExperimentResult& r, const std::string& condition) {
  double m = 0;
  for (const auto& row : r.rows)
    if (row.condition == condition) m = std::max(m, row.level);
  return m;
}

// MAE of the prediction itself on the clean test part (the same for every row there).
std::optional<double> predictor_mae(const ExperimentResult& r) {
  for (const auto& row : r.rows)
    if (row.condition == "clean") return row.mae_pred.mean;
  return std::nullopt;
}

std::string thresholds_of(const ExperimentResult& r) {
  std::string out;
  for (const auto& t : r.calibration.thresholds)
    out += (out.empty() ? "" : ", ") + t.parameter + " = " + format_double(t.value) + (t.calibrated ? "" : " (fixed)");
  return out.empty() ? "none" : out;
}

std::string training_of(const SourceRun& s) {
  const TrainingOverlap& t = s.result.training;
  std::string text = s.training_rule.empty() ? std::string("as configured") : s.training_rule;
  if (t.known)
    text += "; " + std::to_string(t.rows) + " training rows, of them " + std::to_string(t.calibration) +
            " in calibration and " + std::to_string(t.test) + " in test";
  else
    text += "; training rows not recorded";
  return text;
}

}  // namespace

void write_source_comparison(const std::vector<SourceRun>& runs, const fs::path& dir) {
  fs::create_directories(dir);
  std::vector<std::map<RowKey, const ResultRow*>> rows;
  for (const auto& s : runs) rows.push_back(index_rows(s.result));
  {
    OutputFile w(dir / "sources.csv");
    auto& out = w.stream();
    out << "source,source_title,condition,level,gate,policy,trials,exec_frac,mae_exec,mae_issued,mean_jerk,mae_pred,"
           "exec_frac_ci_lo,exec_frac_ci_hi,mae_issued_ci_lo,mae_issued_ci_hi,mean_jerk_ci_lo,mean_jerk_ci_hi\n";
    for (const auto& s : runs)
      for (const auto& row : s.result.rows)
        out << (s.id.empty() ? "primary" : s.id) << "," << csv_field(s.title) << "," << row.condition << ","
            << format_double(row.level) << "," << row.gate << "," << row.policy << "," << row.trials << ","
            << csv_value(row.exec_frac.mean) << "," << csv_value(row.mae_exec.mean) << ","
            << csv_value(row.mae_issued.mean) << "," << csv_value(row.mean_jerk.mean) << ","
            << csv_value(row.mae_pred.mean) << "," << csv_value(row.exec_frac.ci_lo) << ","
            << csv_value(row.exec_frac.ci_hi) << "," << csv_value(row.mae_issued.ci_lo) << ","
            << csv_value(row.mae_issued.ci_hi) << "," << csv_value(row.mean_jerk.ci_lo) << ","
            << csv_value(row.mean_jerk.ci_hi) << "\n";
    w.commit();
  }
  OutputFile w(dir / "sources.md");
  auto& out = w.stream();
  out << "# The protocol on " << runs.size() << " data sources, side by side\n\n"
      << "Each source is split, calibrated and tested alike (the same gates, policies, baselines and noise levels); "
         "its predictor is trained on rows disjoint from both parts. Per source: `results.csv`, `report.md` and "
         "figures in its folder.\n\n";
  out << "| | ";
  for (const auto& s : runs) out << s.title << " | ";
  out << "\n|---|";
  for (std::size_t i = 0; i < runs.size(); ++i) out << "---|";
  out << "\n";
  const auto line = [&](const char* name, const auto& value_of) {
    out << "| " << name << " | ";
    for (const auto& s : runs) out << value_of(s) << " | ";
    out << "\n";
  };
  line("folder", [](const SourceRun& s) { return "`" + (s.id.empty() ? std::string(".") : s.id) + "/`"; });
  line("data", [](const SourceRun& s) { return "`" + fs::path(s.result.data).filename().string() + "`"; });
  line("streams", [](const SourceRun& s) { return std::to_string(s.result.streams); });
  line("calibration / test frames", [](const SourceRun& s) {
    return std::to_string(s.result.calibration_frames) + " / " + std::to_string(s.result.test_frames);
  });
  line("predictor trained on", [](const SourceRun& s) { return training_of(s); });
  line("predictor MAE, clean test (deg)", [](const SourceRun& s) { return cell(predictor_mae(s.result), 3); });
  line("thresholds", [](const SourceRun& s) { return thresholds_of(s.result); });
  line("closed loop", [](const SourceRun& s) {
    return s.result.closed_loop.ran ? std::string("ran (closed_loop.csv)") : s.result.closed_loop.note;
  });
  line("prepared", [](const SourceRun& s) {
    if (s.id.empty()) return std::string("given");
    return std::string(s.from_cache ? "from the cache" : "generated") + " in " + cell(s.prepare_seconds, 1) + " s";
  });
  out << "\n";

  // The clean test part and the highest level of each perturbation, every gate x policy and baseline.
  const ExperimentResult& first = runs.front().result;
  std::vector<std::pair<std::string, double>> conditions{{"clean", 0.0}};
  if (const double c = top_level(first, "centroid"); c > 0) conditions.emplace_back("centroid", c);
  if (const double a = top_level(first, "area"); a > 0) conditions.emplace_back("area", a);
  std::vector<std::pair<std::string, std::string>> lines;  // gate, policy in the first run's order
  for (const auto& row : first.rows)
    if (row.condition == "clean") lines.emplace_back(row.gate, row.policy);
  for (const auto& [condition, level] : conditions) {
    out << "## "
        << (condition == "clean" ? std::string("Clean test part")
                                 : "Highest " + condition + " noise (sigma " + format_double(level) + ")")
        << "\n\nPer source: execution rate (%), issued MAE (deg), mean jerk (deg/step^2); means over trials.\n\n"
        << "| gate | policy |";
    for (const auto& s : runs) out << " " << s.title << " |";
    out << "\n|---|---|";
    for (std::size_t i = 0; i < runs.size(); ++i) out << "---|";
    out << "\n";
    for (const auto& [gate, policy] : lines) {
      out << "| " << gate << " | " << policy << " |";
      for (std::size_t i = 0; i < runs.size(); ++i) {
        const auto it = rows[i].find({condition, level, gate, policy});
        if (it == rows[i].end()) {
          out << " n/a |";
          continue;
        }
        const ResultRow& r = *it->second;
        out << " " << cell(r.exec_frac.mean, 1, 100.0) << " · " << cell(r.mae_issued.mean, 3) << " · "
            << cell(r.mean_jerk.mean, 3) << " |";
      }
      out << "\n";
    }
    out << "\n";
  }

  // The paper's claims, per source.
  std::vector<std::vector<ClaimCheck>> claims;
  for (const auto& s : runs) claims.push_back(check_paper_claims(s.result));
  std::vector<std::string> names;
  for (const auto& list : claims)
    for (const auto& c : list)
      if (std::find(names.begin(), names.end(), c.claim) == names.end()) names.push_back(c.claim);
  if (!names.empty()) {
    out << "## The paper's claims\n\n| claim |";
    for (const auto& s : runs) out << " " << s.title << " |";
    out << "\n|---|";
    for (std::size_t i = 0; i < runs.size(); ++i) out << "---|";
    out << "\n";
    for (const auto& name : names) {
      out << "| " << name << " |";
      for (const auto& list : claims) {
        const auto it = std::find_if(list.begin(), list.end(), [&](const ClaimCheck& c) { return c.claim == name; });
        out << " " << (it == list.end() ? "n/a" : it->holds ? "holds" : "**fails**") << " |";
      }
      out << "\n";
    }
    out << "\nEvidence for each: the source's `report.md`.\n\n";
  }
  out << "## Protocol flags\n\n";
  for (const auto& s : runs) {
    out << "**" << s.title << "**\n\n";
    bool any = false;
    for (const auto& f : protocol_findings(s.result))
      if (f.rfind("**", 0) == 0) {
        out << "- " << f << "\n";
        any = true;
      }
    if (!any) out << "- none\n";
    out << "\n";
  }
  w.commit();
}

}  // namespace confgate::evaluation
