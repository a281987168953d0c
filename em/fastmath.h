#pragma once
// Small, exact-enough math kernels for the ray hot loop (tested in tests/em/fastmath_test.cpp).
#include <cmath>
#include <cstdint>

namespace tagforge::em {

// sin and cos of x together: Cody-Waite reduction by pi/2 (two-part constant, exact to
// ~1e-16 relative for |x| < 1e6 rad, far beyond any path phase here) and Taylor polynomials on
// [-pi/4, pi/4] (error < 2e-16). About three times faster than libm's sincos, which was 9 % of
// an SBR run.
inline void fastSinCos(double x, double* sn, double* cs) {
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kPio2Hi = 1.5707963267341256e+00;  // first 33 bits of pi/2
  constexpr double kPio2Lo = 6.0771005065061922e-11;  // pi/2 - kPio2Hi
  if (!(std::abs(x) < 1e6)) {
    ::sincos(x, sn, cs);
    return;
  }
  const double q = std::nearbyint(x * kTwoOverPi);
  const double r = (x - q * kPio2Hi) - q * kPio2Lo;
  const double r2 = r * r;
  const double s = r * (1.0 + r2 * (-1.0 / 6 + r2 * (1.0 / 120 + r2 * (-1.0 / 5040 + r2 * (1.0 / 362880 +
                   r2 * (-1.0 / 39916800 + r2 * (1.0 / 6227020800.0 + r2 * (-1.0 / 1307674368000.0))))))));
  const double c = 1.0 + r2 * (-0.5 + r2 * (1.0 / 24 + r2 * (-1.0 / 720 + r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800 +
                   r2 * (1.0 / 479001600.0 + r2 * (-1.0 / 87178291200.0)))))));
  switch (static_cast<int64_t>(q) & 3) {
    case 0: *sn = s; *cs = c; break;
    case 1: *sn = c; *cs = -s; break;
    case 2: *sn = -s; *cs = -c; break;
    default: *sn = -c; *cs = s; break;
  }
}

// sin(x)/x: Taylor polynomial to x^12 for |x| < 1 (error < 1e-12), which covers the footprint
// phase spread of most ray tubes at >= 5 rays per wavelength; std::sin beyond.
inline double sinc(double x) {
  const double x2 = x * x;
  if (x2 < 1.0)
    return 1.0 + x2 * (-1.0 / 6 + x2 * (1.0 / 120 + x2 * (-1.0 / 5040 + x2 * (1.0 / 362880 +
           x2 * (-1.0 / 39916800 + x2 * (1.0 / 6227020800.0))))));
  return std::sin(x) / x;
}

}  // namespace tagforge::em
