// Tests of em/po.h: both branches of the triangle phase integral against brute-force quadrature,
// the switch between them, limits, the square plate against its PO closed form, cross-pol and
// reciprocity of the facet amplitude. Formulation: docs/em-po.md.
#include "em/po.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "support/near.h"

namespace tagforge::em {
namespace {

constexpr double kPi = 3.14159265358979323846;
// triangleIntegral's switch (em/po.cpp, docs/em-po.md) takes the series when e^Y < C (estimated
// cancellation of the closed form). Since C >= 4 / W and Y <= 2W/3 for every triangle
// (W = |q_t| * extent of T along q_t), every triangle uses the series below W = 1.4
// (e^{2W/3} < 4/W up to W = 1.45); slivers keep it to larger W. The tests use this bound to sample
// each branch's regime.
constexpr double kSeriesAlwaysBelow = 1.4;

// ---------------------------------------------------------------------------------------------
// Deterministic random numbers (own mapping from the 64-bit engine: same values on every library).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {  // splitmix64
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  double logUniform(double a, double b) { return std::exp(uniform(std::log(a), std::log(b))); }
  Vec3 unitVector() {
    const double z = uniform(-1.0, 1.0);
    const double p = uniform(0.0, 2.0 * kPi);
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {s * std::cos(p), s * std::sin(p), z};
  }

 private:
  std::uint64_t state_;
};

struct Triangle {
  Vec3 r0, r1, r2;
  double area() const { return 0.5 * (r1 - r0).cross(r2 - r0).norm(); }
  Vec3 normal() const { return (r1 - r0).cross(r2 - r0).normalized(); }
};

std::string describe(const Triangle& t, const Vec3& q) {
  std::ostringstream os;
  os.precision(17);
  os << "r0 = (" << t.r0.transpose() << "), r1 = (" << t.r1.transpose() << "), r2 = (" << t.r2.transpose()
     << "), q = (" << q.transpose() << ")";
  return os.str();
}

std::string sci(double x) {
  std::ostringstream os;
  os.precision(3);
  os << std::scientific << x;
  return os.str();
}

std::string str(const Complex& c) {
  std::ostringstream os;
  os.precision(17);
  os << "(" << c.real() << ", " << c.imag() << ")";
  return os.str();
}

// Phase spread W of exp(j q.r) over the triangle: max - min of q.r_i (equal to that of q_t.r_i).
double phaseSpread(const Triangle& t, const Vec3& q) {
  const double a = q.dot(t.r0), b = q.dot(t.r1), c = q.dot(t.r2);
  return std::max({a, b, c}) - std::min({a, b, c});
}

// Random triangle of size ~ scale near an offset point: well shaped (kind 0), a sliver with
// aspect ~1e-3 (kind 1), or a right triangle (kind 2).
Triangle randomTriangle(Rng& rng, double scale, int kind) {
  const Vec3 centre = scale * rng.uniform(0.0, 3.0) * rng.unitVector();
  const Vec3 u = rng.unitVector();
  Vec3 v = rng.unitVector();
  v = (v - v.dot(u) * u).normalized();
  auto at = [&](double a, double b) -> Vec3 { return centre + scale * (a * u + b * v); };
  switch (kind) {
    case 1: {
      const double s = rng.uniform(0.3, 0.7);
      return {at(-0.5, 0.0), at(0.5, 0.0), at(s - 0.5, 1e-3 * rng.uniform(0.5, 2.0))};
    }
    case 2: return {at(0.0, 0.0), at(rng.uniform(0.2, 1.0), 0.0), at(0.0, rng.uniform(0.2, 1.0))};
    default: {
      Triangle t{at(rng.uniform(-1, 1), rng.uniform(-1, 1)), at(rng.uniform(-1, 1), rng.uniform(-1, 1)),
                 at(rng.uniform(-1, 1), rng.uniform(-1, 1))};
      if (t.area() < 0.05 * scale * scale) return randomTriangle(rng, scale, kind);
      return t;
    }
  }
}

// q with a given in-plane phase spread W (random in-plane direction) plus a random normal part
// of phase up to maxNormalPhase across one scale length (it is a constant phase over T).
Vec3 randomQ(Rng& rng, const Triangle& t, double spread, double maxNormalPhase, double scale) {
  const Vec3 n = t.normal();
  Vec3 dir = rng.unitVector();
  dir = (dir - dir.dot(n) * n).normalized();
  const double unitSpread = phaseSpread(t, dir);
  const double qn = rng.uniform(-maxNormalPhase, maxNormalPhase) / scale;
  return (spread / unitSpread) * dir + qn * n;
}

// ---------------------------------------------------------------------------------------------
// Brute-force reference: long-double product Gauss-Legendre on the Duffy square of each of
// M x M congruent subtriangles of the parameter simplex, M chosen so that the phase varies by at
// most 6 rad over a subtriangle (Gauss error bound of the 16-point rule there ~1e-28).
using LD = long double;

struct GaussRule {
  std::vector<LD> x, w;  // on [0, 1]
};

GaussRule gaussLegendre(int n) {
  GaussRule g;
  const LD pi = 3.141592653589793238462643383279502884L;
  for (int i = 0; i < n; ++i) {
    LD z = std::cos(pi * (static_cast<LD>(i) + 0.75L) / (static_cast<LD>(n) + 0.5L));
    LD dp = 0.0L;
    for (int it = 0; it < 100; ++it) {
      LD p0 = 1.0L, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const LD p2 = ((2.0L * k - 1.0L) * z * p1 - (k - 1.0L) * p0) / static_cast<LD>(k);
        p0 = p1;
        p1 = p2;
      }
      dp = static_cast<LD>(n) * (z * p1 - p0) / (z * z - 1.0L);
      const LD dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-19L) break;
    }
    LD p0 = 1.0L, p1 = z;
    for (int k = 2; k <= n; ++k) {
      const LD p2 = ((2.0L * k - 1.0L) * z * p1 - (k - 1.0L) * p0) / static_cast<LD>(k);
      p0 = p1;
      p1 = p2;
    }
    dp = static_cast<LD>(n) * (z * p1 - p0) / (z * z - 1.0L);
    g.x.push_back(0.5L * (1.0L - z));
    g.w.push_back(1.0L / ((1.0L - z * z) * dp * dp));  // 2/((1-z^2)P'^2), halved for [0, 1]
  }
  return g;
}

