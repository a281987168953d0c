// SBR against the closed forms of em/analytic.h on every canonical target.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "em/analytic.h"
#include "em/sbr.h"
#include "em/sweep.h"
#include "geometry/generators.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::em;
using namespace tagforge::geometry;

namespace {
constexpr double kFreq = 10e9;
const double kLambda = 299792458.0 / kFreq;

double sigma(const Solver& s, double theta_deg, double phi_deg, Pol pol, SolveStats* st = nullptr) {
  const auto a = s.solve({degToRad(theta_deg), degToRad(phi_deg)}, std::nullopt, {kFreq}, st);
  return std::norm(a[0][pol]);
}
}  // namespace

TEST(Sbr, SquarePlateNormalIncidence) {
  const double a = 10 * kLambda;
  const Mesh m = makePlate({a, a});
  SbrSolver s(m, {});
  const double ref = analytic::plateNormal(a * a, kLambda);
  EXPECT_NEAR_DB(sigma(s, 0, 0, Pol::VV), ref, 0.2);
  EXPECT_NEAR_DB(sigma(s, 0, 0, Pol::HH), ref, 0.2);
  EXPECT_LT(sigma(s, 0, 0, Pol::VH), ref * 1e-6);
}

TEST(Sbr, SquarePlatePrincipalPlanePattern) {
  const double a = 10 * kLambda;
  const Mesh m = makePlate({a, a});
  SbrSolver s(m, {});
  const double peak = analytic::plateNormal(a * a, kLambda);
  int checked = 0;
  for (double th = 0; th <= 60.0 + 1e-9; th += 0.5) {
    const double ref = analytic::squarePlatePattern(a, kLambda, degToRad(th));
    if (ref < peak * std::pow(10.0, -2.5)) continue;
    for (Pol p : {Pol::VV, Pol::HH}) {
      SCOPED_TRACE("theta " + std::to_string(th) + " pol " + polName(p));
      EXPECT_NEAR_DB(sigma(s, th, 0, p), ref, 0.5);
    }
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(Sbr, DihedralDoubleBouncePeak) {
  const double a = 10 * kLambda, b = 12 * kLambda;
  const Mesh m = makeDihedral({a, b});
  SbrSolver s(m, {});
  const double ref = analytic::dihedralPeak(a, b, kLambda);
  EXPECT_NEAR_DB(sigma(s, 45, 0, Pol::VV), ref, 0.5);
  EXPECT_NEAR_DB(sigma(s, 45, 0, Pol::HH), ref, 0.5);
}

TEST(Sbr, TrihedralsOnTheSymmetricAxis) {
  const double a = 10 * kLambda;
  const double thetaAxis = radToDeg(std::acos(1 / std::sqrt(3.0)));
  {
    SbrSolver s(makeTrihedral({a, a, a, TrihedralFaces::Triangular}), {});
    EXPECT_NEAR_DB(sigma(s, thetaAxis, 45, Pol::VV), analytic::triangularTrihedralPeak(a, kLambda), 0.5);
    EXPECT_NEAR_DB(sigma(s, thetaAxis, 45, Pol::HH), analytic::triangularTrihedralPeak(a, kLambda), 0.5);
  }
  {
    SbrSolver s(makeTrihedral({a, a, a, TrihedralFaces::Square}), {});
    EXPECT_NEAR_DB(sigma(s, thetaAxis, 45, Pol::VV), analytic::squareTrihedralPeak(a, kLambda), 0.5);
  }
}

TEST(Sbr, Sphere) {
  const double r = 5 * kLambda;
  SbrSolver s(makeIcosphere({r, 6}), {});
  EXPECT_NEAR_DB(sigma(s, 30, 20, Pol::VV), analytic::sphere(r), 1.0);
  EXPECT_NEAR_DB(sigma(s, 0, 0, Pol::HH), analytic::sphere(r), 1.0);
}

TEST(Sbr, RayDensityConvergenceOnTrihedralPeak) {
  const double a = 10 * kLambda;
  const Mesh m = makeTrihedral({a, a, a, TrihedralFaces::Triangular});
  const double thetaAxis = radToDeg(std::acos(1 / std::sqrt(3.0)));
  SbrSolver s10(m, {10, 10, 0}), s20(m, {20, 10, 0});
  EXPECT_NEAR_DB(sigma(s10, thetaAxis, 45, Pol::VV), sigma(s20, thetaAxis, 45, Pol::VV), 0.1);
}

TEST(Sbr, SymmetricTrihedralMapIsSymmetricAboutPhi45) {
  const double a = 10 * kLambda;
  SbrSolver s(makeTrihedral({a, a, a, TrihedralFaces::Triangular}), {});
  for (double th : {30.0, 54.7, 70.0})
    for (double dphi : {5.0, 15.0, 30.0}) {
      SCOPED_TRACE("theta " + std::to_string(th) + " dphi " + std::to_string(dphi));
      // Mirror x <-> y swaps V with V and H with -H: sigma_VV and sigma_HH are symmetric.
      EXPECT_NEAR_DB(sigma(s, th, 45 + dphi, Pol::VV), sigma(s, th, 45 - dphi, Pol::VV), 0.1);
      EXPECT_NEAR_DB(sigma(s, th, 45 + dphi, Pol::HH), sigma(s, th, 45 - dphi, Pol::HH), 0.1);
    }
}

// Bistatic pairs near the trihedral's axis, where the bistatic triple-bounce return is strong
// (within a few dB of the peak), so the comparison is not made on a sidelobe.
namespace {
struct ReciprocityCase {
  Direction i, o;
  double maxOneWayCoDb;  // documented bound on the one-way trace's co-pol defect
};
std::vector<ReciprocityCase> trihedralReciprocityCases() {
  const double axis = std::acos(1 / std::sqrt(3.0));
  // Separations 2.6, 3.4 and 5.8 deg; returns 0.7, 0.5 and 0.1 of the peak.
  return {{{axis + degToRad(1.5), degToRad(45)}, {axis - degToRad(1), degToRad(46)}, 0.4},
          {{axis - degToRad(2), degToRad(42)}, {axis + degToRad(1), degToRad(44)}, 0.4},
          {{axis, degToRad(40)}, {axis + degToRad(1), degToRad(47)}, 1.6}};
}
double separationDeg(const ReciprocityCase& c) {
  return radToDeg(std::acos(std::clamp(directionVector(c.i).dot(directionVector(c.o)), -1.0, 1.0)));
}
std::string describe(const ReciprocityCase& c, Pol p) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s i (%.4f, %.4f) o (%.4f, %.4f) deg, separation %.2f deg", polName(p), radToDeg(c.i.theta),
                radToDeg(c.i.phi), radToDeg(c.o.theta), radToDeg(c.o.phi), separationDeg(c));
  return buf;
}
// Reciprocity: s_pq(i -> o) = s_qp(o -> i) (CONVENTIONS basis, no sign: the V/H vectors of a
// direction are the same for transmit and receive).
constexpr std::pair<Pol, Pol> kReciprocalPairs[] = {
    {Pol::VV, Pol::VV}, {Pol::HH, Pol::HH}, {Pol::VH, Pol::HV}, {Pol::HV, Pol::VH}};
}  // namespace

