#include "confgate/io/replay.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "confgate/core/gate_builder.hpp"
#include "confgate/io/csv.hpp"

namespace confgate::runtime {

ReplayOutcome run_replay(const ReplayInput& input, PluginLoader& loader, const GateConfig& config,
                         const ReplayOptions& options) {
  GateCoreOptions core_options;
  core_options.limits = options.limits;
  core_options.limits.ground_truth_required = input.has_ground_truth;
  core_options.naming = FieldNaming::kReplayCsv;
  core_options.prediction_required = true;

  ReplayOutcome out;
  out.decisions.resize(input.rows.size());
  out.rejection_of_row.assign(input.rows.size(), SampleRejection::kNone);
  // Gather each stream's rows: each stream has its own gate, fed in order.
  std::vector<std::vector<std::size_t>> rows_of_stream(input.streams.size());
  for (std::size_t r = 0; r < input.rows.size(); ++r) rows_of_stream[input.stream_of_row[r]].push_back(r);

  std::vector<MetricsAccumulator> accumulators(input.streams.size());
  std::size_t proxies = 0;
  for (std::size_t s = 0; s < input.streams.size(); ++s) {
    GateCore core(build_engine(loader, config), nullptr, core_options);
    Escalator escalator(options.escalation);
    if (s == 0) {
      const DecisionEngine& engine = core.engine();
      proxies = engine.proxy_count();
      for (std::size_t i = 0; i < proxies; ++i) {
        out.proxy_ids.push_back(engine.proxy(i).id);
        out.proxy_classes.push_back(engine.proxy(i).class_name);
      }
      out.policy_class = engine.policy_class();
      out.proxy_values.assign(input.rows.size() * proxies, std::numeric_limits<double>::quiet_NaN());
    }
    for (std::size_t r : rows_of_stream[s]) {
      const Sample sample = sample_of_row(input, r);
      // Replay's only clock is the capture stamp (staleness never applies).
      const GateClock clock{sample.stamp, std::numeric_limits<double>::quiet_NaN()};
      const bool empty_frame = !input.no_detection.empty() && input.no_detection[r];
      GateOutput o =
          empty_frame ? core.on_no_detection(sample.sequence, sample.stamp, clock) : core.on_sample(sample, clock);
      escalator.apply(o, sample.stamp);
      out.decisions[r] = o.decision;
      if (o.judged) {
        const auto verdicts = core.engine().verdicts();
        for (std::size_t i = 0; i < proxies; ++i) out.proxy_values[r * proxies + i] = verdicts[i].value;
      }
      if (!o.rejection.ok()) {
        out.rejection_of_row[r] = o.rejection.reason;
        ++out.rejected;
        if (out.first_rejections.size() < 20)
          out.first_rejections.push_back({input.line_of_row[r], o.rejection.reason, core.last_error()});
      }
      // Rejected samples and rows without a command are issued, not scored.
      if (o.judged && o.decision.has_command)
        accumulators[s].add(o.prediction, input.theta_gt[r], o.decision.command, o.decision.action == Action::kExecute);
    }
    out.skipped_frames += core.counters().skipped_sequences;
  }
  MetricsAccumulator pooled;
  for (const auto& a : accumulators) {
    out.stream_metrics.push_back(a.result());
    pooled.merge(a);
  }
  out.metrics = pooled.result();
  return out;
}

namespace {
std::string number_or_empty(double v) { return std::isnan(v) ? std::string() : format_double(v); }

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
}  // namespace

void write_decisions_csv(const std::filesystem::path& file, const ReplayInput& input, const ReplayOutcome& outcome) {
  const std::size_t proxies = outcome.proxy_ids.size();
  std::size_t sigma_index = proxies;  // the stability proxy's value is the sigma column
  for (std::size_t i = 0; i < proxies; ++i)
    if (outcome.proxy_classes[i] == kStabilityProxyClass) {
      sigma_index = i;
      break;
    }

  OutputFile writer(file);
  std::ostream& out = writer.stream();
  out << "frame,theta_hat,theta_gt,area,sigma,action,hold_count,u,stream,failed,reason,rejection";
  for (const auto& id : outcome.proxy_ids) out << "," << csv_field("proxy." + id);
  out << "\n";
  std::string line;
  for (std::size_t r = 0; r < input.rows.size(); ++r) {
    const auto& obs = input.rows[r];
    const Decision& d = outcome.decisions[r];
    const double* values = outcome.proxy_values.data() + r * proxies;
    line.clear();
    line += std::to_string(obs.frame) + ",";
    line += number_or_empty(obs.theta_hat) + ",";
    line += number_or_empty(input.theta_gt[r]) + ",";
    line += format_double(obs.area) + ",";
    line += (sigma_index < proxies ? number_or_empty(values[sigma_index]) : std::string()) + ",";
    line += action_name(d.action);
    line += "," + std::to_string(d.hold_count) + "," + (d.has_command ? format_double(d.command) : std::string()) + ",";
    line += csv_field(input.streams[input.stream_of_row[r]]) + ",";
    std::string failed;
    for (std::size_t i = 0; i < proxies; ++i)
      if (d.failed_mask & (1u << i)) failed += (failed.empty() ? "" : "|") + outcome.proxy_ids[i];
    line += csv_field(failed);
    line += std::string(",") + reason_name(d.reason) + ",";
    const SampleRejection rejection = outcome.rejection_of_row[r];
    if (rejection != SampleRejection::kNone) line += sample_rejection_key(rejection);
    for (std::size_t i = 0; i < proxies; ++i) line += "," + number_or_empty(values[i]);
    out << line << "\n";
  }
  writer.commit();
}

std::string metrics_json(const Metrics& m) {
  const auto value = [](const std::optional<double>& v) {
    return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json();
  };
  return nlohmann::ordered_json{{"frames", m.frames},
                                {"exec_frac", value(m.exec_frac)},
                                {"mae_exec", value(m.mae_exec)},
                                {"mae_issued", value(m.mae_issued)},
                                {"mean_jerk", value(m.mean_jerk)},
                                {"mae_pred", value(m.mae_pred)},
                                {"rmse_pred", value(m.rmse_pred)}}
      .dump();
}

void write_metrics_json(const std::filesystem::path& file, const Metrics& metrics) {
  OutputFile writer(file);
  writer.stream() << metrics_json(metrics) << "\n";
  writer.commit();
}

std::string format_metrics_table(const ReplayInput& input, const ReplayOutcome& outcome) {
  const auto cell = [](const std::optional<double>& v, int digits) {
    if (!v) return std::string("n/a");
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%.*f", digits, *v);
    return std::string(buffer);
  };
  std::ostringstream out;
  const auto row = [&](const std::string& name, const Metrics& m) {
    char buffer[256];
    std::snprintf(buffer, sizeof buffer, "%-16s %8llu %9s %10s %11s %10s %10s %10s\n", name.c_str(),
                  static_cast<unsigned long long>(m.frames), cell(m.exec_frac, 4).c_str(), cell(m.mae_exec, 6).c_str(),
                  cell(m.mae_issued, 6).c_str(), cell(m.mean_jerk, 6).c_str(), cell(m.mae_pred, 6).c_str(),
                  cell(m.rmse_pred, 6).c_str());
    out << buffer;
  };
  out << "stream             frames exec_frac   mae_exec  mae_issued  mean_jerk   mae_pred  rmse_pred\n";
  if (input.streams.size() > 1)
    for (std::size_t s = 0; s < input.streams.size(); ++s) row(input.streams[s], outcome.stream_metrics[s]);
  row(input.streams.size() > 1 ? "all" : (input.streams.front().empty() ? "all" : input.streams.front()),
      outcome.metrics);
  out << "(angles in deg; mean_jerk in deg/step^2"
      << (input.has_ground_truth ? "" : "; no theta_gt column: error metrics n/a") << ")\n";
  if (outcome.rejected > 0) {
    std::size_t by[static_cast<std::size_t>(SampleRejection::kCount)] = {};
    for (SampleRejection r : outcome.rejection_of_row) ++by[static_cast<std::size_t>(r)];
    out << "rejected samples: " << outcome.rejected << " (held, not scored):";
    for (std::size_t k = 1; k < static_cast<std::size_t>(SampleRejection::kCount); ++k)
      if (by[k]) out << " " << sample_rejection_key(static_cast<SampleRejection>(k)) << "=" << by[k];
    out << "\n";
    for (const auto& r : outcome.first_rejections)
      out << "  " << input.file.string() << ":" << r.line << ": " << r.detail << "\n";
    if (outcome.rejected > outcome.first_rejections.size())
      out << "  ... and " << outcome.rejected - outcome.first_rejections.size()
          << " more (see the decisions CSV: reason REJECTED_INPUT, column rejection)\n";
  }
  if (outcome.skipped_frames > 0)
    out << "skipped frame numbers: " << outcome.skipped_frames << " (gaps within streams)\n";
  return out.str();
}

}  // namespace confgate::runtime
