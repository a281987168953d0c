// [hardening] Numerical robustness of the solvers (docs/hardening.md): grazing incidence, rays
// hitting edges and vertices exactly, coincident faces, tiny (1 mm) and huge (100 m) meshes all
// give finite amplitudes, and where a closed form exists, the right value.
#include <gtest/gtest.h>

#include <cmath>

#include "em/analytic.h"
#include "em/po_solver.h"
#include "em/sbr.h"
#include "geometry/generators.h"
#include "geometry/mesh.h"
#include "support/near.h"

namespace tagforge::em {
namespace {

using geometry::Mesh;

void expectFinite(const std::vector<Amplitudes>& a, const std::string& what) {
  for (const auto& amp : a)
    for (int p = 0; p < 4; ++p)
      EXPECT_TRUE(std::isfinite(amp.s[p].real()) && std::isfinite(amp.s[p].imag()))
          << what << ": pol " << p << " = " << amp.s[p];
}

double sigmaVV(const Solver& s, double theta_deg, double phi_deg, double f, const std::string& what) {
  const auto a = s.solve({degToRad(theta_deg), degToRad(phi_deg)}, std::nullopt, {f});
  expectFinite(a, what);
  return std::norm(a[0][Pol::VV]);
}

// An n x n grid of squares (2 triangles each) tiling [-w/2, w/2]^2 in z = 0.
Mesh gridPlate(double w, int n) {
  Mesh m;
  const uint32_t part = m.part("plate");
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x0 = -w / 2 + w * i / n, x1 = -w / 2 + w * (i + 1) / n;
      const double y0 = -w / 2 + w * j / n, y1 = -w / 2 + w * (j + 1) / n;
      m.addConvexPolygon({{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}}, part);
    }
  m.weld();
  return m;
}

constexpr double kF = 10e9;
const double kLambda = 299792458.0 / kF;

TEST(Robustness, GrazingIncidenceIsFiniteAndSmall) {
  const double a = 10 * kLambda;
  const Mesh plate = geometry::makePlate({a, a});
  const Mesh tri = geometry::makeTrihedral({a, a, a, geometry::TrihedralFaces::Triangular});
  const double broadside = analytic::plateNormal(a * a, kLambda);
  SbrSolver sbr(plate, {});
  PoSolver po(plate, {kLambda / 4, 0});
  for (double t : {89.0, 89.999, 90.0, 90.001, 91.0}) {
    const std::string what = "plate theta " + std::to_string(t);
    EXPECT_LE(sigmaVV(sbr, t, 0, kF, "sbr " + what), broadside) << what;
    EXPECT_LE(sigmaVV(po, t, 0, kF, "po " + what), broadside) << what;
    EXPECT_LE(sigmaVV(sbr, t, 37, kF, "sbr " + what), broadside) << what;
  }
  // From straight below (theta 180) the plate's back face is at broadside again.
  EXPECT_NEAR_DB(sigmaVV(po, 180, 0, kF, "po theta 180"), broadside, 0.1);
  // Trihedral faces seen edge-on (theta 90, phi 0 and 90 graze two faces).
  SbrSolver sbrTri(tri, {});
  for (double p : {0.0, 90.0}) (void)sigmaVV(sbrTri, 90, p, kF, "trihedral grazing phi " + std::to_string(p));
}

TEST(Robustness, RaysOnEdgesAndVerticesCountOnce) {
  // 3 x 3 squares of width w/3 under an odd launch grid: at broadside the ray rows and columns
  // through the centre run exactly along the shared edges, and the central rays hit vertices.
  // A ray counted by two triangles (or lost between them) would move the closed form by dB.
  const double w = 9 * kLambda;
  const Mesh m = gridPlate(w, 3);
  SbrOptions o;
  o.rays_per_lambda = 3.0;  // 27 x 27 cells: odd, centre cell on the middle edges
  SbrSolver sbr(m, o);
  const auto g = sbr.launchGrid({0, 0}, kF);
  ASSERT_EQ(g.nu % 2, 1) << g.nu;
  const double ref = analytic::plateNormal(w * w, kLambda);
  EXPECT_NEAR_DB(sigmaVV(sbr, 0, 0, kF, "grid plate broadside"), ref, 0.1);
  // Diagonal incidence along the triangles' shared diagonals.
  const double s45 = sigmaVV(sbr, 0, 45, kF, "grid plate phi 45");
  EXPECT_NEAR_DB(s45, ref, 0.1);
  PoSolver po(m, {0.0, 0});
  EXPECT_NEAR_REL(sigmaVV(po, 0, 0, kF, "po grid plate"), ref, 1e-6);
}

TEST(Robustness, CoincidentFacesStayFinite) {
  // The same plate twice (a common CAD export artefact): every ray meets two identical faces.
  const double a = 10 * kLambda;
  Mesh m = geometry::makePlate({a, a});
  m.merge(geometry::makePlate({a, a}));
  const double one = analytic::plateNormal(a * a, kLambda);
  SbrSolver sbr(m, {});
  const double s = sigmaVV(sbr, 0, 0, kF, "coincident sbr");
  // Embree reports one of the two faces per ray: one plate's return, not zero and not a blow-up.
  EXPECT_NEAR_DB(s, one, 0.5);
  PoSolver po(m, {kLambda / 4, 0});
  const double p = sigmaVV(po, 0, 0, kF, "coincident po");
  EXPECT_GT(p, 0.0);
  EXPECT_LE(p, 4 * one * (1 + 1e-6));  // at most both faces in phase
  for (double t : {10.0, 45.0, 80.0}) (void)sigmaVV(sbr, t, 20, kF, "coincident sbr theta " + std::to_string(t));
}

TEST(Robustness, TinyOneMillimetreMesh) {
  // 1 mm parts at 79 GHz (a quarter wavelength): PO has a closed form at broadside; SBR and the
  // trihedral stay finite.
  const double f = 79e9, lambda = 299792458.0 / f, a = 1e-3;
  const Mesh plate = geometry::makePlate({a, a});
  PoSolver po(plate, {lambda / 4, 0});
  EXPECT_NEAR_REL(sigmaVV(po, 0, 0, f, "tiny po"), analytic::plateNormal(a * a, lambda), 1e-6);
  SbrSolver sbr(plate, {});
  EXPECT_GT(sigmaVV(sbr, 0, 0, f, "tiny sbr"), 0.0);
  const Mesh tri = geometry::makeTrihedral({a, a, a, geometry::TrihedralFaces::Triangular});
  SbrSolver sbrTri(tri, {});
  for (double t : {0.0, 54.7356, 90.0}) (void)sigmaVV(sbrTri, t, 45, f, "tiny trihedral");
}

TEST(Robustness, HugeHundredMetreMesh) {
  // A 100 m plate at 1 GHz (333 wavelengths): 4 pi A^2 / lambda^2 = 1.4e10 m^2 at broadside.
  const double f = 1e9, lambda = 299792458.0 / f, a = 100.0;
  const Mesh plate = geometry::makePlate({a, a});
  const double ref = analytic::plateNormal(a * a, lambda);
  PoSolver po(plate, {0.0, 0});  // the exact triangle integral needs no subdivision
  EXPECT_NEAR_REL(sigmaVV(po, 0, 0, f, "huge po"), ref, 1e-6);
  SbrOptions o;
  o.rays_per_lambda = 2.0;
  SbrSolver sbr(plate, o);
  EXPECT_NEAR_DB(sigmaVV(sbr, 0, 0, f, "huge sbr"), ref, 0.2);
  (void)sigmaVV(sbr, 60, 30, f, "huge sbr oblique");
  // Far from the origin: the phase reference survives 100 m offsets without losing precision.
  Mesh far = plate;
  far.transform(Eigen::Affine3d(Eigen::Translation3d(100.0, -100.0, 50.0)));
  PoSolver poFar(far, {0.0, 0});
  EXPECT_NEAR_REL(sigmaVV(poFar, 0, 0, f, "huge po offset"), ref, 1e-6);
}

TEST(Robustness, AbsurdRayGridRefusedBeforeAllocating) {
  const Mesh plate = geometry::makePlate({1.5, 1.5});
  SbrOptions o;
  o.rays_per_lambda = 100;
  SbrSolver sbr(plate, o);
  try {
    (void)sbr.solve({0, 0}, std::nullopt, {79e9});
    FAIL() << "a 1.6e9-ray grid was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--max-rays"), std::string::npos) << e.what();
  }
  sbr.setMaxRays(1e3);
  EXPECT_THROW((void)sbr.solve({0, 0}, std::nullopt, {1e9}), InputError);  // 1e3 < 5^2 * 100^2
}

}  // namespace
}  // namespace tagforge::em
