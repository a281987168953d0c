#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "em/fastmath.h"

using namespace tagforge::em;

TEST(FastMath, SinCosMatchesLibmOverPathPhases) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-5000.0, 5000.0);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double x = i < 1000 ? (i - 500) * 1e-3 : u(rng);
    double s, c;
    fastSinCos(x, &s, &c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  EXPECT_LT(worst, 2e-15) << "worst absolute error " << worst;
  double s, c;
  fastSinCos(3e7, &s, &c);  // falls back to libm
  EXPECT_EQ(s, std::sin(3e7));
}

TEST(FastMath, SincPolynomialAndFarBranch) {
  double worst = 0;
  for (int i = -3000; i <= 3000; ++i) {
    const double x = i * 1e-3;
    const double ref = x == 0 ? 1.0 : std::sin(x) / x;
    worst = std::max(worst, std::abs(sinc(x) - ref));
  }
  EXPECT_LT(worst, 1e-12) << "worst absolute error " << worst;
}
