#pragma once
// The design steps of MilliSign Sec. 5, one source file each (cr_size.cpp, side_ratio.cpp,
// pitch.cpp, array_size.cpp, framing.cpp); each file opens with its parameter table.
// All values SI (m, Hz, rad, m^2); linear SNR/gains unless a name says _db / _dbsm.
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "design/requirements.h"
#include "em/rcs_map.h"
#include "em/sbr.h"
#include "em/types.h"

namespace tagforge::design {

// Rounds v up to a multiple of grid (values within 1e-9 grid of a multiple stay on it).
double roundUpToGrid(double v, double grid);
// Extent of one CR mounted as CONVENTIONS prescribes (corner at the origin, tag frame).
Eigen::AlignedBox3d mountedCrBox(double a1, double a2, double a3, double tilt);

// ---- cr_size.cpp: smallest edge with a >= 4 lambda; RCS-versus-edge evidence (MilliSign Fig. 5b)
struct CrSizeOptions {
  double min_edge_lambdas = 4.0;  // a >= this * lambda
  double grid = 1e-4;             // m, a rounded up to it
  bool run_sweep = true;          // compute the evidence curve
  std::vector<double> sweep_lambdas;  // a / lambda values; empty: 1, 1.25, ..., 10
  em::SbrOptions sbr;
};
struct CrSizePoint {
  double a_over_lambda = 0, a_m = 0;
  double sigma_sbr_m2 = 0;     // SBR, triangular trihedral on its symmetric axis, VV
  double sigma_closed_m2 = 0;  // 4 pi a^4 / (3 lambda^2)
};
struct CrSizeResult {
  double freq_hz = 0, lambda_m = 0;
  double a_min_m = 0;  // min_edge_lambdas * lambda (unrounded)
  double a_m = 0;      // rounded up to the grid
  std::vector<CrSizePoint> curve;
  std::string reason;
};
std::vector<CrSizePoint> rcsVersusEdge(double freq_hz, const std::vector<double>& a_over_lambda,
                                       const em::SbrOptions& sbr);
CrSizeResult chooseCrSize(double freq_hz, const CrSizeOptions& opt = {});

// ---- side_ratio.cpp: s1 = a3 / a1 trade-off (MilliSign Fig. 5d)
struct SideRatioOptions {
  std::vector<double> s1_values = {1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0};
  double theta_step = 3.0 * 3.14159265358979323846 / 180.0;  // rad, theta cut 0 .. 89 deg at phi = 0
  double phi_step = 3.0 * 3.14159265358979323846 / 180.0;    // rad, phi cut at the peak theta
  double phi_span = 60.0 * 3.14159265358979323846 / 180.0;   // rad, phi cut covers [-span, span]
  double window_db = 5.0;   // operating range: within this of the triple-bounce maximum
  double theta_exclude = 10.0 * 3.14159265358979323846 / 180.0;  // rad, dihedral spike near 0
  em::Pol pol = em::Pol::VV;
  em::SbrOptions sbr;
  std::vector<double> tilt_values;  // rad; empty: only the tilt passed to chooseSideRatio
  double max_cr_height = std::numeric_limits<double>::infinity();  // m, candidates above are skipped
  // The whole required region (not only the cuts) must lie within window_db of the maximum:
  // each candidate is also swept over the region grid (both ends included) at this step.
  double region_step = 5.0 * 3.14159265358979323846 / 180.0;  // rad
};
struct OperatingRange {
  double s1 = 0, tilt = 0;
  double theta_peak = 0, peak_dbsm = 0;  // triple-bounce maximum on the phi = 0 cut
  double theta_min = 0, theta_max = 0;   // contiguous within window_db, theta >= theta_exclude
  double phi_min = 0, phi_max = 0;       // at theta_peak, contiguous around phi = 0
  double phi_width = 0;                  // phi_max - phi_min
  // Over the required region's grid: the weakest RCS, where it is, and its level relative to
  // peak_dbsm (the operating range must hold the whole region, not only the phi = 0 cut).
  double region_min_dbsm = 0, region_min_rel_db = 0;
  double region_theta_worst = 0, region_phi_worst = 0;
  em::RcsMap region_map;
  bool covers = false;  // theta cut covers the required theta range AND region_min_rel_db >= -window_db
  std::vector<double> theta_cut_dbsm;    // on the theta grid
  std::vector<double> phi_cut_dbsm;      // on the phi grid
  em::RcsMap theta_map, phi_map;         // the two SBR cuts (meta.input etc. left to the caller)
};
struct SideRatioResult {
  std::vector<double> theta_grid, phi_grid;  // rad
  std::vector<OperatingRange> curve;         // one per s1 value
  size_t chosen = 0;
  double s1 = 0, tilt = 0;
  size_t skipped_height = 0;  // candidates above max_cr_height
  std::string reason;
};
// The operating range of one mounted CR (a1 = a2 = a, a3 = s1 a).
OperatingRange operatingRange(double a, double s1, double tilt, double freq_hz, const SideRatioOptions& opt,
                              std::vector<double>* theta_grid = nullptr, std::vector<double>* phi_grid = nullptr);
SideRatioResult chooseSideRatio(double a, double freq_hz, const ReadRegion& region, double tilt,
                                const SideRatioOptions& opt = {});

// ---- cr_edge.cpp: a larger CR instead of rows when the rows cannot add in phase over the region
struct CrEdgeOptions {
  int max_iterations = 6;          // size -> shape -> size refinements
  double max_edge_lambdas = 40.0;  // search ceiling for a (besides the fabrication limits)
};
struct CrEdgeResult {
  bool rows_coherent = false;    // the required |phi| stays inside two rows' 3-dB main lobe
  double phi_coherent_max = 0;   // rad, that half width at theta_max with the smallest row pitch
  bool grown = false;            // the edge was grown (rows incoherent and a_start too weak)
  double a_start_m = 0, a_m = 0, a_cap_m = 0;
  std::string cap_by;            // which limit sets a_cap (height, footprint x, footprint y, ceiling)
  double sigma_required_m2 = 0;  // for the SNR threshold at max_range (one CR per bit)
  double sigma_worst_m2 = 0;     // the final CR's weakest RCS over the region grid
  double theta_worst = 0, phi_worst = 0;
  bool met = false;              // sigma_worst >= sigma_required
  int iterations = 0;
  SideRatioResult side_ratio;    // re-chosen at the final edge
  std::string reason;
};
// Fabrication cap of the edge a (a1 = a2 = a, a3 = s1 a) on `grid`: height, footprint along y
// (one row) and along x (bits CRs at the pitch the CR length forces); writes which limit binds.
double crEdgeCap(const Requirements& req, double s1, double tilt, int bits, double a_start, double ceiling,
                 std::string* cap_by);
CrEdgeResult growCrEdge(const Requirements& req, double a_start, const SideRatioResult& side_ratio, int bits,
                        const SideRatioOptions& so, const CrEdgeOptions& opt = {});

// ---- pitch.cpp: d_x = R_res / (sin(theta_min) cos(phi_max)) (MilliSign Eq. 4, 11)
struct PitchResult {
  double r_res_m = 0;      // c / (2 B)
  double d_min_m = 0;      // R_res / (sin theta_min cos phi_max), unrounded
  double cr_length_x = 0;  // CR footprint along x (the pitch must not be smaller)
  double d_x_m = 0;        // chosen, on the grid
  std::string reason;
};
PitchResult choosePitch(double bandwidth_hz, double theta_min, double phi_abs_max, double grid, double cr_length_x,
                        double resolution_margin = 1.0);

// ---- array_size.cpp: n_y from sigma_array = n_y^2 sigma_cr (MilliSign Eq. 12) + SBR check
struct ArraySizeOptions {
  double theta_step = 5.0 * 3.14159265358979323846 / 180.0;  // rad, region grid (ends included)
  double phi_step = 5.0 * 3.14159265358979323846 / 180.0;    // rad
  em::Pol pol = em::Pol::VV;
  int max_n_y = 64;
  bool verify_sbr = true;  // SBR run of a one-bit tag with n_y rows at the worst look angle
  em::SbrOptions sbr;
};
struct ArraySizeResult {
  double theta_worst = 0, phi_worst = 0;  // rad, CR's weakest look direction in the region
  double sigma_cr_m2 = 0;                 // CR RCS there (SBR)
  double gain = 0;                        // antenna gain (linear) used for Tx and Rx
  double sigma_required_m2 = 0;           // for the SNR threshold at max_range
  double n_y_exact = 0;                   // sqrt(sigma_required / sigma_cr)
  int n_y = 0;                            // ceil, at least 1, at most max_n_y
  double sigma_array_law_m2 = 0;          // n_y^2 sigma_cr
  double range_law_m = 0;                 // Eq. 12
  double snr_law_db = 0;                  // at max_range
  bool sbr_checked = false;
  double sigma_array_sbr_m2 = 0;          // SBR of the one-bit tag with n_y rows
  double range_sbr_m = 0;
  double snr_sbr_db = 0;
  // The n_y^2 law assumes the rows add in phase: exact at phi = 0 only. Off phi = 0 the far-field
  // sum of the rows is an array factor (nulls every ~lambda / (2 n_y p_y)); the SBR at
  // (theta_worst, phi = 0) shows the law's own case.
  double sigma_array_sbr_phi0_m2 = 0;
  double range_sbr_phi0_m = 0;
  double far_field_m = 0;
  em::RcsMap cr_region_map;  // SBR of the single mounted CR over the region grid  // 2 D^2 / lambda of the tag's extent along y (D = (n_y - 1) p_y + CR width)
  std::string reason;
};
// The link-budget part alone (no EM): fills gain, sigma_required, n_y_exact, n_y,
// sigma_array_law, range_law, snr_law from sigma_cr (hand-checkable).
ArraySizeResult arrayRowsFromLaw(const readout::RadarParams& radar, double sigma_cr_m2, double r_max_m,
                                 double snr_threshold, double gain, int max_n_y);
// The weakest RCS of one mounted CR over the region grid; writes the direction.
double crWorstRcs(double a1, double a2, double a3, double tilt, double freq_hz, const ReadRegion& region,
                  const ArraySizeOptions& opt, double* theta_worst, double* phi_worst, em::RcsMap* map = nullptr);
// cr_p_y: row pitch. Uses a1, a2, a3, tilt, p_y, d_x of the template (bits, n_y are set here).
ArraySizeResult chooseArraySize(const Requirements& req, double a1, double a2, double a3, double tilt, double p_y,
                                double d_x, const ArraySizeOptions& opt = {});

// ---- framing.cpp: first and last bits '1'
// Throws std::invalid_argument when the payload holds anything but '0'/'1' or is too long.
void validatePayload(const std::string& payload);
std::string frameBits(const std::string& payload);  // "1" + payload + "1"
int payloadCapacity(int total_bits);                 // total - 2 (>= 0)
// The number of bits that fit a footprint length along x: (n - 1) d_x + cr_length_x + 2 margin <= max_x.
int maxBitsInLength(double max_x, double d_x, double cr_length_x, double margin);
struct FramingResult {
  std::string bits;          // framed
  int payload_bits = 0;      // given
  int payload_capacity = 0;  // of the framed tag (bits - 2)
  int max_bits_footprint = 0;
  int max_payload_footprint = 0;  // what the footprint limit would allow
  std::string reason;
};
FramingResult chooseFraming(const std::string& payload, double d_x, double cr_length_x, double max_x, double margin);

}  // namespace tagforge::design
