#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "readout/fsk/fsk.h"
#include "support/near.h"

namespace tr = tagforge::readout;
using cd = std::complex<double>;

namespace {

// Folded power of offset o, sum_k |X[k N + o]|^2 of the L = N N_s point DFT, without an FFT
// (polyphase + Parseval): N_s sum_n |sum_p x[p N_s + n] e^{-j 2 pi o p / N}|^2.
double foldedPower(const std::vector<cd>& x, int N, int ns, int o) {
  double s = 0.0;
  const cd st = std::polar(1.0, -2.0 * std::numbers::pi * o / N);
  for (int n = 0; n < ns; ++n) {
    cd acc(0, 0), z(1, 0);
    for (int p = 0; p < N; ++p) {
      acc += x[size_t(p) * size_t(ns) + size_t(n)] * z;
      z *= st;
    }
    s += std::norm(acc);
  }
  return double(ns) * s;
}

tr::FskRadar smallRadar(int chirps = 64) {
  tr::FskRadar r = tr::fskRadarPreset("tinyrad");
  r.chirps = chirps;
  return r;
}

double ampFactor(const tr::FskRadar& r) {
  return std::sqrt(r.tx_power_w * r.gain_tx * r.gain_rx * r.wavelength() * r.wavelength() /
                   std::pow(4.0 * std::numbers::pi, 3));
}

}  // namespace

TEST(FskSynth, ClutterOnlyOnTheCombOfOneOverT) {
  const tr::FskRadar r = smallRadar();
  std::vector<tr::FskClutter> cl = {{Eigen::Vector3d(0.3, 0.1, 4.37), 2.0}, {Eigen::Vector3d(-1, 0, 11.2), 0.5}};
  tr::FskSynthOptions o;
  o.noise = false;
  const auto x = tr::synthesizeInterrogation(r, {}, cl, o);
  ASSERT_EQ(x.size(), 1u);
  ASSERT_EQ(x[0].size(), size_t(r.chirps) * 32u);
  const double p0 = foldedPower(x[0], r.chirps, 32, 0);
  double off = 0.0;
  for (int oo = 1; oo < r.chirps; ++oo) off += foldedPower(x[0], r.chirps, 32, oo);
  EXPECT_LT(off / p0, 1e-10) << "off-comb energy " << off << " vs comb " << p0;
}

TEST(FskSynth, StaticTagLinesAtKOverTPlusMinusFm) {
  const tr::FskRadar r = smallRadar();
  const int N = r.chirps, ns = 32;
  const double L = double(N) * ns, binHz = r.sample_rate_hz / L;
  tr::FskTag t;
  t.fm_hz = 645 * binHz;  // offsets +-5, +-15, +-25, +-35 (harmonics 1..7): all distinct
  t.s0 = 0.0;
  t.s1 = cd(0.6, 0.3);
  t.position = Eigen::Vector3d(0.2, 0.0, 5.3);
  tr::FskSynthOptions o;
  o.noise = false;
  const auto x = tr::synthesizeInterrogation(r, {t}, {}, o);
  const double R = t.position.norm();
  const double A = ampFactor(r) / (R * R);
  const double expFund = L * L * std::pow(A * std::abs(t.s1 - t.s0) / std::numbers::pi, 2);
  const double expMean = L * L * std::norm(A * 0.5 * (t.s0 + t.s1));
  const double pPlus = foldedPower(x[0], N, ns, 645 % N), pMinus = foldedPower(x[0], N, ns, N - 645 % N);
  std::printf("fm %.3f Hz, R %.3f m: P(+fm) %.6e, P(-fm) %.6e, expected %.6e; P(0) %.6e vs %.6e\n", t.fm_hz, R, pPlus,
              pMinus, expFund, foldedPower(x[0], N, ns, 0), expMean);
  EXPECT_NEAR_REL(pPlus, expFund, 0.01);
  EXPECT_NEAR_REL(pMinus, expFund, 0.01);
  EXPECT_NEAR_REL(foldedPower(x[0], N, ns, 0), expMean, 0.01);
  EXPECT_NEAR_REL(foldedPower(x[0], N, ns, (3 * 645) % N), expFund / 9.0, 0.01);
  // An empty offset holds nothing.
  EXPECT_LT(foldedPower(x[0], N, ns, 2), 1e-10 * expFund);
}

