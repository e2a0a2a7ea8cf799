// The stability proxy's spread over a block of consecutive frames, four
// frames per instruction where the CPU has AVX2. Bit-identical to the
// proxy's frame-by-frame ring buffer: each frame's deviations are summed in
// the ring's slot order, frames f, f+k, f+2k, ... share that order, and so
// they are the ones that run side by side.
#pragma once

#include <cstddef>
#include <vector>

#include "confgate/sdk/observation.hpp"
#include "confgate/sdk/reliability_proxy.hpp"

namespace confgate::proxies {

class WindowSpread {
 public:
  static constexpr std::size_t kBlock = 256;  // frames per spread()

  /// True when spread() runs the AVX2 kernel on this CPU.
  static bool vectorised() noexcept;

  /// Window k; allocates (off the hot path).
  void configure(std::size_t k);

  /// The block's input: the k-1 predictions before it (oldest first), then
  /// its count <= kBlock frames' theta_hat. False when any lies outside
  /// [-180, 180) (or is NaN): the kernel wraps differences by one turn,
  /// exact only for those.
  bool load(const double* before, const sdk::Observation* frames, std::size_t count) noexcept;

  /// The loaded frames' verdicts: the population std of wrap(p_j - p_f) over
  /// the window ending at frame f, the deviations summed in the order of
  /// ring slots 0..k-1 with frame f's newest in slot (first_slot + f) % k;
  /// pass iff sigma <= tau.
  void spread(std::size_t first_slot, double tau, sdk::ProxyVerdict* out) noexcept;

 private:
  std::size_t k_ = 2, count_ = 0, columns_ = 0;
  // The block's predictions transposed by phase: element j (0 = the oldest
  // before the block) at row j % k, column j / k, so the windows of frames
  // f, f+k, ... lie side by side. Rows are padded for a whole last vector.
  std::vector<double> rows_;
  std::vector<std::size_t> offsets_;  // per phase: where ring slot i's element lies
};

}  // namespace confgate::proxies
