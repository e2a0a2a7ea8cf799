#include "confgate/io/replay_input.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <unordered_map>

#include "confgate/core/input_error.hpp"
#include "confgate/core/stamp.hpp"
#include "confgate/io/csv.hpp"

namespace confgate::io {

using namespace confgate::core;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Columns {
  std::size_t frame, cx, cy, area, aspect_ratio;
  std::optional<std::size_t> theta_hat, theta_gt, stream, stamp, score, box_angle, box_elongation;
};

// What a column of the file feeds, in header order, for the in-place parse.
enum class Field : std::uint8_t {
  kSkip,
  kFrame,
  kCx,
  kCy,
  kArea,
  kAspectRatio,
  kThetaHat,
  kThetaGt,
  kStamp,
  kScore,
  kStream,
  kBoxAngle,
  kBoxElongation
};

std::vector<Field> field_plan(const Columns& c, std::size_t columns) {
  std::vector<Field> plan(columns, Field::kSkip);
  plan[c.frame] = Field::kFrame;
  plan[c.cx] = Field::kCx;
  plan[c.cy] = Field::kCy;
  plan[c.area] = Field::kArea;
  plan[c.aspect_ratio] = Field::kAspectRatio;
  if (c.theta_hat) plan[*c.theta_hat] = Field::kThetaHat;
  if (c.theta_gt) plan[*c.theta_gt] = Field::kThetaGt;
  if (c.stamp) plan[*c.stamp] = Field::kStamp;
  if (c.score) plan[*c.score] = Field::kScore;
  if (c.stream) plan[*c.stream] = Field::kStream;
  if (c.box_angle) plan[*c.box_angle] = Field::kBoxAngle;
  if (c.box_elongation) plan[*c.box_elongation] = Field::kBoxElongation;
  return plan;
}

// The common row, parsed where it lies with from_chars: no quotes, exactly
// the header's field count, every number bare ("1.5", "nan", "-2e-3").
// False for anything else (padding, '+', an empty optional field, an
// error), which the checked path then parses or names: the two paths give
// the same values wherever both apply.
bool parse_in_place(std::string_view row, const std::vector<Field>& plan, sdk::Observation& obs, double& truth,
                    std::string_view& stream, std::int64_t& stamp_ns) noexcept {
  // A quote can only open a text field: from_chars takes none, and a number
  // must be followed by ',' or the row's end, so a quote next to a number
  // fails below. Text fields are searched for one here.
  const char* p = row.data();
  const char* const end = p + row.size();
  const std::size_t n = plan.size();
  for (std::size_t col = 0; col < n; ++col) {
    const Field f = plan[col];
    if (f == Field::kSkip || f == Field::kStream) {
      const void* comma = std::memchr(p, ',', static_cast<std::size_t>(end - p));
      const char* q = comma ? static_cast<const char*>(comma) : end;
      if (std::memchr(p, '"', static_cast<std::size_t>(q - p))) return false;  // quoted: the checked path
      if (f == Field::kStream) stream = std::string_view(p, static_cast<std::size_t>(q - p));
      p = q;
    } else if (f == Field::kFrame) {
      const auto [q, ec] = std::from_chars(p, end, obs.frame);
      if (ec != std::errc()) return false;
      p = q;
    } else {
      double v;
      const char* const start = p;
      const auto [q, ec] = std::from_chars(p, end, v);
      if (ec != std::errc()) return false;
      p = q;
      switch (f) {
        case Field::kCx:
          obs.cx = v;
          break;
        case Field::kCy:
          obs.cy = v;
          break;
        case Field::kArea:
          obs.area = v;
          break;
        case Field::kAspectRatio:
          obs.aspect_ratio = v;
          break;
        case Field::kThetaHat:
          obs.theta_hat = v;
          break;
        case Field::kThetaGt:
          truth = v;
          break;
        case Field::kStamp:
          obs.stamp = v;
          // The same instant to the nanosecond, from the text (a double holds ~240 ns at today's epoch).
          stamp_ns =
              parse_stamp_decimal(std::string_view(start, static_cast<std::size_t>(q - start))).value_or(kNoStamp);
          break;
        case Field::kBoxAngle:
          obs.box_angle = v;
          break;
        case Field::kBoxElongation:
          obs.box_elongation = v;
          break;
        default:
          obs.score = v;
          break;
      }
    }
    if (col + 1 < n) {
      if (p == end || *p != ',') return false;
      ++p;
    } else if (p != end) {
      return false;
    }
  }
  return true;
}

}  // namespace

