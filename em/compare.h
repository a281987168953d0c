#pragma once
// MilliSign Fig. 3 comparison: RCS maps of a Van Atta array, a conventional trihedral and the
// elongated (MilliSign) trihedral of the same geometric surface area, with their peaks and 5-dB
// operating angle ranges. Used by `tagforge compare` (cli/cmd_compare.cpp); docs/em-vaa.md,
// section "Corner reflectors vs Van Atta array".
//
// Targets (all in the tag frame of CONVENTIONS, normal +z, look direction (theta, phi)):
//  * "vaa-linear": LinearVaaSolver (antenna mode only), x-polarised patches (VV is co-pol in the
//    retro-directive xz-plane), pitch_x = lambda0/2, pitch_y = lambda_g of a 50-ohm microstrip on
//    the substrate (series feed in phase), n columns (even) x k patches sized so that the board
//    n pitch_x x k pitch_y is as square as possible and not larger than the area; element cos^1.
//  * "cr-conventional": triangular trihedral a1 = a2 = a3 = sqrt(2 A / 3) (same face area A).
//  * "cr-millisign": triangular trihedral a1 = a2, a3 (default 23 / 23 / 69.1 mm), whose face
//    area (a1 a2 + a2 a3 + a3 a1) / 2 sets A unless area_m2 is given (then the elongated CR is
//    scaled to it, aspect kept). Both CRs mounted with rotate_deg [90, -45, 90] (CONVENTIONS, CR
//    mounting), solved by SBR.
// Peaks are searched over theta >= theta_min_deg for every target (the broadside double bounce
// of the mounted CRs' 45-degree faces and, for the VAA, the degenerate phi at theta = 0 are left
// out); ties in phi go to the smallest |phi|. Operating ranges: the contiguous run of grid samples
// around the peak within range_db of it, in theta (at the peak's phi, theta >= theta_min_deg) and
// in phi (at the peak's theta).
#include <array>
#include <string>
#include <vector>

#include "em/rcs_map.h"
#include "em/vaa_linear.h"

namespace tagforge::em {

struct CompareOptions {
  double freq_hz = 79e9;
  double area_m2 = 0.0;          // 0: the elongated CR's face area
  double cr_a1 = 23.0e-3;        // elongated CR a1 = a2 (m)
  double cr_a3 = 69.1e-3;        // elongated CR a3 (m)
  double theta_step_deg = 1.0;   // grid theta 0..90
  double phi_step_deg = 1.0;     // grid phi -45..45
  double theta_min_deg = 10.0;
  double range_db = 5.0;
  Pol pol = Pol::VV;
  double rays_per_lambda = 10.0;  // SBR of the CRs
  int max_bounces = 10;
  double permittivity = 3.0;          // VAA substrate (RO3003)
  double substrate_thickness = 0.127e-3;
  int threads = 0;
};

struct CompareTarget {
  std::string name;         // "vaa-linear", "cr-conventional", "cr-millisign"
  std::string description;  // human-readable size
  RcsMap map;               // one frequency, theta x phi grid, the one polarization
  double peak_dbsm = 0, peak_theta_deg = 0, peak_phi_deg = 0;
  std::array<double, 2> theta_range_deg{0, 0}, phi_range_deg{0, 0};
  double seconds = 0;
};

struct CompareResult {
  double freq_hz = 0, area_m2 = 0;
  LinearVaaParams vaa;       // completed
  double cr_conventional_a = 0;
  std::array<double, 3> cr_millisign_a{0, 0, 0};
  std::vector<CompareTarget> targets;  // vaa-linear, cr-conventional, cr-millisign
};

// Peak and ranges of an existing map (frequency 0, polarization index poli).
void analyseMap(const RcsMap& map, size_t poli, double thetaMinDeg, double rangeDb, CompareTarget& out);

// Throws std::invalid_argument on bad options.
CompareResult runCompare(const CompareOptions& options);

// Fixed-width table (one row per target) for stderr, tests and docs.
std::string compareTable(const CompareResult& r);

}  // namespace tagforge::em