const GaussRule& rule16() {
  static const GaussRule g = gaussLegendre(16);
  return g;
}

Complex quadrature(const Triangle& t, const Vec3& q) {
  const LD qx = q.x(), qy = q.y(), qz = q.z();
  auto dot = [&](const Vec3& r) { return qx * r.x() + qy * r.y() + qz * r.z(); };
  const LD p0 = dot(t.r0);
  const LD alpha = dot(t.r1) - p0;  // phase = p0 + alpha u + beta v, r = r0 + u e1 + v e2
  const LD beta = dot(t.r2) - p0;
  const LD spread = std::max({0.0L, alpha, beta}) - std::min({0.0L, alpha, beta});
  const int M = std::max(1, static_cast<int>(std::ceil(static_cast<double>(spread) / 6.0)));
  const GaussRule& g = rule16();
  const LD h = 1.0L / static_cast<LD>(M);
  LD sumRe = 0.0L, sumIm = 0.0L;
  // Integral over a subtriangle with corner (u0, v0) and legs (du1, dv1), (du2, dv2) in (u, v).
  auto sub = [&](LD u0, LD v0, LD du1, LD dv1, LD du2, LD dv2) {
    LD re = 0.0L, im = 0.0L;
    for (std::size_t i = 0; i < g.x.size(); ++i) {
      const LD s = g.x[i];
      for (std::size_t k = 0; k < g.x.size(); ++k) {
        const LD tt = g.x[k];
        // Duffy: (s, t) in [0,1]^2 -> a = s (1 - t), b = s t on the unit simplex, Jacobian s.
        const LD a = s * (1.0L - tt), b = s * tt;
        const LD u = u0 + a * du1 + b * du2, v = v0 + a * dv1 + b * dv2;
        const LD ph = alpha * u + beta * v;
        const LD wgt = g.w[i] * g.w[k] * s;
        re += wgt * std::cos(ph);
        im += wgt * std::sin(ph);
      }
    }
    sumRe += re;
    sumIm += im;
  };
  for (int i = 0; i < M; ++i) {
    for (int j = 0; i + j < M; ++j) {
      const LD u0 = i * h, v0 = j * h;
      sub(u0, v0, h, 0.0L, 0.0L, h);                          // "up" subtriangle
      if (i + j < M - 1) sub(u0 + h, v0 + h, -h, 0.0L, 0.0L, -h);  // "down" subtriangle
    }
  }
  // Each subtriangle has parameter area h^2 / 2 = |det| / 2; the Duffy rule integrates over the
  // unit simplex (area 1/2) with the Jacobian s, so multiply by h^2 (the legs' determinant).
  const LD twoA = 2.0L * static_cast<LD>(t.area());
  const LD scale = twoA * h * h;
  const LD cr = std::cos(p0), ci = std::sin(p0);
  const LD re = scale * (cr * sumRe - ci * sumIm), im = scale * (cr * sumIm + ci * sumRe);
  return {static_cast<double>(re), static_cast<double>(im)};
}

