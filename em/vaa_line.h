#pragma once
// Microstrip line, element-port and pair-network formulas shared by the Van Atta solvers
// (em/vaa_model.h, planar; em/vaa_linear.h, linear), and the pieces of their structural-mode
// convention (short reflection, broadside absorption phase) and world-frame pattern rotation.
// Free functions; SI units. Formulas and sources: docs/em-vaa.md, sections "Lines" and "Structural mode".
//
// | field (MicrostripLine) | unit | meaning |
// |------------------------|------|---------|
// | permittivity           | -    | substrate relative permittivity er (> 1 for the loss formula) |
// | thickness              | m    | substrate thickness h |
// | loss_tangent           | -    | tan d |
// | width                  | m    | strip width W |
// | impedance              | ohm  | characteristic impedance Z0 (conductor loss R_s / (Z0 W)) |
// | conductivity           | S/m  | strip conductor (5.8e7: copper) |
#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "em/solver.h"
#include "em/types.h"

namespace tagforge::em {

struct MicrostripLine {
  double permittivity = 3.0;
  double thickness = 0.127e-3;
  double loss_tangent = 0.0;
  double width = 0.0;
  double impedance = 50.0;
  double conductivity = 5.8e7;
};

// Kirschning & Jansen (Electron. Lett. 18(6):272, 1982) dispersive eps_eff(f), from the
// Hammerstad-Jensen quasi-static eps_eff(0) (geometry::microstripEpsEff); f h in GHz mm.
double kirschningJansenEpsEff(const MicrostripLine& line, double freq_hz);
// eps_eff(f) of a line whose eps_eff at f0 is eps_eff0 (from its guided wavelength):
// dispersive = false: eps_eff0 at every frequency; true: Kirschning-Jansen scaled by
// eps_eff0 / eps_KJ(f0), so it still meets lambda_g at f0.
double lineEpsEff(const MicrostripLine& line, double eps_eff0, double f0_hz, bool dispersive, double freq_hz);
// Phase constant 2 pi f sqrt(eps_eff) / c, rad/m.
double lineBeta(double freq_hz, double eps_eff);
// Pozar (Microwave Engineering, 4th ed.) Eq. 3.198: alpha_d = k0 er (eps_eff - 1) tan d / (2 sqrt(eps_eff) (er - 1)), Np/m.
double dielectricAttenuation(const MicrostripLine& line, double eps_eff, double freq_hz);
// Pozar Eq. 3.199: alpha_c = R_s / (Z0 W), R_s = sqrt(omega mu0 / (2 sigma)), Np/m.
double conductorAttenuation(const MicrostripLine& line, double freq_hz);
// Loaded Q of a thin patch from Jackson & Alexopoulos (IEEE TAP 39(3), 1991):
// BW(VSWR 2) = 3.77 (er - 1)/er^2 (W/L)(h/lambda0), Q = 1 / (sqrt 2 BW) (parallel RLC, S = 2).
double jacksonPatchQ(double er, double h, double patch_width, double patch_length, double f0_hz);
// Reflection of the element port: parallel RLC resonant at f0, R = z0 (matched at f0), loaded Q:
// Z_in = z0 / (1 + j Q (f/f0 - f0/f)), Gamma = (Z_in - z0)/(Z_in + z0).
Complex rlcReflection(double freq_hz, double f0_hz, double q, double z0);
// Element impedance Z_A = z0 (1 + gamma) / (1 - gamma) from its port reflection gamma (referenced to z0).
Complex antennaImpedance(Complex gamma, double z0);
// Power-wave reflection of a short at the element port, referenced to Z_A: -Z_A* / Z_A (-1 when matched).
Complex shortReflection(Complex za);
// Electrical length theta of a pair's line with the modulator folded in:
// (alpha + j beta) len + IL_state ln(10)/20 + j state phase (state 0 or 1).
Complex pairElectricalLength(double alpha, double beta, double len, int state, double phase_deg,
                             const std::array<double, 2>& loss_db);
// A line (Z0 = z0, electrical length theta) between two element ports of impedance za, as a
// symmetric 2-port with power waves referenced to za (Kurokawa): {S11, S21} from the even (half
// line open at the middle) and odd (shorted) modes. Exact (all multiple reflections), passive;
// S11 = 0, S21 = exp(-theta) when za = z0.
std::array<Complex, 2> pairNetwork(Complex theta, double z0, Complex za);
// PO amplitude (em/po.h poFacetAmplitude) of the PEC rectangle [lo, hi] x {z} (normal +z), lit
// and seen from +z (broadside), both polarizations along the unit vector e (in the plane).
Complex broadsidePlateAmplitude(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double z, const Vec3& e,
                                double freq_hz);
// Antenna phase reference from the broadside absorption condition: -Gamma_sc A s_self(0) is
// anti-parallel to the plate part s_plate (s_self's broadside pattern product real > 0):
// A = (s_plate / |s_plate|) / Gamma_sc, |A| = 1.
Complex absorptionPhase(Complex plate_part, Complex gamma_sc);

// World-frame placement (rot = world from tag, a rotation): the tag-frame direction of a world
// direction (phi = 0 on the tag normal), and a tag-frame pattern vector p (theta_hat, phi_hat
// components at tagDir) rotated back and projected on the world theta_hat / phi_hat at world.
Direction tagDirection(const Eigen::Matrix3d& rot, const Direction& world);
std::array<double, 2> worldPatternVector(const Eigen::Matrix3d& rot, const Direction& world, const Direction& tagDir,
                                         const std::array<double, 2>& p);
// The four polarization components c (tx . u_p)(rx . e_q) of a scalar c and the world pattern
// vectors at the observer (tx) and the radar (rx).
Amplitudes projectPattern(Complex c, const std::array<double, 2>& tx, const std::array<double, 2>& rx);

// The common frame of the Van Atta solvers (VaaSolver, LinearVaaSolver): they provide terms(),
// the antenna mode (through + S11 self terms) and/or the short-to-matched self term -Gamma_sc s_self;
// solve() adds an optional structural solver (not owned, world frame) coherently: the metal with
// the ports shorted (structural_shorted: with the self term) or a structural mode as given.
class VaaModeSolver : public Solver {
 public:
  std::vector<Amplitudes> solve(const Direction& radar, const std::optional<Direction>& observer,
                                const std::vector<double>& freqs_hz, SolveStats* stats = nullptr) const override;
  // Antenna mode only (no structural part): through + S11 self terms.
  std::vector<Amplitudes> antennaMode(const Direction& radar, const std::optional<Direction>& observer,
                                      const std::vector<double>& freqs_hz) const;
  // The short-to-matched correction -Gamma_sc s_self that solve() adds to a shorted structural mode.
  std::vector<Amplitudes> shortToMatched(const Direction& radar, const std::optional<Direction>& observer,
                                         const std::vector<double>& freqs_hz) const;
  // What solve() adds to SolveStats::rays per frequency for the array terms (pairs evaluated).
  size_t raysPerFrequency() const { return raysPerFrequency_; }

