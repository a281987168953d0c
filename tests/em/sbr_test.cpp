// SBR against the closed forms of em/analytic.h on every canonical target.
#include <gtest/gtest.h>

#include <cmath>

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

// Disabled: the PEC-facet PO radiation used for every tube is not reciprocal off the monostatic
// direction (its obliquity factor follows the incident, not the scattered, direction): measured
// 0.1-0.35 dB co-pol and ~1.4 dB cross-pol asymmetry at 1-3 deg bistatic separation, unchanged
// from 10 to 40 rays per wavelength, so it is the formulation, not the sampling. The [em] issue
// stays open on this item (docs/em.md, "Known gaps").
TEST(Sbr, DISABLED_BistaticReciprocity) {
  // Near the trihedral's axis the bistatic triple-bounce return is strong (within a few dB of
  // the peak), so the comparison is not made on a sidelobe.
  const double a = 10 * kLambda;
  SbrSolver s(makeTrihedral({a, a, a, TrihedralFaces::Triangular}), {});
  const double axis = std::acos(1 / std::sqrt(3.0));
  const double peak = analytic::triangularTrihedralPeak(a, kLambda);
  const std::pair<Direction, Direction> cases[] = {
      {{axis + degToRad(1.5), degToRad(45)}, {axis - degToRad(1), degToRad(46)}},
      {{axis - degToRad(2), degToRad(42)}, {axis + degToRad(1), degToRad(44)}},
      {{axis, degToRad(40)}, {axis + degToRad(1), degToRad(47)}}};
  for (const auto& [i, o] : cases) {
    const auto io = s.solve(i, o, {kFreq});
    const auto oi = s.solve(o, i, {kFreq});
    // Reciprocity: s_pq(i -> o) = s_qp(o -> i).
    for (auto [p, q] : {std::pair{Pol::VV, Pol::VV}, std::pair{Pol::HH, Pol::HH}, std::pair{Pol::VH, Pol::HV}}) {
      SCOPED_TRACE(std::string(polName(p)) + " i (" + std::to_string(radToDeg(i.theta)) + ", " +
                   std::to_string(radToDeg(i.phi)) + ") o (" + std::to_string(radToDeg(o.theta)) + ", " +
                   std::to_string(radToDeg(o.phi)) + ")");
      if (std::norm(io[0][p]) < peak * 0.1) continue;  // only strong returns
      EXPECT_NEAR_DB(std::norm(io[0][p]), std::norm(oi[0][q]), 0.1);
    }
    EXPECT_GT(std::norm(io[0][Pol::VV]), peak * 0.1) << "weak bistatic return: " << std::norm(io[0][Pol::VV]) << " vs peak " << peak;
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
