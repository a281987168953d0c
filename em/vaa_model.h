#pragma once
// Van Atta array (VAA) scattering model: the antenna mode of a planar N x M array of inset-fed
// patches whose centrosymmetric pairs are joined by microstrip lines (geometry/vaa_tag.h), plus an
// optional structural mode (any other Solver, e.g. PO/SBR of the tag's metal mesh) added
// coherently. Formulas, normalisation and the checks against Hawkeye: docs/em-vaa.md.
//
// Antenna mode (CONVENTIONS normalisation, sigma = |s|^2):
//   s_pq = lambda / sqrt(4 pi) * sum_i T_{i->pi(i)}(f) (p_{pi(i)}(r_o) . u_p) (p_i(r_r) . e_q)
//          * exp(j k (r_r . x_i + r_o . x_{pi(i)}))
//        + lambda / sqrt(4 pi) * sum_i Gamma_L(f) (p_i(r_o) . u_p) (p_i(r_r) . e_q) exp(j k (r_r + r_o) . x_i)
// p_i(r): element pattern vector (|p|^2 = gain), x_i element centre, pi(i) its partner,
// T = line transmission (phase, loss, mismatch, modulator), Gamma_L the antenna-port reflection.
//
// | option                 | unit | default | valid range |
// |------------------------|------|---------|-------------|
// | pattern                | -    | Cavity  | Cavity, Isotropic |
// | ground_taper           | -    | 0.5     | [0, 4] (exponent q of ((1 + cos t)/2)^q) |
// | isotropic_gain         | -    | 1       | > 0 (linear, Isotropic pattern only) |
// | element_efficiency     | -    | 1       | (0, 1] |
// | cap_cell_aperture      | -    | true    | gain <= 4 pi pitch_x pitch_y / lambda^2 |
// | line_loss              | -    | true    | dielectric + conductor loss |
// | conductivity           | S/m  | 5.8e7   | > 0 |
// | dispersion             | -    | None    | None, KirschningJansen |
// | mismatch               | -    | true    | RLC element fit |
// | q_factor               | -    | 0       | >= 0 (0: Jackson's bandwidth formula) |
// | modulator_state        | -    | 0       | 0, 1 |
// | modulator_phase_deg    | deg  | 180     | any (extra phase of state 1) |
// | modulator_loss_db      | dB   | {0, 0}  | >= 0 per state |
// | antenna_phase_deg      | deg  | 0       | any (reference phase of the antenna mode vs the structural mode; uncalibrated) |
#include <array>
#include <Eigen/Geometry>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "em/solver.h"
#include "geometry/vaa_tag.h"

namespace tagforge::em {

enum class VaaPattern {
  Cavity,     // two-slot cavity model of the patch (E- and H-plane), times a ground taper
  Isotropic,  // constant gain, polarization = the patch's resonant axis (y) projected (hand checks)
};

enum class VaaDispersion {
  None,              // eps_eff constant (quasi-static), lambda_g = c / (f sqrt(eps_eff))
  KirschningJansen,  // eps_eff(f), Kirschning & Jansen (Electron. Lett. 18(6), 1982)
};

struct VaaOptions {
  VaaPattern pattern = VaaPattern::Cavity;
  double ground_taper = 0.5;
  double isotropic_gain = 1.0;
  double element_efficiency = 1.0;
  bool cap_cell_aperture = true;
  bool line_loss = true;
  double conductivity = 5.8e7;
  VaaDispersion dispersion = VaaDispersion::None;
  bool mismatch = true;
  double q_factor = 0.0;
  int modulator_state = 0;
  double modulator_phase_deg = 180.0;
  std::array<double, 2> modulator_loss_db{0.0, 0.0};
  double antenna_phase_deg = 0.0;
};

class VaaSolver : public Solver {
 public:
  // params: the tag (completed and validated through geometry::vaaLayout; throws InputError).
  // structural: optional solver of the tag's metal in the world frame (not owned; must outlive
  // this object); its amplitudes are added coherently. worldFromTag: placement of the tag
  // (a spec's worldFromShape: rotation + translation, no scaling); directions, polarization
  // bases and phases of solve() are in the world frame. Throws std::invalid_argument on bad
  // options or a non-rigid transform.
  VaaSolver(const geometry::VaaTagParams& params, VaaOptions options = {}, const Solver* structural = nullptr,
            const Eigen::Affine3d& worldFromTag = Eigen::Affine3d::Identity());

  std::vector<Amplitudes> solve(const Direction& radar, const std::optional<Direction>& observer,
                                const std::vector<double>& freqs_hz, SolveStats* stats = nullptr) const override;
  std::string method() const override { return "vaa"; }

  // Antenna mode only (no structural part).
  std::vector<Amplitudes> antennaMode(const Direction& radar, const std::optional<Direction>& observer,
                                      const std::vector<double>& freqs_hz) const;

  // ---- pieces of the model (exposed for tests and reports)
  const geometry::VaaLayout& layout() const { return layout_; }
  const VaaOptions& options() const { return options_; }
  // Element pattern vector at direction d of the TAG frame (theta_hat, phi_hat components), |p|^2 = gain.
  std::array<double, 2> elementPattern(const Direction& d, double freq_hz) const;
  double elementGain(const Direction& d, double freq_hz) const;
  double elementBroadsideGain(double freq_hz) const;  // after efficiency and the aperture cap
  double elementDirectivity(double freq_hz) const;    // broadside directivity of the pattern (uncapped)
  double cellArea() const { return layout_.params.pitch_x * layout_.params.pitch_y; }
  double boardWidth() const { return layout_.board_hi.x() - layout_.board_lo.x(); }
  double boardHeight() const { return layout_.board_hi.y() - layout_.board_lo.y(); }
  // Line model.
  double lineEpsEff(double freq_hz) const;
  double lineBeta(double freq_hz) const;         // rad/m
  double lineAttenuation(double freq_hz) const;  // Np/m, dielectric + conductor (0 when line_loss off)
  double dielectricAttenuation(double freq_hz) const;
  double conductorAttenuation(double freq_hz) const;
  // Element port reflection (RLC fit) and load reflection used for the self term.
  Complex elementReflection(double freq_hz) const;
  double qFactor() const { return q_; }
  // Through transmission of pair k's line (either direction), mismatch and modulator included.
  Complex lineTransmission(size_t pair, double freq_hz) const;

 private:
  geometry::VaaLayout layout_;
  VaaOptions options_;
  const Solver* structural_ = nullptr;
  Eigen::Matrix3d rot_ = Eigen::Matrix3d::Identity();  // world from tag (rotation)
  std::vector<Vec3> pos_;        // element centres in the world frame, index e = i + n j
  std::vector<int> partner_;     // element index of the partner
  std::vector<size_t> pairOf_;   // pair index of each element
  double epsEff0_ = 0.0;         // eps_eff at the design frequency (from lambda_g)
  double epsCal_ = 1.0;          // dispersion-model calibration factor
  double q_ = 0.0;
  double slotSeparation_ = 0.0;  // L + 2 dL (cavity model)
  mutable std::mutex cacheMutex_;
  mutable std::map<double, double> directivityCache_;
  double patternFactor(const Direction& d, double k) const;  // scalar amplitude factor (Cavity)
  double kjEpsEff(double freq_hz) const;
  std::array<double, 2> worldPattern(const Direction& world, double freq_hz) const;  // world basis
};

}  // namespace tagforge::em
