#include "geometry/mesh.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>
#include <unordered_map>

#include "core/error.h"

namespace tagforge::geometry {

uint32_t Mesh::part(const std::string& name) {
  for (size_t i = 0; i < partNames.size(); ++i)
    if (partNames[i] == name) return static_cast<uint32_t>(i);
  partNames.push_back(name);
  return static_cast<uint32_t>(partNames.size() - 1);
}

uint32_t Mesh::addVertex(const Vec3& v) {
  vertices.push_back(v);
  return static_cast<uint32_t>(vertices.size() - 1);
}

void Mesh::addTriangle(uint32_t a, uint32_t b, uint32_t c, uint32_t partId) {
  TF_CHECK_LT(partId, partNames.size());
  triangles.push_back({a, b, c});
  triPart.push_back(partId);
}

void Mesh::addTriangle(const Vec3& a, const Vec3& b, const Vec3& c, uint32_t partId) {
  const uint32_t i = addVertex(a), j = addVertex(b), k = addVertex(c);
  addTriangle(i, j, k, partId);
}

void Mesh::addConvexPolygon(const std::vector<Vec3>& corners, uint32_t partId) {
  TF_CHECK_GE(corners.size(), 3u);
  std::vector<uint32_t> ids;
  for (const auto& c : corners) ids.push_back(addVertex(c));
  for (size_t i = 1; i + 1 < ids.size(); ++i) addTriangle(ids[0], ids[i], ids[i + 1], partId);
}

double Mesh::triangleArea(size_t t) const {
  return 0.5 * (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0)).norm();
}

Vec3 Mesh::triangleNormal(size_t t) const {
  const Vec3 n = (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0));
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : Vec3::Zero();
}

Vec3 Mesh::triangleCentroid(size_t t) const {
  return (corner(t, 0) + corner(t, 1) + corner(t, 2)) / 3.0;
}

double Mesh::area() const {
  double a = 0.0;
  for (size_t t = 0; t < triangles.size(); ++t) a += triangleArea(t);
  return a;
}

Eigen::AlignedBox3d Mesh::bbox() const {
  Eigen::AlignedBox3d box;
  for (const auto& v : vertices) box.extend(v);
  return box;
}

std::vector<PartSummary> Mesh::parts() const {
  std::vector<PartSummary> out(partNames.size());
  for (size_t i = 0; i < partNames.size(); ++i) out[i].name = partNames[i];
  for (size_t t = 0; t < triangles.size(); ++t) {
    out[triPart[t]].triangles++;
    out[triPart[t]].area_m2 += triangleArea(t);
  }
  out.erase(std::remove_if(out.begin(), out.end(), [](const PartSummary& p) { return p.triangles == 0; }),
            out.end());
  return out;
}

double Mesh::signedVolume() const {
  double v = 0.0;
  for (size_t t = 0; t < triangles.size(); ++t)
    v += corner(t, 0).dot(corner(t, 1).cross(corner(t, 2)));
  return v / 6.0;
}

EdgeReport Mesh::edgeReport() const {
  // Key: (min, max) vertex pair; value: uses in each direction.
  std::map<std::pair<uint32_t, uint32_t>, std::pair<int, int>> uses;
  for (const auto& tri : triangles) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = tri[k], b = tri[(k + 1) % 3];
      auto& u = uses[{std::min(a, b), std::max(a, b)}];
      (a < b ? u.first : u.second)++;
    }
  }
  EdgeReport r;
  r.edges = uses.size();
  for (const auto& [e, u] : uses) {
    const int n = u.first + u.second;
    if (n == 1) r.boundary++;
    else if (n > 2) r.nonManifold++;
    else if (u.first != 1) r.misoriented++;
  }
  return r;
}

void Mesh::transform(const Eigen::Affine3d& xf) {
  for (auto& v : vertices) v = xf * v;
  if (xf.linear().determinant() < 0)
    for (auto& t : triangles) std::swap(t[1], t[2]);
}

Mesh Mesh::transformed(const Eigen::Affine3d& xf) const {
  Mesh m = *this;
  m.transform(xf);
  return m;
}

void Mesh::merge(const Mesh& other) {
  const uint32_t base = static_cast<uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  std::vector<uint32_t> partMap(other.partNames.size());
  for (size_t i = 0; i < other.partNames.size(); ++i) partMap[i] = part(other.partNames[i]);
  for (size_t t = 0; t < other.triangles.size(); ++t) {
    const Tri& tri = other.triangles[t];
    triangles.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
    triPart.push_back(partMap[other.triPart[t]]);
  }
}

