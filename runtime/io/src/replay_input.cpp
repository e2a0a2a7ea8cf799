#include "confgate/io/replay_input.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <exception>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>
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

namespace {

// What every row of the file is parsed by: fixed once the header is read,
// then shared read-only by the threads that parse.
struct RowFormat {
  std::filesystem::path file;
  Columns c{};
  std::vector<Field> plan;
  std::vector<std::string> header;
};

// Thrown inside a block's parse only, for its bad row: the block records it
// and the reader's caller raises it, with the line's number in the file.
struct RowError {
  std::string column, detail;
};

// A block of whole lines and the rows parsed from it. What only the file's
// order settles (line numbers, stream indices, checks across rows) is left
// to the reader's caller.
struct ParsedBlock {
  std::string text;
  std::vector<sdk::Observation> rows;
  std::vector<double> theta_gt;
  std::vector<std::int64_t> stamp_ns;  // empty without a stamp column
  std::vector<std::uint32_t> line;     // of each row, 1-based within the block
  std::vector<std::string_view> stream;
  std::deque<std::string> unquoted_streams;  // names the views above point to when unquoted
  std::size_t lines = 0;
  bool end = false;  // no lines: the file is read
  // Parsing stopped at a bad line; the rows before it are good.
  bool failed = false;
  std::size_t error_line = 0;
  std::string error_column, error_detail;
  std::exception_ptr unexpected;  // not an input's fault (memory)

  void clear() noexcept {
    rows.clear();
    theta_gt.clear();
    stamp_ns.clear();
    line.clear();
    stream.clear();
    unquoted_streams.clear();
    lines = 0;
    end = failed = false;
    error_line = 0;
    error_column.clear();
    error_detail.clear();
    unexpected = nullptr;
  }
  void fail(std::size_t at, std::string column, std::string detail) {
    failed = true;
    error_line = at;
    error_column = std::move(column);
    error_detail = std::move(detail);
  }
};

std::string line_too_long_detail() {
  return "line is longer than " + std::to_string(kMaxCsvLineBytes) + " bytes (1 MiB): not a CSV file of detections?";
}

// The rows of block.text: the in-place parse where it applies, else the
// checked one, which names what is wrong. Never throws.
void parse_block(const RowFormat& format, ParsedBlock& block) noexcept {
  const Columns& c = format.c;
  std::vector<std::string_view> fields;
  std::string unquoted;
  const char* p = block.text.data();
  const char* const end = p + block.text.size();
  std::uint32_t line = 0;
  try {
    while (p < end) {
      const char* newline = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      const char* line_end = newline ? newline : end;
      std::string_view row(p, static_cast<std::size_t>(line_end - p));
      p = newline ? newline + 1 : end;
      ++line;
      if (row.size() > kMaxCsvLineBytes) return block.fail(line, "", line_too_long_detail());
      if (!row.empty() && row.back() == '\r') row.remove_suffix(1);
      if (row.find_first_not_of(" \t") == std::string_view::npos) continue;
      sdk::Observation obs;
      obs.theta_hat = obs.stamp = obs.score = kNaN;
      double truth = kNaN;
      std::string_view name;
      std::int64_t stamp_ns = kNoStamp;
      if (!parse_in_place(row, format.plan, obs, truth, name, stamp_ns)) {
        try {
          if (!split_csv_line(row, fields, unquoted)) throw RowError{"", "unterminated quoted field"};
          if (fields.size() != format.header.size())
            throw RowError{"", "has " + std::to_string(fields.size()) + " fields, the header has " +
                                   std::to_string(format.header.size())};
          const auto column_name = [&](std::size_t i) { return format.header[i]; };
          // "nan"/"inf" parse; whether such a value is acceptable is the validator's call.
          const auto number = [&](std::size_t i) {
            const auto value = parse_double(fields[i]);
            if (!value) throw RowError{column_name(i), quote_field(fields[i]) + " is not a number"};
            return *value;
          };
          const auto optional_number = [&](const std::optional<std::size_t>& i) {
            if (!i) return kNaN;
            if (fields[*i].find_first_not_of(" \t") == std::string_view::npos) return kNaN;
            return number(*i);
          };
          const auto trimmed = [](std::string_view text) {
            while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
            while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
            return text;
          };
          obs = sdk::Observation{};
          {
            const std::string_view text = trimmed(fields[c.frame]);
            const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), obs.frame);
            if (ec != std::errc() || ptr != text.data() + text.size() || text.empty())
              throw RowError{"frame", quote_field(fields[c.frame]) + " is not an integer frame index"};
          }
          obs.cx = number(c.cx);
          obs.cy = number(c.cy);
          obs.area = number(c.area);
          obs.aspect_ratio = number(c.aspect_ratio);
          obs.theta_hat = c.theta_hat ? number(*c.theta_hat) : kNaN;
          obs.stamp = optional_number(c.stamp);
          stamp_ns = c.stamp ? parse_stamp_decimal(trimmed(fields[*c.stamp])).value_or(kNoStamp) : kNoStamp;
          obs.score = optional_number(c.score);
          obs.box_angle = optional_number(c.box_angle);
          obs.box_elongation = optional_number(c.box_elongation);
          truth = c.theta_gt ? number(*c.theta_gt) : kNaN;
          name = c.stream ? fields[*c.stream] : std::string_view();
          // An unquoted name lives in a buffer the next row reuses: the block keeps its own copy.
          const bool in_row = name.data() >= row.data() && name.data() + name.size() <= row.data() + row.size();
          if (!name.empty() && !in_row) name = block.unquoted_streams.emplace_back(name);
        } catch (RowError& e) {
          return block.fail(line, std::move(e.column), std::move(e.detail));
        }
      }
      block.rows.push_back(obs);
      block.theta_gt.push_back(truth);
      if (c.stamp) block.stamp_ns.push_back(stamp_ns);
      block.line.push_back(line);
      block.stream.push_back(name);
    }
    block.lines = line;
  } catch (...) {
    block.unexpected = std::current_exception();
  }
}

