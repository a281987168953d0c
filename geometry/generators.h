#pragma once
// Parametric generators. Each lives in its own file (plate.cpp, dihedral.cpp, ...), which opens
// with its parameter table (name, unit, default, valid range) and holds three functions:
//   parseX(ObjectReader&)     spec JSON -> typed, validated parameters (SI)
//   makeX(params)             the EM surface: zero-thickness metal faces, normals toward the
//                             reflecting side, shared edges welded
//   xPieces(params, fab)      closed convex (or closed) pieces whose union is the fabrication
//                             solid; solid.cpp (the only CGAL unit) unions them
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "geometry/mesh.h"

namespace tagforge::geometry {

// Fabrication options common to all specs (spec key "fabrication").
struct FabricationParams {
  double wall_thickness = 2e-3;  // m, thickness given to every reflector plate
  double density = 2700.0;       // kg/m^3, aluminium by default
  std::string material = "aluminium";
};
FabricationParams parseFabrication(ObjectReader& r);

// A closed piece of the fabrication solid, with its material.
struct SolidPiece {
  Mesh mesh;  // closed, outward oriented
  std::string material;
  double density = 0.0;  // kg/m^3
};

// Closed convex prism: the convex planar polygon (any winding) swept by `offset`.
Mesh makePrism(const std::vector<Vec3>& polygon, const Vec3& offset, const std::string& part);
Mesh makeBox(const Vec3& lo, const Vec3& hi, const std::string& part);

// ---- plate.cpp
struct PlateParams {
  double width = 0.0;   // m, along x
  double height = 0.0;  // m, along y
};
PlateParams parsePlate(ObjectReader& r);
Mesh makePlate(const PlateParams& p);
std::vector<SolidPiece> platePieces(const PlateParams& p, const FabricationParams& fab);

// ---- dihedral.cpp
struct DihedralParams {
  double a = 0.0;  // m, face depth from the fold
  double b = 0.0;  // m, length along the fold (y)
};
DihedralParams parseDihedral(ObjectReader& r);
Mesh makeDihedral(const DihedralParams& p);
std::vector<SolidPiece> dihedralPieces(const DihedralParams& p, const FabricationParams& fab);

// ---- trihedral.cpp
enum class TrihedralFaces { Triangular, Square };
struct TrihedralParams {
  double a1 = 0.0, a2 = 0.0, a3 = 0.0;  // m, edges along +x, +y, +z
  TrihedralFaces faces = TrihedralFaces::Triangular;
};
TrihedralParams parseTrihedral(ObjectReader& r);
// Face labels: "face1" spans edges a2,a3 (plane x=0), "face2" spans a3,a1 (y=0),
// "face3" spans a1,a2 (z=0); prefix is prepended ("bit3/row5/").
Mesh makeTrihedral(const TrihedralParams& p, const std::string& prefix = "");
std::vector<SolidPiece> trihedralPieces(const TrihedralParams& p, const FabricationParams& fab,
                                        const std::string& prefix = "");

// ---- icosphere.cpp
struct SphereParams {
  double radius = 0.0;    // m
  int subdivisions = 4;   // 20 * 4^n triangles
};
SphereParams parseSphere(ObjectReader& r);
Mesh makeIcosphere(const SphereParams& p);
std::vector<SolidPiece> spherePieces(const SphereParams& p, const FabricationParams& fab);

// ---- cr_array_tag.cpp
struct CrArrayParams {
  std::string bits;         // '0'/'1', bit 0 first (at x = 0)
  double d_x = 0.0;         // m, bit pitch along -x
  int n_y = 1;              // CRs per '1' bit along y
  double p_y = 0.0;         // m, row pitch along y
  double a1 = 0.0, a2 = 0.0, a3 = 0.0;  // m, CR edges (a3 the long one along +x)
  double tilt = 0.0;        // rad, rotation about the tag's y axis raising the a3 edge
  TrihedralFaces faces = TrihedralFaces::Triangular;
  double base_thickness = 3e-3;  // m, base plate below z = 0 (fabrication solid)
  double margin = 3e-3;          // m, base plate beyond the CR footprints
};
CrArrayParams parseCrArray(ObjectReader& r);
// tagFromCr for bit n, row k: places a canonical trihedral (corner at origin, edges x,y,z)
// as CONVENTIONS' CR mounting prescribes.
Eigen::Affine3d tagFromCr(const CrArrayParams& p, int bit, int row);
double rowOffset(const CrArrayParams& p, int row);  // y of row k (rows centred on y = 0)
// One CR mounted as in the tag (corner at the origin, CONVENTIONS' mounting and tilt); the
// bit/row layout fields of p are not used.
Mesh makeMountedCr(double a1, double a2, double a3, double tilt, TrihedralFaces faces = TrihedralFaces::Triangular);
Eigen::AlignedBox3d crArrayFootprint(const CrArrayParams& p);  // base plate extent (z in [-t, 0])
int crCount(const CrArrayParams& p);
Mesh makeCrArrayTag(const CrArrayParams& p);
std::vector<SolidPiece> crArrayPieces(const CrArrayParams& p, const FabricationParams& fab);

}  // namespace tagforge::geometry
