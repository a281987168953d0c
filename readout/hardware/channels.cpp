// Per-channel calibration residuals (channels.h).
#include "readout/hardware/channels.h"

#include <cmath>
#include <random>

namespace tagforge::readout::hardware {

ChannelResiduals drawChannelResiduals(const ChannelsBlock& b, int ntx, int nrx) {
  ChannelResiduals c;
  std::mt19937_64 rng(b.seed);
  std::normal_distribution<double> g(0.0, 1.0);
  auto draw = [&](int n, double phase_rms, std::vector<std::complex<double>>& gain, std::vector<std::array<double, 2>>& off) {
    for (int i = 0; i < n; ++i) {
      const double gdb = b.enabled ? b.gain_rms_db * g(rng) : 0.0;
      const double ph = b.enabled ? phase_rms * g(rng) : 0.0;
      const double oh = b.enabled ? b.position_rms * g(rng) : 0.0;
      const double oe = b.enabled ? b.position_rms * g(rng) : 0.0;
      gain.push_back(std::polar(std::pow(10.0, gdb / 20.0), ph));
      off.push_back({oh, oe});
    }
  };
  draw(ntx, b.tx_phase_rms, c.tx_gain, c.tx_offset);
  draw(nrx, b.rx_phase_rms, c.rx_gain, c.rx_offset);
  return c;
}

}  // namespace tagforge::readout::hardware
