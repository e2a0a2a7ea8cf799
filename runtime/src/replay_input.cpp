#include "confgate/runtime/replay_input.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_map>

#include "confgate/runtime/csv.hpp"
#include "confgate/runtime/features.hpp"
#include "confgate/runtime/input_error.hpp"

namespace confgate::runtime {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Columns {
  std::size_t frame, cx, cy, area, aspect_ratio;
  std::optional<std::size_t> theta_hat, theta_gt, stream, stamp, score;
};

constexpr std::size_t kKeptRejections = 20;

}  // namespace

const char* sample_rejection_key(SampleRejection r) noexcept {
  switch (r) {
    case SampleRejection::kNone: return "none";
    case SampleRejection::kNonFinite: return "non_finite";
    case SampleRejection::kArea: return "area_out_of_range";
    case SampleRejection::kAspectRatio: return "aspect_ratio_not_positive";
    case SampleRejection::kCentre: return "centre_far_outside";
    case SampleRejection::kFrameOrder: return "frame_repeated_or_back";
    case SampleRejection::kStampBackwards: return "stamp_backwards";
    case SampleRejection::kCount: break;
  }
  return "?";
}

ReplayInput read_replay_input(const std::filesystem::path& file, const ReplayInputOptions& options) {
  CsvReader reader(file);
  const auto required = [&](const char* name) {
    if (auto index = reader.column(name)) return *index;
    std::string present;
    for (const auto& h : reader.header()) present += (present.empty() ? "" : ",") + h;
    throw InputError(file, 1, name,
                     "required column is missing (the header has: " + present +
                         "). Required: frame,cx,cy,area,aspect_ratio" +
                         (options.require_theta_hat ? ",theta_hat (or name a --predictor)" : ""));
  };
  Columns c{required("frame"), required("cx"), required("cy"), required("area"), required("aspect_ratio"),
            reader.column("theta_hat"), reader.column("theta_gt"), reader.column("stream"),
            reader.column("stamp"), reader.column("score")};
  if (options.require_theta_hat && !c.theta_hat) required("theta_hat");

  ReplayInput input;
  input.file = file;
  input.has_ground_truth = c.theta_gt.has_value();
  input.has_theta_hat = c.theta_hat.has_value();
  std::unordered_map<std::string, std::uint32_t> stream_index;
  std::vector<std::int64_t> last_frame;
  std::vector<double> last_stamp;

  std::vector<std::string_view> fields;
  while (reader.next(fields)) {
    const std::size_t line = reader.line();
    const auto column_name = [&](std::size_t i) { return reader.header()[i]; };
    SampleRejection rejection = SampleRejection::kNone;
    std::string rejection_column, rejection_detail;
    // A bad sample: stop (strict) or remember the first reason for this row.
    const auto bad_sample = [&](SampleRejection why, const std::string& column, const std::string& detail) {
      if (!options.reject_bad_samples) throw InputError(file, line, column, detail);
      if (rejection == SampleRejection::kNone) {
        rejection = why;
        rejection_column = column;
        rejection_detail = detail;
      }
    };
    const auto number = [&](std::size_t i) {
      const auto value = parse_double(fields[i]);
      if (!value) throw InputError(file, line, column_name(i), "'" + std::string(fields[i]) + "' is not a number");
      if (!std::isfinite(*value))
        bad_sample(SampleRejection::kNonFinite, column_name(i), "'" + std::string(fields[i]) + "' is not finite");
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
        throw InputError(file, line, "frame", "'" + std::string(fields[c.frame]) + "' is not an integer frame index");
    }
    obs.cx = number(c.cx);
    obs.cy = number(c.cy);
    obs.area = number(c.area);
    if (std::isfinite(obs.area) && !(obs.area > 0.0 && obs.area <= 1.0))
      bad_sample(SampleRejection::kArea, "area",
                 fields[c.area].empty() ? "is empty"
                                        : std::string(fields[c.area]) +
                                              " is outside (0, 1]: area is the box area divided by the image area");
    obs.aspect_ratio = number(c.aspect_ratio);
    if (std::isfinite(obs.aspect_ratio) && !(obs.aspect_ratio > 0.0))
      bad_sample(SampleRejection::kAspectRatio, "aspect_ratio",
                 std::string(fields[c.aspect_ratio]) + " is not positive: aspect_ratio is box height / width");
    for (const auto& [value, column] : {std::pair{obs.cx, c.cx}, std::pair{obs.cy, c.cy}})
      if (std::isfinite(value) && !centre_plausible(value, 0.5))
        bad_sample(SampleRejection::kCentre, column_name(column),
                   std::string(fields[column]) + " is far outside the image (box centres lie in [-0.5, 1.5])");
    obs.theta_hat = c.theta_hat ? number(*c.theta_hat) : kNaN;
    obs.stamp = optional_number(c.stamp);
    obs.score = optional_number(c.score);
    const double truth = c.theta_gt ? number(*c.theta_gt) : kNaN;

    const std::string stream = c.stream ? std::string(fields[*c.stream]) : std::string();
    auto [it, inserted] = stream_index.try_emplace(stream, static_cast<std::uint32_t>(input.streams.size()));
    if (inserted) {
      input.streams.push_back(stream);
      last_frame.push_back(std::numeric_limits<std::int64_t>::min());
      last_stamp.push_back(-std::numeric_limits<double>::infinity());
    } else if (obs.frame <= last_frame[it->second]) {
      bad_sample(SampleRejection::kFrameOrder, "frame",
                 std::to_string(obs.frame) + " does not increase (previous frame " +
                     (stream.empty() ? std::string() : "of stream '" + stream + "' ") + "was " +
                     std::to_string(last_frame[it->second]) + ")");
    } else if (obs.stamp < last_stamp[it->second]) {
      bad_sample(SampleRejection::kStampBackwards, "stamp",
                 std::string(fields[*c.stamp]) + " is earlier than the stream's previous stamp " +
                     format_double(last_stamp[it->second]));
    }
    if (rejection == SampleRejection::kNone) {
      const std::int64_t previous = last_frame[it->second];
      if (!inserted && obs.frame > previous + 1) input.skipped_frames += static_cast<std::size_t>(obs.frame - previous - 1);
      last_frame[it->second] = obs.frame;
      if (std::isfinite(obs.stamp)) last_stamp[it->second] = obs.stamp;
    } else {
      obs.theta_hat = kNaN;  // the engine HOLDs it without judging it
      ++input.rejected;
      if (input.first_rejections.size() < kKeptRejections)
        input.first_rejections.push_back({line, rejection, rejection_column + ": " + rejection_detail});
    }
    input.rejection_of_row.push_back(rejection);

    input.stream_of_row.push_back(it->second);
    input.rows.push_back(obs);
    input.theta_gt.push_back(truth);
    input.line_of_row.push_back(line);
  }
  if (input.rows.empty()) throw InputError(file, 0, "", "has a header but no rows");
  return input;
}

}  // namespace confgate::runtime
