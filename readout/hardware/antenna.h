#pragma once
// Antenna power pattern of one TX or RX array (engine-neutral: any radar, any synthesis).
//
// | key (JSON "impairments.antenna") | field        | unit | default (ti-iwr1443) | valid range | source |
// |-------------------|--------------|------|----------------------|-------------|--------|
// | model             | kind         | -    | "patch_array"        | "gaussian" \| "patch_array" | - |
// | elements_e        | elements_e   | -    | 3                    | 1 .. 32     | fit: with lambda/2 spacing and a cos^q element, N = 3 is the smallest array whose 3-dB width in the E plane does not fall below the 28 deg of the EVM plots |
// | spacing_e         | spacing_e    | lambda | 0.5                | (0, 1]      | series-fed patch rows, lambda_g/2 ~ lambda/2 (assumed) |
// | front_to_back     | front_to_back| dB   | 25 dB                | [0, 60] dB  | patch arrays over a ground plane: 20-30 dB (Balanis, Antenna Theory, 4th ed., ch. 14) |
// Peak gain and the 3-dB beamwidths are the radar's "antenna" keys (radar.h: 10.5 dBi, 28 x 56 deg,
// IWR1443BOOST user guide SWRU518 antenna plots).
//
// Models (off-boresight angles e = atan2(u_e, u_b), h = atan2(u_h, u_b); u the unit direction in the
// antenna frame (h, e, b), b the boresight):
//   gaussian:    G = G0 10^(-1.2 ((e/bw_e)^2 + (h/bw_h)^2))   (the ideal chain; no back-lobe cut)
//   patch_array: G = G0 cos^q_h(h) cos^q_e(e) |AF_N(e)|^2,  AF_N(e) = sin(N psi/2) / (N sin(psi/2)),
//                psi = 2 pi (d/lambda) sin(e);  q_h from cos^q_h(bw_h/2) = 1/2, q_e solved so that the
//                E-plane product is 3 dB down at bw_e/2 (q_e = 0 when the array alone is wider);
//                behind the ground plane (u_b <= 0) G = G0 / front_to_back (no peak gain off boresight).
#include <string>

namespace tagforge::readout::hardware {

struct AntennaModel {
  enum class Kind { Gaussian, PatchArray };
  Kind kind = Kind::Gaussian;
  double peak_gain = 1.0;     // linear
  double beamwidth_e = 0.0;   // rad, full 3-dB
  double beamwidth_h = 0.0;   // rad, full 3-dB
  int elements_e = 3;
  double spacing_e = 0.5;     // wavelengths
  double front_to_back = 316.2;  // linear (25 dB)

  // Derives the exponents from the beamwidths (call after setting the fields).
  void prepare();
  // Power gain (linear) toward the unit direction (u_h, u_e, u_b) in the antenna frame.
  double gain(double u_h, double u_e, double u_b) const;
  // Power gain at off-boresight angles (rad) in the E and H planes (u_b > 0 implied).
  double gainAt(double off_e, double off_h) const;
  std::string describe() const;

  double q_e = 0.0, q_h = 0.0;  // derived by prepare()
};

}  // namespace tagforge::readout::hardware
