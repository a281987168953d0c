// Trihedral corner reflector: corner at the origin, edges of length a1, a2, a3 along +x, +y, +z
// (CONVENTIONS.md). Triangular faces (each face the right triangle of two edges) or square faces
// (each face the a_i x a_j rectangle). Normals point into the corner.
//
// | key   | unit | default      | valid range            |
// |-------|------|--------------|------------------------|
// | a1    | m    | required     | (0, 100 m]             | edge along +x
// | a2    | m    | required     | (0, 100 m]             | edge along +y
// | a3    | m    | required     | (0, 100 m]             | edge along +z
// | faces | -    | "triangular" | "triangular", "square" |
//
// Faces: face1 in x = 0 (edges a2, a3, normal +x), face2 in y = 0 (a3, a1, normal +y),
// face3 in z = 0 (a1, a2, normal +z).
// Fabrication: face k becomes a prism of wall_thickness on its outer side, its footprint grown by
// the thickness past the two edges it shares, so neighbouring plates overlap in volume (a robust
// union) while the reflecting inner faces stay exactly where the EM surface has them.
#include "geometry/generators.h"

namespace tagforge::geometry {

namespace {
const Bounds kSize{0.0, 100.0, true, false};

// Corner coordinates of face k in its own 2-D frame (u along edge i, v along edge j), where
// (i, j, normal) = (y, z, x), (z, x, y), (x, y, z) for k = 1, 2, 3.
struct FaceFrame {
  int u, v, n;  // axis indices
};
constexpr FaceFrame kFaces[3] = {{1, 2, 0}, {2, 0, 1}, {0, 1, 2}};

Vec3 axisPoint(int u, double su, int v, double sv, int n, double sn) {
  Vec3 p = Vec3::Zero();
  p[u] = su;
  p[v] = sv;
  p[n] = sn;
  return p;
}
}  // namespace

TrihedralParams parseTrihedral(ObjectReader& r) {
  TrihedralParams p;
  p.a1 = r.quantity("a1", Quantity::Length, kSize);
  p.a2 = r.quantity("a2", Quantity::Length, kSize);
  p.a3 = r.quantity("a3", Quantity::Length, kSize);
  const std::string faces = r.string("faces", "triangular");
  if (faces == "triangular") p.faces = TrihedralFaces::Triangular;
  else if (faces == "square") p.faces = TrihedralFaces::Square;
  else r.fail("faces", "unknown face shape '" + faces + "'; allowed: \"triangular\", \"square\"");
  r.finish();
  return p;
}

Mesh makeTrihedral(const TrihedralParams& p, const std::string& prefix) {
  const double edge[3] = {p.a1, p.a2, p.a3};
  Mesh m;
  for (int k = 0; k < 3; ++k) {
    const FaceFrame f = kFaces[k];
    const uint32_t pid = m.part(prefix + "face" + std::to_string(k + 1));
    const double eu = edge[f.u], ev = edge[f.v];
    // Counter-clockwise about +n because (u, v, n) is a cyclic (right-handed) axis order.
    if (p.faces == TrihedralFaces::Triangular) {
      m.addConvexPolygon({Vec3::Zero(), axisPoint(f.u, eu, f.v, 0, f.n, 0), axisPoint(f.u, 0, f.v, ev, f.n, 0)}, pid);
    } else {
      m.addConvexPolygon({Vec3::Zero(), axisPoint(f.u, eu, f.v, 0, f.n, 0), axisPoint(f.u, eu, f.v, ev, f.n, 0),
                          axisPoint(f.u, 0, f.v, ev, f.n, 0)},
                         pid);
    }
  }
  m.weld(1e-9 * std::max({p.a1, p.a2, p.a3}));
  return m;
}

std::vector<SolidPiece> trihedralPieces(const TrihedralParams& p, const FabricationParams& fab,
                                        const std::string& prefix) {
  const double edge[3] = {p.a1, p.a2, p.a3};
  const double t = fab.wall_thickness;
  std::vector<SolidPiece> out;
  for (int k = 0; k < 3; ++k) {
    const FaceFrame f = kFaces[k];
    const double eu = edge[f.u], ev = edge[f.v];
    std::vector<Vec3> poly;
    if (p.faces == TrihedralFaces::Triangular) {
      // The triangle u/eu + v/ev <= 1 grown to u >= -t, v >= -t (same hypotenuse line).
      poly = {axisPoint(f.u, -t, f.v, -t, f.n, 0), axisPoint(f.u, eu * (1 + t / ev), f.v, -t, f.n, 0),
              axisPoint(f.u, -t, f.v, ev * (1 + t / eu), f.n, 0)};
    } else {
      poly = {axisPoint(f.u, -t, f.v, -t, f.n, 0), axisPoint(f.u, eu, f.v, -t, f.n, 0),
              axisPoint(f.u, eu, f.v, ev, f.n, 0), axisPoint(f.u, -t, f.v, ev, f.n, 0)};
    }
    Vec3 offset = Vec3::Zero();
    offset[f.n] = -t;  // outside the corner
    out.push_back({makePrism(poly, offset, prefix + "face" + std::to_string(k + 1)), fab.material, fab.density});
  }
  return out;
}

}  // namespace tagforge::geometry
