#pragma once
// Planar Van Atta array tag (Hawkeye): N x M inset-fed rectangular patches on a grounded
// substrate, centrosymmetric element pairs joined by microstrip lines whose lengths differ by
// whole guided wavelengths. Geometry and the pair/line table only; the scattering model is em/.
// Parameter table: vaa_tag.cpp; formulas, references and the routing scheme: docs/geometry-vaa.md.
//
// Tag frame: array centred on the origin (element (i, j) at x = (i - (n-1)/2) pitch_x,
// y = (j - (m-1)/2) pitch_y), top copper at z = 0, ground plane at z = -substrate_thickness.
// Every patch is resonant along y (length along y, width along x) and fed from its -y edge
// through an inset notch, so all elements have the same orientation (y-polarised).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "geometry/generators.h"

namespace tagforge::geometry {

// How the inset depth is chosen when patch.inset_depth is not given.
enum class VaaInsetRule {
  MatinSayeed,  // curve fit of Matin & Sayeed (WSEAS Trans. Commun. 9(1), 2010), Hawkeye's [38]
  Cos2,         // R_in(y0) = R_in(0) cos^2(pi y0 / L), R_in(0) = 1 / (2 (G1 + G12)) (Balanis 14.2)
};

// How the pair lines are routed (docs/geometry-vaa.md).
enum class VaaRouting {
  Perimeter,  // the generic tag: traces in the gap below each row, round the left/right perimeter
  Hawkeye,    // Hawkeye's board (MobiSys '23): nested U routes, outer rows round the left side,
              // inner rows through the middle and round the right side (geometry/vaa_board.cpp)
};

// Hawkeye's routing, modulator network and board (used only with routing = Hawkeye); parameter
// table with units, defaults and sources: geometry/vaa_board.cpp.
struct VaaBoardParams {
  double board_width = 0.0, board_height = 0.0;  // m, outline (0: copper + margin)
  double array_x = -1.0, array_y = -1.0;         // m, array centre from the outline's lower-left (< 0: centred)
  double lane_pitch_x = 0.0, lane_pitch_y = 0.0;  // m, centre spacing of the nested side / top-bottom lanes (0: w + s)
  double lane_clearance = 0.0;                   // m, patch edge to the first top/bottom lane centre (0: s + w/2)
  double side_clearance_left = 0.0, side_clearance_right = 0.0;  // m, patch edge to the first side lane (0: 4 w)
  double feed_stub = 0.0;                        // m, patch (+x) edge to the riser of an unmodulated element (0: 4 w)
  bool pad_to_lambda_g = true;                   // lengths L_min + k lambda_g (side lanes moved out); false: as routed
  std::vector<int> modulator_rows;               // rows j with a modulator on their element (empty: none)
  double coupler_width = 2.675e-3, coupler_height = 2.6e-3;     // m, branch-line ring outer size (x, y)
  double coupler_series_width = 0.8e-3;          // m, the ring's vertical (x-normal) arms; the others: line_width
  double coupler_dx = 3.2655e-3, coupler_dy = 2.824e-3;  // m, ring centre from the patch centre (+x; dy toward -y in the lower half, +y in the upper)
  double via_drill = 0.2e-3, via_pad = 0.4e-3;   // m
  double bias_line_width = 0.2e-3;               // m
  bool rf_choke = true;                          // a lambda_g/4 open stub on every patch bias line
  double bias_pad_size = 4e-3;                   // m (square; 0: no pad)
  double bias_pad_x = -1.0, bias_pad_y = -1.0;   // m, pad centre from the outline's lower-left (< 0: lower right corner)
  int bias_pad_vias = 6;
  double bias_pad_via_pitch = 0.6e-3;            // m
  double bias_bus_width = 1.55e-3;               // m, the bias bus along the +x board edge
  double bias_bus_bottom = 2.0e-3;               // m, the bias bus along the -y board edge
  double bias_corner_x = 7.55e-3, bias_corner_y = 5.0e-3;  // m, copper block in the lower-right corner
};

struct VaaTagParams {
  double frequency = 24.125e9;  // Hz, design (centre) frequency
  int n = 4;                    // elements along x
  int m = 4;                    // elements along y (must be even, see docs)
  // Filled in by parseVaaTag / vaaCompleted (see vaa_tag.cpp for the full table).
  // A zero (or negative, where marked) in a "computed" field means "use the closed-form default".
  double permittivity = 3.55;
  double substrate_thickness = 0.508e-3;
  double loss_tangent = 0.0027;
  double lambda_g = 0.0;                         // m, guided wavelength of the lines (0: computed)
  double max_spread_lambda_g = 9.0;              // longest - shortest line, in guided wavelengths
  double pitch_x = 0.0, pitch_y = 0.0;           // m, element spacing (0: computed)
  double patch_width = 0.0, patch_length = 0.0;  // m (length along the resonant direction y) (0: computed)
  double inset_depth = -1.0, inset_gap = 0.0;    // m (inset_depth < 0: computed by inset_rule; inset_gap 0: computed)
  double line_width = 0.0;                       // m, microstrip line width (0: computed)
  double copper_thickness = 35e-6;               // m
  double margin = -1.0;               // m, substrate beyond the outermost copper (patches and lines) (< 0: computed)
  double substrate_density = 1790.0;  // kg/m^3 (RO4003C)
  double copper_density = 8960.0;     // kg/m^3
  // Added by the generator (defaults reproduce Hawkeye's tag):
  double line_impedance = 50.0;  // ohm, characteristic impedance of the lines and the patch match
  double line_spacing = 0.0;     // m, edge-to-edge copper spacing of a trace to other copper (0: computed)
  VaaInsetRule inset_rule = VaaInsetRule::MatinSayeed;
  std::string substrate_material = "RO4003C";
  // Added for Hawkeye's board (defaults keep the generic tag):
  bool feed_x = false;   // false: patches fed on their -y edge (y-polarised); true: on their +x edge (x-polarised,
                         // patch.length then runs along x and patch.width along y)
  bool mitre = false;    // 45 deg mitred line bends in the fabrication copper (the EM strip keeps square bends)
  VaaRouting routing = VaaRouting::Perimeter;
  VaaBoardParams board;  // routing = Hawkeye only
};

// A via (plated hole from the top copper to the ground) with its top pad (square in the copper).
struct VaaVia {
  Eigen::Vector2d at{0, 0};
  double drill = 0.0, pad = 0.0;  // m
};

// One centrosymmetric pair and the line that joins it.
struct VaaPair {
  int i0 = 0, j0 = 0;        // element (column along x, row along y), always in the lower half (j0 < m/2)
  int i1 = 0, j1 = 0;        // its centrosymmetric partner (n-1-i0, m-1-j0)
  double line_length = 0.0;  // m, physical length of the joining microstrip
  int extra_lambda_g = 0;    // line_length = shortest + extra_lambda_g * lambda_g
  // Added by the generator:
  double routed_distance = 0.0;  // m, length of the unpadded route (before meanders / lane shift)
  int side = +1;                 // perimeter the route goes round: +1 right (+x), -1 left (-x)
};

// A line's centreline in the top-copper plane z = 0, from the feed point of (i0, j0) to the feed
// point of (i1, j1). Axis-parallel segments only; its length is the pair's line_length.
struct VaaLine {
  std::vector<Eigen::Vector2d> centreline;
  int teeth = 0;           // meander teeth on the perimeter segment
  double amplitude = 0.0;  // m, tooth amplitude (0: no teeth)
  double shift = 0.0;      // m, outward shift of the perimeter segment used instead of teeth
};

struct StripRect {
  Eigen::Vector2d lo, hi;
};

// Everything the generator computes: completed parameters, the pair table, the routes and the
// substrate outline. lines[k] joins pairs[k]; mesh part "line/k".
struct VaaLayout {
  VaaTagParams params;  // completed: every "0: computed" field filled in
  std::vector<VaaPair> pairs;
  std::vector<VaaLine> lines;
  Eigen::Vector2d board_lo{0, 0}, board_hi{0, 0};  // substrate and ground outline (xy)
  double shortest = 0.0;                           // m, L_min (routed distance of the shortest route)
  // Hawkeye routing only: the modulator network and bias copper (axis-parallel rectangles, may
  // overlap each other and the lines), the vias, and each pair's electrical length through its
  // modulator beyond the line (feed connector + coupler path), already inside line_length.
  std::vector<StripRect> network;
  std::vector<VaaVia> vias;
  std::vector<double> modulator_path;
  Eigen::Vector2d elementCentre(int i, int j) const;
  Eigen::Vector2d feedPoint(int i, int j) const;  // where the line meets the patch (notch bottom)
};

VaaTagParams parseVaaTag(ObjectReader& r);
// Hawkeye routing (geometry/vaa_board.cpp): pairs, lines, network, vias and outline of `lay`
// (lay.params completed and validated). Throws InputError (pointer relative to the spec).
void vaaHawkeyeLayout(VaaLayout& lay);
void parseVaaBoard(ObjectReader& r, VaaTagParams& p);
// Patch copper (notch cut out) as axis-parallel rectangles, either feed orientation.
std::vector<StripRect> vaaPatchRects(const VaaLayout& lay, int i, int j);
// Optional key "pitch": a length (x = y) or [x, y] (positive lengths); x, y unchanged when absent.
// Shared with vaa_linear_tag.
void parsePitchXY(ObjectReader& r, double& x, double& y);

// Strip of width w along an axis-parallel polyline (shared with vaa_linear_tag):
// stripRects: non-overlapping rectangles, one per segment (trimmed by w/2 at every bend) and a
// w x w square at every bend, area exactly w * (centreline length) (EM surface).
// stripPieceRects: boxes for the fabrication solid, one per segment, extended by w/2 at every bend
// (consecutive segments overlap in the bend square instead of touching along an edge only, which
// CGAL's union refuses) and by `intoPatch` past both ends into the patches.

std::vector<StripRect> stripRects(const std::vector<Eigen::Vector2d>& c, double w);
std::vector<StripRect> stripPieceRects(const std::vector<Eigen::Vector2d>& c, double w, double intoPatch);
std::vector<VaaPair> vaaPairTable(const VaaTagParams& p);
// Element (i, j) with its centrosymmetric partner (n-1-i, m-1-j); `side` as VaaPair::side.
VaaPair vaaCentrosymmetricPair(int i, int j, int n, int m, int side);
Mesh makeVaaTag(const VaaTagParams& p);
// Pieces: "substrate" box, copper "ground" box below it, copper boxes for each convex patch piece
// ("patch/i,j") and each line segment ("line/k"). Line boxes overlap at bends (each segment box
// is extended by w/2 there) and reach vaaPieceFeedOverlap(p) into the patch at both feeds, so
// pieces overlap in volume or share faces, never an edge only. The fabrication block is ignored
// (the board has its own materials).
std::vector<SolidPiece> vaaPieces(const VaaTagParams& p, const FabricationParams& fab);
// The two pieces every printed board starts with: the substrate slab (z in [-h, 0]) and the
// ground copper under it (z in [-h - t, -h]), over the board rectangle [lo, hi].
void addBoardPieces(std::vector<SolidPiece>& out, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double h,
                    double t, const std::string& substrateMaterial, double substrateDensity, double copperDensity);
double vaaPieceFeedOverlap(const VaaTagParams& completed);

// Completes the closed-form defaults and routes the lines. Throws InputError (pointer relative
// to the spec object, no file) when the parameters are inconsistent; parseVaaTag reports the
// same errors with the file.
VaaLayout vaaLayout(const VaaTagParams& p);
// Fills every "0: computed" field (without validating).
VaaTagParams vaaCompleted(const VaaTagParams& p);

// ---- closed forms (SI; used for the defaults, exposed for tests and the em model)
struct PatchDimensions {
  double width = 0.0;    // m, W = c / (2 f) sqrt(2 / (er + 1))
  double eps_eff = 0.0;  // effective permittivity of the W-wide patch
  double delta_l = 0.0;  // m, Hammerstad fringe extension of each radiating edge
  double length = 0.0;   // m, L = c / (2 f sqrt(eps_eff)) - 2 delta_l
};
// Transmission-line model (Balanis, Antenna Theory, 3rd ed., Ch. 14; checked against Example 14.1).
// width > 0: use that width instead of the design formula (L then follows from its eps_eff).
PatchDimensions patchTransmissionLine(double frequency, double er, double h, double width = 0.0);
// Microstrip effective permittivity, Hammerstad (the Pozar Sec. 3.8 form, t = 0; + 0.04 (1-u)^2 term for u < 1).
double microstripEpsEff(double width, double er, double h);
// Microstrip width for impedance z0, Hammerstad-Wheeler synthesis (Pozar, 4th ed., Sec. 3.8; Example 3.7).
double microstripWidth(double z0, double er, double h);
// Guided wavelength c / (f sqrt(eps_eff(width))).
double guidedWavelength(double frequency, double width, double er, double h);
// Radiating-slot conductance G1 and mutual conductance G12 (Balanis Ch. 14; Example 14.3), siemens.
struct SlotConductance {
  double g1 = 0.0, g12 = 0.0;
};
SlotConductance patchSlotConductance(double frequency, double width, double length);
// Inset depths: Matin & Sayeed curve fit y0 = 1e-4 P(er) L / 2 (50 ohm), and the cos^2 rule
// y0 = L / pi acos(sqrt(z0 / R_in(0))).
double insetDepthMatinSayeed(double er, double length);
double insetDepthCos2(double frequency, double width, double length, double z0);

}  // namespace tagforge::geometry
