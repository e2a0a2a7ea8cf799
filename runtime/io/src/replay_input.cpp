#include "confgate/io/replay_input.hpp"

#include <algorithm>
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
  st.c = Columns{required("frame"),         required("cx"),           required("cy"),
                 required("area"),          required("aspect_ratio"), reader.column("theta_hat"),
                 reader.column("theta_gt"), reader.column("stream"),  reader.column("stamp"),
                 reader.column("score")};
  if (options.require_theta_hat && !st.c.theta_hat) required("theta_hat");
  st.has_ground_truth = st.c.theta_gt.has_value();
  st.has_theta_hat = st.c.theta_hat.has_value();
  st.has_stamp = st.c.stamp.has_value();
  st.limits = options.limits;
  st.limits.ground_truth_required = st.has_ground_truth;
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
  input.no_detection.clear();
  auto& fields = st.fields;
  while (input.rows.size() < max_rows && st.reader.next(fields)) {
    const std::size_t line = st.reader.line();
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

    // Rows come in runs of one stream: the previous row's stream needs no lookup.
    const std::string_view name = c.stream ? fields[*c.stream] : std::string_view();
    if (!st.has_last_stream || name != st.stream_name) {
      st.stream_name.assign(name);
      auto it = st.stream_index.find(st.stream_name);
      if (it == st.stream_index.end()) {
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

}  // namespace confgate::runtime
