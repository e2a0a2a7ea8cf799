// Batched MLP forward pass, one dense layer at a time.
//
// The micro-kernel keeps a 4-row x 2-vector block of accumulators in
// registers (GCC vector types: 8 floats or 4 doubles per vector) while the
// inner dimension streams through. target_clones builds an x86-64-v3
// (AVX2 + FMA) version beside the baseline one and picks by CPU features at
// load time (the helpers are always_inline, so each clone compiles them for
// its own instruction set). This file alone is built with -ffast-math -ffp-contract=fast so
// multiply-adds fuse and exp() maps to glibc's vector exp (libmvec).
#include "ann_batch_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace confgate::predictors::detail {
namespace {

template <typename T>
struct Vec;
template <>
struct Vec<float> {
  typedef float type __attribute__((vector_size(32)));
};
template <>
struct Vec<double> {
  typedef double type __attribute__((vector_size(32)));
};

template <typename T>
__attribute__((always_inline)) inline typename Vec<T>::type load(const T* p) {
  typename Vec<T>::type v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

template <typename T>
__attribute__((always_inline)) inline void store(T* p, const typename Vec<T>::type& v) {
  std::memcpy(p, &v, sizeof v);
}

template <typename T>
__attribute__((always_inline)) inline void dense_generic(const T* __restrict in, std::size_t r0, std::size_t r1,
                                                         std::size_t n_in, const T* __restrict weights,
                                                         std::size_t n_out, std::size_t k0, std::size_t k1,
                                                         T* __restrict out) {
  const T* bias = weights + n_in * n_out;
  for (std::size_t r = r0; r < r1; ++r)
    for (std::size_t k = k0; k < k1; ++k) {
      T sum = bias[k];
      for (std::size_t i = 0; i < n_in; ++i) sum += in[r * n_in + i] * weights[i * n_out + k];
      out[r * n_out + k] = sum;
    }
}

template <typename T>
__attribute__((always_inline)) inline void dense(const T* __restrict in, std::size_t rows, std::size_t n_in,
                                                 const T* __restrict weights, std::size_t n_out, T alpha, T beta,
                                                 T* __restrict out) {
  using V = typename Vec<T>::type;
  constexpr std::size_t L = sizeof(V) / sizeof(T);  // lanes
  constexpr std::size_t R = 4, K = 2 * L;
  const T* bias = weights + n_in * n_out;
  const std::size_t rows_blocked = rows - rows % R, cols_blocked = n_out - n_out % K;
  for (std::size_t r0 = 0; r0 < rows_blocked; r0 += R)
    for (std::size_t k0 = 0; k0 < cols_blocked; k0 += K) {
      V acc[R][2];
      const V b0 = load(bias + k0), b1 = load(bias + k0 + L);
      for (std::size_t r = 0; r < R; ++r) {
        acc[r][0] = b0;
        acc[r][1] = b1;
      }
      for (std::size_t i = 0; i < n_in; ++i) {
        const V w0 = load(weights + i * n_out + k0), w1 = load(weights + i * n_out + k0 + L);
        for (std::size_t r = 0; r < R; ++r) {
          const T x = in[(r0 + r) * n_in + i];
          acc[r][0] += x * w0;
          acc[r][1] += x * w1;
        }
      }
      for (std::size_t r = 0; r < R; ++r) {
        store(out + (r0 + r) * n_out + k0, acc[r][0]);
        store(out + (r0 + r) * n_out + k0 + L, acc[r][1]);
      }
    }
  dense_generic(in, 0, rows_blocked, n_in, weights, n_out, cols_blocked, n_out, out);  // column tail
  dense_generic(in, rows_blocked, rows, n_in, weights, n_out, 0, n_out, out);          // row tail
  // Symmetric sigmoid beta (1 - e^{-alpha s}) / (1 + e^{-alpha s}); |alpha s| is
  // clamped at 40, where it is +-beta to working precision, so exp never overflows.
  const std::size_t n = rows * n_out;
#pragma omp simd
  for (std::size_t j = 0; j < n; ++j) {
    const T s = std::clamp(alpha * out[j], T(-40), T(40));
    const T e = std::exp(-s);
    out[j] = beta * (T(1) - e) / (T(1) + e);
  }
}

}  // namespace

// ThreadSanitizer instruments the ifunc resolver that target_clones emits,
// and that resolver runs during relocation, before TSan is initialised: the
// process would crash at start. TSan builds get the portable kernel only.
#if defined(__SANITIZE_THREAD__)
#define CONFGATE_TARGET_CLONES
#else
#define CONFGATE_TARGET_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#endif

CONFGATE_TARGET_CLONES
void dense_layer(const double* in, std::size_t rows, std::size_t n_in, const double* weights, std::size_t n_out,
                 double alpha, double beta, double* out) {
  dense(in, rows, n_in, weights, n_out, alpha, beta, out);
}

CONFGATE_TARGET_CLONES
void dense_layer_f(const float* in, std::size_t rows, std::size_t n_in, const float* weights, std::size_t n_out,
                   float alpha, float beta, float* out) {
  dense(in, rows, n_in, weights, n_out, alpha, beta, out);
}

}  // namespace confgate::predictors::detail