// Reads blocks of whole lines in the file's order and parses them on the
// caller's thread and on `helpers` threads of their own, a few blocks
// ahead. The caller takes blocks in order; while the one it wants is still
// being parsed it parses the next itself, so a busy or slow core only
// shifts the share of the work (the two cores of one machine can differ by
// 1.6x), it never stalls the caller.
class BlockPipeline {
 public:
  BlockPipeline(CsvReader& reader, const RowFormat& format, std::size_t helpers)
      : reader_(reader), format_(format), slot_count_(2 * (helpers + 1)), slots_(new Slot[slot_count_]) {
    for (std::size_t i = 0; i < helpers; ++i) helpers_.emplace_back([this] { help(); });
  }
  ~BlockPipeline() {
    {
      std::lock_guard lock(mutex_);
      stopping_ = true;
    }
    changed_.notify_all();
    for (auto& t : helpers_) t.join();
  }
  BlockPipeline(const BlockPipeline&) = delete;
  BlockPipeline& operator=(const BlockPipeline&) = delete;

  /// The next block in file order; valid until release(). Call only until
  /// a block that is the end or failed.
  ParsedBlock& take() {
    std::unique_lock lock(mutex_);
    const std::size_t wanted = released_;
    for (;;) {
      Slot& slot = slots_[wanted % slot_count_];
      if (wanted < claimed_ && slot.index == wanted && slot.ready) return slot.block;
      if (!claim_and_parse(lock)) changed_.wait(lock);
    }
  }
  void release() {
    {
      std::lock_guard lock(mutex_);
      Slot& slot = slots_[released_ % slot_count_];
      slot.ready = false;
      ++released_;
    }
    changed_.notify_all();
  }

 private:
  struct Slot {
    ParsedBlock block;
    std::size_t index = 0;
    bool ready = false;
  };
  // About this much text per block: a few thousand rows, whose parsed rows
  // stay in a core's cache until the caller takes them.
  static constexpr std::size_t kBlockBytes = std::size_t{1} << 19;