TEST(FskSynth, ExactSquareWaveHasTheSameFundamental) {
  const tr::FskRadar r = smallRadar();
  const int N = r.chirps, ns = 32;
  const double L = double(N) * ns, binHz = r.sample_rate_hz / L;
  tr::FskTag t;
  t.fm_hz = 645 * binHz;
  t.harmonics = 0;
  t.position = Eigen::Vector3d(0.0, 0.0, 3.0);
  tr::FskSynthOptions o;
  o.noise = false;
  const auto x = tr::synthesizeInterrogation(r, {t}, {}, o);
  const double A = ampFactor(r) / 9.0;
  const double expFund = L * L * std::pow(A / std::numbers::pi, 2);
  // The sampled square wave's fundamental differs from 1/pi by the sinc of the sample hold only
  // slightly at f_m / f_s = 0.01 (and by aliased harmonics).
  EXPECT_NEAR_REL(foldedPower(x[0], N, ns, 645 % N), expFund, 0.02);
}

TEST(FskSynth, NoisePowerIsKTFsF) {
  tr::FskRadar r = tr::fskRadarPreset("tinyrad");
  r.rx_count = 4;
  tr::FskSynthOptions o;
  o.seed = 11;
  const auto x = tr::synthesizeInterrogation(r, {}, {}, o);
  double s = 0.0;
  size_t n = 0;
  for (const auto& c : x)
    for (const cd& v : c) {
      s += std::norm(v);
      ++n;
    }
  const double expected = 1.380649e-23 * r.temperature_k * r.sample_rate_hz * r.noise_figure;
  std::printf("noise: %zu samples, mean |w|^2 %.6e W vs k T f_s F %.6e W\n", n, s / double(n), expected);
  EXPECT_NEAR_REL(s / double(n), expected, 0.01);
  // Deterministic in the seed.
  const auto x2 = tr::synthesizeInterrogation(r, {}, {}, o);
  EXPECT_EQ(x[3][1000], x2[3][1000]);
}

TEST(FskSynth, RadarEquationAmplitudeOfAClutterPoint) {
  const tr::FskRadar r = smallRadar(4);
  const double R = 7.5, rcs = 3.0;
  tr::FskSynthOptions o;
  o.noise = false;
  const auto x = tr::synthesizeInterrogation(r, {}, {{Eigen::Vector3d(0, 0, R), rcs}}, o);
  const double expected = std::sqrt(r.tx_power_w * r.gain_tx * r.gain_rx * std::pow(r.wavelength(), 2) * rcs /
                                    std::pow(4.0 * std::numbers::pi, 3)) / (R * R);
  for (size_t i : {0u, 17u, 100u}) EXPECT_NEAR_REL(std::abs(x[0][i]), expected, 1e-3);
  // The beat: the phase advance per sample is 2 pi f_r / f_s.
  const double fr = r.beatOfRange(R);
  const double dphi = std::arg(x[0][11] * std::conj(x[0][10]));
  EXPECT_NEAR(dphi, 2.0 * std::numbers::pi * fr / r.sample_rate_hz, 1e-9);
}

TEST(FskSynth, RxChannelPhaseStep) {
  tr::FskRadar r = smallRadar(4);
  r.rx_count = 2;
  const double theta = 0.3, R = 6.0;
  tr::FskSynthOptions o;
  o.noise = false;
  const auto x = tr::synthesizeInterrogation(
      r, {}, {{Eigen::Vector3d(R * std::sin(theta), 0, R * std::cos(theta)), 1.0}}, o);
  // RX 1 sits lambda/2 along +x, closer to the target: the round trip is shorter by ~lambda/2 sin(theta).
  const double dphi = std::arg(x[0][0] * std::conj(x[1][0]));
  const double expected = std::numbers::pi * std::sin(theta) * r.f_start_hz / r.centreFrequency();
  EXPECT_NEAR(dphi, expected, 2e-3);
}

TEST(FskSynth, InvalidInputsThrow) {
  const tr::FskRadar r = smallRadar(4);
  tr::FskSynthOptions o;
  tr::FskTag t;
  t.fm_hz = -1.0;
  t.position = Eigen::Vector3d(0, 0, 1);
  EXPECT_THROW(tr::synthesizeInterrogation(r, {t}, {}, o), std::invalid_argument);
  t.fm_hz = 1000;
  t.harmonics = -1;
  EXPECT_THROW(tr::synthesizeInterrogation(r, {t}, {}, o), std::invalid_argument);
  tr::FskRadar bad = r;
  bad.chirps = 1;
  EXPECT_THROW(tr::synthesizeInterrogation(bad, {}, {}, o), std::invalid_argument);
  bad = r;
  bad.sample_rate_hz = 1.03e6;
  EXPECT_THROW(tr::synthesizeInterrogation(bad, {}, {}, o), std::invalid_argument);
  EXPECT_THROW(tr::synthesizeInterrogation(r, {}, {{Eigen::Vector3d(0, 0, 2), -1.0}}, o), std::invalid_argument);
}