 protected:
  // rays_per_frequency: what solve() adds to SolveStats::rays per frequency (before the structural solver's own).
  VaaModeSolver(const Solver* structural, bool structural_shorted, size_t rays_per_frequency)
      : structural_(structural), structuralShorted_(structural_shorted), raysPerFrequency_(rays_per_frequency) {}
  // The antenna mode and/or the short-to-matched self term, summed per frequency (world frame).
  virtual std::vector<Amplitudes> terms(const Direction& radar, const std::optional<Direction>& observer,
                                        const std::vector<double>& freqs_hz, bool antenna, bool selfTerm) const = 0;

 private:
  const Solver* structural_ = nullptr;
  bool structuralShorted_ = true;
  size_t raysPerFrequency_ = 0;
};

// The modulated (FSK) return of a Van Atta tag, the part of the backscatter that a reader which
// demodulates the tag's switching sees (Hawkeye's HD-FMCW puts everything unmodulated in the
// clutter bins):
//   s_mod = (s(state 0) - s(state 1)) / 2,   sigma_mod = |s_mod|^2,
// the differential RCS of backscatter RFID (for an ideal lossless 180-degree switch on a matched
// array s_mod is the antenna mode, sigma_mod the antenna-mode RCS; a square-wave switching puts
// (2/pi)^2 of it in the first harmonic, a readout factor not included here). The structural mode
// (the metal with the ports shorted) and the short-to-matched self term do not depend on the
// modulator and cancel exactly, so only the two states' antennaMode() are evaluated: the
// structural solvers of state0/state1, if any, are never called. Both solvers must describe the
// same tag and placement (not owned; they must outlive this object). method() is state0's.
class ModulatedVaaSolver : public Solver {
 public:
  ModulatedVaaSolver(const VaaModeSolver& state0, const VaaModeSolver& state1) : s0_(state0), s1_(state1) {}
  std::vector<Amplitudes> solve(const Direction& radar, const std::optional<Direction>& observer,
                                const std::vector<double>& freqs_hz, SolveStats* stats = nullptr) const override;
  std::string method() const override { return s0_.method(); }

 private:
  const VaaModeSolver& s0_;
  const VaaModeSolver& s1_;
};

}  // namespace tagforge::em