// |a - b| / area with a readable failure message.
::testing::AssertionResult nearArea(const char* what, const Triangle& t, const Vec3& q, const Complex& actual,
                                    const Complex& expected, double tol) {
  const double err = std::abs(actual - expected) / t.area();
  if (std::isfinite(err) && err <= tol) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os.precision(6);
  os << what << ": " << describe(t, q) << ", W = " << phaseSpread(t, q) << ", area = " << t.area()
     << ": got " << str(actual) << ", reference " << str(expected) << ", |diff|/area = " << err << " > " << tol;
  return ::testing::AssertionFailure() << os.str();
}

// ---------------------------------------------------------------------------------------------

TEST(PoQuadrature, ReferenceMatchesAnalyticRightTriangle) {
  // \int over {u, v >= 0, u + v <= 1} of exp(j alpha u) = (1 + j alpha - exp(j alpha)) / alpha^2
  // = sum_m (j alpha)^m / (m + 2)! (the series for small alpha, where the first form cancels).
  const Triangle t{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  for (double alpha : {1e-3, 0.5, 3.0, 17.0, 123.0}) {
    const Vec3 q(alpha, 0, 0);
    const Complex j(0, 1);
    Complex exact = (1.0 + j * alpha - std::exp(j * alpha)) / (alpha * alpha);
    if (alpha < 1.0) {
      exact = 0.0;
      Complex term = 0.5;  // m = 0
      for (int m = 0; m < 40; ++m) {
        exact += term;
        term *= j * alpha / static_cast<double>(m + 3);
      }
    }
    EXPECT_TRUE(nearArea("quadrature", t, q, quadrature(t, q), exact, 1e-14));
  }
}

TEST(PoTriangleIntegral, SeriesMatchesQuadratureInItsRegime) {
  Rng rng(20240601);
  double worst = 0.0;
  for (int i = 0; i < 600; ++i) {
    const double scale = (i % 3 == 0) ? 1e-3 : 1.0;
    const Triangle t = randomTriangle(rng, scale, i % 3);
    const double W = (i % 50 == 0) ? 0.0 : rng.logUniform(1e-12, kSeriesAlwaysBelow);
    const Vec3 q = randomQ(rng, t, W, 50.0, scale);
    const Complex ref = quadrature(t, q);
    const Complex got = triangleIntegralSeries(t.r0, t.r1, t.r2, q);
    worst = std::max(worst, std::abs(got - ref) / t.area());
    EXPECT_TRUE(nearArea("series", t, q, got, ref, 1e-11));
    // In this regime triangleIntegral is the series (bit for bit).
    EXPECT_EQ(triangleIntegral(t.r0, t.r1, t.r2, q), got) << describe(t, q);
  }
  RecordProperty("worst_error_over_area", sci(worst));
}

TEST(PoTriangleIntegral, SeriesStaysAccurateSomewhatBeyondItsRegime) {
  // Slivers use the series to larger W (up to Y = ln C); it stays accurate there (error < eps e^Y).
  Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    const Triangle t = randomTriangle(rng, 1.0, i % 3);
    const Vec3 q = randomQ(rng, t, rng.uniform(kSeriesAlwaysBelow, 15.0), 50.0, 1.0);
    EXPECT_TRUE(nearArea("series", t, q, triangleIntegralSeries(t.r0, t.r1, t.r2, q), quadrature(t, q), 1e-11));
  }
}

