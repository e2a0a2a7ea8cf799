// The ordered calibration/test split: the first `fraction` of every stream's
// frames (in file order) calibrates, the rest tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "confgate/io/replay_input.hpp"

namespace confgate::evaluation {

/// true for calibration rows. Throws std::invalid_argument unless 0 < fraction < 1.
inline std::vector<bool> calibration_mask(const io::ReplayInput& input, double fraction) {
  if (!(fraction > 0.0 && fraction < 1.0))
    throw std::invalid_argument("the calibration fraction must be in (0, 1), got " + std::to_string(fraction));
  std::vector<std::size_t> size(input.streams.size(), 0), seen(input.streams.size(), 0);
  for (std::uint32_t s : input.stream_of_row) ++size[s];
  std::vector<bool> mask(input.rows.size());
  for (std::size_t r = 0; r < input.rows.size(); ++r) {
    const std::uint32_t s = input.stream_of_row[r];
    mask[r] = static_cast<double>(seen[s]++) < std::floor(fraction * static_cast<double>(size[s]));
  }
  return mask;
}

}  // namespace confgate::evaluation