Sample sample_of_row(const ReplayInput& input, std::size_t r) noexcept {
  Sample s = sample_of_observation(input.rows[r], r < input.stamp_ns.size() ? input.stamp_ns[r] : kNoStamp);
  s.ground_truth = input.theta_gt[r];
  s.heading_unknown = r < input.no_heading.size() && input.no_heading[r];
  return s;
}

struct ReplayInputReader::State {
  State(const std::filesystem::path& f, const ReplayInputOptions& o) : file(f), options(o), reader(f) {}
  std::filesystem::path file;
  ReplayInputOptions options;
  CsvReader reader;
  Columns c{};
  bool has_ground_truth = false, has_theta_hat = false, has_stamp = false;
  std::vector<std::string> streams;
  std::unordered_map<std::string, std::uint32_t> stream_index;
  std::vector<StreamOrder> order;  // per stream, strict mode only
  SampleLimits limits;
  std::vector<std::string_view> fields;
  std::vector<Field> plan;
  std::string stream_name;
  std::uint32_t last_stream = 0;  // index of stream_name, the previous row's stream
  bool has_last_stream = false;
  std::size_t rows = 0;
};

ReplayInputReader::ReplayInputReader(const std::filesystem::path& file, const ReplayInputOptions& options)
    : state_(std::make_unique<State>(file, options)) {
  State& st = *state_;
  CsvReader& reader = st.reader;
  const auto required = [&](const char* name) {
    if (auto index = reader.column(name)) return *index;
    std::string present;
    for (const auto& h : reader.header()) present += (present.empty() ? "" : ",") + h;
    throw InputError(file, 1, name,
                     "required column is missing (the header has: " + quote_field(present, 200) +
                         "). Required: frame,cx,cy,area,aspect_ratio" +
                         (options.require_theta_hat ? ",theta_hat (or name a --predictor)" : ""));
  };
  st.c = Columns{required("frame"),
                 required("cx"),
                 required("cy"),
                 required("area"),
                 required("aspect_ratio"),
                 reader.column("theta_hat"),
                 reader.column("theta_gt"),
                 reader.column("stream"),
                 reader.column("stamp"),
                 reader.column("score"),
                 reader.column("box_angle"),
                 reader.column("box_elongation")};
  if (options.require_theta_hat && !st.c.theta_hat) required("theta_hat");
  st.has_ground_truth = st.c.theta_gt.has_value();
  st.has_theta_hat = st.c.theta_hat.has_value();
  st.has_stamp = st.c.stamp.has_value();
  st.limits = options.limits;
  st.limits.ground_truth_required = st.has_ground_truth;
  st.plan = field_plan(st.c, reader.header().size());
}

ReplayInputReader::~ReplayInputReader() = default;

std::size_t ReplayInputReader::rows_read() const noexcept { return state_->rows; }

