// Rectangular plate, centred at the origin in the xy-plane, normal +z (CONVENTIONS.md).
//
// | key    | unit | default  | valid range |
// |--------|------|----------|-------------|
// | width  | m    | required | (0, 100 m]  | along x
// | height | m    | required | (0, 100 m]  | along y
//
// Fabrication: a slab of wall_thickness below the reflecting face (z in [-t, 0]).
#include "geometry/generators.h"

namespace tagforge::geometry {

namespace {
const Bounds kSize{0.0, 100.0, true, false};
}

PlateParams parsePlate(ObjectReader& r) {
  PlateParams p;
  p.width = r.quantity("width", Quantity::Length, kSize);
  p.height = r.quantity("height", Quantity::Length, kSize);
  r.finish();
  return p;
}

Mesh makePlate(const PlateParams& p) {
  Mesh m;
  const double hx = p.width / 2, hy = p.height / 2;
  m.addConvexPolygon({{-hx, -hy, 0}, {hx, -hy, 0}, {hx, hy, 0}, {-hx, hy, 0}}, m.part("plate"));
  m.weld();
  return m;
}

std::vector<SolidPiece> platePieces(const PlateParams& p, const FabricationParams& fab) {
  const double hx = p.width / 2, hy = p.height / 2;
  return {{makeBox({-hx, -hy, -fab.wall_thickness}, {hx, hy, 0}, "plate"), fab.material, fab.density}};
}

}  // namespace tagforge::geometry
