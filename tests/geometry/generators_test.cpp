// Property tests for every generator: areas against formulas, normals, orientation and
// watertightness of the EM surfaces, and closed outward fabrication pieces.
#include <gtest/gtest.h>

#include <cmath>

#include "geometry/generators.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::geometry;

namespace {
double partArea(const Mesh& m, const std::string& name) {
  for (const auto& p : m.parts())
    if (p.name == name) return p.area_m2;
  ADD_FAILURE() << "no part " << name;
  return 0.0;
}
Vec3 partNormal(const Mesh& m, const std::string& name) {
  for (size_t t = 0; t < m.numTriangles(); ++t)
    if (m.partOf(t) == name) return m.triangleNormal(t);
  ADD_FAILURE() << "no part " << name;
  return Vec3::Zero();
}
// Every triangle of a part has the same normal (planar faces).
void expectPlanarParts(const Mesh& m) {
  for (size_t t = 0; t < m.numTriangles(); ++t)
    EXPECT_GT(m.triangleNormal(t).dot(partNormal(m, m.partOf(t))), 1.0 - 1e-12) << "triangle " << t;
}
void expectPiecesClosedOutward(const std::vector<SolidPiece>& pieces) {
  ASSERT_FALSE(pieces.empty());
  for (const auto& p : pieces) {
    const EdgeReport r = p.mesh.edgeReport();
    EXPECT_TRUE(r.closed()) << p.mesh.partNames[0] << ": boundary " << r.boundary << " non-manifold " << r.nonManifold
                            << " misoriented " << r.misoriented;
    EXPECT_GT(p.mesh.signedVolume(), 0.0) << p.mesh.partNames[0];
    EXPECT_GT(p.density, 0.0);
  }
}
const FabricationParams kFab{};
}  // namespace

TEST(Plate, AreaNormalAndBbox) {
  const Mesh m = makePlate({0.3, 0.2});
  EXPECT_NEAR_REL(m.area(), 0.06, 1e-14);
  EXPECT_NEAR((partNormal(m, "plate") - Vec3::UnitZ()).norm(), 0.0, 1e-15);
  EXPECT_NEAR_REL(m.bbox().sizes().x(), 0.3, 1e-15);
  EXPECT_NEAR_REL(m.bbox().sizes().y(), 0.2, 1e-15);
  const EdgeReport r = m.edgeReport();
  EXPECT_EQ(r.boundary, 4u);
  EXPECT_EQ(r.misoriented + r.nonManifold, 0u);
  const auto pieces = platePieces({0.3, 0.2}, kFab);
  expectPiecesClosedOutward(pieces);
  EXPECT_NEAR_REL(pieces[0].mesh.signedVolume(), 0.06 * kFab.wall_thickness, 1e-12);
}