  // With the lock held: reads the next block (reads go in file order) and
  // parses it without the lock. False when there is nothing to claim.
  bool claim_and_parse(std::unique_lock<std::mutex>& lock) noexcept {
    if (read_to_end_ || claimed_ >= released_ + slot_count_) return false;
    Slot& slot = slots_[claimed_ % slot_count_];
    slot.index = claimed_++;
    ParsedBlock& block = slot.block;
    block.clear();
    bool parse = false;
    try {
      switch (reader_.read_lines(block.text, kBlockBytes)) {
        case CsvLines::kLines:
          parse = true;
          break;
        case CsvLines::kEnd:
          block.end = true;
          read_to_end_ = true;
          break;
        case CsvLines::kLineTooLong:
          block.fail(1, "", line_too_long_detail());
          read_to_end_ = true;
          break;
        case CsvLines::kReadError:
          block.fail(0, "", "read error");
          read_to_end_ = true;
          break;
      }
    } catch (...) {
      block.unexpected = std::current_exception();
      read_to_end_ = true;
    }
    if (parse) {
      lock.unlock();
      parse_block(format_, block);
      lock.lock();
    }
    slot.ready = true;
    changed_.notify_all();
    return true;
  }
  void help() {
    std::unique_lock lock(mutex_);
    while (!stopping_)
      if (!claim_and_parse(lock)) changed_.wait(lock);
  }

  CsvReader& reader_;
  const RowFormat& format_;
  const std::size_t slot_count_;
  std::unique_ptr<Slot[]> slots_;
  std::size_t claimed_ = 0, released_ = 0;  // blocks claimed for parsing; blocks the caller is done with
  bool read_to_end_ = false, stopping_ = false;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::thread> helpers_;  // last: started once the state above exists
};

}  // namespace

