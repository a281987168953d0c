// Icosphere (for validation against the sphere's closed forms): a regular icosahedron whose
// triangles are split 4:1 `subdivisions` times, new vertices projected onto the sphere.
// Vertices lie on the sphere, so the polyhedron is inscribed: its area approaches 4 pi r^2
// from below (about -0.08 % at 5 subdivisions).
//
// | key          | unit | default  | valid range  |
// |--------------|------|----------|--------------|
// | radius       | m    | required | (0, 100 m]   |
// | subdivisions | -    | 4        | 0 .. 8       | 20 * 4^n triangles
//
// Normals point outward. Fabrication: the solid ball itself.
#include <map>

#include "geometry/generators.h"

namespace tagforge::geometry {

SphereParams parseSphere(ObjectReader& r) {
  SphereParams p;
  p.radius = r.quantity("radius", Quantity::Length, Bounds{0.0, 100.0, true, false});
  p.subdivisions = static_cast<int>(r.integer("subdivisions", 4, Bounds::closed(0, 8)));
  r.finish();
  return p;
}

Mesh makeIcosphere(const SphereParams& p) {
  const double g = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                         {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  for (auto& x : v) x.normalize();
  std::vector<Tri> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                        {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int s = 0; s < p.subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const auto id = static_cast<uint32_t>(v.size() - 1);
      mid.emplace(key, id);
      return id;
    };
    std::vector<Tri> next;
    next.reserve(f.size() * 4);
    for (const auto& t : f) {
      const uint32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({t[1], bc, ab});
      next.push_back({t[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    f = std::move(next);
  }
  Mesh m;
  const uint32_t pid = m.part("sphere");
  for (const auto& x : v) m.addVertex(x * p.radius);
  for (const auto& t : f) m.addTriangle(t[0], t[1], t[2], pid);
  return m;
}

std::vector<SolidPiece> spherePieces(const SphereParams& p, const FabricationParams& fab) {
  return {{makeIcosphere(p), fab.material, fab.density}};
}

}  // namespace tagforge::geometry
