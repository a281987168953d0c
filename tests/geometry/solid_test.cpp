// Fabrication solid (geometry/solid.h): CGAL corefinement unions of closed pieces, verified
// against analytic volumes and, for whole tags, against an independent ray-parity
// inside/outside test.
#include "geometry/solid.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "geometry/generators.h"
#include "tests/support/near.h"

namespace tagforge::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

SolidPiece piece(Mesh mesh, const std::string& material = "aluminium", double density = 2700.0) {
  SolidPiece p;
  p.mesh = std::move(mesh);
  p.material = material;
  p.density = density;
  return p;
}

// V - E + F of a triangle mesh (2 per closed genus-0 component).
long eulerCharacteristic(const Mesh& m) {
  std::set<std::pair<uint32_t, uint32_t>> edges;
  std::set<uint32_t> used;
  for (const Tri& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = t[k], b = t[(k + 1) % 3];
      edges.insert({std::min(a, b), std::max(a, b)});
      used.insert(a);
    }
  return static_cast<long>(used.size()) - static_cast<long>(edges.size()) +
         static_cast<long>(m.numTriangles());
}

// Everything unionPieces promises about its result, checked independently where possible.
void expectValidSolid(const Solid& s, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_TRUE(s.report.closed);
  EXPECT_TRUE(s.report.manifold);
  EXPECT_FALSE(s.report.self_intersecting);
  EXPECT_TRUE(s.report.outward);
  ASSERT_FALSE(s.mesh.empty());
  ASSERT_EQ(s.mesh.partNames.size(), 1u);
  EXPECT_EQ(s.mesh.partNames[0], "solid");
  const EdgeReport er = s.mesh.edgeReport();
  EXPECT_TRUE(er.closed()) << "edges " << er.edges << ", boundary " << er.boundary
                           << ", non-manifold " << er.nonManifold << ", misoriented "
                           << er.misoriented;
  EXPECT_TRUE(cgalIsClosed(s.mesh));
  EXPECT_FALSE(cgalSelfIntersects(s.mesh));
  EXPECT_NEAR_REL(s.mesh.signedVolume(), s.report.volume_m3, 1e-9);
  EXPECT_NEAR_REL(cgalVolume(s.mesh), s.report.volume_m3, 1e-12);
}

// Three overlapping thick plates forming a trihedral corner: plate i lies in the plane
// x_i in [-t, 0], its two other coordinates >= -t with sum <= a. The plates overlap in the
// corner and share the coplanar faces x_j = -t.
std::vector<SolidPiece> thickTrihedral(double a, double t, const Vec3& at = Vec3::Zero()) {
  std::vector<SolidPiece> out;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    auto pt = [&](double u, double v) {
      Vec3 p = Vec3::Zero();
      p[j] = u;
      p[k] = v;
      return Vec3(p + at);
    };
    Vec3 off = Vec3::Zero();
    off[i] = -t;
    out.push_back(piece(makePrism({pt(-t, -t), pt(a + t, -t), pt(-t, a + t)}, off,
                                  "plate" + std::to_string(i))));
  }
  return out;
}
double thickTrihedralVolume(double a, double t) {
  // Inclusion-exclusion: 3 plates, 3 pairwise overlaps, 1 triple overlap (the cube [-t,0]^3).
  const double plate = t * (a + 2 * t) * (a + 2 * t) / 2;
  const double pair = (a + t) * t * t + t * t * t / 3;
  return 3 * plate - 3 * pair + t * t * t;
}

// ---------------------------------------------------------------- ray-parity oracle

// Independent inside test: parity of the crossings of a ray with the triangles
// (Moller-Trumbore), majority vote over three random directions.
class RayParity {
 public:
  explicit RayParity(const Mesh& m) {
    for (size_t t = 0; t < m.numTriangles(); ++t) {
      Tri3 tri;
      tri.v0 = m.corner(t, 0);
      tri.e1 = m.corner(t, 1) - tri.v0;
      tri.e2 = m.corner(t, 2) - tri.v0;
      tris_.push_back(tri);
    }
  }

  int crossings(const Vec3& o, const Vec3& d) const {
    int n = 0;
    for (const Tri3& t : tris_) {
      const Vec3 p = d.cross(t.e2);
      const double det = t.e1.dot(p);
      if (det == 0.0) continue;  // ray parallel to the triangle's plane
      const double inv = 1.0 / det;
      const Vec3 s = o - t.v0;
      const double u = s.dot(p) * inv;
      if (u < 0.0 || u > 1.0) continue;
      const Vec3 q = s.cross(t.e1);
      const double v = d.dot(q) * inv;
      if (v < 0.0 || u + v > 1.0) continue;
      if (t.e2.dot(q) * inv > 0.0) ++n;
    }
    return n;
  }

