#pragma once
// A spectral component found in an IfCube by Root-MUSIC or by the range-FFT baseline: the
// common currency of the slant-range pipeline (angles, clustering and decoding do not care which
// engine found it).
#include <Eigen/Core>

namespace tagforge::readout {

struct SpectralPoint {
  double freq = 0.0;     // cycles per sample, in [-0.5, 0.5); beat frequency f = freq * sample_rate
  double radius = 1.0;   // |z| of the root (1 for an FFT peak)
  // Complex amplitude per column: column c = (chirp k, channel l) with c = k * channels + l for
  // the first `chirps_used` chirps, i.e. the model x_c[n] = sum_m amplitude_m[c] z_m^n.
  Eigen::VectorXcd amplitude;
  double power() const { return amplitude.squaredNorm() / double(amplitude.size()); }  // mean |c|^2
};

}  // namespace tagforge::readout
