#pragma once
// Planar Van Atta array tag (Hawkeye): N x M inset-fed rectangular patches on a grounded
// substrate, centrosymmetric element pairs joined by microstrip lines whose lengths differ by
// whole guided wavelengths. Geometry and the pair/line table only; the scattering model is em/.
// Parameter table and formulas: vaa_tag.cpp and docs/geometry.md.
#include <string>
#include <vector>

#include "geometry/generators.h"

namespace tagforge::geometry {

struct VaaTagParams {
  double frequency = 24.125e9;   // Hz, design (centre) frequency
  int n = 4;                     // elements along x
  int m = 4;                     // elements along y
  // Filled in by parseVaaTag (see vaa_tag.cpp for the full table).
  double permittivity = 3.55;
  double substrate_thickness = 0.508e-3;
  double loss_tangent = 0.0027;
  double lambda_g = 0.0;         // m, guided wavelength of the lines (0: computed)
  double max_spread_lambda_g = 9.0;  // longest - shortest line, in guided wavelengths
  double pitch_x = 0.0, pitch_y = 0.0;  // m, element spacing
  double patch_width = 0.0, patch_length = 0.0;  // m (length along the resonant direction)
  double inset_depth = 0.0, inset_gap = 0.0;     // m
  double line_width = 0.0;       // m, microstrip line width
  double copper_thickness = 35e-6;  // m
  double margin = 0.0;           // m, substrate beyond the outermost patches
  double substrate_density = 1790.0;  // kg/m^3 (RO4003C)
  double copper_density = 8960.0;     // kg/m^3
};

// One centrosymmetric pair and the line that joins it.
struct VaaPair {
  int i0 = 0, j0 = 0;   // element (column along x, row along y)
  int i1 = 0, j1 = 0;   // its centrosymmetric partner (n-1-i0, m-1-j0)
  double line_length = 0.0;   // m, physical length of the joining microstrip
  int extra_lambda_g = 0;     // line_length = shortest + extra_lambda_g * lambda_g
};

VaaTagParams parseVaaTag(ObjectReader& r);
std::vector<VaaPair> vaaPairTable(const VaaTagParams& p);
Mesh makeVaaTag(const VaaTagParams& p);
std::vector<SolidPiece> vaaPieces(const VaaTagParams& p, const FabricationParams& fab);

}  // namespace tagforge::geometry
