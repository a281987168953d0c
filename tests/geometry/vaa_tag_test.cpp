// Planar Van Atta array tag: closed forms against textbook worked examples, the pair/line table
// (centrosymmetry, whole-lambda_g differences, spread cap), the routes (drawn length, no overlap,
// clearance), the EM surface and the fabrication pieces, and the input errors.
#include "geometry/vaa_tag.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "core/error.h"
#include "core/units.h"
#include "geometry/solid.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::geometry;

namespace {

using Vec2 = Eigen::Vector2d;

VaaTagParams parseText(const std::string& text) {
  const Json j = Json::parse(text);
  ObjectReader r(j, "spec.json", "");
  r.consume("type");
  return parseVaaTag(r);
}

VaaTagParams hawkeyeExample() {
  const Json j = loadJsonFile(std::string(TAGFORGE_SOURCE_DIR) + "/examples/hawkeye_vaa_4x4.json");
  ObjectReader r(j, "hawkeye_vaa_4x4.json", "");
  EXPECT_EQ(r.string("type"), "vaa_tag");
  return parseVaaTag(r);
}

double polylineLength(const std::vector<Vec2>& c) {
  double len = 0.0;
  for (size_t k = 0; k + 1 < c.size(); ++k) len += (c[k + 1] - c[k]).norm();
  return len;
}

double partArea(const Mesh& m, const std::string& name) {
  for (const auto& p : m.parts())
    if (p.name == name) return p.area_m2;
  ADD_FAILURE() << "no part " << name;
  return 0.0;
}

std::string patchName(int i, int j) { return "patch/" + std::to_string(i) + "," + std::to_string(j); }

// ---- 2-D triangle geometry for the top-layer checks
struct Tri2 {
  std::array<Vec2, 3> v;
  Eigen::AlignedBox2d box;
  uint32_t part = 0;
};

// True if the interiors overlap (sharing an edge or a corner is not an overlap).
bool interiorsOverlap(const Tri2& a, const Tri2& b, double eps) {
  for (const Tri2* t : {&a, &b})
    for (int k = 0; k < 3; ++k) {
      const Vec2 e = t->v[(k + 1) % 3] - t->v[k];
      const Vec2 axis(-e.y(), e.x());
      double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
      for (const auto& p : a.v) a0 = std::min(a0, axis.dot(p)), a1 = std::max(a1, axis.dot(p));
      for (const auto& p : b.v) b0 = std::min(b0, axis.dot(p)), b1 = std::max(b1, axis.dot(p));
      const double tol = eps * axis.norm();
      if (a1 <= b0 + tol || b1 <= a0 + tol) return false;
    }
  return true;
}

double pointSegment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

// Distance between two triangles whose interiors do not overlap.
double triDistance(const Tri2& a, const Tri2& b) {
  double d = 1e300;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      d = std::min(d, pointSegment(a.v[i], b.v[k], b.v[(k + 1) % 3]));
      d = std::min(d, pointSegment(b.v[i], a.v[k], a.v[(k + 1) % 3]));
    }
  return d;
}

// Every pair of top-layer triangles from different parts: no interior overlap, and at least
// line_spacing apart unless the parts are a line and one of the two patches it feeds.
struct TopLayerReport {
  size_t triangles = 0, overlaps = 0, tooClose = 0;
  double closest = 1e300;  // smallest distance between unconnected parts
  std::string first;       // the first problem found
};