bool ReplayInputReader::next(ReplayInput& input, std::size_t max_rows) {
  State& st = *state_;
  const Columns& c = st.c;
  const std::filesystem::path& file = st.file;
  input.file = file;
  input.has_ground_truth = st.has_ground_truth;
  input.has_theta_hat = st.has_theta_hat;
  input.has_stamp = st.has_stamp;
  input.rows.clear();
  input.theta_gt.clear();
  input.stream_of_row.clear();
  input.line_of_row.clear();
  input.stamp_ns.clear();
  input.no_detection.clear();
  input.no_heading.clear();
  auto& fields = st.fields;
  std::string_view row;
  while (input.rows.size() < max_rows && st.reader.next_row(row)) {
    const std::size_t line = st.reader.line();
    sdk::Observation obs;
    obs.theta_hat = obs.stamp = obs.score = kNaN;
    double truth = kNaN;
    std::string_view name;
    std::int64_t stamp_ns = kNoStamp;
    if (!parse_in_place(row, st.plan, obs, truth, name, stamp_ns)) {
      st.reader.split_row(fields);
      const auto column_name = [&](std::size_t i) { return st.reader.header()[i]; };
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
      obs = sdk::Observation{};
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
      stamp_ns = kNoStamp;
      if (c.stamp) {
        std::string_view text = fields[*c.stamp];
        while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
        while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
        stamp_ns = parse_stamp_decimal(text).value_or(kNoStamp);
      }
      obs.score = optional_number(c.score);
      obs.box_angle = optional_number(c.box_angle);
      obs.box_elongation = optional_number(c.box_elongation);
      truth = c.theta_gt ? number(*c.theta_gt) : kNaN;
      name = c.stream ? fields[*c.stream] : std::string_view();
    }

    // Rows come in runs of one stream: the previous row's stream needs no lookup.
    if (!st.has_last_stream || name != st.stream_name) {
      st.stream_name.assign(name);
      auto it = st.stream_index.find(st.stream_name);
      if (it == st.stream_index.end()) {
        if (st.streams.size() >= kMaxReplayStreams)
          throw InputError(file, line, "stream",
                           quote_field(name) + " would be stream number " + std::to_string(kMaxReplayStreams + 1) +
                               ": a replay holds at most " + std::to_string(kMaxReplayStreams) +
                               " streams (a gate each); split the file by stream");
        it = st.stream_index.emplace(st.stream_name, static_cast<std::uint32_t>(st.streams.size())).first;
        st.streams.push_back(st.stream_name);
        st.order.emplace_back();
      }
      st.last_stream = it->second;
      st.has_last_stream = true;
    }
    input.stream_of_row.push_back(st.last_stream);
    input.rows.push_back(obs);
    input.theta_gt.push_back(truth);
    input.line_of_row.push_back(line);
    if (st.has_stamp) input.stamp_ns.push_back(stamp_ns);
    if (st.options.validate_samples) {
      const Sample sample = sample_of_row(input, input.rows.size() - 1);
      StreamOrder& o = st.order[st.last_stream];
      SampleCheck check = check_sample_content(sample, st.limits, kNaN);
      // A theta_hat column holds predictions: NaN there is a non-finite value, not "predict it".
      if (check.ok() && c.theta_hat) check = check_prediction(sample.prediction, st.limits);
      if (check.ok()) check = check_order(sample, o);
      if (!check.ok())
        throw InputError(file, line, sample_field_name(check.field, FieldNaming::kReplayCsv),
                         describe_rejection(check, sample, o, st.limits, FieldNaming::kReplayCsv));
      o.advance(sample);
    }
  }
  // New streams only: a chunk's list is every stream seen so far.
  if (input.streams.size() > st.streams.size() ||
      !std::equal(input.streams.begin(), input.streams.end(), st.streams.begin()))
    input.streams.clear();
  input.streams.insert(input.streams.end(), st.streams.begin() + static_cast<std::ptrdiff_t>(input.streams.size()),
                       st.streams.end());
  st.rows += input.rows.size();
  if (st.rows == 0) throw InputError(file, 0, "", "has a header but no rows");
  return !input.rows.empty();
}

ReplayInput read_replay_input(const std::filesystem::path& file, const ReplayInputOptions& options) {
  ReplayInputReader reader(file, options);
  ReplayInput input;
  reader.next(input, std::numeric_limits<std::size_t>::max());
  return input;
}

}  // namespace confgate::io
