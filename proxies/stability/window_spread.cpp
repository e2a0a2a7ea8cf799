#include "window_spread.hpp"

#include <cmath>

#include "confgate/sdk/angles.hpp"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define CONFGATE_WINDOW_SPREAD_AVX2 1
#endif

namespace confgate::proxies {
namespace {

constexpr std::size_t kLanes = 4;

// The proxy's arithmetic for one frame: the same operations in the same order.
double spread_of(const double* row_start, const std::size_t* offsets, std::size_t k, double newest) noexcept {
  double sum = 0.0, squares = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    const double d = sdk::wrap_deg(row_start[offsets[i]] - newest);
    sum += d;
    squares += d * d;
  }
  const double kk = static_cast<double>(k);
  const double mean = sum / kk;
  const double variance = squares / kk - mean * mean;
  return std::sqrt(variance < 0.0 ? 0.0 : variance);
}

void write(sdk::ProxyVerdict& out, double sigma, double tau) noexcept { out = {sigma, true, sigma <= tau}; }

void spread_scalar(const double* rows, const std::size_t* offsets, std::size_t k, const double* newest,
                   std::size_t frames, double tau, sdk::ProxyVerdict* out) noexcept {
  for (std::size_t m = 0; m < frames; ++m) write(out[m * k], spread_of(rows + m, offsets, k, newest[m]), tau);
}

#ifdef CONFGATE_WINDOW_SPREAD_AVX2
// Four frames of one phase per step, the last step padded. The vector
// operations are the scalar ones lane by lane (no FMA: the target has none,
// and the plugin builds with -ffp-contract=off), and an exact +-360
// replaces wrap_deg, whose inputs here are differences in (-360, 360).
__attribute__((target("avx2"))) void spread_avx2(const double* rows, const std::size_t* offsets, std::size_t k,
                                                 const double* newest, std::size_t frames, double tau,
                                                 sdk::ProxyVerdict* out) noexcept {
  const __m256d up = _mm256_set1_pd(180.0), down = _mm256_set1_pd(-180.0), turn = _mm256_set1_pd(360.0);
  const __m256d kk = _mm256_set1_pd(static_cast<double>(k)), zero = _mm256_setzero_pd();
  for (std::size_t m = 0; m < frames; m += kLanes) {
    const __m256d p = _mm256_loadu_pd(newest + m);
    __m256d sum = zero, squares = zero;
    for (std::size_t i = 0; i < k; ++i) {
      __m256d d = _mm256_sub_pd(_mm256_loadu_pd(rows + offsets[i] + m), p);
      d = _mm256_sub_pd(d, _mm256_and_pd(_mm256_cmp_pd(d, up, _CMP_GE_OQ), turn));
      d = _mm256_add_pd(d, _mm256_and_pd(_mm256_cmp_pd(d, down, _CMP_LT_OQ), turn));
      sum = _mm256_add_pd(sum, d);
      squares = _mm256_add_pd(squares, _mm256_mul_pd(d, d));
    }
    const __m256d mean = _mm256_div_pd(sum, kk);
    __m256d variance = _mm256_sub_pd(_mm256_div_pd(squares, kk), _mm256_mul_pd(mean, mean));
    variance = _mm256_andnot_pd(_mm256_cmp_pd(variance, zero, _CMP_LT_OQ), variance);  // < 0 -> +0, as the scalar
    alignas(32) double sigma[kLanes];
    _mm256_store_pd(sigma, _mm256_sqrt_pd(variance));
    const std::size_t lanes = frames - m < kLanes ? frames - m : kLanes;
    for (std::size_t l = 0; l < lanes; ++l) write(out[(m + l) * k], sigma[l], tau);
  }
}
#endif

}  // namespace

bool WindowSpread::vectorised() noexcept {
#ifdef CONFGATE_WINDOW_SPREAD_AVX2
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

void WindowSpread::configure(std::size_t k) {
  k_ = k;
  columns_ = (kBlock + k - 1) / k + 1 + kLanes;
  rows_.assign(k * columns_, 0.0);  // padded lanes compute numbers nobody reads
  offsets_.assign(k, 0);
}

bool WindowSpread::load(const double* before, const sdk::Observation* frames, std::size_t count) noexcept {
  const std::size_t k = k_;
  count_ = count;
  bool in_range = true;
  std::size_t row = 0, column = 0;
  const auto put = [&](double p) {
    rows_[row * columns_ + column] = p;
    in_range &= (p >= -180.0) & (p < 180.0);
    if (++row == k) {
      row = 0;
      ++column;
    }
  };
  for (std::size_t j = 0; j + 1 < k; ++j) put(before[j]);
  for (std::size_t f = 0; f < count; ++f) put(frames[f].theta_hat);
  return in_range;
}

void WindowSpread::spread(std::size_t first_slot, double tau, sdk::ProxyVerdict* out) noexcept {
  const std::size_t k = k_, cols = columns_;
  const double* rows = rows_.data();
#ifdef CONFGATE_WINDOW_SPREAD_AVX2
  const bool avx2 = vectorised();
#endif
  for (std::size_t r = 0; r < k && r < count_; ++r) {  // phase r: frames r, r+k, r+2k, ...
    std::size_t slot = first_slot + r;                 // where the phase's newest sits in the ring
    if (slot >= k) slot -= k;
    for (std::size_t i = 0; i < k; ++i) {
      const std::size_t age = i <= slot ? slot - i : slot + k - i;
      const std::size_t j = r + k - 1 - age;  // in [0, 2k-2]: row j % k, column j / k
      offsets_[i] = j >= k ? (j - k) * cols + 1 : j * cols;
    }
    const std::size_t newest_j = r + k - 1;
    const double* newest = rows + (newest_j >= k ? (newest_j - k) * cols + 1 : newest_j * cols);
    const std::size_t frames = (count_ - r + k - 1) / k;
#ifdef CONFGATE_WINDOW_SPREAD_AVX2
    if (avx2) {
      spread_avx2(rows, offsets_.data(), k, newest, frames, tau, out + r);
      continue;
    }
#endif
    spread_scalar(rows, offsets_.data(), k, newest, frames, tau, out + r);
  }
}

}  // namespace confgate::proxies
