// The tag as built: roughness and self-occlusion (tag_as_built.h).
#include "readout/hardware/tag_as_built.h"

#include <cmath>

#include "core/units.h"
#include "em/embree_scene.h"

namespace tagforge::readout::hardware {

double roughnessAmplitudeFactor(double rms, double lambda) {
  const double x = 4.0 * kPi * rms / lambda;
  return std::exp(-0.5 * x * x);
}

geometry::Mesh perturbedMountedCr(const geometry::CrArrayParams& p, double rms, std::mt19937_64& rng) {
  geometry::Mesh m = geometry::makeMountedCr(p.a1, p.a2, p.a3, p.tilt, p.faces);
  std::normal_distribution<double> g(0.0, rms);
  geometry::Mesh out;
  const uint32_t part = out.part("cr");
  for (size_t i = 0; i < m.numTriangles(); ++i) {
    Eigen::Vector3d v[3] = {m.corner(i, 0), m.corner(i, 1), m.corner(i, 2)};
    // The corner vertex (nearest the CR's corner at the origin) and the two along its edges.
    int c = 0;
    for (int k = 1; k < 3; ++k)
      if (v[k].norm() < v[c].norm()) c = k;
    const int a = (c + 1) % 3, b = (c + 2) % 3;
    const Eigen::Vector3d axis = (v[a] - v[c]).normalized();
    const Eigen::AngleAxisd rot(g(rng), axis);
    v[b] = v[c] + rot * (v[b] - v[c]);
    out.addTriangle(v[0], v[1], v[2], part);
  }
  return out;
}

struct TagOcclusion::Impl {
  geometry::CrArrayParams p;
  geometry::Mesh mesh;
  std::unique_ptr<em::EmbreeScene> scene;
  std::vector<std::pair<int, int>> crOfTri;         // (bit, row) per triangle, (-1, -1) for the base
  std::map<std::pair<int, int>, std::vector<Eigen::Vector3d>> points;  // face sample points per CR
  Eigen::Matrix3d mountT;                             // canonical-from-tag rotation (transpose of the mount)
};

TagOcclusion::TagOcclusion(const geometry::CrArrayParams& p, int ppf) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.p = p;
  const uint32_t part = m.mesh.part("tag");
  // Base plate top (z = 0), the footprint rectangle.
  const auto box = geometry::crArrayFootprint(p);
  m.mesh.addConvexPolygon({{box.min().x(), box.min().y(), 0.0}, {box.max().x(), box.min().y(), 0.0},
                           {box.max().x(), box.max().y(), 0.0}, {box.min().x(), box.max().y(), 0.0}},
                          part);
  m.crOfTri.assign(m.mesh.numTriangles(), {-1, -1});
  const geometry::Mesh unit = geometry::makeMountedCr(p.a1, p.a2, p.a3, p.tilt, p.faces);
  m.mountT = geometry::tagFromCr(p, 0, 0).linear().transpose();
  for (int b = 0; b < int(p.bits.size()); ++b) {
    if (p.bits[size_t(b)] != '1') continue;
    for (int k = 0; k < p.n_y; ++k) {
      const Eigen::Vector3d t = geometry::tagFromCr(p, b, k).translation();
      std::vector<Eigen::Vector3d>& pts = m.points[{b, k}];
      for (size_t i = 0; i < unit.numTriangles(); ++i) {
        const Eigen::Vector3d a = unit.corner(i, 0) + t, c1 = unit.corner(i, 1) + t, c2 = unit.corner(i, 2) + t;
        m.mesh.addTriangle(a, c1, c2, part);
        m.crOfTri.push_back({b, k});
        // Interior sample points (barycentric grid), nudged off the face along its normal.
        const Eigen::Vector3d n = unit.triangleNormal(i);
        for (int u = 0; u < ppf; ++u)
          for (int v = 0; u + v < ppf; ++v) {
            const double su = (u + 1.0 / 3.0) / ppf, sv = (v + 1.0 / 3.0) / ppf;
            pts.push_back(a + su * (c1 - a) + sv * (c2 - a) + 1e-5 * n);
          }
      }
    }
  }
  m.scene = std::make_unique<em::EmbreeScene>(m.mesh);
}

TagOcclusion::~TagOcclusion() = default;

double TagOcclusion::factor(int bit, int row, const Eigen::Vector3d& radar_tag) const {
  const Impl& m = *impl_;
  const Eigen::Vector3d corner = geometry::tagFromCr(m.p, bit, row).translation();
  const Eigen::Vector3d w = (radar_tag - corner).normalized();
  if (w.z() <= 0.0) return 0.0;  // behind or below the tag plane
  const Eigen::Vector3d c = m.mountT * w;
  if (c.x() <= 0.0 || c.y() <= 0.0 || c.z() <= 0.0) return 0.0;  // outside the open octant
  auto it = m.points.find({bit, row});
  if (it == m.points.end()) return 1.0;
  const auto& pts = it->second;
  int clear = 0, total = 0;
  for (const auto& p0 : pts) {
    // Only points the CR's own faces do not hide matter (SBR of the CR alone has them); trace
    // toward the radar, skipping the CR's own triangles.
    Eigen::Vector3d org = p0;
    bool blocked = false, own = false;
    for (int hop = 0; hop < 8; ++hop) {
      em::RayQuery q;
      q.org = org.cast<float>();
      q.dir = w.cast<float>();
      q.tnear = 1e-5f;
      q.tfar = 1e3f;
      em::RayResult h;
      m.scene->intersect(&q, &h, 1, false);
      if (h.prim == em::EmbreeScene::kNoHit) break;
      if (m.crOfTri[h.prim] == std::make_pair(bit, row)) {
        own = true;
        break;
      }
      blocked = true;
      break;
    }
    if (own) continue;
    ++total;
    clear += blocked ? 0 : 1;
  }
  if (total == 0) return 1.0;
  const double f = double(clear) / total;
  return f * f;
}

}  // namespace tagforge::readout::hardware
