#pragma once
// Per-channel calibration residuals of a MIMO array, TX-to-RX leakage, losses (engine-neutral).
//
// "impairments.channels":
// | key          | unit | default (ti-iwr1443) | valid range   | source |
// |--------------|------|----------------------|---------------|--------|
// | tx_phase_rms | deg  | 2.5 deg                | [0, 180] deg  | fit to MilliSign 7.2.1 (0.55 / 0.97 deg az / el at 12.6 m); within the few-degree residuals TI quotes after its per-chirp phase-shifter/boot-time calibration (IWR1443 TRM SWRU522; AWR/IWR "mmWave radar calibration" app note SPRACF4) |
// | rx_phase_rms | deg  | 5 deg                  | [0, 180] deg  | as tx_phase_rms |
// | gain_rms     | dB   | 0.5 dB               | [0, 10] dB    | assumed: TI's RX gain matching (SPRACF4-class notes: < 0.5-1 dB) |
// | position_rms | m    | 50 um                | [0, 10 mm]    | assumed: PCB etching and patch phase-centre tolerance |
// | seed         | -    | 1                    | 0 .. 1e15     | the radar unit (one fixed draw per unit) |
// Channel (t, r) gets the complex gain g_t g_r (g = 10^(N(0, gain_rms)/20) e^{j N(0, phase_rms)})
// and its elements' phase centres move by N(0, position_rms) in h and e; fixed for the unit (drawn
// once from seed), so they bias the angles rather than add noise.
//
// "impairments.leakage": TX-to-RX coupling, a tone of power P_t / isolation at the one-way path
// `distance` on every channel (then filtered by the IF high-pass):
// | isolation    | dB   | 40 dB                | [0, 120] dB   | assumed: on-board patch TX-RX isolation of 35-45 dB typical of 77 GHz AiP/PCB arrays |
// | distance     | m    | 20 mm                | [0, 1] m      | IWR1443BOOST TX-RX spacing (user guide antenna layout) |
//
// "impairments.losses":
// | radome         | dB (two-way) | 2 dB  | [0, 30] dB | UAV housing/radome over the EVM: 0.5-1 dB one-way typical at 77 GHz (assumed) |
// | implementation | dB           | 0 dB  | [0, 40] dB | documented fit: with tag.rcs_loss (Fig. 17e) the Fig. 11e detection limit needs no further loss (docs/readout.md, calibration) |
#include <array>
#include <complex>
#include <vector>

#include "readout/hardware/impairments.h"

namespace tagforge::readout::hardware {

struct ChannelResiduals {
  std::vector<std::complex<double>> tx_gain, rx_gain;   // complex amplitude factors
  std::vector<std::array<double, 2>> tx_offset, rx_offset;  // [h, e] m
};

ChannelResiduals drawChannelResiduals(const ChannelsBlock& b, int ntx, int nrx);

}  // namespace tagforge::readout::hardware
