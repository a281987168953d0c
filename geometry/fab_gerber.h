#pragma once
// PCB fabrication files for the Van Atta tag: Gerber RS-274X (with X2 attributes) for the top
// copper (patches and lines), the bottom copper (ground plane) and the board outline, and an
// Excellon drill file writer. Everything is taken from the EM surface (makeVaaTag), so the fab
// house gets exactly the copper the model scattered from. Formats, layers and how to check the
// files: docs/fabrication.md.
//
// Units: millimetres in every file, Gerber format 4.6 (1 nm grid), Excellon METRIC with
// decimal points (1 nm). Frame: the tag frame (spec transforms are not applied), +x right, +y up,
// seen from the top (patch) side.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "geometry/mesh.h"
#include "geometry/vaa_tag.h"

namespace tagforge::geometry {

using Vec2 = Eigen::Vector2d;

// A closed ring in the board plane (m), no repeated closing vertex. Counter-clockwise (positive
// area) for copper, clockwise for a hole in it.
using Ring = std::vector<Vec2>;

// Boundary loops of the triangles of `mesh` whose part satisfies `keep`, projected on xy
// (every kept triangle must face +z). Collinear vertices are dropped. One loop per boundary
// component; orientation follows the triangles (outer rings CCW, holes CW).
template <class Keep>
std::vector<Ring> meshOutlines(const Mesh& mesh, Keep keep);
std::vector<Ring> meshOutlines(const Mesh& mesh, const std::vector<bool>& triangleMask);

double ringArea(const Ring& r);  // signed, m^2 (CCW positive)

// One copper region of a layer and the X2 net it belongs to ("" for none).
struct CopperRegion {
  std::string name;  // "patch/i,j", "line/k", "ground"
  std::string net;   // X2 .N attribute: "VA<k>" for pair k's patches and line, "GND"
  std::vector<Ring> rings;
};

struct DrillHit {
  Vec2 at{0, 0};      // m
  double diameter = 0.0;  // m
  bool plated = true;
};

struct VaaFabrication {
  VaaTagParams params;  // completed
  std::vector<CopperRegion> top;     // L1: patches then lines
  std::vector<CopperRegion> bottom;  // L2: the ground plane
  Vec2 board_lo{0, 0}, board_hi{0, 0};  // outline (m)
  std::vector<DrillHit> drills;         // the model has no vias: empty (see docs/fabrication.md)
  double top_copper_area_m2 = 0.0, bottom_copper_area_m2 = 0.0;  // EM surface areas of the layers
};

// Exact union of axis-parallel rectangles as rings (outer CCW, holes CW; touching corners split).
std::vector<Ring> rectUnionRings(const std::vector<StripRect>& rects);
// Leg of the optimal 45 deg mitre triangle cut from a bend's outer corner (Douville & James 1978), m.
double mitreLeg(double line_width, double substrate_thickness);

// Design-rule check of a board's top copper (docs/fabrication.md "DRC"): every two copper
// rectangles (patch pieces, line segments, modulator and bias copper, via pads) that do not touch
// are at least min_clearance apart; every via's annular ring (pad - drill) / 2 >= min_annular_ring;
// every via sits in a pad; all copper inside
// the outline. Defaults: the common 4 mil / 0.1 mm rule of PCB fabs (clearance and ring).
struct DrcReport {
  std::vector<std::string> violations;  // one line each, with positions in mm
  size_t checked_pairs = 0;
  double min_clearance = 0.0;           // m, smallest gap found between non-touching copper
  double min_annular_ring = 0.0;        // m (infinity without vias)
};
DrcReport vaaDrc(const VaaLayout& lay, double min_clearance = 0.1e-3, double min_annular_ring = 0.1e-3);

// Outlines of every copper part of makeVaaTag(p), grouped by layer and net. Routing "hawkeye":
// one top region, the union of patches, lines (mitred when p.mitre), modulators and bias copper,
// and one plated drill hit per via.
VaaFabrication vaaFabrication(const VaaTagParams& p);

// File texts. `function` is the X2 .FileFunction value ("Copper,L1,Top"); `title` goes into
// a G04 comment. x2: attributes as X2 extended commands (%TF...*%); false: as the standard
// comment form G04 #@! TF...* for readers that reject X2 (gerbv 2.9). Geometry is identical.
std::string gerberCopper(const std::vector<CopperRegion>& regions, const std::string& function,
                         const std::string& title, bool x2 = true);
std::string gerberProfile(const Vec2& lo, const Vec2& hi, const std::string& title, bool x2 = true);
// Excellon (M48 header, METRIC, one tool per diameter and plating). Throws InternalError on an
// empty list: a drill file without holes is not written (docs/fabrication.md).
std::string excellonDrill(const std::vector<DrillHit>& hits, const std::string& title);

struct FabFile {
  std::string name;      // file name only
  std::string contents;
};
// The set a PCB fab gets: <stem>-F_Cu.gtl, <stem>-B_Cu.gbl, <stem>-Edge_Cuts.gm1 and, when the
// model has holes, <stem>.drl. The stack-up (substrate, thickness, copper) is in fabJson.
std::vector<FabFile> vaaFabFiles(const VaaFabrication& fab, const std::string& stem, bool x2 = true);
// The manifest (fab.json): board size, stack-up, layers with their files, copper areas, drill
// count and why there is no drill file.
Json vaaFabJson(const VaaFabrication& fab, const std::vector<FabFile>& files);

}  // namespace tagforge::geometry

// ---- template implementation
namespace tagforge::geometry {
template <class Keep>
std::vector<Ring> meshOutlines(const Mesh& mesh, Keep keep) {
  std::vector<bool> mask(mesh.numTriangles());
  for (size_t t = 0; t < mesh.numTriangles(); ++t) mask[t] = keep(mesh.partOf(t));
  return meshOutlines(mesh, mask);
}
}  // namespace tagforge::geometry
