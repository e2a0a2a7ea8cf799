#include "confgate/evaluation/normal_sampler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {
using confgate::evaluation::NormalSampler;

TEST(NormalSampler, MomentsAndDistributionOfAMillionDraws) {
  NormalSampler n(123);
  const int N = 1000000;
  std::vector<double> x(N);
  double m = 0, m2 = 0, m4 = 0;
  for (auto& v : x) v = n();
  for (double v : x) m += v / N;
  for (double v : x) {
    m2 += (v - m) * (v - m) / N;
    m4 += std::pow(v - m, 4) / N;
  }
  EXPECT_NEAR(m, 0.0, 5.0 / std::sqrt(N));
  EXPECT_NEAR(m2, 1.0, 0.005);
  EXPECT_NEAR(m4 / (m2 * m2), 3.0, 0.03);
  // Kolmogorov-Smirnov distance to the normal CDF: critical value 1.63/sqrt(N) at 1%.
  std::sort(x.begin(), x.end());
  double ks = 0;
  for (int i = 0; i < N; i += 97) {
    const double cdf = 0.5 * std::erfc(-x[i] / std::sqrt(2.0));
    ks = std::max(ks, std::fabs(cdf - (i + 0.5) / N));
  }
  EXPECT_LT(ks, 1.63 / std::sqrt(N));
  // Tails: P(|x| > 3) = 0.0027
  const auto tail = std::count_if(x.begin(), x.end(), [](double v) { return std::fabs(v) > 3.0; });
  EXPECT_NEAR(static_cast<double>(tail) / N, 0.0026998, 0.0003);
}

TEST(NormalSampler, SameSeedSameStream) {
  NormalSampler a(7), b(7), c(8);
  int differ = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = a(), y = b(), z = c();
    EXPECT_EQ(x, y);
    differ += x != z;
  }
  EXPECT_GT(differ, 990);
}
}  // namespace