TopLayerReport checkTopLayer(const VaaLayout& lay, const Mesh& mesh) {
  TopLayerReport rep;
  std::vector<Tri2> tris;
  for (size_t t = 0; t < mesh.numTriangles(); ++t) {
    const Vec3 a = mesh.corner(t, 0), b = mesh.corner(t, 1), c = mesh.corner(t, 2);
    if (std::abs(a.z()) > 1e-12 || std::abs(b.z()) > 1e-12 || std::abs(c.z()) > 1e-12) continue;
    Tri2 tri;
    tri.v = {a.head<2>(), b.head<2>(), c.head<2>()};
    for (const auto& v : tri.v) tri.box.extend(v);
    tri.part = mesh.triPart[t];
    tris.push_back(tri);
  }
  rep.triangles = tris.size();
  std::map<std::string, uint32_t> id;
  for (size_t k = 0; k < mesh.partNames.size(); ++k) id[mesh.partNames[k]] = static_cast<uint32_t>(k);
  std::set<std::pair<uint32_t, uint32_t>> connected;
  for (size_t k = 0; k < lay.pairs.size(); ++k) {
    const uint32_t line = id.at("line/" + std::to_string(k));
    for (const auto& e : {patchName(lay.pairs[k].i0, lay.pairs[k].j0), patchName(lay.pairs[k].i1, lay.pairs[k].j1)}) {
      connected.insert({line, id.at(e)});
      connected.insert({id.at(e), line});
    }
  }
  const double s = lay.params.line_spacing;
  for (size_t a = 0; a < tris.size(); ++a)
    for (size_t b = a + 1; b < tris.size(); ++b) {
      if (tris[a].part == tris[b].part) continue;
      Eigen::AlignedBox2d grown = tris[a].box;
      grown.extend(grown.min() - Vec2(s, s)).extend(grown.max() + Vec2(s, s));
      if (!grown.intersects(tris[b].box)) continue;
      const std::string names = mesh.partNames[tris[a].part] + " / " + mesh.partNames[tris[b].part];
      if (interiorsOverlap(tris[a], tris[b], 1e-12)) {
        if (rep.first.empty()) rep.first = "overlap: " + names;
        rep.overlaps++;
        continue;
      }
      if (connected.count({tris[a].part, tris[b].part})) continue;
      const double d = triDistance(tris[a], tris[b]);
      rep.closest = std::min(rep.closest, d);
      if (d < s * (1.0 - 1e-9)) {
        if (rep.first.empty()) rep.first = "closer than line_spacing: " + names;
        rep.tooClose++;
      }
    }
  return rep;
}

void expectTopLayerClean(const VaaLayout& lay, const Mesh& mesh) {
  const TopLayerReport rep = checkTopLayer(lay, mesh);
  EXPECT_GT(rep.triangles, 0u);
  EXPECT_EQ(rep.overlaps, 0u) << rep.first;
  EXPECT_EQ(rep.tooClose, 0u) << rep.first;
  EXPECT_GE(rep.closest, lay.params.line_spacing * (1.0 - 1e-9)) << rep.first;
}

