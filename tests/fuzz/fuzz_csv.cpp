// The replay CSV reader on arbitrary bytes: it either rejects with an
// InputError or returns rows that satisfy every documented invariant; and
// read in small chunks (for some inputs with a parsing thread beside the
// caller's), it gives the same rows, lines and streams, or the same error.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

#include "confgate/core/input_error.hpp"
#include "confgate/io/replay_input.hpp"
#include "fuzz_support.hpp"

namespace {
struct Read {
  confgate::io::ReplayInput all;  // rows, lines and stream names gathered over the chunks
  std::vector<std::string> stream_names;
  std::string error;  // empty: no error
};

Read read_in_chunks(const std::filesystem::path& file, std::size_t parse_threads) {
  Read out;
  try {
    confgate::io::ReplayInputReader reader(file, {.parse_threads = parse_threads});
    confgate::io::ReplayInput chunk;
    while (reader.next(chunk, 3))
      for (std::size_t r = 0; r < chunk.rows.size(); ++r) {
        out.all.rows.push_back(chunk.rows[r]);
        out.all.line_of_row.push_back(chunk.line_of_row[r]);
        out.stream_names.push_back(chunk.streams.at(chunk.stream_of_row[r]));
      }
  } catch (const confgate::core::InputError& e) {
    out.error = e.what();
  }
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = confgate::fuzz::write_input(data, size, ".csv");
  std::string error;
  confgate::io::ReplayInput in;
  try {
    in = confgate::io::read_replay_input(file);
    for (std::size_t r = 0; r < in.rows.size(); ++r) {
      const auto& o = in.rows[r];
      if (!(o.area > 0 && o.area <= 1) || !std::isfinite(o.cx) || !std::isfinite(o.cy) || !(o.aspect_ratio > 0) ||
          !std::isfinite(o.theta_hat))
        std::abort();  // an invalid row got through
      if (in.stream_of_row[r] >= in.streams.size()) std::abort();
    }
  } catch (const confgate::core::InputError& e) {
    error = e.what();
  }
  // A parsing thread for one input in eight: starting one costs more than
  // reading a small input.
  const Read chunked = read_in_chunks(file, size % 8 == 0 ? 1 : 0);
  if (chunked.error != error) std::abort();  // the same error, or none
  if (error.empty()) {
    if (chunked.all.rows.size() != in.rows.size()) std::abort();
    for (std::size_t r = 0; r < in.rows.size(); ++r) {
      const auto &a = in.rows[r], &b = chunked.all.rows[r];
      if (a.frame != b.frame || !same_bits(a.cx, b.cx) || !same_bits(a.theta_hat, b.theta_hat) ||
          in.line_of_row[r] != chunked.all.line_of_row[r] || in.streams[in.stream_of_row[r]] != chunked.stream_names[r])
        std::abort();  // chunks or threads changed what a row reads as
    }
  }
  return 0;
}
