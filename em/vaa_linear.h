#pragma once
// Linear (1-D, RoS / Millimetro style) Van Atta array: n columns along x, each column a fixed
// (non-retro-directive) in-phase line of k patches along y (series-fed, or one tall element when
// k = 1), columns joined centrosymmetrically in x only (column i <-> column n-1-i). The array is
// retro-directive in the xz-plane and has a narrow fixed beam in the yz-plane. Antenna mode
// plus an optional structural mode, with the planar solver's physics (em/vaa_model.h): the pair
// line as the exact passive 2-port, the structural solver = the metal with the ports shorted
// (short-to-matched self term) and the antenna phase reference from the broadside absorption
// condition (em/vaa_line.h). Formulas and checks: docs/em-vaa.md, section "Linear Van Atta array".
//
// Tag frame: board centred on the origin, normal +z; column i at x_i = (i - (n-1)/2) pitch_x,
// patch j of a column at y_j = (j - (k-1)/2) pitch_y, all in z = 0.
//
// Antenna mode (CONVENTIONS normalisation, sigma = |s|^2):
//   P(r)  = p(r) AF(r) / sqrt(k),   AF(r) = sum_j exp(j k0 r . y_j y_hat)   (column pattern vector;
//           |P|^2 = column gain, k G_el at broadside: a lossless equal-split in-phase feed)
//   s_pq  = lambda / sqrt(4 pi) A * (P(r_o) . u_p)(P(r_r) . e_q)
//           * sum_i [S21_pair(i) exp(j k0 (r_r . x_i + r_o . x_{n-1-i})) + S11_pair(i) exp(j k0 (r_r + r_o) . x_i)]
// S11, S21: the pair's line with the modulator as a symmetric 2-port between the two column ports,
// power waves referenced to the column impedance Z_A (em/vaa_line.h pairNetwork; S11 = 0 when matched).
// Structural mode (structural solver = PEC metal, ports shorted; structural_shorted): solve() adds
// -Gamma_sc s_self, s_self = lambda / sqrt(4 pi) A (P(r_o) . u_p)(P(r_r) . e_q) sum_i exp(j k0 (r_r + r_o) . x_i),
// Gamma_sc = -Z_A* / Z_A. A (|A| = 1) = (s_plate / |s_plate|) / Gamma_sc, s_plate the PO amplitude of the
// n pitch_x x k pitch_y plate at the ground (z = -lines.substrate_thickness), co-pol along the
// polarization axis, at broadside (a lossless matched array filling the board absorbs the broadside wave).
// Monostatically with equal S21 = T and S11 = 0 the sum is n T (retro-directive in x), so
//   sigma(theta, phi) = lambda^2 / (4 pi) n^2 |T|^2 G_el(r)^2 |AF(r)|^4 / k^2,
// at broadside 4 pi (n k A_e)^2 / lambda^2 (the plate formula with the array's effective area).
//
// Element: p(r) = sqrt(G0 cos^q theta) u(r), upper hemisphere only; u = the element's
// polarization axis (x or y) projected on the transverse plane and normalised. Directivity of
// cos^q theta over the hemisphere: D0 = 2 (q + 1). G0 = efficiency * (element_gain > 0 ?
// element_gain : D0), capped at the cell aperture 4 pi pitch_x pitch_y / lambda^2 when
// cap_cell_aperture (then sigma(broadside) <= the plate of the n pitch_x x k pitch_y board).
//
// | parameter          | unit | default | valid range |
// |--------------------|------|---------|-------------|
// | frequency          | Hz   | 79e9    | > 0 (design frequency: pitches default to lambda0/2 there) |
// | n                  | -    | 8       | even, >= 2 (columns along x) |
// | k                  | -    | 8       | >= 1 (patches per column along y) |
// | pitch_x, pitch_y   | m    | 0       | > 0, 0 = lambda0 / 2 at frequency |
// | cos_q              | -    | 1       | [0, 8] (element power pattern cos^q theta) |
// | element_gain       | -    | 0       | >= 0, linear broadside gain; 0 = D0 = 2 (q + 1) |
// | efficiency         | -    | 1       | (0, 1] |
// | cap_cell_aperture  | -    | true    | G0 <= 4 pi pitch_x pitch_y / lambda^2 |
// | line_loss_db       | dB   | 0       | >= 0, extra insertion loss of every pair line (on top of the line model) |
// | polarization       | -    | Y       | X or Y (the patches' polarization axis) |
// | modulator_state    | -    | 0       | 0, 1 |
// | modulator_phase_deg| deg  | 180     | any (extra phase of state 1) |
// | modulator_loss_db  | dB   | {0, 0}  | >= 0 per state |
// | antenna_phase_deg  | deg  | unset   | any; unset = A from the broadside absorption condition (above) |
// | structural_shorted | -    | true    | the structural solver models the ports shorted (PEC metal): add -Gamma_sc s_self |
// | lines.enabled      | -    | false   | false: ideal lines, in phase at every frequency (line_loss_db only) |
// | lines.permittivity, substrate_thickness, loss_tangent | -, m, - | 3.0, 0.127 mm, 0.001 | the substrate (RO3003) |
// | lines.line_width   | m    | 0       | > 0, 0 = Hammerstad-Wheeler width for line_impedance |
// | lines.line_impedance | ohm | 50     | > 0 |
// | lines.conductivity | S/m  | 5.8e7   | > 0 |
// | lines.lambda_g     | m    | 0       | > 0, 0 = quasi-static at frequency |
// | lines.lengths      | m    | -       | n/2 lengths, pair p joins column n/2-1-p and n/2+p (required when enabled) |
// | lines.line_loss    | -    | true    | dielectric + conductor loss (em/vaa_line.h) |
// | lines.dispersion   | -    | None    | None, KirschningJansen |
// | lines.mismatch     | -    | true    | column port = RLC at frequency (Q below): Z_A of the pair network |
// | lines.q_factor     | -    | 0       | >= 0, 0 = Jackson's formula from patch_width, patch_length |
// | lines.patch_width, patch_length | m | 0 | > 0, 0 = transmission-line model (for the Q only) |
// | lines.series_feed_squint | - | true | the column's phase step beta(f) lambda_g(f0) (beam squint) |
//
// Line model (lines.enabled): pair p's electrical length
//   theta_p(f) = (alpha + j beta) L_p + IL_state ln(10)/20 + j state phase + line_loss_db ln(10)/20
// in the pair network (matched: S21 = e^{-theta_p}), the column port a parallel RLC (one patch's Q),
// and with series_feed_squint the column excitation w_j = e^{-j (j - (k-1)/2) (beta(f) lambda_g0 - 2 pi)}
// (the feed runs one guided wavelength of line per patch at f0, fed at j = 0; its loss and the
// amplitude taper of a real series feed are not modelled). Without the line model only the modulator
// and line_loss_db act (theta_p = their terms, matched ports; the column is in phase at every frequency).
//
// Not modelled: mutual coupling, the series feed's loss, reflections and
// amplitude taper, coupling between lines.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "em/solver.h"
#include "em/vaa_line.h"
#include "em/vaa_model.h"  // VaaDispersion
#include "geometry/vaa_linear_tag.h"

