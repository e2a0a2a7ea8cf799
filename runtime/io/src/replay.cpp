#include "confgate/io/replay.hpp"
#include "confgate/presets/paper_gate.hpp"

#include "confgate/core/stamp.hpp"

#include <nlohmann/json.hpp>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <utility>

#include "confgate/core/gate_builder.hpp"
#include "confgate/core/text.hpp"
#include "confgate/io/csv.hpp"
#include "job_thread.hpp"

namespace confgate::io {

using namespace confgate::core;
using namespace confgate::presets;

struct ReplayRunner::Stream {
  Stream(DecisionEngine engine, const GateCoreOptions& core_options, const EscalationOptions& escalation)
      : core(std::move(engine), nullptr, core_options), escalator(escalation) {}
  GateCore core;
  Escalator escalator;
  MetricsAccumulator metrics;
};

ReplayRunner::ReplayRunner(PluginLoader& loader, const GateConfig& config, const ReplayOptions& options,
                           bool has_ground_truth)
    : loader_(loader), config_(config), options_(options) {
  core_options_.limits = options.limits;
  core_options_.limits.ground_truth_required = has_ground_truth;
  core_options_.naming = FieldNaming::kReplayCsv;
  core_options_.prediction_required = true;
  summary_.has_ground_truth = has_ground_truth;
  // The first stream's gate, built now: configuration errors surface before any row is read.
  streams_.push_back(std::make_unique<Stream>(build_engine(loader_, config_), core_options_, options_.escalation));
  const DecisionEngine& engine = streams_.front()->core.engine();
  for (std::size_t i = 0; i < engine.proxy_count(); ++i) {
    summary_.proxy_ids.push_back(engine.proxy(i).id);
    summary_.proxy_classes.push_back(engine.proxy(i).class_name);
  }
  summary_.policy_class = engine.policy_class();
}

ReplayRunner::~ReplayRunner() = default;

const std::vector<std::string>& ReplayRunner::proxy_ids() const noexcept { return summary_.proxy_ids; }
const std::vector<std::string>& ReplayRunner::proxy_classes() const noexcept { return summary_.proxy_classes; }

void ReplayRunner::run(const ReplayInput& input, ReplayRows& out) {
  const std::size_t proxies = summary_.proxy_ids.size();
  const std::size_t n = input.rows.size();
  const bool keep = options_.keep_rows;
  out.decisions.resize(keep ? n : 0);
  out.rejection_of_row.assign(keep ? n : 0, SampleRejection::kNone);
  out.proxy_values.assign(keep ? n * proxies : 0, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t s = summary_.streams.size(); s < input.streams.size(); ++s)
    summary_.streams.push_back(input.streams[s]);
  while (streams_.size() < input.streams.size())
    streams_.push_back(std::make_unique<Stream>(build_engine(loader_, config_), core_options_, options_.escalation));
  // Runs of consecutive rows of one stream go through the gate together
  // (each proxy judges a chunk per call); what follows is row by row.
  std::size_t r = 0;
  while (r < n) {
    const std::uint32_t stream_index = input.stream_of_row[r];
    Stream& stream = *streams_[stream_index];
    GateCore& core = stream.core;
    const auto empty_frame = [&](std::size_t row) { return !input.no_detection.empty() && input.no_detection[row]; };
    std::size_t end = r;
    if (empty_frame(r)) {
      end = r + 1;
    } else {
      // A few hundred rows at a time: the run's buffers stay in the core's cache.
      constexpr std::size_t kRunRows = 256;
      while (end < n && end - r < kRunRows && input.stream_of_row[end] == stream_index && !empty_frame(end)) ++end;
    }
    const std::size_t count = end - r;
    run_samples_.resize(count);
    run_clocks_.resize(count);
    run_outputs_.resize(count);
    run_verdicts_.assign(count * proxies, sdk::ProxyVerdict{});
    for (std::size_t k = 0; k < count; ++k) {
      run_samples_[k] = sample_of_row(input, r + k);
      // Replay's only clock is the capture stamp (staleness never applies).
      run_clocks_[k] = GateClock{run_samples_[k].stamp, std::numeric_limits<double>::quiet_NaN()};
    }
    std::size_t handled = 1;
    if (empty_frame(r))
      run_outputs_[0] = core.on_no_detection(run_samples_[0].sequence, run_samples_[0].stamp, run_clocks_[0]);
    else  // up to the first rejection, whose message is then the gate's last error
      handled = core.on_samples(run_samples_, run_clocks_, run_outputs_, run_verdicts_);
    for (std::size_t k = 0; k < handled; ++k) {
      const std::size_t row = r + k;
      GateOutput& o = run_outputs_[k];
      stream.escalator.apply(o, run_samples_[k].stamp);
      if (keep) {
        out.decisions[row] = o.decision;
        if (o.judged)
          for (std::size_t i = 0; i < proxies; ++i)
            out.proxy_values[row * proxies + i] = run_verdicts_[k * proxies + i].value;
        if (!o.rejection.ok()) out.rejection_of_row[row] = o.rejection.reason;
      }
      if (!o.rejection.ok()) {
        ++summary_.rejected;
        ++summary_.rejected_by_reason[static_cast<std::size_t>(o.rejection.reason)];
        if (summary_.first_rejections.size() < 20)
          summary_.first_rejections.push_back({input.line_of_row[row], o.rejection.reason, core.last_error()});
      }
      // Rejected samples and rows without a command are issued, not scored.
      if (o.judged && o.decision.has_command)
        stream.metrics.add(o.prediction, input.theta_gt[row], o.decision.command,
                           o.decision.action == Action::kExecute);
    }
    r += handled;
  }
  summary_.rows += n;
}

ReplaySummary ReplayRunner::summary() const {
  ReplaySummary out = summary_;
  MetricsAccumulator pooled;
  for (std::size_t s = 0; s < summary_.streams.size(); ++s) {
    out.stream_metrics.push_back(streams_[s]->metrics.result());
    pooled.merge(streams_[s]->metrics);
    out.skipped_frames += streams_[s]->core.counters().skipped_sequences;
  }
  out.metrics = pooled.result();
  return out;
}

ReplayOutcome run_replay(const ReplayInput& input, PluginLoader& loader, const GateConfig& config,
                         const ReplayOptions& options) {
  ReplayRunner runner(loader, config, options, input.has_ground_truth);
  ReplayOutcome out;
  runner.run(input, out);
  static_cast<ReplaySummary&>(out) = runner.summary();
  return out;
}

namespace {
// Appends to the reused line buffer: shortest round-trip digits, as format_double.
void append_double(std::string& line, double v) {
  char b[32];
  const auto [ptr, ec] = std::to_chars(b, b + sizeof b, v);
  if (ec == std::errc()) line.append(b, ptr);
}
template <typename Int>
void append_integer(std::string& line, Int v) {
  char b[24];
  const auto [ptr, ec] = std::to_chars(b, b + sizeof b, v);
  if (ec == std::errc()) line.append(b, ptr);
}
constexpr std::size_t kFlushBytes = std::size_t{1} << 16;

// The numbers of one row as formatted so far: a value with the same bits as
// one already in the row is copied, not formatted again. Formatting doubles
// is most of the writer's time, and rows repeat values: u = theta_hat on
// EXECUTE, and the proxies' columns repeat area and sigma.
class RowNumbers {
 public:
  explicit RowNumbers(std::string& line) : line_(line) {}
  // A NaN is written as an empty field here and as "nan" by append(); it is
  // never remembered.
  void append_number_or_empty(double v) {
    if (!std::isnan(v)) append_not_nan(v);
  }
  void append(double v) {
    if (std::isnan(v))
      append_double(line_, v);
    else
      append_not_nan(v);
  }

