#pragma once
// Workshop files for the corner-reflector array tag: a dimensioned 2-D layout drawing (top view
// of the base plate with every CR footprint, the bit positions, the pitches d_x and p_y and the
// outline) as SVG and as ASCII DXF R12 for CAM tools, and a bill of materials. Formats and how
// to check them: docs/fabrication.md.
//
// Units: millimetres in both drawings (SVG user unit = 1 mm, SVG y = -tag y; DXF $INSUNITS 4).
// Frame: the tag frame (spec transforms are not applied): bit n at x = -n d_x, rows along y.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "geometry/generators.h"
#include "geometry/solid.h"

namespace tagforge::geometry {

struct CrFootprint {
  int bit = 0, row = 0;
  Eigen::Vector2d corner{0, 0};                 // m, the CR's corner (bit n, row k)
  std::vector<Eigen::Vector2d> outline;         // m, convex hull of the CR surface seen from +z, CCW
};

struct CrArrayDrawing {
  CrArrayParams params;
  Eigen::Vector2d outline_lo{0, 0}, outline_hi{0, 0};  // m, base plate (crArrayFootprint)
  std::vector<Eigen::Vector2d> bit_refs;               // m, bit n's reference point (-n d_x, 0), all bits
  std::vector<CrFootprint> crs;                        // '1' bits only, bit-major then row
};

CrArrayDrawing crArrayDrawing(const CrArrayParams& p);
// Layers / SVG classes: outline, cr-footprint (data-bit, data-row), bit-ref (data-bit,
// data-value), dimension, notes.
std::string crLayoutSvg(const CrArrayDrawing& d, const FabricationParams& fab);
std::string crLayoutDxf(const CrArrayDrawing& d, const FabricationParams& fab);

struct BomLine {
  std::string item;               // "base plate", "CR face 1 (a2 x a3)", ...
  int count = 0;
  std::string shape;              // "rectangle" or "right triangle" (legs)
  double size_x = 0.0, size_y = 0.0;  // m, rectangle sides or triangle legs
  double thickness = 0.0;         // m
  double unit_mass_kg = 0.0;      // volume of the part as modelled x density
};

struct CrArrayBom {
  std::string material;
  double density = 0.0;    // kg/m^3
  int bits = 0, ones = 0, cr_count = 0;
  int part_count = 0;      // base plate + 3 faces per CR
  std::vector<BomLine> lines;
  double mass_kg = 0.0;        // of the fabrication solid (CGAL union)
  double parts_mass_kg = 0.0;  // sum over the cut parts as modelled (their seams overlap: >= mass_kg)
  Eigen::Vector3d stock_block{0, 0, 0};  // m, bounding box of the solid (a block to mill it from)
};

// `solid` is the union of crArrayPieces(p, fab) in the tag frame (no spec transform).
CrArrayBom crArrayBom(const CrArrayParams& p, const FabricationParams& fab, const Solid& solid);
Json crBomJson(const CrArrayBom& bom);

}  // namespace tagforge::geometry