namespace tagforge::em {

enum class LinearVaaPolarization { X, Y };

struct LinearVaaLines {
  bool enabled = false;
  double permittivity = 3.0;
  double substrate_thickness = 0.127e-3;
  double loss_tangent = 0.001;
  double line_width = 0.0;
  double line_impedance = 50.0;
  double conductivity = 5.8e7;
  double lambda_g = 0.0;
  std::vector<double> lengths;
  bool line_loss = true;
  VaaDispersion dispersion = VaaDispersion::None;
  bool mismatch = true;
  double q_factor = 0.0;
  double patch_width = 0.0, patch_length = 0.0;
  bool series_feed_squint = true;
};

struct LinearVaaParams {
  double frequency = 79e9;
  int n = 8;
  int k = 8;
  double pitch_x = 0.0;
  double pitch_y = 0.0;
  double cos_q = 1.0;
  double element_gain = 0.0;
  double efficiency = 1.0;
  bool cap_cell_aperture = true;
  double line_loss_db = 0.0;
  LinearVaaPolarization polarization = LinearVaaPolarization::Y;
  int modulator_state = 0;
  double modulator_phase_deg = 180.0;
  std::array<double, 2> modulator_loss_db{0.0, 0.0};
  // Unset: A(f) from the broadside absorption condition; set: A = exp(j antenna_phase_deg) (override).
  std::optional<double> antenna_phase_deg;
  // true: the structural solver is the metal with the ports shorted (PEC PO/SBR of the mesh) and
  // solve() adds the short-to-matched self term; false: it is added as given.
  bool structural_shorted = true;
  LinearVaaLines lines;
};

// The solver parameters of a vaa_linear_tag spec: its columns, pitches, element, the line table
// (lengths from the layout, substrate, width, lambda_g, patch size for the Q), line model on.
LinearVaaParams linearVaaParams(const geometry::VaaLinearTagParams& tag, int modulator_state = 0);

class LinearVaaSolver : public VaaModeSolver {
 public:
  // Throws std::invalid_argument on parameters outside the table above or a non-rigid transform.
  // structural: optional solver of the tag's metal in the world frame (not owned; must outlive
  // this object), added coherently. worldFromTag: placement (rotation + translation); directions,
  // bases and phases of solve() are in the world frame.
  explicit LinearVaaSolver(const LinearVaaParams& params, const Solver* structural = nullptr,
                           const Eigen::Affine3d& worldFromTag = Eigen::Affine3d::Identity());

