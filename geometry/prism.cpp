// Building blocks of fabrication pieces: convex prisms and boxes (closed, outward oriented),
// and the "fabrication" spec block.
//
// | key            | unit   | default    | valid range |
// |----------------|--------|------------|-------------|
// | wall_thickness | m      | 2 mm       | (0, 50 mm]  |
// | density        | kg/m^3 | 2700       | (0, 30000]  |
// | material       | -      | aluminium  | any name    |
#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "geometry/generators.h"

namespace tagforge::geometry {

FabricationParams parseFabrication(ObjectReader& r) {
  FabricationParams f;
  f.wall_thickness = r.quantity("wall_thickness", Quantity::Length, f.wall_thickness, Bounds{0.0, 0.05, true, false});
  f.density = r.quantity("density", Quantity::Density, f.density, Bounds{0.0, 30000.0, true, false});
  f.material = r.string("material", f.material);
  r.finish();
  return f;
}

Mesh makePrism(const std::vector<Vec3>& polygon, const Vec3& offset, const std::string& part) {
  const size_t n = polygon.size();
  TF_CHECK_GE(n, 3u);
  // Newell normal of the polygon.
  Vec3 normal = Vec3::Zero();
  for (size_t i = 0; i < n; ++i) normal += polygon[i].cross(polygon[(i + 1) % n]);
  TF_CHECK_GT(normal.norm(), 0.0);
  std::vector<Vec3> ring = polygon;
  // Make the ring counter-clockwise about the sweep direction.
  if (normal.dot(offset) < 0) std::reverse(ring.begin(), ring.end());
  TF_CHECK_GT(std::abs(normal.normalized().dot(offset)), 0.0);
  Mesh m;
  const uint32_t pid = m.part(part);
  std::vector<uint32_t> bottom(n), top(n);
  for (size_t i = 0; i < n; ++i) {
    bottom[i] = m.addVertex(ring[i]);
    top[i] = m.addVertex(ring[i] + offset);
  }
  for (size_t i = 1; i + 1 < n; ++i) {
    m.addTriangle(bottom[0], bottom[i + 1], bottom[i], pid);  // faces -offset
    m.addTriangle(top[0], top[i], top[i + 1], pid);           // faces +offset
  }
  for (size_t i = 0; i < n; ++i) {
    const size_t j = (i + 1) % n;
    m.addTriangle(bottom[i], bottom[j], top[j], pid);
    m.addTriangle(bottom[i], top[j], top[i], pid);
  }
  return m;
}

Mesh makeBox(const Vec3& lo, const Vec3& hi, const std::string& part) {
  TF_CHECK((hi.array() > lo.array()).all());
  const std::vector<Vec3> base = {{lo.x(), lo.y(), lo.z()}, {hi.x(), lo.y(), lo.z()},
                                  {hi.x(), hi.y(), lo.z()}, {lo.x(), hi.y(), lo.z()}};
  return makePrism(base, Vec3(0, 0, hi.z() - lo.z()), part);
}

}  // namespace tagforge::geometry