TEST(PoTriangleIntegral, ClosedFormMatchesQuadratureInItsRegime) {
  Rng rng(99);
  double worst = 0.0;
  for (int i = 0; i < 400; ++i) {
    const double scale = (i % 3 == 0) ? 1e-3 : 1.0;
    const Triangle t = randomTriangle(rng, scale, i % 3);
    const Vec3 q = randomQ(rng, t, rng.logUniform(kSeriesAlwaysBelow, 200.0), 500.0, scale);
    const Complex ref = quadrature(t, q);
    const Complex got = triangleIntegralClosedForm(t.r0, t.r1, t.r2, q);
    worst = std::max(worst, std::abs(got - ref) / t.area());
    EXPECT_TRUE(nearArea("closed form", t, q, got, ref, 1e-11));
  }
  RecordProperty("worst_error_over_area", sci(worst));
}

TEST(PoTriangleIntegral, ClosedFormNearlyPerpendicularToAnEdge) {
  // q_t (almost) perpendicular to an edge: q.a_m ~ 0 for that edge, no loss of precision (sinc form).
  Rng rng(3);
  for (int i = 0; i < 100; ++i) {
    const Triangle t = randomTriangle(rng, 1.0, i % 3);
    const Vec3 n = t.normal();
    const Vec3 edge = (t.r1 - t.r0).normalized();
    const Vec3 perp = n.cross(edge);
    const double tilt = (i % 2 == 0) ? 0.0 : rng.logUniform(1e-12, 1e-3);
    const Vec3 dir = (perp + tilt * edge).normalized();
    const Vec3 q = rng.logUniform(2.0, 100.0) / phaseSpread(t, dir) * dir + rng.uniform(-30, 30) * n;
    EXPECT_TRUE(nearArea("closed form", t, q, triangleIntegralClosedForm(t.r0, t.r1, t.r2, q), quadrature(t, q),
                         1e-11));
  }
}

TEST(PoTriangleIntegral, DispatcherAccurateEverywhere) {
  // triangleIntegral to 1e-11 of the area over W from 1e-14 to 300, all triangle kinds.
  Rng rng(1234567);
  double worst = 0.0;
  for (int i = 0; i < 600; ++i) {
    const double scale = (i % 2 == 0) ? 3.8e-3 : 1.0;
    const Triangle t = randomTriangle(rng, scale, i % 3);
    const Vec3 q = randomQ(rng, t, rng.logUniform(1e-14, 300.0), 2000.0, scale);
    const Complex ref = quadrature(t, q);
    const Complex got = triangleIntegral(t.r0, t.r1, t.r2, q);
    worst = std::max(worst, std::abs(got - ref) / t.area());
    EXPECT_TRUE(nearArea("triangleIntegral", t, q, got, ref, 1e-11));
  }
  RecordProperty("worst_error_over_area", sci(worst));
}

TEST(PoTriangleIntegral, ContinuousAcrossTheSwitch) {
  // Along q = q_n n + f q_t the switch is crossed once (e^{f Y1} f < C1 is monotone in f). Find it
  // by bisection, using which branch triangleIntegral returns (bit for bit), and compare the values
  // just below and just above it with each other and with the quadrature reference. Measured:
  // jumps up to 2e-13 of the area (the closed form's eps C at the switch, slivers), series side 5e-14.
  Rng rng(42);
  int found = 0;
  for (int i = 0; i < 150; ++i) {
    const Triangle t = randomTriangle(rng, 1.0, i % 3);
    const Vec3 q0 = randomQ(rng, t, 1.0, 20.0, 1.0);
    const Vec3 n = t.normal();
    const Vec3 qn = q0.dot(n) * n, qt = q0 - qn;
    auto at = [&](double f) -> Vec3 { return qn + f * qt; };
    auto isSeries = [&](double f) {
      const Vec3 q = at(f);
      return triangleIntegral(t.r0, t.r1, t.r2, q) == triangleIntegralSeries(t.r0, t.r1, t.r2, q);
    };
    double lo = 1e-3, hi = 100.0;  // W = f here
    ASSERT_TRUE(isSeries(lo)) << describe(t, at(lo));
    ASSERT_FALSE(isSeries(hi)) << describe(t, at(hi));
    while (hi - lo > 1e-15 * hi) {
      const double mid = 0.5 * (lo + hi);
      (isSeries(mid) ? lo : hi) = mid;
    }
    ++found;
    const Vec3 qLo = at(lo), qHi = at(hi);
    const Complex below = triangleIntegral(t.r0, t.r1, t.r2, qLo);
    const Complex above = triangleIntegral(t.r0, t.r1, t.r2, qHi);
    std::ostringstream where;
    where << "switch at W = " << lo;
    EXPECT_TRUE(nearArea(("just above vs just below the switch, " + where.str()).c_str(), t, qHi, above, below,
                         1e-12));
    const Complex ref = quadrature(t, qLo);
    EXPECT_TRUE(nearArea(("series at the switch, " + where.str()).c_str(), t, qLo, below, ref, 1e-12));
    EXPECT_TRUE(nearArea(("closed form at the switch, " + where.str()).c_str(), t, qHi, above, ref, 1e-12));
  }
  EXPECT_EQ(found, 150);
}

