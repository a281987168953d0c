#pragma once
// Linear (1-D, RoS / Millimetro style) Van Atta array tag: n columns along x, each a series-fed
// column of k edge-fed rectangular patches along y on a grounded substrate; column i is joined to
// column n-1-i (centrosymmetric in x only) by a U-shaped microstrip below the array whose length
// is L_min + extra_lambda_g lambda_g. Geometry and the line table only; the scattering model is
// em/vaa_linear.h. Parameter table: vaa_linear_tag.cpp; routing and formulas: docs/geometry-vaa.md,
// section "vaa_linear_tag".
//
// Tag frame: column i at x_i = (i - (n-1)/2) pitch_x, patch j of a column centred at
// y_j = (j - (k-1)/2) pitch_y, top copper at z = 0, ground plane at z = -substrate_thickness.
// Every patch is resonant along y (y-polarised); the column is fed at the -y edge of patch 0.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "geometry/generators.h"

namespace tagforge::geometry {

struct VaaLinearTagParams {
  double frequency = 79e9;  // Hz, design (centre) frequency
  int n = 8;                // columns along x (even)
  int k = 8;                // patches per column along y
  double permittivity = 3.0;             // RO3003
  double substrate_thickness = 0.127e-3;
  double loss_tangent = 0.001;
  double line_impedance = 50.0;          // ohm
  double line_width = 0.0;               // m (0: Hammerstad-Wheeler for line_impedance)
  double line_spacing = 0.0;             // m, edge-to-edge spacing of a trace to other copper (0: h)
  double lambda_g = 0.0;                 // m, guided wavelength of the lines (0: computed)
  double pitch_x = 0.0, pitch_y = 0.0;   // m (0: max(lambda0/2, W + s) and lambda_g)
  double patch_width = 0.0, patch_length = 0.0;  // m (0: transmission-line model)
  double copper_thickness = 35e-6;       // m
  double margin = -1.0;                  // m, substrate beyond the outermost copper (< 0: 6 h)
  double substrate_density = 2100.0;     // kg/m^3 (RO3003)
  double copper_density = 8960.0;        // kg/m^3
  std::string substrate_material = "RO3003";
  // The element and the modulator (read by em/vaa_linear.h):
  double cos_q = 1.0;               // element power pattern cos^q theta
  double element_gain = 0.0;        // linear broadside gain (0: directivity 2 (q + 1))
  double element_efficiency = 1.0;  // (0, 1]
  double modulator_phase_deg = 180.0;
  std::array<double, 2> modulator_loss_db{0.0, 0.0};
};

// Everything the generator computes. Pair p (p = 0 innermost) joins column n/2-1-p (left) and
// column n/2+p (right); lines[p] is its centreline, from the feed of the left column to the feed
// of the right one; mesh part "line/p".
struct VaaLinearLayout {
  VaaLinearTagParams params;  // completed
  std::vector<double> line_length;    // m, per pair
  std::vector<int> extra_lambda_g;    // line_length = shortest + extra_lambda_g lambda_g
  std::vector<double> track_depth;    // m, centreline of the pair's horizontal run below the feeds
  std::vector<std::vector<Eigen::Vector2d>> lines;
  double shortest = 0.0;              // m, L_min (the innermost pair's route)
  Eigen::Vector2d board_lo{0, 0}, board_hi{0, 0};
  Eigen::Vector2d patchCentre(int i, int j) const;
  Eigen::Vector2d feedPoint(int i) const;  // middle of the -y edge of patch (i, 0)
  int leftColumn(size_t pair) const { return params.n / 2 - 1 - static_cast<int>(pair); }
};

VaaLinearTagParams parseVaaLinearTag(ObjectReader& r);
// Completes the defaults (without validating).
VaaLinearTagParams vaaLinearCompleted(const VaaLinearTagParams& p);
// Completes, validates (InputError with a pointer relative to the spec object, no file) and routes.
VaaLinearLayout vaaLinearLayout(const VaaLinearTagParams& p);
// EM surface: parts "patch/i,j", "feed/i" (the k-1 series-feed strips of column i), "line/p",
// "ground" (board outline at z = -h); all normals +z; welded.
Mesh makeVaaLinearTag(const VaaLinearTagParams& p);
// Fabrication pieces: "substrate" box, copper "ground" box below it, a copper box per patch, per
// series-feed strip and per line segment (strips reach min(w/2, L/2) into the patches).
std::vector<SolidPiece> vaaLinearPieces(const VaaLinearTagParams& p, const FabricationParams& fab);

}  // namespace tagforge::geometry