void expectTableProperties(const VaaLayout& lay) {
  const VaaTagParams& p = lay.params;
  const double lg = p.lambda_g;
  ASSERT_EQ(lay.pairs.size(), static_cast<size_t>(p.n * p.m / 2));
  ASSERT_EQ(lay.lines.size(), lay.pairs.size());
  double longest = 0.0;
  int zeros = 0;
  for (size_t k = 0; k < lay.pairs.size(); ++k) {
    const VaaPair& q = lay.pairs[k];
    // L = L_min + k lambda_g with k integer (to 1e-9 relative), each line at least its route.
    const double waves = (q.line_length - lay.shortest) / lg;
    EXPECT_NEAR(waves, std::round(waves), 1e-9 * q.line_length / lg) << "line " << k;
    EXPECT_EQ(std::lround(waves), q.extra_lambda_g) << "line " << k;
    EXPECT_GE(q.line_length, q.routed_distance * (1.0 - 1e-12)) << "line " << k;
    EXPECT_LT(q.line_length - q.routed_distance, lg) << "line " << k;
    // Drawn centreline length equals the table length.
    EXPECT_NEAR_REL(polylineLength(lay.lines[k].centreline), q.line_length, 1e-9);
    // ... and runs from feed point to feed point.
    EXPECT_NEAR((lay.lines[k].centreline.front() - lay.feedPoint(q.i0, q.j0)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((lay.lines[k].centreline.back() - lay.feedPoint(q.i1, q.j1)).norm(), 0.0, 1e-15);
    longest = std::max(longest, q.line_length);
    zeros += q.extra_lambda_g == 0;
  }
  EXPECT_GE(zeros, 1);  // the shortest line is the unpadded shortest route
  EXPECT_LE(longest - lay.shortest, p.max_spread_lambda_g * lg * (1.0 + 1e-12));
  // Every pair of lengths differs by a whole number of lambda_g.
  for (const auto& a : lay.pairs)
    for (const auto& b : lay.pairs) {
      const double waves = (a.line_length - b.line_length) / lg;
      EXPECT_NEAR(waves, std::round(waves), 1e-9 * longest / lg);
    }
}

}  // namespace

// ---------------------------------------------------------------- closed forms

// Balanis, Antenna Theory, 3rd ed., Example 14.1: er = 2.2, h = 0.1588 cm, fr = 10 GHz gives
// W = 1.186 cm, eps_reff = 1.972, dL = 0.081 cm, L = 0.906 cm (the book uses c = 3e8 m/s, we
// use the exact c: 0.1 % tolerance covers that and the book's rounding).
TEST(VaaTag, PatchDimensionsMatchBalanisExample14_1) {
  const PatchDimensions d = patchTransmissionLine(10e9, 2.2, 1.588e-3);
  EXPECT_NEAR_REL(d.width, 1.186e-2, 2e-3);
  EXPECT_NEAR_REL(d.eps_eff, 1.972, 1e-3);
  EXPECT_NEAR_REL(d.delta_l, 0.081e-2, 3e-3);
  EXPECT_NEAR_REL(d.length, 0.906e-2, 2e-3);
}

// Balanis, Example 14.3 (same patch, W = 1.186 cm, L = 0.906 cm): G1 = 0.00157 S,
// G12 = 6.1683e-4 S, R_in(y = 0) = 228.3 ohm, 50-ohm inset y0 = 0.3126 cm.
TEST(VaaTag, InsetCos2MatchesBalanisExample14_3) {
  const SlotConductance g = patchSlotConductance(10e9, 1.186e-2, 0.906e-2);
  EXPECT_NEAR_REL(g.g1, 0.00157, 5e-3);  // the book rounds G1 to 3 digits
  EXPECT_NEAR_REL(g.g12, 6.1683e-4, 3e-3);
  EXPECT_NEAR_REL(1.0 / (2.0 * (g.g1 + g.g12)), 228.3, 3e-3);
  EXPECT_NEAR_REL(insetDepthCos2(10e9, 1.186e-2, 0.906e-2, 50.0), 0.3126e-2, 3e-3);
}

// Pozar, Microwave Engineering, 4th ed., Example 3.7: 50 ohm on er = 2.20, d = 0.127 cm gives
// W/d = 3.081 (W = 0.391 cm) and eps_e = 1.87.
TEST(VaaTag, MicrostripSynthesisMatchesPozarExample3_7) {
  const double h = 0.127e-2;
  const double w = microstripWidth(50.0, 2.2, h);
  EXPECT_NEAR_REL(w / h, 3.081, 1e-3);
  EXPECT_NEAR_REL(microstripEpsEff(w, 2.2, h), 1.87, 2e-3);
  // The narrow branch (W/h < 2, here 100 ohm): W shrinks as Z0 grows.
  EXPECT_LT(microstripWidth(100.0, 2.2, h), w);
  EXPECT_GT(microstripWidth(100.0, 2.2, h), 0.0);
}

// Hawkeye quotes lambda_g = 7.56 mm at 24.125 GHz on RO4003C (er = 3.55, 0.508 mm). The
// quasi-static Hammerstad eps_eff of the 50-ohm line (W = 1.136 mm) gives 2.780 and
// lambda_g = 7.452 mm, 1.4 % shorter; we accept 2 % (the paper's value includes whatever the
// HFSS model of their board had: thickness, Dk 3.55 vs 3.38 process value, dispersion).
TEST(VaaTag, ComputedLambdaGVsHawkeye) {
  VaaTagParams p;  // defaults: Hawkeye's substrate, 24.125 GHz, lambda_g computed
  const VaaTagParams q = vaaCompleted(p);
  std::printf("line width %.4f mm, eps_eff %.4f, lambda_g computed %.4f mm vs paper 7.56 mm (%+.2f %%)\n",
              q.line_width * 1e3, microstripEpsEff(q.line_width, 3.55, 0.508e-3), q.lambda_g * 1e3,
              (q.lambda_g / 7.56e-3 - 1.0) * 100.0);
  EXPECT_NEAR_REL(q.line_width, 1.136e-3, 2e-3);
  EXPECT_NEAR_REL(q.lambda_g, 7.56e-3, 0.02);
  const VaaTagParams ex = vaaCompleted(hawkeyeExample());
  EXPECT_NEAR_REL(ex.lambda_g, 7.56e-3, 1e-15);  // the example gives the paper's value
}

TEST(VaaTag, HawkeyePatchDefaultsAndInsetRules) {
  const VaaTagParams q = vaaCompleted(VaaTagParams{});
  const PatchDimensions d = patchTransmissionLine(24.125e9, 3.55, 0.508e-3);
  EXPECT_NEAR_REL(q.patch_width, d.width, 1e-15);
  EXPECT_NEAR_REL(q.patch_length, d.length, 1e-15);
  EXPECT_NEAR_REL(d.width, 4.119e-3, 1e-3);
  EXPECT_NEAR_REL(d.length, 3.067e-3, 1e-3);
  const double ms = insetDepthMatinSayeed(3.55, d.length);
  const double c2 = insetDepthCos2(24.125e9, d.width, d.length, 50.0);
  std::printf("patch W %.4f mm L %.4f mm; inset: matin_sayeed %.4f mm, cos2 %.4f mm\n", d.width * 1e3, d.length * 1e3,
              ms * 1e3, c2 * 1e3);
  EXPECT_NEAR_REL(q.inset_depth, ms, 1e-15);
  EXPECT_GT(ms, 0.0);
  EXPECT_LT(ms, 0.5 * d.length);
  EXPECT_GT(c2, 0.0);
  EXPECT_LT(c2, 0.5 * d.length);
  // The Matin & Sayeed polynomial evaluated independently (by hand) at er = 2.2: y0 = 0.24066 L.
  EXPECT_NEAR_REL(insetDepthMatinSayeed(2.2, 1.0), 0.24066, 1e-4);
}

// ---------------------------------------------------------------- table and routes

TEST(VaaTag, PatchCountAndPositions) {
  const VaaLayout lay = vaaLayout(hawkeyeExample());
  const VaaTagParams& p = lay.params;
  const Mesh mesh = makeVaaTag(hawkeyeExample());
  int patches = 0;
  for (const auto& part : mesh.parts()) patches += part.name.rfind("patch/", 0) == 0;
  EXPECT_EQ(patches, 16);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      Eigen::AlignedBox3d box;
      for (size_t t = 0; t < mesh.numTriangles(); ++t)
        if (mesh.partOf(t) == patchName(i, j))
          for (int k = 0; k < 3; ++k) box.extend(mesh.corner(t, k));
      const Vec2 c((i - 1.5) * p.pitch_x, (j - 1.5) * p.pitch_y);
      EXPECT_NEAR((lay.elementCentre(i, j) - c).norm(), 0.0, 1e-15);
      EXPECT_NEAR_REL(box.center().x() + 1.0, c.x() + 1.0, 1e-12);
      EXPECT_NEAR_REL(box.center().y() + 1.0, c.y() + 1.0, 1e-12);
      EXPECT_NEAR_REL(box.sizes().x(), p.patch_width, 1e-12);
      EXPECT_NEAR_REL(box.sizes().y(), p.patch_length, 1e-12);
      EXPECT_EQ(box.sizes().z(), 0.0);
    }
  // Array centred on the origin.
  EXPECT_NEAR(lay.elementCentre(0, 0).x() + lay.elementCentre(3, 3).x(), 0.0, 1e-15);
  EXPECT_NEAR(lay.elementCentre(0, 0).y() + lay.elementCentre(3, 3).y(), 0.0, 1e-15);
}

