#pragma once
// One FMCW frame of complex IF samples: samples x channels x chirps.
//
// Layout: sample n of virtual channel l in chirp loop k is data[(k * channels + l) * samples + n],
// so each (channel, chirp) sequence is contiguous. Channels are the MIMO virtual channels in the
// order of RadarParams::virtualArray(); a chirp loop is one pass over all transmitters.
#include <complex>
#include <vector>

namespace tagforge::readout {

using cd = std::complex<double>;

struct IfCube {
  int samples = 0;
  int channels = 0;
  int chirps = 0;
  std::vector<cd> data;

  IfCube() = default;
  IfCube(int n, int l, int k) : samples(n), channels(l), chirps(k), data(std::size_t(n) * l * k) {}
  cd* seq(int channel, int chirp) { return data.data() + (std::size_t(chirp) * channels + channel) * samples; }
  const cd* seq(int channel, int chirp) const {
    return data.data() + (std::size_t(chirp) * channels + channel) * samples;
  }
  int sequences() const { return channels * chirps; }
};

}  // namespace tagforge::readout