TEST(Dihedral, FacesPerpendicularAreasAndFoldWelded) {
  const DihedralParams p{0.12, 0.2};
  const Mesh m = makeDihedral(p);
  EXPECT_NEAR_REL(partArea(m, "face1"), p.a * p.b, 1e-14);
  EXPECT_NEAR_REL(partArea(m, "face2"), p.a * p.b, 1e-14);
  EXPECT_NEAR((partNormal(m, "face1") - Vec3::UnitZ()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((partNormal(m, "face2") - Vec3::UnitX()).norm(), 0.0, 1e-15);
  const EdgeReport r = m.edgeReport();
  EXPECT_EQ(r.boundary, 6u);  // the fold is shared, consistently oriented
  EXPECT_EQ(r.misoriented + r.nonManifold, 0u);
  expectPlanarParts(m);
  expectPiecesClosedOutward(dihedralPieces(p, kFab));
}

class TrihedralFacesTest : public ::testing::TestWithParam<TrihedralFaces> {};

TEST_P(TrihedralFacesTest, AreasPerpendicularNormalsAndWeldedEdges) {
  const TrihedralParams p{0.023, 0.031, 0.0691, GetParam()};
  const Mesh m = makeTrihedral(p);
  const bool tri = GetParam() == TrihedralFaces::Triangular;
  const double k = tri ? 0.5 : 1.0;
  EXPECT_NEAR_REL(partArea(m, "face1"), k * p.a2 * p.a3, 1e-14);
  EXPECT_NEAR_REL(partArea(m, "face2"), k * p.a3 * p.a1, 1e-14);
  EXPECT_NEAR_REL(partArea(m, "face3"), k * p.a1 * p.a2, 1e-14);
  const Vec3 n1 = partNormal(m, "face1"), n2 = partNormal(m, "face2"), n3 = partNormal(m, "face3");
  EXPECT_NEAR(n1.dot(n2), 0.0, 1e-15);
  EXPECT_NEAR(n2.dot(n3), 0.0, 1e-15);
  EXPECT_NEAR(n3.dot(n1), 0.0, 1e-15);
  EXPECT_NEAR((n1 - Vec3::UnitX()).norm() + (n2 - Vec3::UnitY()).norm() + (n3 - Vec3::UnitZ()).norm(), 0.0, 1e-15);
  expectPlanarParts(m);
  const EdgeReport r = m.edgeReport();
  EXPECT_EQ(r.misoriented + r.nonManifold, 0u);
  // Three shared edges from the corner; the rest is the open rim.
  EXPECT_EQ(r.edges - r.boundary, tri ? 3u : 3u + 3u);  // square faces: plus each face's diagonal
  EXPECT_NEAR_REL(m.bbox().max().x(), p.a1, 1e-15);
  EXPECT_NEAR_REL(m.bbox().max().y(), p.a2, 1e-15);
  EXPECT_NEAR_REL(m.bbox().max().z(), p.a3, 1e-15);
  const auto pieces = trihedralPieces(p, kFab);
  expectPiecesClosedOutward(pieces);
  // The inner faces of the pieces are the EM faces: no piece reaches into the open octant.
  for (const auto& piece : pieces)
    for (const auto& v : piece.mesh.vertices) EXPECT_LE(v.minCoeff(), 1e-15);
}

INSTANTIATE_TEST_SUITE_P(Both, TrihedralFacesTest,
                         ::testing::Values(TrihedralFaces::Triangular, TrihedralFaces::Square));

TEST(Icosphere, ClosedOutwardAndConvergesToSphere) {
  for (int s = 0; s <= 5; ++s) {
    const SphereParams p{0.05, s};
    const Mesh m = makeIcosphere(p);
    EXPECT_EQ(m.numTriangles(), 20u * (1u << (2 * s)));
    EXPECT_TRUE(m.isClosed());
    for (size_t t = 0; t < m.numTriangles(); ++t) ASSERT_GT(m.triangleNormal(t).dot(m.triangleCentroid(t)), 0.0);
    for (const auto& v : m.vertices) ASSERT_NEAR(v.norm(), p.radius, 1e-15);
    const double sphereArea = 4 * kPi * p.radius * p.radius;
    EXPECT_LT(m.area(), sphereArea);  // inscribed
    if (s == 5) {
      EXPECT_NEAR_REL(m.area(), sphereArea, 1e-3);
      EXPECT_NEAR_REL(m.signedVolume(), 4.0 / 3.0 * kPi * std::pow(p.radius, 3), 2e-3);
    }
  }
}

TEST(Prism, BoxAndPrismAreClosedWithExactVolume) {
  const Mesh box = makeBox({-1, -2, -3}, {1, 2, 3}, "b");
  EXPECT_TRUE(box.isClosed());
  EXPECT_NEAR_REL(box.signedVolume(), 2 * 4 * 6.0, 1e-14);
  // A clockwise triangle swept downward: still outward.
  const Mesh pr = makePrism({{0, 0, 0}, {0, 1, 0}, {1, 0, 0}}, {0, 0, -0.5}, "p");
  EXPECT_TRUE(pr.isClosed());
  EXPECT_NEAR_REL(pr.signedVolume(), 0.25, 1e-14);
}