TEST(VaaTag, CentrosymmetricPairingEachElementOnce) {
  for (auto [n, m] : {std::pair{4, 4}, {2, 2}, {3, 2}, {1, 2}, {6, 4}, {4, 6}, {5, 2}}) {
    VaaTagParams p;
    p.n = n;
    p.m = m;
    p.max_spread_lambda_g = 100;  // the larger arrays need more than Hawkeye's 9 lambda_g
    const auto pairs = vaaPairTable(p);
    ASSERT_EQ(pairs.size(), static_cast<size_t>(n * m / 2)) << n << "x" << m;
    std::map<std::pair<int, int>, int> uses;
    for (const auto& q : pairs) {
      EXPECT_EQ(q.i1, n - 1 - q.i0);
      EXPECT_EQ(q.j1, m - 1 - q.j0);
      uses[{q.i0, q.j0}]++;
      uses[{q.i1, q.j1}]++;
    }
    EXPECT_EQ(uses.size(), static_cast<size_t>(n * m));
    for (const auto& [e, k] : uses) EXPECT_EQ(k, 1) << e.first << "," << e.second;
  }
}

TEST(VaaTag, HawkeyeTableWholeLambdaGSpreadAndDrawnLengths) {
  const VaaLayout lay = vaaLayout(hawkeyeExample());
  ASSERT_EQ(lay.pairs.size(), 8u);
  expectTableProperties(lay);
  std::printf("lambda_g %.4f mm, pitch %.4f x %.4f mm, board %.3f x %.3f mm\n", lay.params.lambda_g * 1e3,
              lay.params.pitch_x * 1e3, lay.params.pitch_y * 1e3, (lay.board_hi - lay.board_lo).x() * 1e3,
              (lay.board_hi - lay.board_lo).y() * 1e3);
  std::printf("| line | element | partner | side | routed (mm) | length (mm) | k | meander |\n");
  for (size_t k = 0; k < lay.pairs.size(); ++k) {
    const VaaPair& q = lay.pairs[k];
    const VaaLine& l = lay.lines[k];
    std::printf("| line/%zu | (%d,%d) | (%d,%d) | %s | %.4f | %.4f | %d | %s |\n", k, q.i0, q.j0, q.i1, q.j1,
                q.side > 0 ? "right" : "left", q.routed_distance * 1e3, q.line_length * 1e3, q.extra_lambda_g,
                l.teeth ? (std::to_string(l.teeth) + " teeth x " + std::to_string(l.amplitude * 1e3) + " mm").c_str()
                        : ("shift " + std::to_string(l.shift * 1e3) + " mm").c_str());
  }
}