  bool inside(const Vec3& p, std::mt19937_64& rng) const {
    std::normal_distribution<double> g(0.0, 1.0);
    int votes = 0;
    for (int r = 0; r < 3; ++r) {
      Vec3 d(g(rng), g(rng), g(rng));
      d.normalize();
      votes += crossings(p, d) % 2;
    }
    return votes >= 2;
  }

 private:
  struct Tri3 {
    Vec3 v0, e1, e2;
  };
  std::vector<Tri3> tris_;
};

// Samples `count` points uniformly in the mesh's bounding box enlarged by 5% on every side
// (points CGAL calls boundary are redrawn) and compares CGAL's side-of-mesh with ray parity.
// Returns the fraction of inside points.
double expectSideAgreesWithRayParity(const Mesh& m, int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  Eigen::AlignedBox3d box = m.bbox();
  const Vec3 pad = 0.05 * box.sizes();
  box.min() -= pad;
  box.max() += pad;
  std::uniform_real_distribution<double> ux(box.min().x(), box.max().x()),
      uy(box.min().y(), box.max().y()), uz(box.min().z(), box.max().z());
  std::vector<Vec3> pts;
  std::vector<int> side;
  int boundaryRedraws = 0;
  while (static_cast<int>(pts.size()) < count) {
    std::vector<Vec3> batch;
    for (int i = static_cast<int>(pts.size()); i < count; ++i) batch.emplace_back(ux(rng), uy(rng), uz(rng));
    const std::vector<int> s = cgalSideOfMesh(m, batch);
    for (size_t i = 0; i < batch.size(); ++i) {
      if (s[i] == 0) {
        ++boundaryRedraws;
        continue;
      }
      pts.push_back(batch[i]);
      side.push_back(s[i]);
    }
  }
  EXPECT_LT(boundaryRedraws, count / 100);
  const RayParity oracle(m);
  int disagree = 0, inside = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const bool rayInside = oracle.inside(pts[i], rng);
    inside += side[i] > 0;
    if (rayInside != (side[i] > 0)) {
      if (++disagree <= 10)
        ADD_FAILURE() << "point " << i << " (" << pts[i].transpose()
                      << ") m: CGAL side " << side[i] << ", ray parity "
                      << (rayInside ? "inside" : "outside");
    }
  }
  EXPECT_EQ(disagree, 0) << "of " << pts.size() << " points (seed " << seed << ")";
  return static_cast<double>(inside) / static_cast<double>(pts.size());
}

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---------------------------------------------------------------- unions of simple pieces

TEST(SolidUnion, TwoOverlappingBoxesHaveTheAnalyticVolume) {
  const Vec3 lo1(0, 0, 0), hi1(0.03, 0.02, 0.01);
  const Vec3 lo2(0.01, 0.005, 0.002), hi2(0.05, 0.03, 0.012);
  const Solid s = unionPieces({piece(makeBox(lo1, hi1, "a")), piece(makeBox(lo2, hi2, "b"))});
  expectValidSolid(s, "two boxes");
  const double v1 = (hi1 - lo1).prod(), v2 = (hi2 - lo2).prod();
  const double overlap = (hi1.cwiseMin(hi2) - lo1.cwiseMax(lo2)).prod();
  EXPECT_NEAR_REL(s.report.volume_m3, v1 + v2 - overlap, 1e-9);
  EXPECT_EQ(eulerCharacteristic(s.mesh), 2);
}

TEST(SolidUnion, BoxesTouchingOnACoplanarFaceMergeIntoOneSolid) {
  // B rests on part of A's top face; C touches A's side and shares A's bottom plane.
  const Solid s = unionPieces({piece(makeBox({0, 0, 0}, {0.04, 0.03, 0.003}, "base")),
                               piece(makeBox({0.01, 0.01, 0.003}, {0.02, 0.015, 0.02}, "post")),
                               piece(makeBox({0.04, 0.005, 0}, {0.05, 0.025, 0.002}, "tab"))});
  expectValidSolid(s, "touching boxes");
  const double expected = 0.04 * 0.03 * 0.003 + 0.01 * 0.005 * 0.017 + 0.01 * 0.02 * 0.002;
  EXPECT_NEAR_REL(s.report.volume_m3, expected, 1e-9);
  // One connected genus-0 body: the touching faces were merged, not just stacked.
  EXPECT_EQ(eulerCharacteristic(s.mesh), 2);
  // No vertex may remain inside the contact faces' interior (they are gone).
  for (const Vec3& v : s.mesh.vertices)
    EXPECT_FALSE(std::abs(v.z() - 0.003) < 1e-12 && v.x() > 0.0101 && v.x() < 0.0199 &&
                 v.y() > 0.0101 && v.y() < 0.0149)
        << v.transpose();
}

