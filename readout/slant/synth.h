#pragma once
// FMCW IF synthesis per virtual channel and chirp: MilliSign Eq. 1-7 generalised to 3-D
// positions, the TDM MIMO array and a moving radar.
//
// For scatterer i with amplitude s_i, TX t and RX r (phase centres in the radar's (h, e) plane),
// chirp loop k: the chirp starts at t_c = t0 + (k n_tx + t) T_int; the radar has moved by v t_c.
// With d = |x_i - p_tx| + |x_i - p_rx| (two-way path at the chirp start) and its rate
// d' = -(u_tx + u_rx) . v, the IF sample n (t_n = n / f_s) is the stop-and-go response at the
// instantaneous frequency f(t_n) = f_0 + S t_n (f_0 = f_c - B/2, S = B / T_c), e^{+j w t}:
//   x[n] += A_i exp(-j 2 pi f(t_n) (d + d' t_n) / c),
//   A_i = sqrt(P_t G_t G_r lambda^2 / (4 pi)^3) s_i / (|x_i - p_tx| |x_i - p_rx|) 10^(-alpha d / 20),
// G from the radar's pattern at the scatterer's off-boresight angles, alpha the one-way specific
// attenuation (dB/m) over the two-way path d. The phase is evaluated exactly to second order in
// t_n by a phasor recurrence (the S d' t^2 term included), so range-Doppler coupling, the TDM
// phase error of a moving radar and the residual video phase of the chirp start are all present.
// Thermal noise: complex Gaussian per sample, E|w|^2 = k T B_n F.
// The IF tone of range R therefore sits at -2 R S / (c f_s) cycles per sample (see
// RadarParams::rangeOfFreq).
//
// Impairments (radar.impairments, readout/hardware/; none: the loop above, bit for bit): the
// pattern of antennaModel() toward each element; per-TX/RX complex gains and phase-centre offsets
// (channels); A scaled by (radome x implementation)^-1/2 (losses) and by the IF filter's response
// at the tone's beat -S d / c (receiver); the true slope S (1 + slope_error) and the quadratic
// non-linearity D q(t) adding -2 pi D q(t_n) tau (chirp); per chirp one LO phase-noise realization
// whose residual phi(t) - phi(t - tau) multiplies every echo of delay tau (phase_noise); the
// TX-to-RX leakage tone (leakage); noise with the receiver's noise figure; then IQ imbalance, DC
// offset and the ADC (receiver).
#include <cstdint>
#include <vector>

#include "readout/if_cube.h"
#include "readout/radar.h"
#include "readout/slant/scene.h"

namespace tagforge::readout {

struct SynthOptions {
  double t0 = 0.0;                 // s, frame start (the pose is the radar at t = 0)
  double atmospheric_loss_db_per_m = 0.0;
  bool noise = true;
  uint64_t seed = 1;               // noise seed (frame seeds are derived by the caller)
};

IfCube synthesize(const RadarParams& radar, const std::vector<Scatterer>& scatterers, const RadarPose& pose,
                  const SynthOptions& options);

// The received power (W) of one scatterer on channel 0 at chirp 0 (radar equation with the
// pattern and the atmosphere), for tests and SNR bookkeeping.
double scattererPower(const RadarParams& radar, const Scatterer& s, const RadarPose& pose, double atm_db_per_m);

}  // namespace tagforge::readout
