// The replay CSV reader on arbitrary bytes: it either rejects with an
// InputError or returns rows that satisfy every documented invariant.
#include <cmath>
#include <cstdlib>

#include "confgate/core/input_error.hpp"
#include "confgate/io/replay_input.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = confgate::fuzz::write_input(data, size, ".csv");
  try {
    const auto in = confgate::io::read_replay_input(file);
    for (std::size_t r = 0; r < in.rows.size(); ++r) {
      const auto& o = in.rows[r];
      if (!(o.area > 0 && o.area <= 1) || !std::isfinite(o.cx) || !std::isfinite(o.cy) || !(o.aspect_ratio > 0) ||
          !std::isfinite(o.theta_hat))
        std::abort();  // an invalid row got through
      if (in.stream_of_row[r] >= in.streams.size()) std::abort();
    }
  } catch (const confgate::core::InputError&) {
  }
  return 0;
}