void Mesh::weld(double tol) {
  TF_CHECK_GT(tol, 0.0);
  // Hash on a grid of cell tol; compare against the 27 neighbouring cells.
  struct Key {
    int64_t x, y, z;
    bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct Hash {
    size_t operator()(const Key& k) const {
      return static_cast<size_t>(static_cast<uint64_t>(k.x) * 73856093ULL ^ static_cast<uint64_t>(k.y) * 19349663ULL ^
                                 static_cast<uint64_t>(k.z) * 83492791ULL);
    }
  };
  std::unordered_map<Key, std::vector<uint32_t>, Hash> grid;
  std::vector<Vec3> kept;
  std::vector<uint32_t> remap(vertices.size());
  auto keyOf = [&](const Vec3& v) {
    return Key{static_cast<int64_t>(std::floor(v.x() / tol)), static_cast<int64_t>(std::floor(v.y() / tol)),
               static_cast<int64_t>(std::floor(v.z() / tol))};
  };
  for (size_t i = 0; i < vertices.size(); ++i) {
    const Vec3& v = vertices[i];
    const Key k = keyOf(v);
    int64_t found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          auto it = grid.find(Key{k.x + dx, k.y + dy, k.z + dz});
          if (it == grid.end()) continue;
          for (uint32_t j : it->second)
            if ((kept[j] - v).norm() <= tol) {
              found = j;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<int64_t>(kept.size());
      kept.push_back(v);
      grid[k].push_back(static_cast<uint32_t>(found));
    }
    remap[i] = static_cast<uint32_t>(found);
  }
  std::vector<Tri> tris;
  std::vector<uint32_t> parts;
  for (size_t t = 0; t < triangles.size(); ++t) {
    Tri tri{remap[triangles[t][0]], remap[triangles[t][1]], remap[triangles[t][2]]};
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2]) continue;
    tris.push_back(tri);
    parts.push_back(triPart[t]);
  }
  vertices = std::move(kept);
  triangles = std::move(tris);
  triPart = std::move(parts);
}

Mesh Mesh::subdivided(double maxEdge) const {
  TF_CHECK_GT(maxEdge, 0.0);
  // Longest-edge-first bisection: every edge longer than maxEdge is split at its midpoint
  // together with all triangles that share it, so the result stays conforming (a closed mesh
  // stays closed, no T-junctions) and triangles keep their shape (Rivara-style refinement).
  Mesh out = *this;
  using Edge = std::pair<uint32_t, uint32_t>;
  auto key = [](uint32_t a, uint32_t b) { return a < b ? Edge{a, b} : Edge{b, a}; };
  std::map<Edge, std::vector<uint32_t>> edgeTris;
  for (uint32_t t = 0; t < out.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) edgeTris[key(out.triangles[t][k], out.triangles[t][(k + 1) % 3])].push_back(t);
  struct Item {
    double len;
    Edge e;
    bool operator<(const Item& o) const { return len < o.len || (len == o.len && e > o.e); }
  };
  std::priority_queue<Item> queue;
  auto push = [&](uint32_t a, uint32_t b) {
    const double len = (out.vertices[a] - out.vertices[b]).norm();
    if (len > maxEdge) queue.push({len, key(a, b)});
  };
  for (const auto& [e, tris] : edgeTris) push(e.first, e.second);
  auto replaceTri = [&](const Edge& e, uint32_t from, uint32_t to) {
    for (auto& t : edgeTris[e])
      if (t == from) t = to;
  };
  while (!queue.empty()) {
    const Item item = queue.top();
    queue.pop();
    auto it = edgeTris.find(item.e);
    if (it == edgeTris.end()) continue;  // already split
    const std::vector<uint32_t> tris = it->second;
    edgeTris.erase(it);
    const uint32_t m = out.addVertex(0.5 * (out.vertices[item.e.first] + out.vertices[item.e.second]));
    for (uint32_t t : tris) {
      Tri tri = out.triangles[t];
      int k = 0;  // rotate so that the split edge is (tri[0], tri[1])
      while (key(tri[k], tri[(k + 1) % 3]) != item.e) ++k;
      const uint32_t a = tri[k], b = tri[(k + 1) % 3], c = tri[(k + 2) % 3];
      const uint32_t u = static_cast<uint32_t>(out.triangles.size());
      out.triangles[t] = {a, m, c};
      out.triangles.push_back({m, b, c});
      out.triPart.push_back(out.triPart[t]);
      replaceTri(key(b, c), t, u);
      edgeTris[key(a, m)].push_back(t);
      edgeTris[key(m, c)].push_back(t);
      edgeTris[key(m, c)].push_back(u);
      edgeTris[key(m, b)].push_back(u);
      push(m, c);
    }
    push(item.e.first, m);
    push(m, item.e.second);
  }
  return out;
}

void Mesh::scale(double factor) {
  for (auto& v : vertices) v *= factor;
}

void Mesh::validate() const {
  TF_CHECK_EQ(triangles.size(), triPart.size());
  for (size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) TF_CHECK_LT(triangles[t][k], vertices.size());
    TF_CHECK_LT(triPart[t], partNames.size());
  }
}

}  // namespace tagforge::geometry