TEST(SolidUnion, DisjointPiecesKeepTwoBodies) {
  const Solid s = unionPieces({piece(makeBox({0, 0, 0}, {0.01, 0.01, 0.01}, "a")),
                               piece(makeBox({0.02, 0, 0}, {0.03, 0.02, 0.01}, "b"))});
  expectValidSolid(s, "disjoint boxes");
  EXPECT_NEAR_REL(s.report.volume_m3, 1e-6 + 2e-6, 1e-9);
  EXPECT_EQ(eulerCharacteristic(s.mesh), 4);
}

TEST(SolidUnion, ObliquePrismFromMakePrismRestingOnABox) {
  // A hexagonal prism swept obliquely, standing on a box (coplanar contact at z = 0).
  std::vector<Vec3> hex;
  const double r = 0.01;
  for (int i = 0; i < 6; ++i)
    hex.emplace_back(r * std::cos(i * kPi / 3), r * std::sin(i * kPi / 3), 0.0);
  const Vec3 offset(0.004, -0.002, 0.015);
  const double hexArea = 1.5 * std::sqrt(3.0) * r * r;
  const Solid alone = unionPieces({piece(makePrism(hex, offset, "hex"))});
  expectValidSolid(alone, "prism alone");
  EXPECT_NEAR_REL(alone.report.volume_m3, hexArea * offset.z(), 1e-9);

  const Solid s = unionPieces({piece(makePrism(hex, offset, "hex")),
                               piece(makeBox({-0.02, -0.02, -0.004}, {0.02, 0.02, 0}, "base"))});
  expectValidSolid(s, "prism on box");
  EXPECT_NEAR_REL(s.report.volume_m3, hexArea * offset.z() + 0.04 * 0.04 * 0.004, 1e-9);
  EXPECT_EQ(eulerCharacteristic(s.mesh), 2);
}

TEST(SolidUnion, ThickTrihedralOfThreeOverlappingPrisms) {
  const double a = 0.023, t = 0.002;
  const Solid s = unionPieces(thickTrihedral(a, t));
  expectValidSolid(s, "thick trihedral");
  EXPECT_NEAR_REL(s.report.volume_m3, thickTrihedralVolume(a, t), 1e-9);
  EXPECT_EQ(eulerCharacteristic(s.mesh), 2);
  expectSideAgreesWithRayParity(s.mesh, 2000, 7);
}

TEST(SolidUnion, ReportsVolumeAndMassPerMaterial) {
  // Aluminium: two overlapping boxes; PLA: a box resting on them (touching, not overlapping).
  std::vector<SolidPiece> pieces = {
      piece(makeBox({0, 0, 0}, {0.02, 0.02, 0.002}, "al1"), "aluminium", 2700),
      piece(makeBox({0.01, 0, 0}, {0.03, 0.02, 0.002}, "al2"), "aluminium", 2700),
      piece(makeBox({0, 0, 0.002}, {0.01, 0.01, 0.012}, "pla"), "pla", 1240)};
  const Solid s = unionPieces(pieces);
  expectValidSolid(s, "two materials");
  ASSERT_EQ(s.report.materials.size(), 2u);
  const MaterialVolume& al = s.report.materials[0];
  const MaterialVolume& pla = s.report.materials[1];
  EXPECT_EQ(al.material, "aluminium");
  EXPECT_EQ(pla.material, "pla");
  EXPECT_EQ(al.density, 2700);
  EXPECT_EQ(pla.density, 1240);
  EXPECT_NEAR_REL(al.volume_m3, 0.03 * 0.02 * 0.002, 1e-9);
  EXPECT_NEAR_REL(pla.volume_m3, 0.01 * 0.01 * 0.01, 1e-9);
  EXPECT_NEAR_REL(al.mass_kg, 2700 * 0.03 * 0.02 * 0.002, 1e-9);
  EXPECT_NEAR_REL(pla.mass_kg, 1240 * 0.01 * 0.01 * 0.01, 1e-9);
  EXPECT_NEAR_REL(s.report.mass_kg, al.mass_kg + pla.mass_kg, 1e-12);
  EXPECT_NEAR_REL(s.report.volume_m3, al.volume_m3 + pla.volume_m3, 1e-9);
  EXPECT_EQ(eulerCharacteristic(s.mesh), 2);
}

