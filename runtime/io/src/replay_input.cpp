#include "confgate/io/replay_input.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

#include "confgate/core/input_error.hpp"
#include "confgate/io/csv.hpp"

namespace confgate::runtime {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Columns {
  std::size_t frame, cx, cy, area, aspect_ratio;
  std::optional<std::size_t> theta_hat, theta_gt, stream, stamp, score;
};

}  // namespace

Sample sample_of_row(const ReplayInput& input, std::size_t r) noexcept {
  const sdk::Observation& o = input.rows[r];
  Sample s;
  s.sequence = sequence_of_frame(o.frame);
  s.stamp = o.stamp;
  s.cx = o.cx;
  s.cy = o.cy;
  s.area = o.area;
  s.aspect_ratio = o.aspect_ratio;
  s.score = o.score;
  s.prediction = o.theta_hat;
  s.ground_truth = input.theta_gt[r];
  return s;
}

ReplayInput read_replay_input(const std::filesystem::path& file, const ReplayInputOptions& options) {
  CsvReader reader(file);
  const auto required = [&](const char* name) {
    if (auto index = reader.column(name)) return *index;
    std::string present;
    for (const auto& h : reader.header()) present += (present.empty() ? "" : ",") + h;
    throw InputError(file, 1, name,
                     "required column is missing (the header has: " + quote_field(present, 200) +
                         "). Required: frame,cx,cy,area,aspect_ratio" +
                         (options.require_theta_hat ? ",theta_hat (or name a --predictor)" : ""));
  };
  Columns c{required("frame"),         required("cx"),           required("cy"),
            required("area"),          required("aspect_ratio"), reader.column("theta_hat"),
            reader.column("theta_gt"), reader.column("stream"),  reader.column("stamp"),
            reader.column("score")};
  if (options.require_theta_hat && !c.theta_hat) required("theta_hat");

  ReplayInput input;
  input.file = file;
  input.has_ground_truth = c.theta_gt.has_value();
  input.has_theta_hat = c.theta_hat.has_value();
  input.has_stamp = c.stamp.has_value();
  std::unordered_map<std::string, std::uint32_t> stream_index;
  std::vector<StreamOrder> order;  // per stream, strict mode only
  SampleLimits limits = options.limits;
  limits.ground_truth_required = input.has_ground_truth;

  std::vector<std::string_view> fields;
  while (reader.next(fields)) {
    const std::size_t line = reader.line();
    const auto column_name = [&](std::size_t i) { return reader.header()[i]; };
    // "nan"/"inf" parse; whether such a value is acceptable is the validator's call.
    const auto number = [&](std::size_t i) {
      const auto value = parse_double(fields[i]);
      if (!value) throw InputError(file, line, column_name(i), quote_field(fields[i]) + " is not a number");
      return *value;
    };
    const auto optional_number = [&](const std::optional<std::size_t>& i) {
      if (!i) return kNaN;
      if (fields[*i].find_first_not_of(" \t") == std::string_view::npos) return kNaN;
      return number(*i);
    };

    sdk::Observation obs;
    {
      std::string_view text = fields[c.frame];
      while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
      while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
      const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), obs.frame);
      if (ec != std::errc() || ptr != text.data() + text.size() || text.empty())
        throw InputError(file, line, "frame", quote_field(fields[c.frame]) + " is not an integer frame index");
    }
    obs.cx = number(c.cx);
    obs.cy = number(c.cy);
    obs.area = number(c.area);
    obs.aspect_ratio = number(c.aspect_ratio);
    obs.theta_hat = c.theta_hat ? number(*c.theta_hat) : kNaN;
    obs.stamp = optional_number(c.stamp);
    obs.score = optional_number(c.score);
    const double truth = c.theta_gt ? number(*c.theta_gt) : kNaN;

    const std::string stream = c.stream ? std::string(fields[*c.stream]) : std::string();
    auto [it, inserted] = stream_index.try_emplace(stream, static_cast<std::uint32_t>(input.streams.size()));
    if (inserted) {
      input.streams.push_back(stream);
      order.emplace_back();
    }
    input.stream_of_row.push_back(it->second);
    input.rows.push_back(obs);
    input.theta_gt.push_back(truth);
    input.line_of_row.push_back(line);
    if (options.validate_samples) {
      const Sample sample = sample_of_row(input, input.rows.size() - 1);
      StreamOrder& o = order[it->second];
      SampleCheck check = check_sample_content(sample, limits, kNaN);
      // A theta_hat column holds predictions: NaN there is a non-finite value, not "predict it".
      if (check.ok() && c.theta_hat) check = check_prediction(sample.prediction, limits);
      if (check.ok()) check = check_order(sample, o);
      if (!check.ok())
        throw InputError(file, line, sample_field_name(check.field, FieldNaming::kReplayCsv),
                         describe_rejection(check, sample, o, limits, FieldNaming::kReplayCsv));
      o.advance(sample);
    }
  }
  if (input.rows.empty()) throw InputError(file, 0, "", "has a header but no rows");
  return input;
}

}  // namespace confgate::runtime
