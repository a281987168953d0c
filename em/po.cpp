// Physical optics on triangles: the exact phase integral over a flat triangle and the PO facet
// amplitude. Formulation, derivations and references: docs/em-po.md.
//
// Notation (all functions):
//   N = (r1 - r0) x (r2 - r0), A = |N| / 2, n = N / |N| (the edges r0 -> r1 -> r2 -> r0 run
//   counter-clockwise about n; the results do not depend on that choice),
//   rc = (r0 + r1 + r2) / 3 (phase reference of the local sums), d_i = r_i - rc,
//   q_t = q - (q.n) n (the part of q in the plane of T),
//   y_i = q_t . d_i (phase of vertex i relative to the centroid; y0 + y1 + y2 = 0),
//   W = max_i y_i - min_i y_i = |q_t| x (extent of T along q_t): the phase spread over T.
//
// Closed form (Gordon's edge sum; divergence theorem in the plane):
//   I = exp(j q.rc) * (j / |q_t|^2) * sum_m n.(a_m x q_t) exp(j q_t.(c_m - rc)) sinc(q_t.a_m / 2)
//   a_m = r_{m+1} - r_m, c_m = (r_m + r_{m+1}) / 2, sinc(x) = sin(x) / x.
//   The terms sum in size to 2 w_perp / |q_t| (w_perp: extent of T across q_t) while I ~ A:
//   relative to A the rounding error is ~ eps C (C below; C >= 4 / W, ~ L / (h W) for a sliver
//   L x h), so it degrades as W -> 0 (measured 4e-11 at W = 1e-4, 8e-9 at W = 1e-6).
//
// Series (Taylor expansion of exp(j q.(r - rc)) and exact barycentric moments):
//   with r = sum_i l_i r_i, q.(r - rc) = sum_i l_i y_i and
//   \int_T l0^a l1^b l2^c dS = 2A a! b! c! / (a + b + c + 2)!, so
//   I = 2A exp(j q.rc) * sum_{m>=0} j^m H_m,  H_m = h_m(y0, y1, y2) / (m + 2)!,
//   h_m = complete homogeneous symmetric polynomial of degree m (sum of all monomials).
//   H_m comes from three positive-coefficient recurrences in the loop index m (no cancellation
//   beyond that of the y_i's signs):
//     g_m = y0 g_{m-1} / m,               g_0 = 1   (g_m = y0^m / m!)
//     f_m = (y1 f_{m-1} + g_m) / (m + 1), f_0 = 1   (f_m = h_m(y0, y1) / (m + 1)!)
//     H_m = (y2 H_{m-1} + f_m) / (m + 2), H_0 = 1/2 (H_m = h_m(y0, y1, y2) / (m + 2)!)
//   The same recurrences on |y_i| give B_m >= |H_m|, a bound used to stop: the sum stops at the
//   first m with B_m <= 1e-17 |sum| once the bound is decreasing geometrically (m + 3 >= 6 Y,
//   Y = max |y_i|, so the ratio B_{m+1} / B_m <= 3Y / (m + 3) <= 1/2 and the tail is below B_m).
//   Rounding error relative to A is about eps * e^Y: tiny for W <~ 5, useless beyond W ~ 30.
//
// Switch (by estimated cancellation): with Y = max_i |y_i| and
//   C = sum_m |n.(a_m x q_t)| / (|q_t|^2 A)   (sum of the closed form's term sizes over |I| ~ A),
// the closed form's rounding error relative to A is ~ eps C (measured: <= 10 eps C) and the
// series' is below eps e^Y (measured: far below). triangleIntegral takes the series when
// Y < ln C, i.e. e^Y < C, and Y < 20; otherwise the closed form. Every triangle has C >= 4 / W
// and Y <= 2W/3, so every triangle takes the series for W < 1.4; a compact one switches at
// W ~ 1.5..3; a sliver of aspect h/L with q_t across it has C ~ L / (h W) and keeps the series
// to larger W (up to Y = ln C, W ~ 11 for h/L = 1e-3). At the switch both branches are accurate
// to ~ eps C (measured <= 2e-13 of A), so triangleIntegral is continuous to that level.
// q_t = 0 exactly: C = infinity, the series (which then is the single term A exp(j q.rc)).
#include "em/po.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tagforge::em {

