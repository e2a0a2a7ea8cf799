// FNV-1a (64 bit): the evaluation's content fingerprints (cache keys,
// training rows, decision sequences). Not cryptographic; stable across runs
// and machines, which is what a cache key and a logged fingerprint need.
#pragma once

#include <cstddef>
#include <cstdint>

namespace confgate::evaluation {

inline constexpr std::uint64_t kFnv1aBasis = 0xcbf29ce484222325ULL;

inline std::uint64_t fnv1a(std::uint64_t h, unsigned char byte) noexcept { return (h ^ byte) * 0x100000001b3ULL; }

inline std::uint64_t fnv1a(std::uint64_t h, const void* data, std::size_t n) noexcept {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = fnv1a(h, p[i]);
  return h;
}

}  // namespace confgate::evaluation
