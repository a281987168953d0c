#pragma once
// Mesh: the one geometry type every layer exchanges. Vertices in metres, triangles as vertex
// index triples (counter-clockwise seen from the side the normal points to), and a part label
// per triangle ("bit3/row5/face2", "base", "patch/2,1"). For an EM surface the normal points to
// the illuminated (reflecting) side of a zero-thickness metal face; for a closed solid, outward.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tagforge::geometry {

using Vec3 = Eigen::Vector3d;
using Tri = std::array<uint32_t, 3>;

struct PartSummary {
  std::string name;
  size_t triangles = 0;
  double area_m2 = 0.0;
};

// Edge-incidence statistics: what a closed, oriented 2-manifold needs (all zeros).
struct EdgeReport {
  size_t edges = 0;
  size_t boundary = 0;       // edges used by one triangle
  size_t nonManifold = 0;    // edges used by more than two triangles
  size_t misoriented = 0;    // edges used twice in the same direction
  bool closed() const { return edges > 0 && boundary == 0 && nonManifold == 0 && misoriented == 0; }
};

class Mesh {
 public:
  std::vector<Vec3> vertices;
  std::vector<Tri> triangles;
  std::vector<uint32_t> triPart;        // one per triangle, index into partNames
  std::vector<std::string> partNames;

  size_t numVertices() const { return vertices.size(); }
  size_t numTriangles() const { return triangles.size(); }
  bool empty() const { return triangles.empty(); }

  // Returns the id of the part with this name, creating it if needed.
  uint32_t part(const std::string& name);
  uint32_t addVertex(const Vec3& v);
  void addTriangle(uint32_t a, uint32_t b, uint32_t c, uint32_t partId);
  // Adds a triangle from three new vertices (weld() joins shared corners later).
  void addTriangle(const Vec3& a, const Vec3& b, const Vec3& c, uint32_t partId);
  // Adds a planar convex polygon (fan from the first corner), counter-clockwise about its normal.
  void addConvexPolygon(const std::vector<Vec3>& corners, uint32_t partId);

  Vec3 corner(size_t tri, int k) const { return vertices[triangles[tri][k]]; }
  double triangleArea(size_t tri) const;
  Vec3 triangleNormal(size_t tri) const;  // unit normal (zero for a degenerate triangle)
  Vec3 triangleCentroid(size_t tri) const;
  const std::string& partOf(size_t tri) const { return partNames[triPart[tri]]; }

  double area() const;
  Eigen::AlignedBox3d bbox() const;
  std::vector<PartSummary> parts() const;
  // Signed volume by the divergence theorem (meaningful for a closed, outward-oriented mesh).
  double signedVolume() const;
  EdgeReport edgeReport() const;
  bool isClosed() const { return edgeReport().closed(); }

  // Applies an affine map; a reflection (negative determinant) flips the winding so that
  // normals keep pointing to the same physical side.
  void transform(const Eigen::Affine3d& xf);
  Mesh transformed(const Eigen::Affine3d& xf) const;
  // Appends another mesh; parts with the same name are joined.
  void merge(const Mesh& other);
  // Joins vertices closer than tol (metres) and drops triangles that become degenerate.
  void weld(double tol = 1e-9);
  // Bisects edges (longest first, conforming) until every edge is <= maxEdge (metres).
  Mesh subdivided(double maxEdge) const;
  // Multiplies every coordinate (unit conversion on import/export).
  void scale(double factor);
  // Throws tagforge::InternalError if the arrays disagree in size or an index is out of range.
  void validate() const;
};

}  // namespace tagforge::geometry
