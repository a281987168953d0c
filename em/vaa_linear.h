#pragma once
// Linear (1-D, RoS / Millimetro style) Van Atta array: n columns along x, each column a fixed
// (non-retro-directive) in-phase line of k patches along y (series-fed, or one tall element when
// k = 1), columns joined centrosymmetrically in x only (column i <-> column n-1-i). The array is
// retro-directive in the xz-plane and has a narrow fixed beam in the yz-plane. Antenna mode only
// (no structural mode). Formulas and checks: docs/em-vaa.md, section "Linear Van Atta array".
//
// Tag frame: board centred on the origin, normal +z; column i at x_i = (i - (n-1)/2) pitch_x,
// patch j of a column at y_j = (j - (k-1)/2) pitch_y, all in z = 0.
//
// Antenna mode (CONVENTIONS normalisation, sigma = |s|^2):
//   P(r)  = p(r) AF(r) / sqrt(k),   AF(r) = sum_j exp(j k0 r . y_j y_hat)   (column pattern vector;
//           |P|^2 = column gain, k G_el at broadside: a lossless equal-split in-phase feed)
//   s_pq  = lambda / sqrt(4 pi) * T * (P(r_o) . u_p)(P(r_r) . e_q) * sum_i exp(j k0 (r_r . x_i + r_o . x_{n-1-i}))
// Monostatically the sum is n (retro-directive in x), so
//   sigma(theta, phi) = lambda^2 / (4 pi) n^2 T^2 G_el(r)^2 |AF(r)|^4 / k^2,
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
// | line_loss_db       | dB   | 0       | >= 0, insertion loss of every pair line (the same for all) |
// | polarization       | -    | Y       | X or Y (the patches' polarization axis) |
//
// Not modelled: line dispersion and series-feed beam squint across the band (the lines and the
// series feed are taken in phase at every frequency), mismatch, mutual coupling, structural mode.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "em/solver.h"

namespace tagforge::em {

enum class LinearVaaPolarization { X, Y };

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
};

class LinearVaaSolver : public Solver {
 public:
  // Throws std::invalid_argument on parameters outside the table above.
  explicit LinearVaaSolver(const LinearVaaParams& params);

  std::vector<Amplitudes> solve(const Direction& radar, const std::optional<Direction>& observer,
                                const std::vector<double>& freqs_hz, SolveStats* stats = nullptr) const override;
  std::string method() const override { return "vaa-linear"; }

  const LinearVaaParams& params() const { return p_; }  // completed (pitches filled in)
  double boardWidth() const { return p_.n * p_.pitch_x; }   // m, along x
  double boardHeight() const { return p_.k * p_.pitch_y; }  // m, along y
  double cellArea() const { return p_.pitch_x * p_.pitch_y; }
  // Element broadside gain G0 (after efficiency and the aperture cap) and pattern vector
  // (theta_hat, phi_hat components at d, |p|^2 = gain), tag frame.
  double elementBroadsideGain(double freq_hz) const;
  std::array<double, 2> elementPattern(const Direction& d, double freq_hz) const;
  // Complex array factor of one column, sum_j exp(j k0 r . y_j), |AF| = k at broadside.
  Complex columnArrayFactor(const Direction& d, double freq_hz) const;

  // Closed forms (exposed for tests and docs).
  // Two-way normalised column factor |AF / k|^4 at psi = k0 pitch_y sin(theta) sin(phi).
  static double twoWayColumnFactor(int k, double psi);
  // Full 3-dB width (rad) of the two-way factor |AF/k|^4 in the yz-plane (element pattern left
  // out): 2 asin(psi_3 / (k0 pitch_y)), psi_3 solving |AF(psi)/k|^4 = 1/2 (bisection);
  // for large k about 2 x0 lambda / (pi k pitch_y), x0 = 1.00190 (sinc x0 = 2^{-1/4}).
  static double twoWayBeamwidth(int k, double pitch_y, double freq_hz);

 private:
  LinearVaaParams p_;
};

}  // namespace tagforge::em