TEST(VaaTag, OtherSizesKeepTheTableProperties) {
  for (auto [n, m] : {std::pair{2, 2}, {3, 2}, {1, 2}, {6, 4}, {4, 6}, {3, 4}, {8, 2}}) {
    VaaTagParams p;
    p.n = n;
    p.m = m;
    p.max_spread_lambda_g = 100;
    SCOPED_TRACE(std::to_string(n) + "x" + std::to_string(m));
    const VaaLayout lay = vaaLayout(p);
    expectTableProperties(lay);
    expectTopLayerClean(lay, makeVaaTag(p));
  }
}

// A long lambda_g makes the padding longer than two tracks: the meander teeth are used.
TEST(VaaTag, MeanderTeethKeepTheTableProperties) {
  for (double lg : {15e-3, 25e-3}) {
    VaaTagParams p;
    p.lambda_g = lg;
    p.max_spread_lambda_g = 100;
    SCOPED_TRACE(lg);
    const VaaLayout lay = vaaLayout(p);
    int teeth = 0;
    for (const auto& l : lay.lines) {
      teeth += l.teeth;
      if (l.teeth) {
        EXPECT_GE(l.amplitude, lay.params.line_width + lay.params.line_spacing);
      }
    }
    EXPECT_GT(teeth, 0);
    expectTableProperties(lay);
    expectTopLayerClean(lay, makeVaaTag(p));
  }
}

TEST(VaaTag, TopLayerPartsDoNotOverlapAndKeepSpacing) {
  const VaaTagParams p = hawkeyeExample();
  expectTopLayerClean(vaaLayout(p), makeVaaTag(p));
  // Tighter spacing and a computed lambda_g route as cleanly.
  VaaTagParams q;
  q.line_spacing = 0.2e-3;
  expectTopLayerClean(vaaLayout(q), makeVaaTag(q));
}