TEST(PoTriangleIntegral, ZeroQGivesTheArea) {
  Rng rng(5);
  for (int i = 0; i < 50; ++i) {
    const Triangle t = randomTriangle(rng, (i % 2) ? 1.0 : 1e-3, i % 3);
    const Vec3 q = Vec3::Zero();
    const Complex area(t.area(), 0.0);
    EXPECT_TRUE(nearArea("triangleIntegral", t, q, triangleIntegral(t.r0, t.r1, t.r2, q), area, 1e-14));
    EXPECT_TRUE(nearArea("series", t, q, triangleIntegralSeries(t.r0, t.r1, t.r2, q), area, 1e-14));
    EXPECT_TRUE(nearArea("closed form", t, q, triangleIntegralClosedForm(t.r0, t.r1, t.r2, q), area, 1e-14));
  }
}

TEST(PoTriangleIntegral, NormalQGivesAreaTimesPhase) {
  // Well-shaped and right triangles (a sliver's normal is itself only known to eps / aspect, so
  // "q along the normal" is not well defined for it), and an exact axis-aligned case.
  Rng rng(6);
  for (int i = 0; i < 50; ++i) {
    const Triangle t = randomTriangle(rng, 1.0, (i % 2) * 2);
    const Vec3 q = rng.uniform(-200.0, 200.0) * t.normal();
    const Complex expected = t.area() * std::exp(Complex(0.0, q.dot(t.r0)));
    EXPECT_TRUE(nearArea("triangleIntegral", t, q, triangleIntegral(t.r0, t.r1, t.r2, q), expected, 1e-12));
  }
  const Triangle flat{{0.1, -0.2, 0.3}, {0.7, 0.1, 0.3}, {-0.4, 0.5, 0.3}};
  for (double qz : {-1234.5, -3.0, 0.25, 77.0, 5e4}) {
    const Vec3 q(0, 0, qz);
    const Complex expected = flat.area() * std::exp(Complex(0.0, qz * 0.3));
    EXPECT_TRUE(nearArea("triangleIntegral", flat, q, triangleIntegral(flat.r0, flat.r1, flat.r2, q), expected,
                         1e-14));
  }
}

TEST(PoTriangleIntegral, IndependentOfVertexOrderAndDegenerateIsZero) {
  Rng rng(8);
  for (int i = 0; i < 50; ++i) {
    const Triangle t = randomTriangle(rng, 1.0, i % 3);
    const Vec3 q = randomQ(rng, t, rng.logUniform(1e-6, 100.0), 10.0, 1.0);
    const Complex a = triangleIntegral(t.r0, t.r1, t.r2, q);
    // 1e-12: a sliver's area and normal are only known to ~eps L / h = 1e-13 (order-dependent).
    EXPECT_TRUE(nearArea("reversed order", t, q, triangleIntegral(t.r0, t.r2, t.r1, q), a, 1e-12));
    EXPECT_TRUE(nearArea("rotated order", t, q, triangleIntegral(t.r1, t.r2, t.r0, q), a, 1e-12));
  }
  const Vec3 a(0, 0, 0), b(1, 1, 1);
  EXPECT_EQ(triangleIntegral(a, b, 2.0 * b, Vec3(1, 2, 3)), Complex(0.0, 0.0));
  EXPECT_EQ(triangleIntegralClosedForm(a, b, 2.0 * b, Vec3(1, 2, 3)), Complex(0.0, 0.0));
  EXPECT_EQ(triangleIntegralSeries(a, b, 2.0 * b, Vec3(1, 2, 3)), Complex(0.0, 0.0));
  // Non-finite input gives NaN, never a silent zero.
  const Vec3 bad(std::nan(""), 0, 0);
  EXPECT_TRUE(std::isnan(triangleIntegral(bad, b, Vec3(0, 1, 0), Vec3(1, 2, 3)).real()));
  EXPECT_TRUE(std::isnan(triangleIntegral(a, b, Vec3(0, 1, 0), Vec3(1, std::nan(""), 3)).real()));
}