// The default (reciprocal-mean) estimator: 0.1 dB is the [em] issue's criterion. The mean is
// reciprocal by construction once the V/H transposition is right (a wrong pairing of VH and HV
// fails here); that it is also accurate is shown against PO-PO in ipo_reciprocity_test.cpp.
TEST(Sbr, BistaticReciprocity) {
  const double a = 10 * kLambda;
  SbrSolver s(makeTrihedral({a, a, a, TrihedralFaces::Triangular}), {});
  const double peak = analytic::triangularTrihedralPeak(a, kLambda);
  int crossChecked = 0;
  for (const auto& c : trihedralReciprocityCases()) {
    const auto io = s.solve(c.i, c.o, {kFreq});
    const auto oi = s.solve(c.o, c.i, {kFreq});
    ASSERT_GT(std::norm(io[0][Pol::VV]), peak * 0.05) << "weak bistatic return: " << std::norm(io[0][Pol::VV]) << " vs peak " << peak;
    for (auto [p, q] : kReciprocalPairs) {
      SCOPED_TRACE(describe(c, p));
      if (std::norm(io[0][p]) < peak * 1e-3) continue;  // only returns within 30 dB of the peak
      if (p == Pol::VH || p == Pol::HV) ++crossChecked;
      EXPECT_NEAR_DB(std::norm(io[0][p]), std::norm(oi[0][q]), 0.1);
      EXPECT_LT(std::abs(io[0][p] - oi[0][q]), 1e-3 * std::abs(io[0][p])) << "complex amplitudes differ: " << io[0][p] << " vs " << oi[0][q];
    }
  }
  EXPECT_GT(crossChecked, 0) << "no cross-pol return strong enough to compare";
}