// The checker itself: a stray square across a patch, and one too close to a patch, are caught.
namespace {
TopLayerReport checkWithSquare(double dx) {
  const VaaTagParams p = hawkeyeExample();
  const VaaLayout lay = vaaLayout(p);
  Mesh mesh = makeVaaTag(p);
  const Vec2 c = lay.elementCentre(1, 1) + Vec2(dx, 0.0);
  const double w = 0.5 * lay.params.line_width;
  mesh.addConvexPolygon({Vec3(c.x() - w, c.y() - w, 0), Vec3(c.x() + w, c.y() - w, 0), Vec3(c.x() + w, c.y() + w, 0),
                         Vec3(c.x() - w, c.y() + w, 0)},
                        mesh.part("line/3"));
  return checkTopLayer(lay, mesh);
}
}  // namespace

TEST(VaaTag, TopLayerCheckerCatchesOverlapAndCrowding) {
  const TopLayerReport on = checkWithSquare(0.0);
  EXPECT_GT(on.overlaps, 0u);
  EXPECT_NE(on.first.find("patch/1,1"), std::string::npos) << on.first;
  // Square's right edge half a line_spacing left of patch (1,1): too close, not overlapping.
  const VaaLayout lay = vaaLayout(hawkeyeExample());
  const TopLayerReport near =
      checkWithSquare(-0.5 * lay.params.patch_width - 0.5 * lay.params.line_spacing - 0.5 * lay.params.line_width);
  EXPECT_EQ(near.overlaps, 0u) << near.first;
  EXPECT_GT(near.tooClose, 0u);
  EXPECT_NEAR_REL(near.closest, 0.5 * lay.params.line_spacing, 1e-9);
}

TEST(VaaTag, MeshAreasNormalsAndGround) {
  const VaaTagParams in = hawkeyeExample();
  const VaaLayout lay = vaaLayout(in);
  const VaaTagParams& p = lay.params;
  const Mesh mesh = makeVaaTag(in);
  mesh.validate();
  const double notch = p.inset_depth * (p.line_width + 2.0 * p.inset_gap);
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i)
      EXPECT_NEAR_REL(partArea(mesh, patchName(i, j)), p.patch_width * p.patch_length - notch, 1e-12);
  // A strip of width w along a Manhattan centreline has area w * length exactly.
  for (size_t k = 0; k < lay.pairs.size(); ++k)
    EXPECT_NEAR_REL(partArea(mesh, "line/" + std::to_string(k)), p.line_width * lay.pairs[k].line_length, 1e-9);
  const Vec2 board = lay.board_hi - lay.board_lo;
  EXPECT_NEAR_REL(partArea(mesh, "ground"), board.x() * board.y(), 1e-12);
  for (size_t t = 0; t < mesh.numTriangles(); ++t) {
    EXPECT_GT(mesh.triangleNormal(t).z(), 1.0 - 1e-12) << mesh.partOf(t);
    const double z = mesh.triangleCentroid(t).z();
    const double zWant = mesh.partOf(t) == "ground" ? -p.substrate_thickness : 0.0;
    EXPECT_NEAR(z, zWant, 1e-15) << mesh.partOf(t);
  }
  // All copper (patches and lines) inside the board by the margin.
  const Eigen::AlignedBox3d box = mesh.bbox();
  EXPECT_NEAR(box.min().x(), lay.board_lo.x(), 1e-15);
  EXPECT_NEAR(box.max().y(), lay.board_hi.y(), 1e-15);
  // Lines are welded to their patches at the feed: both corners of the feed edge are single
  // vertices used by the line and by the patch.
  for (size_t k = 0; k < lay.pairs.size(); ++k) {
    const VaaPair& q = lay.pairs[k];
    for (const auto& [i, j] : {std::pair{q.i0, q.j0}, std::pair{q.i1, q.j1}})
      for (double side : {-0.5, 0.5}) {
        const Vec2 f = lay.feedPoint(i, j) + Vec2(side * p.line_width, 0.0);
        std::set<uint32_t> ids;
        std::set<std::string> parts;
        for (size_t t = 0; t < mesh.numTriangles(); ++t)
          for (int c = 0; c < 3; ++c)
            if ((mesh.corner(t, c) - Vec3(f.x(), f.y(), 0.0)).norm() < 1e-12) {
              ids.insert(mesh.triangles[t][c]);
              parts.insert(mesh.partOf(t));
            }
        EXPECT_EQ(ids.size(), 1u) << "line/" << k;
        EXPECT_EQ(parts.size(), 2u) << "line/" << k;
        EXPECT_TRUE(parts.count("line/" + std::to_string(k)) && parts.count(patchName(i, j))) << "line/" << k;
      }
  }
  const EdgeReport r = mesh.edgeReport();
  EXPECT_EQ(r.nonManifold, 0u);
  EXPECT_EQ(r.misoriented, 0u);
}

