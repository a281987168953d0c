// The PO solver (single bounce, shadowed) on the canonical targets it models.
#include <gtest/gtest.h>

#include <cmath>

#include "em/analytic.h"
#include "em/po_solver.h"
#include "geometry/generators.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::em;
using namespace tagforge::geometry;

namespace {
constexpr double kFreq = 10e9;
const double kLambda = 299792458.0 / kFreq;
double sigma(const Solver& s, double theta_deg, double phi_deg, Pol pol) {
  return std::norm(s.solve({degToRad(theta_deg), degToRad(phi_deg)}, std::nullopt, {kFreq})[0][pol]);
}
}  // namespace

TEST(PoSolver, SquarePlateNormalAndPrincipalPlanePattern) {
  const double a = 10 * kLambda;
  PoSolver s(makePlate({a, a}), {kLambda / 4, 0});
  const double peak = analytic::plateNormal(a * a, kLambda);
  EXPECT_NEAR_DB(sigma(s, 0, 0, Pol::VV), peak, 0.01);
  for (double th = 0; th <= 60.0; th += 0.5) {
    const double ref = analytic::squarePlatePattern(a, kLambda, degToRad(th));
    if (ref < peak * std::pow(10.0, -2.5)) continue;
    SCOPED_TRACE("theta " + std::to_string(th));
    EXPECT_NEAR_DB(sigma(s, th, 0, Pol::VV), ref, 0.01);
    EXPECT_NEAR_DB(sigma(s, th, 0, Pol::HH), ref, 0.01);
  }
}

TEST(PoSolver, SphereOpticalLimit) {
  const double r = 5 * kLambda;
  PoSolver s(makeIcosphere({r, 5}), {kLambda / 4, 0});
  EXPECT_NEAR_DB(sigma(s, 0, 0, Pol::VV), analytic::sphere(r), 1.0);
  EXPECT_NEAR_DB(sigma(s, 37, 110, Pol::HH), analytic::sphere(r), 1.0);
}

TEST(PoSolver, DihedralSingleBounceIsTheLitFace) {
  // At theta = 0 only face 1 (a x b, in z = 0) is lit; face 2 is edge-on. PO has no double bounce.
  const double a = 10 * kLambda, b = 12 * kLambda;
  PoSolver s(makeDihedral({a, b}), {kLambda / 4, 0});
  EXPECT_NEAR_DB(sigma(s, 0, 0, Pol::VV), analytic::plateNormal(a * b, kLambda), 0.05);
}

TEST(PoSolver, ShadowedPlateDoesNotScatter) {
  // Two identical parallel plates, one above the other: the lower is in the upper's shadow.
  const double a = 8 * kLambda;
  Mesh m = makePlate({a, a});
  Mesh lower = makePlate({a, a});
  Eigen::Affine3d down = Eigen::Affine3d::Identity();
  down.translation() = Vec3(0, 0, -2 * kLambda);
  m.merge(lower.transformed(down));
  PoSolver s(m, {kLambda / 4, 0});
  PoSolver single(makePlate({a, a}), {kLambda / 4, 0});
  EXPECT_NEAR_DB(sigma(s, 0, 0, Pol::VV), sigma(single, 0, 0, Pol::VV), 0.01);
  EXPECT_NEAR_DB(sigma(s, 0, 0, Pol::VV), analytic::plateNormal(a * a, kLambda), 0.01);
}

TEST(PoSolver, TrihedralSingleFaceSpecular) {
  // Looking along +x at the trihedral (theta = 90, phi = 0) only face1 (x = 0, a2 x a3 / 2) is
  // face-on; the other two are edge-on.
  const double a = 10 * kLambda;
  PoSolver s(makeTrihedral({a, a, a, TrihedralFaces::Triangular}), {kLambda / 4, 0});
  EXPECT_NEAR_DB(sigma(s, 90, 0, Pol::VV), analytic::plateNormal(0.5 * a * a, kLambda), 0.05);
}

TEST(PoSolver, DeterministicForAnyThreadCount) {
  const double r = 3 * kLambda;
  const Mesh m = makeIcosphere({r, 4});
  PoSolver s1(m, {kLambda / 4, 1}), s2(m, {kLambda / 4, 2});
  const auto a = s1.solve({0.3, 0.4}, std::nullopt, {kFreq});
  const auto b = s2.solve({0.3, 0.4}, std::nullopt, {kFreq});
  for (Pol p : kAllPols) EXPECT_EQ(a[0][p], b[0][p]);
}