// The one-way trace (BistaticMode::OneWay) is not reciprocal off the monostatic direction
// (docs/em.md, "Bistatic reciprocity"): this measures its defect and holds it to the documented
// bound: co-pol <= 0.4 dB at 2.6-3.4 deg separation (measured 0.10-0.30 dB), <= 1.6 dB at 5.8 deg
// (measured 1.1-1.4 dB, 10 dB below the peak); cross-pol <= 6.5 dB where within 30 dB of the peak.
TEST(Sbr, BistaticOneWayReciprocityDefect) {
  const double a = 10 * kLambda;
  SbrOptions o;
  o.bistatic = BistaticMode::OneWay;
  SbrSolver s(makeTrihedral({a, a, a, TrihedralFaces::Triangular}), o);
  const double peak = analytic::triangularTrihedralPeak(a, kLambda);
  double worstCross = 0;
  for (const auto& c : trihedralReciprocityCases()) {
    const auto io = s.solve(c.i, c.o, {kFreq});
    const auto oi = s.solve(c.o, c.i, {kFreq});
    for (auto [p, q] : kReciprocalPairs) {
      if (std::norm(io[0][p]) < peak * 1e-3) continue;
      const double d = 10 * std::log10(std::norm(io[0][p]) / std::norm(oi[0][q]));
      std::printf("one-way defect %s: %+.3f dB (|s|^2 %.4g of the peak)\n", describe(c, p).c_str(), d, std::norm(io[0][p]) / peak);
      if (p == Pol::VV || p == Pol::HH)
        EXPECT_LE(std::abs(d), c.maxOneWayCoDb) << describe(c, p);
      else
        worstCross = std::max(worstCross, std::abs(d));
    }
  }
  // Cross-pol 27 dB below the peak (the 6 deg case only): measured 6.0 dB; bounded at the
  // measurement plus 0.5 dB, so a regression of the forward trace shows and an improvement passes.
  EXPECT_LE(worstCross, 6.5);
}

// Single bounce with the symmetric obliquity is exactly reciprocal: on a plate whose projection
// the launch grid tiles exactly (both directions in the xz-plane), the tube sum is the exact PO
// integral of the plate for either launch direction, so forward and reverse one-way traces agree
// to rounding. (With the incident-side obliquity alone HH would differ by cos(20)/cos(24).)
TEST(Sbr, BistaticSingleBounceOneWayIsReciprocal) {
  const double a = 10.3 * kLambda;
  SbrOptions o;
  o.bistatic = BistaticMode::OneWay;
  SbrSolver s(makePlate({a, a}), o);
  const Direction i{degToRad(20), 0.0}, r{degToRad(24), degToRad(180)};
  const auto io = s.solve(i, r, {kFreq});
  const auto oi = s.solve(r, i, {kFreq});
  for (auto [p, q] : {std::pair{Pol::VV, Pol::VV}, std::pair{Pol::HH, Pol::HH}}) {
    SCOPED_TRACE(polName(p));
    EXPECT_GT(std::norm(io[0][p]), 1e-3 * analytic::plateNormal(a * a, kLambda));
    EXPECT_LT(std::abs(io[0][p] - oi[0][q]), 1e-9 * std::abs(io[0][p])) << io[0][p] << " vs " << oi[0][q];
  }
}