TEST(VaaTag, PiecesAreClosedBoxesWithMaterials) {
  const VaaTagParams in = hawkeyeExample();
  const VaaLayout lay = vaaLayout(in);
  const auto pieces = vaaPieces(in, FabricationParams{});
  ASSERT_GE(pieces.size(), 2u + 16u);
  EXPECT_EQ(pieces[0].material, "RO4003C");
  EXPECT_EQ(pieces[0].density, 1790.0);
  const Vec2 board = lay.board_hi - lay.board_lo;
  EXPECT_NEAR_REL(pieces[0].mesh.signedVolume(), board.x() * board.y() * lay.params.substrate_thickness, 1e-12);
  std::map<std::string, double> volume;
  for (const auto& piece : pieces) {
    EXPECT_TRUE(piece.mesh.isClosed()) << piece.mesh.partNames[0];
    EXPECT_GT(piece.mesh.signedVolume(), 0.0) << piece.mesh.partNames[0];
    if (piece.material == "copper") {
      EXPECT_EQ(piece.density, 8960.0);
    }
    volume[piece.mesh.partNames[0]] += piece.mesh.signedVolume();
  }
  // Patch boxes tile the patch; line boxes cover the strip, plus one w x w overlap per bend and
  // the overlap into both patches.
  const Mesh mesh = makeVaaTag(in);
  const double t = lay.params.copper_thickness, w = lay.params.line_width;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) EXPECT_NEAR_REL(volume[patchName(i, j)], partArea(mesh, patchName(i, j)) * t, 1e-9);
  for (size_t k = 0; k < lay.lines.size(); ++k) {
    const double bends = static_cast<double>(lay.lines[k].centreline.size() - 2);
    EXPECT_NEAR_REL(volume["line/" + std::to_string(k)],
                    (lay.pairs[k].line_length + bends * w + 2.0 * vaaPieceFeedOverlap(lay.params)) * w * t, 1e-9);
  }
}

// The CGAL union of the pieces is a valid solid whose copper volume is the copper area times
// the thickness (no edge-only contacts between pieces, which CGAL refuses).
TEST(VaaTag, FabricationSolidUnionIsClosed) {
  const VaaTagParams in = hawkeyeExample();
  const VaaLayout lay = vaaLayout(in);
  const Solid solid = unionPieces(vaaPieces(in, FabricationParams{}));
  EXPECT_TRUE(solid.report.closed);
  EXPECT_TRUE(solid.report.manifold);
  EXPECT_FALSE(solid.report.self_intersecting);
  const Mesh mesh = makeVaaTag(in);
  const double t = lay.params.copper_thickness, h = lay.params.substrate_thickness;
  const double board = partArea(mesh, "ground");
  std::map<std::string, double> vol;
  for (const auto& mv : solid.report.materials) vol[mv.material] = mv.volume_m3;
  EXPECT_NEAR_REL(vol["RO4003C"], board * h, 1e-9);
  EXPECT_NEAR_REL(vol["copper"], board * t + (mesh.area() - board) * t, 1e-9);
  EXPECT_NEAR_REL(solid.report.volume_m3, board * (h + t) + (mesh.area() - board) * t, 1e-9);
}