TEST(SolidUnion, ManyTrihedralsOnABasePlate) {
  // A hand-made stand-in for a CR-array tag: a 4 x 3 grid of thick trihedrals on a base plate
  // (each trihedral's bottom plate rests on the base top face at z = -t).
  const double a = 0.023, t = 0.002, pitch = 0.03;
  std::vector<SolidPiece> pieces;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) {
      auto tri = thickTrihedral(a, t, Vec3(i * pitch, j * pitch, 0.0));
      for (auto& p : tri) pieces.push_back(std::move(p));
    }
  const Vec3 lo(-0.005, -0.005, -t - 0.003), hi(3 * pitch + a + 0.005, 2 * pitch + a + 0.005, -t);
  pieces.push_back(piece(makeBox(lo, hi, "base")));
  const auto t0 = std::chrono::steady_clock::now();
  const Solid s = unionPieces(pieces);
  std::cout << "[ SOLID    ] 12 trihedrals on a plate: " << pieces.size() << " pieces, "
            << seconds(t0) << " s, " << s.mesh.numTriangles() << " triangles\n";
  expectValidSolid(s, "trihedral grid");
  EXPECT_NEAR_REL(s.report.volume_m3, 12 * thickTrihedralVolume(a, t) + (hi - lo).prod(), 1e-9);
  EXPECT_EQ(eulerCharacteristic(s.mesh), 2);
  expectSideAgreesWithRayParity(s.mesh, 10000, 11);
}

// ---------------------------------------------------------------- failures and checks

TEST(SolidUnion, RejectsBadInput) {
  EXPECT_THROW(unionPieces({}), InternalError);
  Mesh open = makeBox({0, 0, 0}, {1, 1, 1}, "open");
  open.triangles.pop_back();
  open.triPart.pop_back();
  EXPECT_THROW(unionPieces({piece(open)}), InternalError);
  Mesh inverted = makeBox({0, 0, 0}, {1, 1, 1}, "inverted");
  for (Tri& t : inverted.triangles) std::swap(t[1], t[2]);
  EXPECT_THROW(unionPieces({piece(inverted)}), InternalError);
  // Two densities under one material name.
  EXPECT_THROW(unionPieces({piece(makeBox({0, 0, 0}, {1, 1, 1}, "a"), "al", 2700),
                            piece(makeBox({2, 0, 0}, {3, 1, 1}, "b"), "al", 2000)}),
               InternalError);
}

TEST(SolidUnion, BoxesTouchingAlongAnEdgeOnlyAreRejected) {
  // The union would have a non-manifold edge: not a fabricable solid.
  try {
    unionPieces({piece(makeBox({0, 0, 0}, {1, 1, 1}, "a")), piece(makeBox({1, 1, 0}, {2, 2, 1}, "b"))});
    FAIL() << "expected InternalError";
  } catch (const InternalError& e) {
    EXPECT_NE(std::string(e.what()).find("manifold"), std::string::npos) << e.what();
  }
}

TEST(SolidCheck, ClosedSelfIntersectionVolumeAndSide) {
  const Mesh box = makeBox({0, 0, 0}, {0.02, 0.03, 0.04}, "box");
  EXPECT_TRUE(cgalIsClosed(box));
  EXPECT_FALSE(cgalSelfIntersects(box));
  EXPECT_NEAR_REL(cgalVolume(box), 0.02 * 0.03 * 0.04, 1e-12);

  Mesh open = box;
  open.triangles.pop_back();
  open.triPart.pop_back();
  EXPECT_FALSE(cgalIsClosed(open));
  EXPECT_THROW(cgalVolume(open), InternalError);

  Mesh flipped = box;  // one triangle misoriented
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  EXPECT_FALSE(cgalIsClosed(flipped));

  // Unwelded copy (three vertices per triangle) is still closed: coordinates are joined.
  Mesh soup;
  const uint32_t pid = soup.part("soup");
  for (size_t t = 0; t < box.numTriangles(); ++t)
    soup.addTriangle(box.corner(t, 0), box.corner(t, 1), box.corner(t, 2), pid);
  EXPECT_TRUE(cgalIsClosed(soup));
  EXPECT_NEAR_REL(cgalVolume(soup), 0.02 * 0.03 * 0.04, 1e-12);

  // Two boxes sharing only a corner vertex: closed (each edge used twice), not a manifold.
  Mesh corner = makeBox({0, 0, 0}, {1, 1, 1}, "a");
  corner.merge(makeBox({1, 1, 1}, {2, 2, 2}, "b"));
  EXPECT_TRUE(cgalIsClosed(corner));

  // Two overlapping boxes merely appended intersect each other.
  Mesh both = box;
  both.merge(makeBox({0.01, 0.01, 0.01}, {0.05, 0.05, 0.05}, "other"));
  EXPECT_TRUE(cgalSelfIntersects(both));
  Mesh apart = box;
  apart.merge(makeBox({0.1, 0.1, 0.1}, {0.15, 0.15, 0.15}, "other"));
  EXPECT_FALSE(cgalSelfIntersects(apart));

  const std::vector<int> side =
      cgalSideOfMesh(box, {{0.01, 0.01, 0.01}, {0.03, 0.01, 0.01}, {0.02, 0.01, 0.01}, {0, 0, 0}});
  EXPECT_EQ(side, (std::vector<int>{1, -1, 0, 0}));
}

}  // namespace
}  // namespace tagforge::geometry