TEST(Sbr, DeterministicForAnyThreadCount) {
  const double a = 10 * kLambda;
  const Mesh m = makeTrihedral({a, a, a, TrihedralFaces::Square});
  SbrSolver s1(m, {10, 10, 1}), s2(m, {10, 10, 2}), s3(m, {10, 10, 3});
  const Direction d{degToRad(50), degToRad(30)};
  const auto r1 = s1.solve(d, std::nullopt, {kFreq, 1.1 * kFreq});
  const auto r2 = s2.solve(d, std::nullopt, {kFreq, 1.1 * kFreq});
  const auto r3 = s3.solve(d, std::nullopt, {kFreq, 1.1 * kFreq});
  for (size_t f = 0; f < 2; ++f)
    for (Pol p : kAllPols) {
      EXPECT_EQ(r1[f][p], r2[f][p]);
      EXPECT_EQ(r1[f][p], r3[f][p]);
    }
}

TEST(Sweep, MapIdenticalForAnyThreadCountAndRun) {
  const double a = 6 * kLambda;
  SbrSolver s(makeTrihedral({a, a, 2 * a, TrihedralFaces::Triangular}), {});
  SweepSpec sw;
  sw.freqs_hz = {kFreq, 1.05 * kFreq};
  for (int t = 0; t <= 80; t += 10) sw.theta.push_back(degToRad(t));
  sw.phi = {degToRad(0), degToRad(30), degToRad(60)};
  sw.threads = 1;
  const SweepResult one = runSweep(s, sw);
  sw.threads = 2;
  const SweepResult two = runSweep(s, sw);
  const SweepResult again = runSweep(s, sw);
  ASSERT_EQ(one.map.s.size(), two.map.s.size());
  for (size_t i = 0; i < one.map.s.size(); ++i) {
    ASSERT_EQ(one.map.s[i], two.map.s[i]) << "sample " << i;
    ASSERT_EQ(two.map.s[i], again.map.s[i]) << "sample " << i;
  }
  EXPECT_EQ(one.stats.rays, two.stats.rays);
}

TEST(Sbr, DihedralRolled45DegreesIsPureCrossPol) {
  // A dihedral rolled by psi about the look direction scatters S ~ [[cos 2psi, sin 2psi],
  // [sin 2psi, -cos 2psi]]: at psi = 45 deg all the double-bounce power is in VH and HV. This
  // checks the polarization bookkeeping through both reflections (E_r = 2 (n.E) n - E).
  const double a = 10 * kLambda;
  Mesh m = makeDihedral({a, a});
  const Direction look{degToRad(45), 0.0};
  Eigen::Affine3d roll = Eigen::Affine3d::Identity();
  roll.linear() = Eigen::AngleAxisd(degToRad(45), directionVector(look)).toRotationMatrix();
  m.transform(roll);
  SbrSolver s(m, {});
  const auto r = s.solve(look, std::nullopt, {kFreq});
  const double peak = analytic::dihedralPeak(a, a, kLambda);
  EXPECT_NEAR_DB(std::norm(r[0][Pol::VH]), peak, 0.5);
  EXPECT_NEAR_DB(std::norm(r[0][Pol::HV]), peak, 0.5);
  EXPECT_LT(std::norm(r[0][Pol::VV]), peak * 0.01);
  EXPECT_LT(std::norm(r[0][Pol::HH]), peak * 0.01);
  // Unrolled: co-pol, with VV and HH in opposite phase (two reflections).
  SbrSolver s0(makeDihedral({a, a}), {});
  const auto r0 = s0.solve(look, std::nullopt, {kFreq});
  EXPECT_NEAR_DB(std::norm(r0[0][Pol::VV]), peak, 0.5);
  EXPECT_LT(std::norm(r0[0][Pol::VH]), peak * 1e-6);
  EXPECT_LT(std::real(r0[0][Pol::VV] * std::conj(r0[0][Pol::HH])), 0.0);
}
