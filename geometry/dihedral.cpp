// 90-degree dihedral: fold along the y axis through the origin; face 1 in z = 0 for x in [0, a],
// face 2 in x = 0 for z in [0, a]; both y in [-b/2, b/2]. Normals point into the corner
// (+z on face 1, +x on face 2). Double-bounce peak at theta = 45 deg, phi = 0 (CONVENTIONS.md).
//
// | key | unit | default  | valid range |
// |-----|------|----------|-------------|
// | a   | m    | required | (0, 100 m]  | face depth from the fold
// | b   | m    | required | (0, 100 m]  | length along the fold
//
// Fabrication: each face becomes a plate of wall_thickness behind it (outside the corner),
// extended by the thickness past the fold so the two plates overlap in volume.
#include "geometry/generators.h"

namespace tagforge::geometry {

namespace {
const Bounds kSize{0.0, 100.0, true, false};
}

DihedralParams parseDihedral(ObjectReader& r) {
  DihedralParams p;
  p.a = r.quantity("a", Quantity::Length, kSize);
  p.b = r.quantity("b", Quantity::Length, kSize);
  r.finish();
  return p;
}

Mesh makeDihedral(const DihedralParams& p) {
  Mesh m;
  const double a = p.a, hb = p.b / 2;
  m.addConvexPolygon({{0, -hb, 0}, {a, -hb, 0}, {a, hb, 0}, {0, hb, 0}}, m.part("face1"));
  m.addConvexPolygon({{0, -hb, 0}, {0, hb, 0}, {0, hb, a}, {0, -hb, a}}, m.part("face2"));
  m.weld(1e-9 * a);
  return m;
}

std::vector<SolidPiece> dihedralPieces(const DihedralParams& p, const FabricationParams& fab) {
  const double a = p.a, hb = p.b / 2, t = fab.wall_thickness;
  return {{makeBox({-t, -hb, -t}, {a, hb, 0}, "face1"), fab.material, fab.density},
          {makeBox({-t, -hb, -t}, {0, hb, a}, "face2"), fab.material, fab.density}};
}

}  // namespace tagforge::geometry