TEST(VaaTag, DefaultsWorkWithoutASpec) {
  const VaaTagParams p = parseText(R"({"type": "vaa_tag"})");
  const VaaLayout lay = vaaLayout(p);
  EXPECT_EQ(lay.pairs.size(), 8u);
  EXPECT_NEAR_REL(lay.params.pitch_x, 0.5 * kSpeedOfLight / 24.125e9, 1e-12);
  // pitch_y: the 4 traces of a row need more than lambda0/2 (see docs).
  EXPECT_GT(lay.params.pitch_y, 0.5 * kSpeedOfLight / 24.125e9);
  EXPECT_NEAR_REL(
      lay.params.pitch_y,
      lay.params.patch_length + 4 * (lay.params.line_width + lay.params.line_spacing) + lay.params.line_spacing, 1e-12);
  // Keys with units and a pitch array.
  const VaaTagParams q = parseText(R"({"type": "vaa_tag", "frequency": "24.125 GHz", "n": 2, "m": 2,
      "pitch": ["7 mm", "9 mm"], "line_width": "1.1 mm", "line_spacing": "0.3 mm", "margin": "2 mm",
      "patch": {"width": "4 mm", "length": "3.1 mm", "inset_depth": "0.9 mm", "inset_gap": "0.25 mm"},
      "substrate": {"permittivity": 3.55, "thickness": "0.508 mm", "loss_tangent": 0.0027,
                    "density": "1.79 g/cm^3", "material": "RO4003C"},
      "copper_thickness": "35 um", "copper_density": 8960, "line_impedance": 50})");
  EXPECT_NEAR_REL(q.pitch_x, 7e-3, 1e-12);
  EXPECT_NEAR_REL(q.pitch_y, 9e-3, 1e-12);
  EXPECT_NEAR_REL(q.inset_depth, 0.9e-3, 1e-12);
  EXPECT_NEAR_REL(q.substrate_density, 1790.0, 1e-12);
  EXPECT_EQ(vaaPairTable(q).size(), 2u);
}

// ---------------------------------------------------------------- bad input

namespace {
void expectInputError(const std::string& text, const std::string& pointer, const std::string& fragment = "") {
  try {
    parseText(text);
    ADD_FAILURE() << "no InputError for " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), pointer) << e.what();
    EXPECT_NE(std::string(e.what()).find(pointer), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("spec.json"), std::string::npos) << e.what();
    if (!fragment.empty()) {
      EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
    }
  }
}
}  // namespace

TEST(VaaTag, BadInputThrowsInputErrorWithPointer) {
  expectInputError(R"({"colour": "red"})", "/colour", "unknown key");
  expectInputError(R"({"patch": {"widht": "4 mm"}})", "/patch/widht", "unknown key");
  expectInputError(R"({"substrate": {"thickness": "-0.5 mm"}})", "/substrate/thickness");
  expectInputError(R"({"substrate": {"thickness": "5 mm"}})", "/substrate/thickness", "thin-substrate");
  expectInputError(R"({"max_spread_lambda_g": 3})", "/max_spread_lambda_g", "lambda_g");
  expectInputError(R"({"patch": {"inset_depth": "3.5 mm"}})", "/patch/inset_depth", "deeper than the patch");
  expectInputError(R"({"pitch": "3 mm"})", "/pitch", "overlap");
  expectInputError(R"({"pitch": "6.2 mm"})", "/pitch", "traces");
  expectInputError(R"({"pitch": ["7 mm"]})", "/pitch");
  expectInputError(R"({"pitch": ["7 mm", "9 parsecs"]})", "/pitch/1");
  expectInputError(R"({"n": 3, "m": 3})", "/m", "centre element");
  expectInputError(R"({"n": 4, "m": 3})", "/m", "even");
  expectInputError(R"({"patch": {"inset_rule": "guess"}})", "/patch/inset_rule");
  expectInputError(R"({"patch": {"inset_gap": "2 mm"}})", "/patch/inset_gap", "notch");
  expectInputError(R"({"line_impedance": 75})", "/patch/inset_rule", "50 ohm");
  expectInputError(R"({"frequency": "24 parsecs"})", "/frequency");
  expectInputError(R"({"substrate": "RO4003C"})", "/substrate");
}

TEST(VaaTag, ProgrammaticParamsValidateToo) {
  VaaTagParams p;
  p.max_spread_lambda_g = 1.0;
  try {
    vaaPairTable(p);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/max_spread_lambda_g");
  }
}