struct ReplayInputReader::State {
  State(const std::filesystem::path& f, const ReplayInputOptions& o) : options(o), reader(f) { format.file = f; }
  ReplayInputOptions options;
  CsvReader reader;
  RowFormat format;
  bool has_ground_truth = false, has_theta_hat = false, has_stamp = false;
  std::vector<std::string> streams;
  std::unordered_map<std::string, std::uint32_t> stream_index;
  std::vector<StreamOrder> order;  // per stream, strict mode only
  SampleLimits limits;
  std::string stream_name;
  std::uint32_t last_stream = 0;  // index of stream_name, the previous row's stream
  bool has_last_stream = false;
  std::size_t rows = 0;
  std::unique_ptr<BlockPipeline> blocks;  // last: its helpers use the state above
  ParsedBlock* block = nullptr;           // taken, with rows from `offset` on not yet returned
  std::size_t offset = 0, block_rows = 0;
  std::size_t line_base = 0;  // lines before the current block (the header's included)
  bool finished = false;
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
  Columns& c = st.format.c;
  c = Columns{required("frame"),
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
  if (options.require_theta_hat && !c.theta_hat) required("theta_hat");
  st.has_ground_truth = c.theta_gt.has_value();
  st.has_theta_hat = c.theta_hat.has_value();
  st.has_stamp = c.stamp.has_value();
  st.limits = options.limits;
  st.limits.ground_truth_required = st.has_ground_truth;
  st.format.header = reader.header();
  st.format.plan = field_plan(c, st.format.header.size());
  st.line_base = reader.line();
  st.blocks = std::make_unique<BlockPipeline>(st.reader, st.format, options.parse_threads);
}

ReplayInputReader::~ReplayInputReader() = default;

std::size_t ReplayInputReader::rows_read() const noexcept { return state_->rows; }

bool ReplayInputReader::next(ReplayInput& input, std::size_t max_rows) {
  State& st = *state_;
  const std::filesystem::path& file = st.format.file;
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
  while (!st.finished && input.rows.size() < max_rows) {
    if (!st.block) {
      st.block = &st.blocks->take();
      st.offset = 0;
      st.block_rows = st.block->rows.size();
      if (st.block->end) {
        st.finished = true;
        break;
      }
    }
    ParsedBlock& b = *st.block;
    if (st.offset == st.block_rows) {  // its rows are all out: then its error, if it stopped at one
      if (b.failed || b.unexpected) {
        st.finished = true;
        if (b.unexpected) std::rethrow_exception(b.unexpected);
        throw InputError(file, st.line_base + b.error_line, b.error_column, b.error_detail);
      }
      st.line_base += b.lines;
      st.block = nullptr;
      st.blocks->release();
      continue;
    }
    const std::size_t count = st.block_rows;
    const std::size_t first = st.offset;
    const std::size_t last = first + std::min(count - first, max_rows - input.rows.size());
    const std::size_t at = input.rows.size();
    if (first == 0 && last == count && at == 0) {  // the common case: the whole block, handed over
      input.rows.swap(b.rows);
      input.theta_gt.swap(b.theta_gt);
      if (st.has_stamp) input.stamp_ns.swap(b.stamp_ns);
    } else {
      const auto range = [&](auto& to, const auto& from) {
        to.insert(to.end(), from.begin() + static_cast<std::ptrdiff_t>(first),
                  from.begin() + static_cast<std::ptrdiff_t>(last));
      };
      range(input.rows, b.rows);
      range(input.theta_gt, b.theta_gt);
      if (st.has_stamp) range(input.stamp_ns, b.stamp_ns);
    }
    for (std::size_t k = first; k < last; ++k) {
      const std::size_t line = st.line_base + b.line[k];
      const std::string_view name = b.stream[k];
      // Rows come in runs of one stream: the previous row's stream needs no lookup.
      if (!st.has_last_stream || name != st.stream_name) {
        st.stream_name.assign(name);
        auto it = st.stream_index.find(st.stream_name);
        if (it == st.stream_index.end()) {
          if (st.streams.size() >= kMaxReplayStreams) {
            st.finished = true;
            throw InputError(file, line, "stream",
                             quote_field(name) + " would be stream number " + std::to_string(kMaxReplayStreams + 1) +
                                 ": a replay holds at most " + std::to_string(kMaxReplayStreams) +
                                 " streams (a gate each); split the file by stream");
          }
          it = st.stream_index.emplace(st.stream_name, static_cast<std::uint32_t>(st.streams.size())).first;
          st.streams.push_back(st.stream_name);
          st.order.emplace_back();
        }
        st.last_stream = it->second;
        st.has_last_stream = true;
      }
      input.stream_of_row.push_back(st.last_stream);
      input.line_of_row.push_back(line);
      if (st.options.validate_samples) {
        const std::size_t row = at + (k - first);
        const Sample sample = sample_of_row(input, row);
        StreamOrder& o = st.order[st.last_stream];
        SampleCheck check = check_sample_content(sample, st.limits, kNaN);
        // A theta_hat column holds predictions: NaN there is a non-finite value, not "predict it".
        if (check.ok() && st.format.c.theta_hat) check = check_prediction(sample.prediction, st.limits);
        if (check.ok()) check = check_order(sample, o);
        if (!check.ok()) {
          st.finished = true;
          throw InputError(file, line, sample_field_name(check.field, FieldNaming::kReplayCsv),
                           describe_rejection(check, sample, o, st.limits, FieldNaming::kReplayCsv));
        }
        o.advance(sample);
      }
    }
    st.offset = last;
  }
  // New streams only: a chunk's list is every stream seen so far.
  if (input.streams.size() > st.streams.size() ||
      !std::equal(input.streams.begin(), input.streams.end(), st.streams.begin()))
    input.streams.clear();
  input.streams.insert(input.streams.end(), st.streams.begin() + static_cast<std::ptrdiff_t>(input.streams.size()),
                       st.streams.end());
  st.rows += input.rows.size();
  if (st.rows == 0 && st.finished) throw InputError(file, 0, "", "has a header but no rows");
  return !input.rows.empty();
}

ReplayInput read_replay_input(const std::filesystem::path& file, const ReplayInputOptions& options) {
  ReplayInputReader reader(file, options);
  ReplayInput input;
  reader.next(input, std::numeric_limits<std::size_t>::max());
  return input;
}

}  // namespace confgate::io
