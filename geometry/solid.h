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
// CGAL's corefinement pairs boxes in address order (Box_intersection_d::ID_FROM_BOX_ADDRESS), so
// the triangulation of the same union depends on the heap layout of the process: after OpenMP
// work (a `design` run with 1 or 2 threads) the MilliSign solid came out with 6,792 or 6,794
// triangles. A freshly started process has the same heap history for the same input, so when a
// helper executable is set (the tagforge CLI sets itself), the union runs in a new copy of it
// (geometry/solid_process.cpp) and the written solid is a function of the pieces only; otherwise
// (library and Python use) it runs in this process.
Solid unionPieces(const std::vector<SolidPiece>& pieces);
Solid unionPiecesInProcess(const std::vector<SolidPiece>& pieces);
// Path of an executable whose main() hands `argv[1] == kSolidHelperArg` to solidHelperMain();
// "" = union in process.
void setSolidHelperExecutable(const std::string& path);
inline constexpr const char* kSolidHelperArg = "__union-pieces";
// The helper side: pieces on stdin, the Solid (or the error) on stdout; returns the exit code.
int solidHelperMain();

// CGAL checks on any mesh (used by tests and by `info` on imported meshes).
bool cgalIsClosed(const Mesh& m);
bool cgalSelfIntersects(const Mesh& m);
double cgalVolume(const Mesh& m);
// For each point: +1 inside, -1 outside, 0 on the boundary (CGAL::Side_of_triangle_mesh).
std::vector<int> cgalSideOfMesh(const Mesh& m, const std::vector<Vec3>& points);

}  // namespace tagforge::geometry
