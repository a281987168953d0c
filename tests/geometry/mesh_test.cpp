#include <gtest/gtest.h>

#include "geometry/generators.h"
#include "geometry/mesh.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::geometry;

TEST(Mesh, TransformKeepsAreaAndReflectionKeepsOutwardNormals) {
  Mesh m = makeIcosphere({0.1, 2});
  const double area = m.area(), vol = m.signedVolume();
  Eigen::Affine3d xf = Eigen::Affine3d::Identity();
  xf.rotate(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  xf.translation() = Vec3(1, -2, 0.5);
  m.transform(xf);
  EXPECT_NEAR_REL(m.area(), area, 1e-12);
  EXPECT_NEAR_REL(m.signedVolume(), vol, 1e-12);
  Eigen::Affine3d mirror = Eigen::Affine3d::Identity();
  mirror.linear() = Vec3(-1, 1, 1).asDiagonal();
  m.transform(mirror);
  EXPECT_NEAR_REL(m.signedVolume(), vol, 1e-12);  // still positive: winding flipped
}

TEST(Mesh, MergeJoinsPartsByNameAndWeldCloses) {
  Mesh a = makeBox({0, 0, 0}, {1, 1, 1}, "x");
  const Mesh b = makeBox({2, 0, 0}, {3, 1, 1}, "x");
  a.merge(b);
  EXPECT_EQ(a.partNames.size(), 1u);
  EXPECT_EQ(a.numTriangles(), 24u);
  EXPECT_NEAR_REL(a.signedVolume(), 2.0, 1e-14);
  // A box made of unshared corners is open until welded.
  Mesh loose;
  const uint32_t pid = loose.part("loose");
  const Mesh box = makeBox({0, 0, 0}, {1, 1, 1}, "b");
  for (size_t t = 0; t < box.numTriangles(); ++t) loose.addTriangle(box.corner(t, 0), box.corner(t, 1), box.corner(t, 2), pid);
  EXPECT_FALSE(loose.isClosed());
  loose.weld(1e-9);
  EXPECT_TRUE(loose.isClosed());
  EXPECT_EQ(loose.numVertices(), 8u);
}

TEST(Mesh, SubdivisionKeepsAreaClosednessAndBoundsEdges) {
  const Mesh box = makeBox({0, 0, 0}, {0.1, 0.2, 0.3}, "b");
  const Mesh fine = box.subdivided(0.01);
  EXPECT_NEAR_REL(fine.area(), box.area(), 1e-12);
  EXPECT_TRUE(fine.isClosed());
  for (size_t t = 0; t < fine.numTriangles(); ++t)
    for (int k = 0; k < 3; ++k) ASSERT_LE((fine.corner(t, k) - fine.corner(t, (k + 1) % 3)).norm(), 0.01 * (1 + 1e-9));
  EXPECT_EQ(fine.partNames, box.partNames);
}

TEST(Mesh, EdgeReportFindsBoundaryAndMisorientation) {
  Mesh m;
  const uint32_t p = m.part("p");
  const uint32_t a = m.addVertex({0, 0, 0}), b = m.addVertex({1, 0, 0}), c = m.addVertex({0, 1, 0}), d = m.addVertex({1, 1, 0});
  m.addTriangle(a, b, c, p);
  m.addTriangle(b, c, d, p);  // shares b-c in the same direction: misoriented
  const EdgeReport r = m.edgeReport();
  EXPECT_EQ(r.edges, 5u);
  EXPECT_EQ(r.boundary, 4u);
  EXPECT_EQ(r.misoriented, 1u);
  EXPECT_FALSE(r.closed());
}
