// Standard normal variates by the Ziggurat method (Marsaglia & Tsang, 2000,
// 128 layers, 32-bit resolution): about five times faster than
// std::normal_distribution's polar method, which matters when a Monte Carlo
// sweep draws millions per second. Deterministic for a given seed.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace confgate::evaluation {

class NormalSampler {
 public:
  explicit NormalSampler(std::uint64_t seed) : rng_(seed) { tables(); }

  double operator()() noexcept {
    const std::int32_t hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(rng_()));
    const std::uint32_t iz = static_cast<std::uint32_t>(hz) & 127u;
    if (static_cast<std::uint32_t>(hz < 0 ? -static_cast<std::int64_t>(hz) : hz) < t().kn[iz]) return hz * t().wn[iz];
    return tail(hz, iz);
  }

 private:
  struct Tables {
    std::uint32_t kn[128];
    double wn[128], fn[128];
  };
  static const Tables& t() {
    static const Tables tables = make();
    return tables;
  }
  static void tables() { (void)t(); }
  static Tables make() {
    Tables z{};
    const double m1 = 2147483648.0, vn = 9.91256303526217e-3;
    double dn = 3.442619855899, tn = dn;
    const double q = vn / std::exp(-0.5 * dn * dn);
    z.kn[0] = static_cast<std::uint32_t>((dn / q) * m1);
    z.kn[1] = 0;
    z.wn[0] = q / m1;
    z.wn[127] = dn / m1;
    z.fn[0] = 1.0;
    z.fn[127] = std::exp(-0.5 * dn * dn);
    for (int i = 126; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(vn / dn + std::exp(-0.5 * dn * dn)));
      z.kn[i + 1] = static_cast<std::uint32_t>((dn / tn) * m1);
      tn = dn;
      z.fn[i] = std::exp(-0.5 * dn * dn);
      z.wn[i] = dn / m1;
    }
    return z;
  }
  double uniform() noexcept { return (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53; }  // (0, 1)
  double tail(std::int32_t hz, std::uint32_t iz) noexcept {
    constexpr double r = 3.442620;
    for (;;) {
      const double x = hz * t().wn[iz];
      if (iz == 0) {  // the base strip: sample the tail beyond r
        double xx, y;
        do {
          xx = -std::log(uniform()) * 0.2904764;  // 1 / r
          y = -std::log(uniform());
        } while (y + y < xx * xx);
        return hz > 0 ? r + xx : -r - xx;
      }
      if (t().fn[iz] + uniform() * (t().fn[iz - 1] - t().fn[iz]) < std::exp(-0.5 * x * x)) return x;
      hz = static_cast<std::int32_t>(static_cast<std::uint32_t>(rng_()));
      iz = static_cast<std::uint32_t>(hz) & 127u;
      if (static_cast<std::uint32_t>(hz < 0 ? -static_cast<std::int64_t>(hz) : hz) < t().kn[iz]) return hz * t().wn[iz];
    }
  }
  std::mt19937_64 rng_;
};

}  // namespace confgate::evaluation