TEST(PoTriangleIntegral, SeriesFixedTermCount) {
  // terms > 0 sums exactly that many orders (m = 0 .. terms-1): one term is A exp(j q.rc);
  // enough terms equal the automatic series.
  Rng rng(11);
  for (int i = 0; i < 50; ++i) {
    const Triangle t = randomTriangle(rng, 1.0, i % 3);
    const Vec3 q = randomQ(rng, t, rng.uniform(0.01, 1.0), 10.0, 1.0);
    const Vec3 rc = (t.r0 + t.r1 + t.r2) / 3.0;
    EXPECT_TRUE(nearArea("series, 1 term", t, q, triangleIntegralSeries(t.r0, t.r1, t.r2, q, 1),
                         t.area() * std::exp(Complex(0.0, q.dot(rc))), 1e-14));
    EXPECT_TRUE(nearArea("series, 60 terms", t, q, triangleIntegralSeries(t.r0, t.r1, t.r2, q, 60),
                         triangleIntegralSeries(t.r0, t.r1, t.r2, q), 1e-15));
  }
}

// ---------------------------------------------------------------------------------------------
// Square plate (CONVENTIONS: centred at the origin in the xy-plane, normal +z) as two triangles.

struct Plate {
  double a;
  Vec3 p00, p10, p11, p01;
  explicit Plate(double side)
      : a(side),
        p00(-side / 2, -side / 2, 0),
        p10(side / 2, -side / 2, 0),
        p11(side / 2, side / 2, 0),
        p01(-side / 2, side / 2, 0) {}
  Complex amplitude(double k, const Vec3& kInc, const Vec3& eInc, const Vec3& sHat, const Vec3& pRec) const {
    const Vec3 n(0, 0, 1);
    return poFacetAmplitude(p00, p10, p11, n, k, kInc, eInc, sHat, pRec) +
           poFacetAmplitude(p00, p11, p01, n, k, kInc, eInc, sHat, pRec);
  }
  // Monostatic amplitude at look direction d for a polarization pair (receive, transmit).
  Complex monostatic(double k, const Direction& d, Pol pol) const {
    const Vec3 r = directionVector(d), th = thetaHat(d), ph = phiHat(d);
    const Vec3 rx = (pol == Pol::VV || pol == Pol::VH) ? th : ph;
    const Vec3 tx = (pol == Pol::VV || pol == Pol::HV) ? th : ph;
    return amplitude(k, -r, tx, r, rx);
  }
};

constexpr double kFreq = 79e9;

TEST(PoPlate, NormalIncidence) {
  const double k = wavenumber(kFreq), lambda = 2 * kPi / k;
  const Plate plate(10 * lambda);
  const double A = plate.a * plate.a;
  const double expected = 4 * kPi * A * A / (lambda * lambda);
  for (double phi : {0.0, 0.3, kPi / 2}) {
    for (Pol pol : {Pol::VV, Pol::HH}) {
      const Complex s = plate.monostatic(k, {0.0, phi}, pol);
      SCOPED_TRACE(std::string("pol ") + polName(pol) + ", phi = " + std::to_string(phi));
      EXPECT_NEAR_REL(std::norm(s), expected, 1e-9);
      // s = -j k A / sqrt(pi): phase -90 degrees with the plate centre as phase reference.
      EXPECT_NEAR_REL(s.imag(), -k * A / std::sqrt(kPi), 1e-9);
      EXPECT_NEAR(s.real(), 0.0, 1e-9 * std::abs(s));
    }
  }
}

