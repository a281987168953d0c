// Fabrication solid (geometry/solid.h): CGAL corefinement unions of closed pieces, verified
// against analytic volumes and, for whole tags, against an independent ray-parity
// inside/outside test.
#include "geometry/solid.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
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

// Connected components of a triangle mesh (triangles joined through shared vertices).
int components(const Mesh& m) {
  std::vector<uint32_t> parent(m.numVertices());
  for (uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
  auto find = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const Tri& t : m.triangles) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  std::set<uint32_t> roots;
  for (const Tri& t : m.triangles) roots.insert(find(t[0]));
  return static_cast<int>(roots.size());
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
// (Moller-Trumbore), majority vote over three random directions. A small bounding-volume
// hierarchy only skips triangles whose box the ray misses.
class RayParity {
 public:
  explicit RayParity(const Mesh& m) {
    for (size_t t = 0; t < m.numTriangles(); ++t) {
      Tri3 tri;
      tri.v0 = m.corner(t, 0);
      tri.e1 = m.corner(t, 1) - tri.v0;
      tri.e2 = m.corner(t, 2) - tri.v0;
      tri.box.extend(m.corner(t, 0)).extend(m.corner(t, 1)).extend(m.corner(t, 2));
      tris_.push_back(tri);
    }
    if (!tris_.empty()) {
      nodes_.resize(1);
      buildInto(0, 0, tris_.size());
    }
  }

  // Crossings of the ray o + s d, s > 0.
  int crossings(const Vec3& o, const Vec3& d) const {
    const Vec3 inv = d.cwiseInverse();
    int n = 0;
    std::vector<size_t> stack = {0};
    while (!stack.empty() && !nodes_.empty()) {
      const Node& node = nodes_[stack.back()];
      stack.pop_back();
      if (!hitsBox(node.box, o, inv)) continue;
      if (node.left == 0) {
        for (size_t i = node.begin; i < node.end; ++i) n += hits(tris_[i], o, d);
      } else {
        stack.push_back(node.left);
        stack.push_back(node.left + 1);
      }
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
    Eigen::AlignedBox3d box;
  };
  struct Node {
    Eigen::AlignedBox3d box;
    size_t begin = 0, end = 0;
    size_t left = 0;  // children at left, left + 1; 0 for a leaf
  };

  static int hits(const Tri3& t, const Vec3& o, const Vec3& d) {
    const Vec3 p = d.cross(t.e2);
    const double det = t.e1.dot(p);
    if (det == 0.0) return 0;  // ray parallel to the triangle's plane
    const double inv = 1.0 / det;
    const Vec3 s = o - t.v0;
    const double u = s.dot(p) * inv;
    if (u < 0.0 || u > 1.0) return 0;
    const Vec3 q = s.cross(t.e1);
    const double v = d.dot(q) * inv;
    if (v < 0.0 || u + v > 1.0) return 0;
    return t.e2.dot(q) * inv > 0.0 ? 1 : 0;
  }

  static bool hitsBox(const Eigen::AlignedBox3d& b, const Vec3& o, const Vec3& inv) {
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      double lo = (b.min()[a] - o[a]) * inv[a], hi = (b.max()[a] - o[a]) * inv[a];
      if (lo > hi) std::swap(lo, hi);
      t0 = std::max(t0, lo);
      t1 = std::min(t1, hi);
    }
    return t0 <= t1;
  }

  // Node id covers triangles [begin, end); children are stored side by side.
  void buildInto(size_t id, size_t begin, size_t end) {
    Eigen::AlignedBox3d box, centres;
    for (size_t i = begin; i < end; ++i) {
      box.extend(tris_[i].box);
      centres.extend(tris_[i].box.center());
    }
    nodes_[id].box = box;
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    nodes_[id].left = 0;
    if (end - begin <= 4) return;
    int axis;
    centres.sizes().maxCoeff(&axis);
    const size_t mid = (begin + end) / 2;
    std::nth_element(tris_.begin() + static_cast<std::ptrdiff_t>(begin),
                     tris_.begin() + static_cast<std::ptrdiff_t>(mid),
                     tris_.begin() + static_cast<std::ptrdiff_t>(end),
                     [axis](const Tri3& a, const Tri3& b) {
                       return a.box.center()[axis] < b.box.center()[axis];
                     });
    const size_t left = nodes_.size();
    nodes_.resize(left + 2);
    nodes_[id].left = left;
    buildInto(left, begin, mid);
    buildInto(left + 1, mid, end);
  }

  std::vector<Tri3> tris_;
  std::vector<Node> nodes_;
};

// Draws `count` points with `draw`, classifies them with CGAL's side-of-mesh (points CGAL calls
// boundary are redrawn) and requires the ray-parity oracle to agree on every one. Returns the
// number of points inside.
template <class Draw>
int expectSidesAgree(const Mesh& m, int count, std::mt19937_64& rng, Draw draw, const std::string& what) {
  SCOPED_TRACE(what);
  std::vector<Vec3> pts;
  std::vector<int> side;
  int boundaryRedraws = 0;
  while (static_cast<int>(pts.size()) < count) {
    std::vector<Vec3> batch;
    for (int i = static_cast<int>(pts.size()); i < count; ++i) batch.push_back(draw());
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
    if (rayInside != (side[i] > 0) && ++disagree <= 10)
      ADD_FAILURE() << "point " << i << " (" << pts[i].transpose().format(Eigen::IOFormat(17))
                    << ") m: CGAL side " << side[i] << ", ray parity "
                    << (rayInside ? "inside" : "outside");
  }
  EXPECT_EQ(disagree, 0) << "of " << pts.size() << " points";
  return inside;
}

// `count` points uniform in the bounding box enlarged by 5% on every side; the inside fraction
// also estimates the volume (checked to 5 standard deviations).
void expectSideAgreesWithRayParity(const Mesh& m, int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  Eigen::AlignedBox3d box = m.bbox();
  const Vec3 pad = 0.05 * box.sizes();
  box.min() -= pad;
  box.max() += pad;
  std::uniform_real_distribution<double> ux(box.min().x(), box.max().x()),
      uy(box.min().y(), box.max().y()), uz(box.min().z(), box.max().z());
  std::ostringstream what;
  what << count << " uniform points, seed " << seed;
  const int inside = expectSidesAgree(m, count, rng, [&] { return Vec3(ux(rng), uy(rng), uz(rng)); },
                                      what.str());
  const double p = static_cast<double>(inside) / count;
  ASSERT_GT(inside, 0);
  const double monteCarloVolume = p * box.volume();
  EXPECT_NEAR_REL(monteCarloVolume, m.signedVolume(), 5 * std::sqrt((1 - p) / (p * count)));
}

// `count` points near the surface: on a random triangle, moved along its normal by
// +-(1 um .. 1 mm, log-uniform), both sides.
void expectSideAgreesNearSurface(const Mesh& m, int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> tri(0, m.numTriangles() - 1);
  std::uniform_real_distribution<double> u01(0.0, 1.0), logOffset(std::log(1e-6), std::log(1e-3));
  auto draw = [&] {
    const size_t t = tri(rng);
    double a = u01(rng), b = u01(rng);
    if (a + b > 1) {
      a = 1 - a;
      b = 1 - b;
    }
    const Vec3 onFace = m.corner(t, 0) + a * (m.corner(t, 1) - m.corner(t, 0)) + b * (m.corner(t, 2) - m.corner(t, 0));
    const double offset = std::exp(logOffset(rng)) * (u01(rng) < 0.5 ? -1 : 1);
    return Vec3(onFace + offset * m.triangleNormal(t));
  };
  std::ostringstream what;
  what << count << " points near the surface, seed " << seed;
  const int inside = expectSidesAgree(m, count, rng, draw, what.str());
  // About half of them lie inside (less where the walls are thinner than the offset).
  EXPECT_GT(inside, count / 5);
  EXPECT_LT(inside, count * 4 / 5);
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
  expectSideAgreesNearSurface(s.mesh, 2000, 8);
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
  expectSideAgreesNearSurface(s.mesh, 2000, 12);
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
  corner.weld();
  EXPECT_TRUE(cgalIsClosed(corner));
  EXPECT_NEAR_REL(cgalVolume(corner), 2.0, 1e-12);
  EXPECT_EQ(cgalSideOfMesh(corner, {{0.5, 0.5, 0.5}, {1.5, 1.5, 1.5}, {1.5, 0.5, 0.5}}),
            (std::vector<int>{1, 1, -1}));
  EXPECT_THROW(cgalSideOfMesh(open, {{0.01, 0.01, 0.01}}), InternalError);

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

// ---------------------------------------------------------------- generators' pieces

// MilliSign tag (bits 11000101, 8 rows of 23/23/69.1 mm CRs, 75 mm bit pitch, 36 mm row pitch).
CrArrayParams milliSign(double tiltRad = 0.0, TrihedralFaces faces = TrihedralFaces::Triangular) {
  CrArrayParams p;
  p.bits = "11000101";
  p.d_x = 0.075;
  p.n_y = 8;
  p.p_y = 0.036;
  p.a1 = p.a2 = 0.023;
  p.a3 = 0.0691;
  p.tilt = tiltRad;
  p.faces = faces;
  p.base_thickness = 0.003;
  p.margin = 0.003;
  return p;
}

FabricationParams aluminium() {
  FabricationParams f;
  f.wall_thickness = 0.002;
  f.density = 2700.0;
  f.material = "aluminium";
  return f;
}

// Bounds every union must respect: at least the largest piece, at most the sum of the pieces.
void expectVolumeBounds(const Solid& s, const std::vector<SolidPiece>& pieces) {
  double sum = 0.0, largest = 0.0;
  for (const auto& p : pieces) {
    const double v = p.mesh.signedVolume();
    sum += v;
    largest = std::max(largest, v);
  }
  EXPECT_GT(s.report.volume_m3, largest);
  EXPECT_LT(s.report.volume_m3, sum);
}

void checkTag(const CrArrayParams& p, const std::string& what, uint64_t seed) {
  const FabricationParams fab = aluminium();
  const std::vector<SolidPiece> pieces = crArrayPieces(p, fab);
  ASSERT_EQ(pieces.size(), static_cast<size_t>(3 * crCount(p) + 1));
  const auto t0 = std::chrono::steady_clock::now();
  const Solid s = unionPieces(pieces);
  const double dt = seconds(t0);
  std::cout << "[ SOLID    ] " << what << ": " << pieces.size() << " pieces, union " << dt
            << " s, " << s.mesh.numTriangles() << " triangles, volume " << s.report.volume_m3 * 1e6
            << " cm^3, mass " << s.report.mass_kg * 1e3 << " g\n";
  expectValidSolid(s, what);
  expectVolumeBounds(s, pieces);
  ASSERT_EQ(s.report.materials.size(), 1u);
  EXPECT_NEAR_REL(s.report.materials[0].volume_m3, s.report.volume_m3, 1e-9);
  EXPECT_NEAR_REL(s.report.mass_kg, fab.density * s.report.volume_m3, 1e-9);
  // One connected body: every CR is fused to the base plate. (Its genus is not 0: where the
  // walls of neighbouring CRs overlap they close tunnels over the base plate.)
  EXPECT_EQ(components(s.mesh), 1);
  std::cout << "[ SOLID    ] " << what << ": genus " << (2 - eulerCharacteristic(s.mesh)) / 2 << "\n";
  const auto t1 = std::chrono::steady_clock::now();
  expectSideAgreesWithRayParity(s.mesh, 10000, seed);
  expectSideAgreesNearSurface(s.mesh, 2000, seed + 1);
  std::cout << "[ SOLID    ] " << what << ": side-of-mesh vs ray parity on 12000 points " << seconds(t1)
            << " s\n";
}

TEST(SolidCrArray, MilliSignTagIsAClosedSolidAgreeingWithRayParity) {
  checkTag(milliSign(), "MilliSign tag", 2024);
}

TEST(SolidCrArray, TiltedTwentyDegrees) {
  CrArrayParams p = milliSign(20.0 * kPi / 180.0);
  // Tilted, the 2 mm walls reach 3.34 mm below the tag plane: crArrayPieces wants a thicker base.
  p.base_thickness = 0.004;
  checkTag(p, "MilliSign tag, tilt 20 deg", 2025);
}

// The square-face trihedral's pieces are three axis-aligned boxes [-t, a_u] x [-t, a_v] x [-t, 0]:
// the union's volume follows by inclusion-exclusion. Rotated and moved, it must not change.
TEST(SolidTrihedral, SquareFacePiecesHaveTheAnalyticVolume) {
  const TrihedralParams p{0.023, 0.031, 0.0691, TrihedralFaces::Square};
  const FabricationParams fab = aluminium();
  const double t = fab.wall_thickness;
  const double a1 = p.a1 + t, a2 = p.a2 + t, a3 = p.a3 + t;  // grown edges
  const double expected = t * (a2 * a3 + a3 * a1 + a1 * a2) - t * t * (a1 + a2 + a3) + t * t * t;
  Eigen::Affine3d xf = Eigen::Affine3d::Identity();
  xf.rotate(Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()));
  xf.translation() = Vec3(-0.1, 0.02, 0.005);
  for (const bool moved : {false, true}) {
    std::vector<SolidPiece> pieces = trihedralPieces(p, fab, "cr/");
    ASSERT_EQ(pieces.size(), 3u);
    if (moved)
      for (auto& piece : pieces) piece.mesh.transform(xf);
    const Solid s = unionPieces(pieces);
    expectValidSolid(s, moved ? "square trihedral, moved" : "square trihedral");
    EXPECT_NEAR_REL(s.report.volume_m3, expected, 1e-9) << (moved ? "moved" : "canonical");
    EXPECT_NEAR_REL(s.report.mass_kg, fab.density * expected, 1e-9);
    EXPECT_EQ(eulerCharacteristic(s.mesh), 2);
    expectSideAgreesWithRayParity(s.mesh, 10000, moved ? 5 : 6);
    expectSideAgreesNearSurface(s.mesh, 2000, moved ? 15 : 16);
  }
}

// Equal edges: trihedralPieces' triangular plates are exactly the hand-made thick trihedral.
TEST(SolidTrihedral, TriangularPiecesWithEqualEdgesHaveTheAnalyticVolume) {
  const double a = 0.023;
  const FabricationParams fab = aluminium();
  const Solid s = unionPieces(trihedralPieces({a, a, a, TrihedralFaces::Triangular}, fab));
  expectValidSolid(s, "triangular trihedral");
  EXPECT_NEAR_REL(s.report.volume_m3, thickTrihedralVolume(a, fab.wall_thickness), 1e-9);
  EXPECT_EQ(eulerCharacteristic(s.mesh), 2);
}

TEST(SolidTrihedral, TriangularPiecesWithUnequalEdges) {
  const FabricationParams fab = aluminium();
  const std::vector<SolidPiece> pieces =
      trihedralPieces({0.023, 0.023, 0.0691, TrihedralFaces::Triangular}, fab);
  const Solid s = unionPieces(pieces);
  expectValidSolid(s, "unequal triangular trihedral");
  expectVolumeBounds(s, pieces);
  EXPECT_EQ(eulerCharacteristic(s.mesh), 2);
  expectSideAgreesWithRayParity(s.mesh, 10000, 8);
  expectSideAgreesNearSurface(s.mesh, 2000, 9);
}

}  // namespace
}  // namespace tagforge::geometry