  std::string method() const override { return "vaa-linear"; }
  // solve() (structural mode added with the short-to-matched term), antennaMode() and
  // shortToMatched(): VaaModeSolver (em/vaa_line.h), on this solver's terms().
  // Antenna phase reference A(f) (|A| = 1) of every antenna-mode and self term.
  Complex antennaPhase(double freq_hz) const;
  // PO amplitude of the n pitch_x x k pitch_y PEC plate at the ground (z = -lines.substrate_thickness,
  // tag frame) at broadside, co-pol along the polarization axis: the plate part A refers to.
  Complex platePartBroadside(double freq_hz) const;
  // Power-wave reflection of a short at the column port, referenced to Z_A: -Z_A* / Z_A.
  Complex shortReflection(double freq_hz) const;

  const LinearVaaParams& params() const { return p_; }  // completed (pitches filled in)
  double boardWidth() const { return p_.n * p_.pitch_x; }   // m, along x
  double boardHeight() const { return p_.k * p_.pitch_y; }  // m, along y
  double cellArea() const { return p_.pitch_x * p_.pitch_y; }
  // Element broadside gain G0 (after efficiency and the aperture cap) and pattern vector
  // (theta_hat, phi_hat components at d, |p|^2 = gain), tag frame.
  double elementBroadsideGain(double freq_hz) const;
  std::array<double, 2> elementPattern(const Direction& d, double freq_hz) const;
  // Complex array factor of one column, sum_j w_j exp(j k0 r . y_j) (tag frame), |AF| = k at
  // broadside at f0 (w_j = 1 without the series-feed squint).
  Complex columnArrayFactor(const Direction& d, double freq_hz) const;
  // Line model (lines.enabled; else ideal: eps_eff 1, no loss, Gamma 0).
  double lineEpsEff(double freq_hz) const;
  double lineAttenuation(double freq_hz) const;  // Np/m, dielectric + conductor (0 when line_loss off)
  Complex elementReflection(double freq_hz) const;  // column port Gamma (0 without mismatch)
  double qFactor() const { return q_; }
  // Per-patch phase error of the series feed, beta(f) lambda_g0 - 2 pi (0 without squint).
  double seriesFeedPhaseStep(double freq_hz) const;
  // Pair p (column n/2-1-p <-> n/2+p): its line (loss, phase), modulator and line_loss_db as the
  // 2-port between the column ports (power waves referenced to Z_A): {S11, S21}.
  // lineTransmission = S21 (the through term), portReflection = S11 (the self term's Gamma_L).
  std::array<Complex, 2> pairNetwork(size_t pair, double freq_hz) const;
  Complex lineTransmission(size_t pair, double freq_hz) const;
  Complex portReflection(size_t pair, double freq_hz) const;

  // Closed forms (exposed for tests and docs).
  // Two-way normalised column factor |AF / k|^4 at psi = k0 pitch_y sin(theta) sin(phi).
  static double twoWayColumnFactor(int k, double psi);
  // Full 3-dB width (rad) of the two-way factor |AF/k|^4 in the yz-plane (element pattern left
  // out): 2 asin(psi_3 / (k0 pitch_y)), psi_3 solving |AF(psi)/k|^4 = 1/2 (bisection);
  // for large k about 2 x0 lambda / (pi k pitch_y), x0 = 1.00190 (sinc x0 = 2^{-1/4}).
  static double twoWayBeamwidth(int k, double pitch_y, double freq_hz);

 private:
  LinearVaaParams p_;
  Eigen::Matrix3d rot_ = Eigen::Matrix3d::Identity();
  Vec3 shift_ = Vec3::Zero();
  double epsEff0_ = 1.0;
  double q_ = 0.0;
  Complex elementImpedance(double freq_hz) const;  // Z_A of the column port (z0 when matched)
  std::vector<Amplitudes> terms(const Direction& radar, const std::optional<Direction>& observer,
                                const std::vector<double>& freqs_hz, bool antenna, bool selfTerm) const override;
};

}  // namespace tagforge::em
