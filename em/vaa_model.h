#pragma once
// Van Atta array (VAA) scattering model: the antenna mode of a planar N x M array of inset-fed
// patches whose centrosymmetric pairs are joined by microstrip lines (geometry/vaa_tag.h), plus an
// optional structural mode (any other Solver, e.g. PO/SBR of the tag's metal mesh, ports shorted)
// turned into the matched one and added coherently (below). Formulas, normalisation and the checks against Hawkeye: docs/em-vaa.md.
//
// Antenna mode (CONVENTIONS normalisation, sigma = |s|^2):
//   s_pq = lambda / sqrt(4 pi) * sum_i T_{i->pi(i)}(f) (p_{pi(i)}(r_o) . u_p) (p_i(r_r) . e_q)
//          * exp(j k (r_r . x_i + r_o . x_{pi(i)}))
//        + lambda / sqrt(4 pi) * sum_i Gamma_L,i(f) (p_i(r_o) . u_p) (p_i(r_r) . e_q) exp(j k (r_r + r_o) . x_i)
// p_i(r): element pattern vector (|p|^2 = gain), x_i element centre, pi(i) its partner,
// T = S21 and Gamma_L = S11 of the pair's line (phase, loss, modulator) as a 2-port between the
// two element ports, power waves referenced to the element impedance (mismatch; exact, passive).
// Both terms carry the antenna phase reference A(f) (below).
//
// Structural mode (antenna-scattering decomposition, Green 1963; Hansen, Proc. IEEE 77(5), 1989):
// a structural solver of the metal (PEC PO/SBR of the mesh) is the array with its ports SHORTED.
// With the self re-radiation s_self = lambda / sqrt(4 pi) A sum_i (p_i(r_o) . u_p)(p_i(r_r) . e_q)
// exp(j k (r_r + r_o) . x_i) and the short's power-wave reflection Gamma_sc = -Z_A* / Z_A (-1 when
// matched), the matched structural mode is s_struct - Gamma_sc s_self, and
//   s_total = s_struct - Gamma_sc s_self + (through + Gamma_L self terms above).
// A(f) is not free: a lossless matched array whose effective area fills the board absorbs the
// broadside wave, so -Gamma_sc s_self(broadside) is anti-parallel to the PO plate part (the
// board-sized ground at z = -h) there: A = (s_plate / |s_plate|) / Gamma_sc for the co-pol
// (y) broadside pattern (|A| = 1). antenna_phase_deg overrides it.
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
// | antenna_phase_deg      | deg  | unset   | any; unset = derived from the broadside absorption condition (above) |
// | structural_shorted     | -    | true    | the structural solver models the ports shorted (PEC metal): add -Gamma_sc s_self |
#include <array>
#include <Eigen/Geometry>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "em/solver.h"
#include "em/vaa_line.h"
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
  // Unset: the phase reference A(f) derived from the broadside absorption condition (docs/em-vaa.md).
  // Set: A = exp(j antenna_phase_deg) at every frequency (the old free parameter; an override).
  std::optional<double> antenna_phase_deg;
  // true: the structural solver is the metal with the ports shorted (PEC PO/SBR of the mesh), and
  // solve() adds the short-to-matched self term; false: it is added as given (already the
  // matched structural mode, or a stand-in).
  bool structural_shorted = true;
};

class VaaSolver : public VaaModeSolver {
 public:
  // params: the tag (completed and validated through geometry::vaaLayout; throws InputError).
  // structural: optional solver of the tag's metal in the world frame (not owned; must outlive
  // this object); its amplitudes are added coherently. worldFromTag: placement of the tag
  // (a spec's worldFromShape: rotation + translation, no scaling); directions, polarization
  // bases and phases of solve() are in the world frame. Throws std::invalid_argument on bad
  // options or a non-rigid transform.
  VaaSolver(const geometry::VaaTagParams& params, VaaOptions options = {}, const Solver* structural = nullptr,
            const Eigen::Affine3d& worldFromTag = Eigen::Affine3d::Identity());

  std::string method() const override { return "vaa"; }
  // solve() (structural mode added with the short-to-matched term), antennaMode() and
  // shortToMatched(): VaaModeSolver (em/vaa_line.h), on this solver's terms().

  // Antenna phase reference A(f) (|A| = 1) shared by the through, Gamma_L and self terms.
  Complex antennaPhase(double freq_hz) const;
  // PO amplitude of the board-sized PEC plate at the ground (z = -h, tag frame) at broadside,
  // co-pol along the patches' polarization (y): the plate part the phase condition refers to.
  Complex platePartBroadside(double freq_hz) const;
  // Power-wave reflection of a short at the element port, referenced to the element impedance:
  // -Z_A* / Z_A (-1 when matched or mismatch off).
  Complex shortReflection(double freq_hz) const;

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
  // Element port reflection (RLC fit, referenced to Z0); it sets Z_A for the pair network.
  Complex elementReflection(double freq_hz) const;
  double qFactor() const { return q_; }
  // Pair k's line with the modulator as a 2-port between its element ports (power waves referenced
  // to the element impedance): {S11, S21}. lineTransmission = S21 (either direction; the through
  // term), portReflection = S11 (the self term's load reflection, Gamma_L).
  std::array<Complex, 2> pairNetwork(size_t pair, double freq_hz) const;
  Complex lineTransmission(size_t pair, double freq_hz) const;
  Complex portReflection(size_t pair, double freq_hz) const;

 private:
  geometry::VaaLayout layout_;
  VaaOptions options_;
  Eigen::Matrix3d rot_ = Eigen::Matrix3d::Identity();  // world from tag (rotation)
  std::vector<Vec3> pos_;        // element centres in the world frame, index e = i + n j
  std::vector<int> partner_;     // element index of the partner
  std::vector<size_t> pairOf_;   // pair index of each element
  double epsEff0_ = 0.0;         // eps_eff at the design frequency (from lambda_g)
  double q_ = 0.0;
  double slotSeparation_ = 0.0;  // L + 2 dL (cavity model)
  mutable std::mutex cacheMutex_;
  mutable std::map<double, double> directivityCache_;
  double patternFactor(const Direction& d, double k) const;  // scalar amplitude factor (Cavity)
  std::array<double, 2> worldPattern(const Direction& world, double freq_hz) const;  // world basis
  Complex elementImpedance(double freq_hz) const;  // Z_A from the RLC fit (Z0 when mismatch off)
  // Per frequency: the through and self sums (without lambda / sqrt(4 pi) and A) and the pattern
  // projections at radar and observer; false when either pattern is zero (below the ground).
  struct ModeSums {
    Complex through, self, reflected;  // sum S21 e^{..}, sum e^{..}, sum S11 e^{..}
    std::array<double, 2> rx, tx;
  };
  bool modeSums(const Vec3& rr, const Vec3& ro, const Direction& radar, const Direction& obs, double f,
                ModeSums& out) const;
  std::vector<Amplitudes> terms(const Direction& radar, const std::optional<Direction>& observer,
                                const std::vector<double>& freqs_hz, bool antenna, bool selfTerm) const override;
};

}  // namespace tagforge::em
