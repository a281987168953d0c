#pragma once
// Microstrip line and element-port formulas shared by the Van Atta solvers (em/vaa_model.h,
// planar; em/vaa_linear.h, linear). Free functions on a substrate/line description; SI units.
// Formulas and sources: docs/em-vaa.md, section "Lines".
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
// Reflection seen by the received wave at the port (the self term): the antenna's load is z0,
// Gamma_L = (z0 - Z_in*) / (z0 + Z_in) with Z_in from gamma.
Complex portLoadReflection(Complex gamma, double z0);
// Modulator (switch in the line): 10^(-loss_db[state]/20) e^{-j state phase}; state 0 or 1.
Complex modulatorFactor(int state, double phase_deg, const std::array<double, 2>& loss_db);
// Through transmission of a line of length len: e^{-(alpha + j beta) len} (1 - |gamma|^2) modulator
// (both ends mismatched by gamma; multiple reflections on the line neglected).
Complex lineThrough(double alpha, double beta, double len, Complex gamma, Complex modulator);

}  // namespace tagforge::em