 private:
  void append_not_nan(double v) {
    const auto bits = std::bit_cast<std::uint64_t>(v);
    for (std::size_t k = 0; k < count_; ++k)
      if (bits_[k] == bits) {
        char text[32];
        std::memcpy(text, line_.data() + at_[k], length_[k]);
        line_.append(text, length_[k]);
        return;
      }
    const std::size_t at = line_.size();
    append_double(line_, v);  // at most 24 characters: fits the copy buffer above
    if (count_ < kRemembered) {
      bits_[count_] = bits;
      at_[count_] = at;
      length_[count_] = line_.size() - at;
      ++count_;
    }
  }

  static constexpr std::size_t kRemembered = 6;
  std::string& line_;
  std::uint64_t bits_[kRemembered];
  std::size_t at_[kRemembered], length_[kRemembered];
  std::size_t count_ = 0;
};
}  // namespace

DecisionsWriter::DecisionsWriter(const std::filesystem::path& file, const std::vector<std::string>& proxy_ids,
                                 const std::vector<std::string>& proxy_classes, bool with_stamp)
    : writer_(file), proxy_ids_(proxy_ids), sigma_index_(sigma_column(proxy_classes)), with_stamp_(with_stamp) {
  buffer_.reserve(kFlushBytes + 4096);
  buffer_ = with_stamp ? "frame,stamp,theta_hat,theta_gt,area,sigma,action,hold_count,u,stream,failed,reason,rejection"
                       : "frame,theta_hat,theta_gt,area,sigma,action,hold_count,u,stream,failed,reason,rejection";
  for (const auto& id : proxy_ids_) {
    buffer_ += ',';
    append_csv_field(buffer_, "proxy." + id);
  }
  buffer_ += '\n';
  // The failed column of every mask, ready to copy (up to 8 proxies; more are joined per row).
  if (proxy_ids_.size() <= 8)
    for (std::uint32_t mask = 0; mask < (1u << proxy_ids_.size()); ++mask)
      append_failed_field(failed_fields_.emplace_back(), mask);
}

void DecisionsWriter::append_failed_field(std::string& out, std::uint32_t mask) const {
  // The failing proxies' ids joined by '|', one field.
  std::string ids;
  for (std::size_t i = 0; i < proxy_ids_.size(); ++i)
    if (mask & (1u << i)) {
      if (!ids.empty()) ids += '|';
      ids += proxy_ids_[i];
    }
  append_csv_field(out, ids);
}

void DecisionsWriter::write(const ReplayInput& input, const ReplayRows& rows) {
  const std::size_t proxies = proxy_ids_.size();
  while (stream_fields_.size() < input.streams.size()) {
    std::string field;
    append_csv_field(field, printable(input.streams[stream_fields_.size()]));
    stream_fields_.push_back(std::move(field));
  }
  std::string& line = buffer_;
  for (std::size_t r = 0; r < input.rows.size(); ++r) {
    const auto& obs = input.rows[r];
    const Decision& d = rows.decisions[r];
    const double* values = rows.proxy_values.data() + r * proxies;
    RowNumbers numbers(line);
    append_integer(line, obs.frame);
    line += ',';
    if (with_stamp_) {
      // The row's own stamp, exactly as it came (reads back to the same nanoseconds).
      const std::int64_t ns = r < input.stamp_ns.size() ? input.stamp_ns[r] : kNoStamp;
      if (ns != kNoStamp) {
        char text[32];
        line.append(text, format_stamp_decimal(ns, text));
      } else if (std::isfinite(obs.stamp)) {
        numbers.append(obs.stamp);
      }
      line += ',';
    }
    numbers.append_number_or_empty(obs.theta_hat);
    line += ',';
    numbers.append_number_or_empty(input.theta_gt[r]);
    line += ',';
    numbers.append(obs.area);
    line += ',';
    if (sigma_index_ < proxies) numbers.append_number_or_empty(values[sigma_index_]);
    line += ',';
    line += action_name(d.action);
    line += ',';
    append_integer(line, d.hold_count);
    line += ',';
    if (d.has_command) numbers.append(d.command);
    line += ',';
    line += stream_fields_[input.stream_of_row[r]];
    line += ',';
    if (d.failed_mask < failed_fields_.size()) {
      line += failed_fields_[d.failed_mask];
    } else {
      failed_.clear();
      append_failed_field(failed_, d.failed_mask);
      line += failed_;
    }
    line += ',';
    line += reason_name(d.reason);
    line += ',';
    const SampleRejection rejection = rows.rejection_of_row[r];
    if (rejection != SampleRejection::kNone) line += sample_rejection_key(rejection);
    for (std::size_t i = 0; i < proxies; ++i) {
      line += ',';
      numbers.append_number_or_empty(values[i]);
    }
    line += '\n';
    if (line.size() >= kFlushBytes) {
      writer_.stream().write(line.data(), static_cast<std::streamsize>(line.size()));
      line.clear();
    }
  }
}

DecisionsWriter::~DecisionsWriter() = default;

void DecisionsWriter::write_async(ReplayInput& chunk, ReplayRows& rows) {
  if (!writing_) writing_ = std::make_unique<JobThread>([this] { write(pending_chunk_, pending_rows_); });
  writing_->wait();
  std::swap(pending_chunk_, chunk);
  std::swap(pending_rows_, rows);
  writing_->request();
}

void DecisionsWriter::commit() {
  if (writing_) writing_->wait();
  writer_.stream().write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  buffer_.clear();
  writer_.commit();
}

void write_decisions_csv(const std::filesystem::path& file, const ReplayInput& input, const ReplayOutcome& outcome) {
  DecisionsWriter writer(file, outcome.proxy_ids, outcome.proxy_classes, input.has_stamp);
  writer.write(input, outcome);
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

std::string format_metrics_table(const std::filesystem::path& file, const ReplaySummary& outcome) {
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
  if (outcome.streams.size() > 1)
    for (std::size_t s = 0; s < outcome.streams.size(); ++s) row(outcome.streams[s], outcome.stream_metrics[s]);
  row(outcome.streams.size() > 1 ? "all" : (outcome.streams.front().empty() ? "all" : outcome.streams.front()),
      outcome.metrics);
  out << "(angles in deg; mean_jerk in deg/step^2"
      << (outcome.has_ground_truth ? "" : "; no theta_gt column: error metrics n/a") << ")\n";
  if (outcome.rejected > 0) {
    const auto& by = outcome.rejected_by_reason;
    out << "rejected samples: " << outcome.rejected << " (held, not scored):";
    for (std::size_t k = 1; k < static_cast<std::size_t>(SampleRejection::kCount); ++k)
      if (by[k]) out << " " << sample_rejection_key(static_cast<SampleRejection>(k)) << "=" << by[k];
    out << "\n";
    for (const auto& r : outcome.first_rejections)
      out << "  " << file.string() << ":" << r.line << ": " << r.detail << "\n";
    if (outcome.rejected > outcome.first_rejections.size())
      out << "  ... and " << outcome.rejected - outcome.first_rejections.size()
          << " more (see the decisions CSV: reason REJECTED_INPUT, column rejection)\n";
  }
  if (outcome.skipped_frames > 0)
    out << "skipped frame numbers: " << outcome.skipped_frames << " (gaps within streams)\n";
  return out.str();
}

}  // namespace confgate::io