TEST(PoPlate, PrincipalPlanePatternVVandHH) {
  // PO of a square plate of side a, monostatic at (theta, phi = 0 or 90 deg):
  //   s_VV = s_HH = (-j k A / sqrt(pi)) cos(theta) sinc(k a sin(theta)),
  //   sigma = (4 pi A^2 / lambda^2) cos^2(theta) sinc^2(k a sin(theta)) (docs/em-po.md).
  const double k = wavenumber(kFreq), lambda = 2 * kPi / k;
  const Plate plate(10 * lambda);
  const double A = plate.a * plate.a;
  const double peak = 4 * kPi * A * A / (lambda * lambda);
  int checked = 0;
  for (double phiDeg : {0.0, 90.0}) {
    for (int i = 0; i <= 6000; ++i) {
      const double thetaDeg = 0.01 * i;
      const Direction d{thetaDeg * kPi / 180, phiDeg * kPi / 180};
      const double x = k * plate.a * std::sin(d.theta);
      const double sinc = x == 0.0 ? 1.0 : std::sin(x) / x;
      const double ref = peak * std::cos(d.theta) * std::cos(d.theta) * sinc * sinc;
      const Complex sRef(0.0, -k * A / std::sqrt(kPi) * std::cos(d.theta) * sinc);
      if (ref < peak * std::pow(10.0, -2.5)) continue;
      for (Pol pol : {Pol::VV, Pol::HH}) {
        const Complex s = plate.monostatic(k, d, pol);
        SCOPED_TRACE(std::string("pol ") + polName(pol) + ", theta = " + std::to_string(thetaDeg) +
                     " deg, phi = " + std::to_string(phiDeg) + " deg, s = " + str(s) + ", reference " + str(sRef));
        EXPECT_NEAR_REL(std::norm(s), ref, 1e-6);
        EXPECT_LE(std::abs(s - sRef), 1e-7 * std::abs(sRef));
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(PoPlate, CrossPolZeroInPrincipalPlanes) {
  const double k = wavenumber(kFreq), lambda = 2 * kPi / k;
  const Plate plate(10 * lambda);
  const double sPeak = k * plate.a * plate.a / std::sqrt(kPi);
  for (double phiDeg : {0.0, 90.0, 180.0, 270.0}) {
    for (int i = 0; i <= 90; ++i) {
      const Direction d{i * kPi / 180, phiDeg * kPi / 180};
      for (Pol pol : {Pol::VH, Pol::HV}) {
        const Complex s = plate.monostatic(k, d, pol);
        EXPECT_LE(std::abs(s), 1e-12 * sPeak) << polName(pol) << " at theta = " << i << " deg, phi = " << phiDeg
                                              << " deg: s = " << str(s);
      }
    }
  }
  // Bistatic, incidence and observation both in the xz-plane: VH = HV = 0 as well.
  for (int i = 0; i < 90; i += 7) {
    for (int j = -89; j < 90; j += 11) {
      const Direction di{i * kPi / 180, 0.0};
      const Direction ds{std::abs(j) * kPi / 180, j < 0 ? kPi : 0.0};
      const Vec3 kInc = -directionVector(di), sHat = directionVector(ds);
      const Complex vh = plate.amplitude(k, kInc, phiHat(di), sHat, thetaHat(ds));
      const Complex hv = plate.amplitude(k, kInc, thetaHat(di), sHat, phiHat(ds));
      EXPECT_LE(std::abs(vh), 1e-12 * sPeak) << "bistatic VH, theta_i = " << i << ", theta_s = " << j << ": " << str(vh);
      EXPECT_LE(std::abs(hv), 1e-12 * sPeak) << "bistatic HV, theta_i = " << i << ", theta_s = " << j << ": " << str(hv);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Reciprocity of the facet amplitude: s(kInc, eInc -> sHat, pRec) = s(-sHat, pRec -> -kInc, eInc).
// PO holds it exactly for backscatter (any facet, any polarizations: s_pq = s_qp) and in the
// specular direction; for other bistatic pairs PO is not reciprocal (next test).

Vec3 perpendicularUnit(Rng& rng, const Vec3& dir) {
  Vec3 v = rng.unitVector();
  return (v - v.dot(dir) * dir).normalized();
}

TEST(PoFacet, ReciprocalInBackscatter) {
  Rng rng(77);
  const double k = wavenumber(kFreq);
  for (int i = 0; i < 200; ++i) {
    const Triangle t = randomTriangle(rng, 5e-3, i % 3);
    const Vec3 n = t.normal();
    Vec3 sHat = rng.unitVector();
    if (sHat.dot(n) < 0) sHat = -sHat;  // lit side
    const Vec3 kInc = -sHat;
    const Vec3 eInc = perpendicularUnit(rng, kInc), pRec = perpendicularUnit(rng, sHat);
    const Complex forward = poFacetAmplitude(t.r0, t.r1, t.r2, n, k, kInc, eInc, sHat, pRec);
    const Complex reverse = poFacetAmplitude(t.r0, t.r1, t.r2, n, k, -sHat, pRec, -kInc, eInc);
    EXPECT_LE(std::abs(forward - reverse), 1e-12 * std::max(std::abs(forward), k * t.area()))
        << describe(t, k * (sHat - kInc)) << ": forward " << str(forward) << ", reverse " << str(reverse);
  }
}

TEST(PoFacet, ReciprocalInSpecularDirection) {
  Rng rng(78);
  const double k = wavenumber(kFreq);
  for (int i = 0; i < 200; ++i) {
    const Triangle t = randomTriangle(rng, 5e-3, i % 3);
    const Vec3 n = t.normal();
    Vec3 kInc = rng.unitVector();
    if (kInc.dot(n) > 0) kInc = -kInc;  // toward the lit face
    const Vec3 sHat = kInc - 2.0 * kInc.dot(n) * n;
    const Vec3 eInc = perpendicularUnit(rng, kInc), pRec = perpendicularUnit(rng, sHat);
    const Complex forward = poFacetAmplitude(t.r0, t.r1, t.r2, n, k, kInc, eInc, sHat, pRec);
    const Complex reverse = poFacetAmplitude(t.r0, t.r1, t.r2, n, k, -sHat, pRec, -kInc, eInc);
    EXPECT_LE(std::abs(forward - reverse), 1e-12 * std::max(std::abs(forward), k * t.area()))
        << describe(t, k * (sHat - kInc)) << ": forward " << str(forward) << ", reverse " << str(reverse);
  }
}

TEST(PoFacet, PolarizationFactorIdentityAndGeneralBistaticNonReciprocity) {
  // s = (-j k / sqrt(pi)) [(p.kInc)(n.e) - (p.e)(n.kInc)] I(k (sHat - kInc)) for any facet.
  Rng rng(79);
  const double k = wavenumber(kFreq);
  for (int i = 0; i < 100; ++i) {
    const Triangle t = randomTriangle(rng, 5e-3, i % 3);
    const Vec3 n = t.normal();
    Vec3 kInc = rng.unitVector();
    if (kInc.dot(n) > 0) kInc = -kInc;
    const Vec3 sHat = rng.unitVector();
    const Vec3 e = perpendicularUnit(rng, kInc), p = perpendicularUnit(rng, sHat);
    const double factor = p.dot(kInc) * n.dot(e) - p.dot(e) * n.dot(kInc);
    const Complex expected =
        Complex(0.0, -k / std::sqrt(kPi)) * factor * triangleIntegral(t.r0, t.r1, t.r2, k * (sHat - kInc));
    const Complex got = poFacetAmplitude(t.r0, t.r1, t.r2, n, k, kInc, e, sHat, p);
    EXPECT_LE(std::abs(got - expected), 1e-13 * k * t.area()) << "got " << str(got) << ", expected " << str(expected);
  }
  // Normal incidence on the plate, E-plane observation at theta: the forward factor is cos(theta),
  // the reversed one 1 (PO is not reciprocal for general bistatic pairs; docs/em-po.md).
  const double lambda = 2 * kPi / k;
  const Plate plate(10 * lambda);
  for (double thetaDeg : {10.0, 30.0, 50.0}) {
    const Direction ds{thetaDeg * kPi / 180, 0.0};
    const Vec3 kInc(0, 0, -1), eInc(1, 0, 0), sHat = directionVector(ds), pRec = thetaHat(ds);
    const Complex forward = plate.amplitude(k, kInc, eInc, sHat, pRec);
    const Complex reverse = plate.amplitude(k, -sHat, pRec, -kInc, eInc);
    EXPECT_NEAR_REL(std::abs(forward) / std::abs(reverse), std::cos(ds.theta), 1e-9);
  }
}

}  // namespace
}  // namespace tagforge::em
