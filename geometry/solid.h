#pragma once
// Fabrication solid: the union of closed pieces by CGAL Polygon Mesh Processing corefinement,
// verified closed, manifold and free of self-intersections. solid.cpp is the only CGAL unit.
#include <string>
#include <vector>

#include "geometry/generators.h"
#include "geometry/mesh.h"

namespace tagforge::geometry {

struct MaterialVolume {
  std::string material;
  double density = 0.0;    // kg/m^3
  double volume_m3 = 0.0;  // volume of the union of this material's pieces
  double mass_kg = 0.0;
};

struct SolidReport {
  bool closed = false;
  bool manifold = false;
  bool self_intersecting = true;
  bool outward = false;      // positive enclosed volume
  double volume_m3 = 0.0;    // of the whole union
  double mass_kg = 0.0;      // sum over materials
  std::vector<MaterialVolume> materials;
};

struct Solid {
  Mesh mesh;  // one part, "solid"
  SolidReport report;
};

// Unions the pieces and verifies the result; throws tagforge::InternalError when a check fails.
Solid unionPieces(const std::vector<SolidPiece>& pieces);

// CGAL checks on any mesh (used by tests and by `info` on imported meshes).
bool cgalIsClosed(const Mesh& m);
bool cgalSelfIntersects(const Mesh& m);
double cgalVolume(const Mesh& m);
// For each point: +1 inside, -1 outside, 0 on the boundary (CGAL::Side_of_triangle_mesh).
std::vector<int> cgalSideOfMesh(const Mesh& m, const std::vector<Vec3>& points);

}  // namespace tagforge::geometry
