#pragma once
// The ground under the tag: diffuse backscatter per surface type and the specular ground bounce
// (engine-neutral: surface constants and reflection coefficients).
//
// Surfaces (W band, ~79-94 GHz):
// | surface | gamma (dB) | eps_r          | rms height | sources |
// |---------|-----------|----------------|------------|---------|
// | grass   | -10       | 5 - j1.5       | 10 mm      | gamma: Ulaby & Long, "Microwave Radar and Radiometric Remote Sensing" (2014) ch. 12, W-band vegetation sigma0 ~ -10..-13 dB at 40-50 deg; eps: moist soil under the canopy (Ulaby & Long ch. 4, assumed) |
// | sand    | -15       | 2.5 - j0.03    | 2 mm       | gamma: Nashashibi & Ulaby 94 GHz dry-soil/sand sigma0 ~ -15..-20 dB at 45 deg (assumed from their orders of magnitude); eps: dry sand (Matzler 1998) |
// | asphalt | -20       | 3.2 - j0.1     | 0.5 mm     | gamma: Ulaby & Long ch. 12 / Sarabandi et al. 94 GHz road sigma0 ~ -20..-25 dB at 45 deg; eps assumed |
// | water   | -30       | 9.8 - j17      | 0.3 mm     | gamma: calm water at 45 deg is specular, far below land (MilliSign Fig. 17e: below sand); eps: fresh water at 79 GHz, 20 C (double-Debye, Meissner & Wentz 2004) |
// | metal   | -40       | PEC (Gamma=-1) | 0          | gamma: a flat plate returns nothing off its normal (MilliSign Fig. 17e: below sand); PEC |
// Diffuse clutter (constant-gamma model): sigma0 = gamma cos(theta_i) (readout/slant/scene.h).
// Specular bounce: Fresnel coefficients at grazing angle psi (e^{+j w t}, eps = eps' - j eps''):
//   Gamma_H = (sin psi - sqrt(eps - cos^2 psi)) / (sin psi + sqrt(eps - cos^2 psi))
//   Gamma_V = (eps sin psi - sqrt(eps - cos^2 psi)) / (eps sin psi + sqrt(eps - cos^2 psi))
// times Ament's coherent-roughness factor exp(-2 (k h sin psi)^2) (Ament, Proc. IRE 41, 1953).
#include <complex>
#include <string>

namespace tagforge::readout::hardware {

struct Surface {
  std::string name;
  double gamma_db = 0.0;
  std::complex<double> eps{1.0, 0.0};
  bool pec = false;
  double rms_height_m = 0.0;
};

// Throws std::invalid_argument for an unknown name (the message lists the known ones).
Surface surface(const std::string& name);
// Specular reflection coefficient (amplitude) at grazing angle psi (rad), polarization V or H.
std::complex<double> specularReflection(const Surface& s, double psi, bool vertical, double freq_hz);

}  // namespace tagforge::readout::hardware