namespace {

constexpr double kPi = 3.14159265358979323846;
// triangleIntegral never uses the series above this Y = max |y_i| (rad): its rounding error grows
// like eps e^Y (measured 2e-13 of A at Y ~ 13, 1e-5 at Y ~ 33).
constexpr double kSeriesMaxY = 20.0;
// Automatic series: stop once the term bound is below this fraction of the running sum.
constexpr double kSeriesRelStop = 1e-17;
// Automatic series: hard cap on the number of terms (converges for Y up to ~300, far beyond the
// regime where the series is used).
constexpr int kSeriesMaxTerms = 1000;

struct Local {
  double area = 0.0;
  Vec3 n = Vec3::Zero();
  Vec3 rc = Vec3::Zero();
  std::array<Vec3, 3> r{};
  std::array<Vec3, 3> d{};
  Vec3 qt = Vec3::Zero();
  std::array<double, 3> y{};
  std::array<Vec3, 3> a{};         // edge vectors a_m = r_{m+1} - r_m
  std::array<double, 3> weight{};  // n . (a_m x q_t)
  double qt2 = 0.0;                // |q_t|^2
  double ymax = 0.0;               // Y = max |y_i|
};

// Fills the local quantities; false for a degenerate (zero-area) or non-finite triangle, whose
// integral is degenerateValue(L).
bool prepare(const Vec3& r0, const Vec3& r1, const Vec3& r2, const Vec3& q, Local& L) {
  const Vec3 N = (r1 - r0).cross(r2 - r0);
  const double norm = N.norm();
  L.area = 0.5 * norm;
  if (!(norm > 0.0) || !std::isfinite(norm)) return false;
  L.n = N / norm;
  L.r = {r0, r1, r2};
  L.rc = (r0 + r1 + r2) / 3.0;
  for (int i = 0; i < 3; ++i) L.d[i] = L.r[i] - L.rc;
  L.qt = q - q.dot(L.n) * L.n;
  L.qt2 = L.qt.squaredNorm();
  for (int i = 0; i < 3; ++i) {
    L.y[i] = L.qt.dot(L.d[i]);
    L.a[i] = L.r[(i + 1) % 3] - L.r[i];
    L.weight[i] = L.n.dot(L.a[i].cross(L.qt));
  }
  L.ymax = std::max({std::abs(L.y[0]), std::abs(L.y[1]), std::abs(L.y[2])});
  return true;
}

// Zero for a zero-area triangle; NaN when the vertices are not finite (never a silent 0).
Complex degenerateValue(const Local& L) {
  if (L.area == 0.0) return {0.0, 0.0};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {nan, nan};
}

inline Complex expj(double phase) { return {std::cos(phase), std::sin(phase)}; }

inline double sinc(double x) {
  // sin(x)/x is accurate to rounding for any x != 0; the series only avoids 0/0.
  if (std::abs(x) < 1e-4) {
    const double x2 = x * x;
    return 1.0 - x2 / 6.0 * (1.0 - x2 / 20.0);
  }
  return std::sin(x) / x;
}

Complex closedForm(const Local& L, const Vec3& q) {
  if (!(L.qt2 > 0.0)) return L.area * expj(q.dot(L.rc));  // exact limit q_t = 0
  Complex sum(0.0, 0.0);
  for (int m = 0; m < 3; ++m) {
    const double midPhase = 0.5 * (L.y[m] + L.y[(m + 1) % 3]);  // q_t . (c_m - rc)
    sum += L.weight[m] * sinc(0.5 * L.qt.dot(L.a[m])) * expj(midPhase);
  }
  return expj(q.dot(L.rc)) * Complex(0.0, 1.0) * sum / L.qt2;
}

// terms <= 0: automatic stop; terms > 0: exactly the orders m = 0 .. terms-1.
Complex series(const Local& L, const Vec3& q, int terms) {
  const bool automatic = terms <= 0;
  const int count = automatic ? kSeriesMaxTerms : terms;
  const double y0 = L.y[0], y1 = L.y[1], y2 = L.y[2];
  const double a0 = std::abs(y0), a1 = std::abs(y1), a2 = std::abs(y2);
  const double ymax = L.ymax;
  // m = 0
  double g = 1.0, f = 1.0, H = 0.5;
  double gb = 1.0, fb = 1.0, Hb = 0.5;
  double re = 0.5, im = 0.0;  // sum_m j^m H_m, j^m cycles through 1, j, -1, -j
  for (int m = 1; m < count; ++m) {
    const double dm = static_cast<double>(m);
    g = y0 * g / dm;
    f = (y1 * f + g) / (dm + 1.0);
    H = (y2 * H + f) / (dm + 2.0);
    switch (m & 3) {
      case 0: re += H; break;
      case 1: im += H; break;
      case 2: re -= H; break;
      default: im -= H; break;
    }
    if (automatic) {
      gb = a0 * gb / dm;
      fb = (a1 * fb + gb) / (dm + 1.0);
      Hb = (a2 * Hb + fb) / (dm + 2.0);
      if (dm + 3.0 >= 6.0 * ymax && Hb * Hb <= kSeriesRelStop * kSeriesRelStop * (re * re + im * im)) break;
    }
  }
  return 2.0 * L.area * expj(q.dot(L.rc)) * Complex(re, im);
}

}  // namespace

Complex triangleIntegralClosedForm(const Vec3& r0, const Vec3& r1, const Vec3& r2, const Vec3& q) {
  Local L;
  if (!prepare(r0, r1, r2, q, L)) return degenerateValue(L);
  return closedForm(L, q);
}

Complex triangleIntegralSeries(const Vec3& r0, const Vec3& r1, const Vec3& r2, const Vec3& q, int terms) {
  Local L;
  if (!prepare(r0, r1, r2, q, L)) return degenerateValue(L);
  return series(L, q, terms);
}

Complex triangleIntegral(const Vec3& r0, const Vec3& r1, const Vec3& r2, const Vec3& q) {
  Local L;
  if (!prepare(r0, r1, r2, q, L)) return degenerateValue(L);
  // Series iff e^Y < C = sum |weight| / (|q_t|^2 A), written without division or overflow.
  const double absWeights = std::abs(L.weight[0]) + std::abs(L.weight[1]) + std::abs(L.weight[2]);
  const bool useSeries = L.ymax < kSeriesMaxY && std::exp(L.ymax) * L.qt2 * L.area < absWeights;
  return useSeries || !(L.qt2 > 0.0) ? series(L, q, 0) : closedForm(L, q);
}

Complex poFacetAmplitude(const Vec3& r0, const Vec3& r1, const Vec3& r2, const Vec3& n, double k, const Vec3& kInc,
                         const Vec3& eInc, const Vec3& sHat, const Vec3& pRec) {
  // J_PO / H0 = 2 n x (kInc x eInc) (H_i = kInc x E_i / eta); receive projection pRec . J.
  const double polarization = pRec.dot(n.cross(kInc.cross(eInc)));
  if (polarization == 0.0) return {0.0, 0.0};
  const Complex I = triangleIntegral(r0, r1, r2, k * (sHat - kInc));
  return Complex(0.0, -k / std::sqrt(kPi)) * polarization * I;
}

}  // namespace tagforge::em
