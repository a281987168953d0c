// Generic hardware models against closed forms: antenna patterns, phase noise with range
// correlation, IF filter, ADC, IQ imbalance.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "core/units.h"
#include "readout/hardware/antenna.h"
#include "readout/hardware/phase_noise.h"
#include "readout/hardware/receiver.h"
#include "support/near.h"

namespace tagforge::readout::hardware {
namespace {

using tagforge::test::nearRel;

AntennaModel evmPatch() {
  AntennaModel a;
  a.kind = AntennaModel::Kind::PatchArray;
  a.peak_gain = std::pow(10.0, 1.05);
  a.beamwidth_e = degToRad(28.0);
  a.beamwidth_h = degToRad(56.0);
  a.elements_e = 3;
  a.prepare();
  return a;
}

TEST(Antenna, PatchArrayIsThreeDbDownAtHalfBeamwidthInBothPlanes) {
  const AntennaModel a = evmPatch();
  EXPECT_PRED_FORMAT3(nearRel, a.gainAt(0.0, degToRad(28.0)), 0.5 * a.peak_gain, 1e-9);
  EXPECT_PRED_FORMAT3(nearRel, a.gainAt(degToRad(14.0), 0.0), 0.5 * a.peak_gain, 1e-9);
  EXPECT_PRED_FORMAT3(nearRel, a.gain(0.0, 0.0, 1.0), a.peak_gain, 1e-12);
  // Behind the ground plane: G0 / front-to-back, never the peak.
  EXPECT_PRED_FORMAT3(nearRel, a.gain(0.0, 0.1, -1.0), a.peak_gain / a.front_to_back, 1e-12);
  EXPECT_LT(a.gainAt(degToRad(40.0), 0.0), 0.05 * a.peak_gain) << "E-plane beyond the main lobe";
}

TEST(Antenna, GaussianMatchesTheIdealChainFormula) {
  AntennaModel a;
  a.peak_gain = 10.0;
  a.beamwidth_e = degToRad(28.0);
  a.beamwidth_h = degToRad(56.0);
  const double e = degToRad(7.0), h = degToRad(-20.0);
  const double expect = 10.0 * std::pow(10.0, -1.2 * (0.25 * 0.25 + (20.0 / 56.0) * (20.0 / 56.0)));
  EXPECT_PRED_FORMAT3(nearRel, a.gainAt(e, h), expect, 1e-12);
}

PhaseNoiseMask flatMask(double dbc) { return PhaseNoiseMask{{{1e3, dbc}, {1e9, dbc}}}; }

TEST(PhaseNoise, ResidualVarianceOfFlatMaskMatchesClosedForm) {
  // Flat L0, small tau: var = 2 L0 int 4 (pi f tau)^2 df = 8 pi^2 tau^2 L0 (f2^3 - f1^3) / 3.
  const double L0 = std::pow(10.0, -9.0), tau = 84e-9, f1 = 1e4, f2 = 2e6;
  const double expect = 8.0 * kPi * kPi * tau * tau * L0 * (f2 * f2 * f2 - f1 * f1 * f1) / 3.0;
  const double got = residualPhaseVariance(flatMask(-90.0), tau, f1, f2);
  // sin(x) ~ x to 1 % at pi f2 tau = 0.53 rad: the closed form is itself 5 % high there.
  EXPECT_PRED_FORMAT3(nearRel, got, expect, 0.06);
  // Exact: int 4 sin^2(pi f tau) df = 2 (f - sin(2 pi f tau) / (2 pi tau)).
  auto prim = [&](double f) { return 2.0 * (f - std::sin(2 * kPi * f * tau) / (2 * kPi * tau)); };
  EXPECT_PRED_FORMAT3(nearRel, got, 2.0 * L0 * (prim(f2) - prim(f1)), 1e-4);
}

TEST(PhaseNoise, RealizationsReproduceTheRangeCorrelatedVariance) {
  const PhaseNoiseMask mask{{{1e4, -82.0}, {1e5, -86.0}, {1e6, -93.0}, {1e7, -118.0}}};
  const int n = 512;
  const double dt = 110e-6 / 512;
  const PhaseNoiseGenerator gen(mask, n, dt);
  std::mt19937_64 rng(5);
  PhaseNoiseRealization real;
  for (double tau : {20e-9, 84e-9}) {
    double acc = 0.0;
    int cnt = 0;
    for (int d = 0; d < 400; ++d) {
      gen.draw(rng, real);
      for (int i = 0; i < n; i += 7) {
        const double r = real.residual(i, tau);
        acc += r * r;
        ++cnt;
      }
    }
    const double nfft = 1024.0, df = 1.0 / (nfft * dt);
    const double expect = residualPhaseVariance(mask, tau, df, 0.5 / dt);
    EXPECT_PRED_FORMAT3(nearRel, acc / cnt, expect, 0.08) << "tau " << tau;
  }
}

TEST(IfFilter, ButterworthCornersAndPhase) {
  IfFilter f;
  f.hpf_corner_hz = 175e3;
  f.hpf_order = 1;
  const cd h = f.response(175e3);
  EXPECT_PRED_FORMAT3(nearRel, std::abs(h), 1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(std::arg(h), kPi / 4, 1e-12) << "first-order high-pass leads by 45 deg at its corner";
  EXPECT_PRED_FORMAT3(nearRel, std::abs(f.response(1750e3)), 10.0 / std::sqrt(101.0), 1e-12);
  EXPECT_NEAR(std::arg(f.response(-175e3)), -kPi / 4, 1e-12) << "negative frequency: conjugate";
  IfFilter l;
  l.lpf_corner_hz = 15e6;
  l.lpf_order = 4;
  EXPECT_PRED_FORMAT3(nearRel, std::abs(l.response(15e6)), 1.0 / std::sqrt(2.0), 1e-12);
  EXPECT_PRED_FORMAT3(nearRel, std::abs(l.response(30e6)), 1.0 / std::sqrt(1.0 + std::pow(2.0, 8)), 1e-12);
}

TEST(Adc, QuantizationNoiseIsStepSquaredOverTwelveAndClipsAreCounted) {
  Adc adc;
  adc.bits = 8;
  adc.full_scale = 1.0;
  const double step = 2.0 / 256;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  std::vector<cd> x(20000), y;
  for (auto& v : x) v = cd(u(rng), u(rng));
  y = x;
  EXPECT_EQ(adc.apply(y.data(), int(y.size())), 0);
  double e2 = 0.0;
  for (size_t i = 0; i < x.size(); ++i) e2 += std::norm(y[i] - x[i]);
  EXPECT_PRED_FORMAT3(nearRel, e2 / double(x.size()), 2.0 * step * step / 12.0, 0.03);
  cd big[2] = {cd(1.5, 0.0), cd(-0.2, -3.0)};
  EXPECT_EQ(adc.apply(big, 2), 2);
  EXPECT_LE(big[0].real(), 1.0);
  EXPECT_GE(big[1].imag(), -1.0);
}

TEST(IqImbalance, ImageRejectionMatchesCotSquaredAndATone) {
  IqImbalance iq;
  iq.gain = 1.0;
  iq.phase = degToRad(2.0);
  const double expect = 1.0 / std::pow(std::tan(0.5 * iq.phase), 2);
  EXPECT_PRED_FORMAT3(nearRel, iq.imageRejection(), expect, 1e-12);
  iq.gain = std::pow(10.0, 0.5 / 20.0);
  // Tone e^{j w n}: the image e^{-j w n} carries nu; measure both by correlation.
  const int n = 1024;
  std::vector<cd> x(n);
  for (int i = 0; i < n; ++i) x[size_t(i)] = std::polar(1.0, 2 * kPi * 37.0 * i / n);
  iq.apply(x.data(), n);
  cd a = 0.0, b = 0.0;
  for (int i = 0; i < n; ++i) {
    a += x[size_t(i)] * std::polar(1.0, -2 * kPi * 37.0 * i / n);
    b += x[size_t(i)] * std::polar(1.0, 2 * kPi * 37.0 * i / n);
  }
  EXPECT_PRED_FORMAT3(nearRel, std::norm(a) / std::norm(b), iq.imageRejection(), 1e-9);
}

}  // namespace
}  // namespace tagforge::readout::hardware
