// Angle arithmetic in degrees shared by plugins and the runtime.
#pragma once

#include <cmath>

namespace confgate::sdk {

/// wrap(x) = ((x + 180) mod 360) - 180 with a floored mod, in [-180, 180).
/// Values already in range are returned unchanged (the literal formula would
/// round tiny angles through +180), and one turn either way is removed by an
/// exact subtraction (Sterbenz), so the common cases cost a compare.
inline double wrap_deg(double x) noexcept {
  if (x >= -180.0 && x < 180.0) return x;
  if (x >= 180.0 && x < 540.0) return x - 360.0;
  if (x >= -540.0 && x < -180.0) return x + 360.0;
  double r = std::fmod(x + 180.0, 360.0);  // NaN/Inf propagate as NaN
  if (r < 0.0) r += 360.0;
  r -= 180.0;
  if (r >= 180.0) r -= 360.0;  // rounding can land exactly on +180
  return r;
}

/// Absolute angular error |wrap(x - y)|, in [0, 180].
inline double angular_error_deg(double x, double y) noexcept { return std::fabs(wrap_deg(x - y)); }

}  // namespace confgate::sdk
