#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "readout/fsk/fsk.h"
#include "support/near.h"

namespace tr = tagforge::readout;
using cd = std::complex<double>;

namespace {

tr::FskRadar outdoor(int chirps) {
  tr::FskRadar r = tr::fskRadarPreset("tinyrad-outdoor");
  r.chirps = chirps;
  return r;
}

struct Rmse {
  double refined = 0, paper = 0, fft = 0, crb = 0, crb_theory = 0;
  double snr_db = 0;
};

// RMSE over `trials` noisy interrogations of one tag at a random sub-bin range in [r0, r0 + bin).
// The link's CRB: the one period's tone amplitude K |s1| / (pi R^2) |D(delta)| (D: the coherent
// average's loss for the residual delta bins of f_m), noise k T f_s F / N per sample, n = N_s.
double theoryCrbRange(const tr::FskRadar& r, double R, cd s1, double fm) {
  const double K = std::sqrt(r.tx_power_w * r.gain_tx * r.gain_rx * std::pow(r.wavelength(), 2) /
                             std::pow(4.0 * std::numbers::pi, 3));
  const double beta = fm / r.idSpacingHz(), delta = beta - std::round(beta);
  const int N = r.chirps;
  cd D(0, 0);
  for (int k = 0; k < N; ++k) D += std::polar(1.0 / N, 2.0 * std::numbers::pi * delta * k / N);
  const double a = K * std::abs(s1) / (std::numbers::pi * R * R) * std::abs(D);
  const double noise = 1.380649e-23 * r.temperature_k * r.sample_rate_hz * r.noise_figure / N;
  return r.rangeOfBeat(tr::toneFrequencyCrb(a * a / noise, r.samplesPerChirp(), r.sample_rate_hz));
}

Rmse rangingTrials(const tr::FskRadar& r, double r0, cd s1, int trials, uint64_t seed, bool elimination = true) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double binRange = r.rangeOfBeat(1.0 / r.period_s);
  Rmse out;
  for (int t = 0; t < trials; ++t) {
    tr::FskTag tag;
    tag.fm_hz = 50e3;
    tag.s0 = 0.0;
    tag.s1 = s1;
    tag.harmonics = 3;
    const double R = r0 + binRange * u(rng);
    tag.position = Eigen::Vector3d(0, 0, R);
    tr::FskSynthOptions o;
    o.seed = seed * 1000 + uint64_t(t);
    const auto x = tr::synthesizeInterrogation(r, {tag}, {{Eigen::Vector3d(0.5, 0.0, 1.2), 10.0}}, o);
    tr::FskProcessParams p;
    p.fm_elimination = elimination;
    const auto e = tr::processInterrogation(r, x, {tag.fm_hz}, p);
    p.estimator = tr::FrEstimator::Paper;
    const auto ep = tr::processInterrogation(r, x, {tag.fm_hz}, p);
    if (std::getenv("FSK_DEBUG") && std::abs(e[0].range_m - R) > 0.3) std::printf("  outlier: R %.4f est %.4f fft %.4f snr %.1f fm %.2f\n", R, e[0].range_m, e[0].range_fft_m, e[0].snr_db, e[0].fm_hz);
    out.refined += std::pow(e[0].range_m - R, 2);
    out.paper += std::pow(ep[0].range_m - R, 2);
    out.fft += std::pow(e[0].range_fft_m - R, 2);
    out.crb += std::pow(e[0].crb_range_m, 2);
    out.crb_theory += std::pow(theoryCrbRange(r, R, s1, tag.fm_hz), 2);
    out.snr_db += e[0].snr_db / trials;
  }
  out.refined = std::sqrt(out.refined / trials);
  out.paper = std::sqrt(out.paper / trials);
  out.fft = std::sqrt(out.fft / trials);
  out.crb = std::sqrt(out.crb / trials);
  out.crb_theory = std::sqrt(out.crb_theory / trials);
  return out;
}

}  // namespace

TEST(FskCrb, FormulaAndValidation) {
  const double fs = 1e6;
  const int n = 32;
  const double snr = 10.0;
  EXPECT_NEAR_REL(tr::toneFrequencyCrb(snr, n, fs),
                  std::sqrt(6.0 * fs * fs / (4.0 * std::numbers::pi * std::numbers::pi * snr * n * (n * n - 1.0))), 1e-12);
  EXPECT_THROW(tr::toneFrequencyCrb(0.0, n, fs), std::invalid_argument);
  EXPECT_THROW(tr::toneFrequencyCrb(1.0, 1, fs), std::invalid_argument);
  EXPECT_THROW(tr::toneFrequencyCrb(1.0, n, -1.0), std::invalid_argument);
}

TEST(FskChoose, DistinctGuardedOffsets) {
  const tr::FskRadar r = tr::fskRadarPreset("tinyrad");
  const int N = r.chirps;
  const auto f = tr::chooseModulationFrequencies(r, 100, 100e3, 250e3, 3, 2);
  ASSERT_EQ(f.size(), 100u);
  EXPECT_EQ(f, tr::chooseModulationFrequencies(r, 100, 100e3, 250e3, 3, 2));  // deterministic
  std::vector<long long> offs;
  for (double fm : f) {
    EXPECT_GE(fm, 100e3);
    EXPECT_LE(fm, 250e3);
    const long long b = std::llround(fm / r.idSpacingHz());
    for (long long h : {1, -1, 3, -3}) offs.push_back(((h * b) % N + N) % N);
  }
  for (size_t i = 0; i < offs.size(); ++i) {
    EXPECT_GE(std::min(offs[i], N - offs[i]), 2) << "offset " << offs[i] << " near the clutter comb";
    for (size_t j = 0; j < i; ++j) {
      const long long d = std::abs(offs[i] - offs[j]);
      EXPECT_GE(std::min(d, N - d), 2) << "offsets " << offs[i] << ", " << offs[j];
    }
  }
  EXPECT_THROW(tr::chooseModulationFrequencies(r, 2000, 100e3, 250e3), std::invalid_argument);
  EXPECT_THROW(tr::chooseModulationFrequencies(r, 0, 100e3, 250e3), std::invalid_argument);
  EXPECT_THROW(tr::chooseModulationFrequencies(r, 5, 250e3, 100e3), std::invalid_argument);
}

// Link: tinyrad-outdoor (8 dBm, 13 + 13 dBi, NF 12 dB, T = 8.192 ms, 1 MHz) with 64 chirps
// (0.52 s), an ideal retro-reflective tag s0 = 0, |s1|^2 = 10 dBsm (sigma of the "on" state),
// f_m = 50 kHz (off-bin: residual 0.4 bin), a 10 m^2 clutter point at 3 m.
TEST(FskProcess, RangingAccuracyVsCrbOutdoor) {
  const tr::FskRadar r = outdoor(64);
  const cd s1 = std::sqrt(10.0);
  for (double r0 : {5.0, 40.0, 160.0}) {
    const Rmse m = rangingTrials(r, r0, s1, 40, uint64_t(r0) + 3);
    std::printf("R ~ %6.1f m  tone SNR %5.1f dB: RMSE refined %.3e m, paper %.3e m, FMCW FFT %.3e m; CRB link %.3e m, "
                "reported %.3e m; refined/CRB %.2f, FFT/refined %.0f\n",
                r0, m.snr_db, m.refined, m.paper, m.fft, m.crb_theory, m.crb, m.refined / m.crb_theory,
                m.fft / m.refined);
    EXPECT_LT(m.refined, 1.5 * m.crb_theory) << "R0 " << r0;
    EXPECT_GT(m.refined, 0.6 * m.crb_theory) << "R0 " << r0;
    // The reported CRB uses the measured SNR, whose residual also holds the tag's own mirror and
    // harmonic leakage (about -60 dB here): it matches the link's below ~60 dB.
    if (m.snr_db < 60.0) {
      EXPECT_NEAR(m.crb, m.crb_theory, 0.3 * m.crb_theory) << "reported CRB vs the link's, R0 " << r0;
    }
    EXPECT_GT(m.fft / m.refined, 60.0) << "R0 " << r0;
    EXPECT_LT(m.paper, 0.01) << "R0 " << r0;
  }
}

TEST(FskProcess, RefinedNearCrbAtLowSnr) {
  // Indoor tinyrad (N_s = 32, 1025 chirps) at 12 m with small |s1|^2: integrated tone SNR ~ 10, 13
  // and 16 dB; the nominal f_m (f_m detection is not part of this estimator test). At 10 dB a
  // 32-sample tone is in the ML threshold region (a noise bin beats the tone in ~5-10 % of the
  // trials): reported, not asserted; from ~13 dB the RMSE is within 1.5x of the CRB.
  const tr::FskRadar r = tr::fskRadarPreset("tinyrad");
  for (double rcs : {2.2e-5, 4.4e-5, 9e-5}) {
    const Rmse m = rangingTrials(r, 12.0, std::sqrt(rcs), 40, 99, false);
    std::printf("tinyrad 12 m, %.1f dBsm: tone SNR %.1f dB: RMSE refined %.3e m, paper %.3e m, FFT %.3e m, CRB link %.3e m, "
                "reported %.3e m (ratio %.2f)\n",
                10 * std::log10(rcs), m.snr_db, m.refined, m.paper, m.fft, m.crb_theory, m.crb, m.refined / m.crb_theory);
    if (rcs > 3e-5) {
      EXPECT_GE(m.snr_db, 12.0);
      EXPECT_LT(m.refined, 1.5 * m.crb_theory) << "rcs " << rcs;
    }
  }
}

TEST(FskProcess, OscillatorOffsetNeedsFmElimination) {
  const tr::FskRadar r = outdoor(64);
  for (double ppm : {-500.0, 500.0}) {
    tr::FskTag tag;
    tag.fm_hz = 409.25 / r.period_s;  // 49957 Hz, a quarter of 1/T off the clutter comb
    tag.ppm = ppm;
    tag.s0 = 0.0;
    tag.s1 = std::sqrt(10.0);
    tag.harmonics = 3;
    const double R = 23.417;
    tag.position = Eigen::Vector3d(0.5, 0, std::sqrt(R * R - 0.25));
    tr::FskSynthOptions o;
    o.seed = 7;
    const auto x = tr::synthesizeInterrogation(r, {tag}, {{Eigen::Vector3d(0, 1, 8), 5.0}}, o);
    tr::FskProcessParams p;
    const auto on = tr::processInterrogation(r, x, {tag.fm_hz}, p);
    p.fm_elimination = false;
    const auto off = tr::processInterrogation(r, x, {tag.fm_hz}, p);
    std::printf("ppm %+.0f: f_m actual %.4f Hz, detected %.4f Hz; range error with elimination %.3e m, without %.3e m\n",
                ppm, tag.actualFm(), on[0].fm_hz, on[0].range_m - R, off[0].range_m - R);
    EXPECT_TRUE(on[0].detected);
    EXPECT_NEAR(on[0].fm_hz, tag.actualFm(), 0.05);
    EXPECT_LT(std::abs(on[0].range_m - R), 4e-3);
    EXPECT_GT(std::abs(off[0].range_m - R), 0.02);
  }
  // Range error without f_m elimination vs the oscillator offset (Hawkeye Fig. 20), for the record.
  for (double ppm : {2.0, 10.0, 50.0}) {
    tr::FskTag tag;
    tag.fm_hz = 409.25 / r.period_s;
    tag.ppm = ppm;
    tag.s0 = 0.0;
    tag.s1 = std::sqrt(10.0);
    tag.harmonics = 3;
    tag.position = Eigen::Vector3d(0, 0, 23.417);
    tr::FskSynthOptions o;
    o.seed = 8;
    const auto x = tr::synthesizeInterrogation(r, {tag}, {}, o);
    tr::FskProcessParams p;
    const auto on = tr::processInterrogation(r, x, {tag.fm_hz}, p);
    p.fm_elimination = false;
    const auto off = tr::processInterrogation(r, x, {tag.fm_hz}, p);
    std::printf("ppm %+.0f (%.3f Hz): range error with elimination %.3e m, without %.3e m\n", ppm,
                tag.actualFm() - tag.fm_hz, on[0].range_m - 23.417, off[0].range_m - 23.417);
    EXPECT_LT(std::abs(on[0].range_m - 23.417), 4e-3);
  }
}

// 100 tags, indoor tinyrad (1025 chirps x 32 samples), |s|^2 = 0 dBsm each, 1-15 m, 3 harmonics.
TEST(FskProcess, HundredTagsOnePass) {
  const tr::FskRadar r = tr::fskRadarPreset("tinyrad");
  const auto fm = tr::chooseModulationFrequencies(r, 100, 100e3, 250e3, 3, 2);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> ur(1.0, 15.0), ua(-0.5, 0.5);
  std::vector<tr::FskTag> tags(fm.size());
  for (size_t i = 0; i < fm.size(); ++i) {
    tags[i].id = int(i);
    tags[i].fm_hz = fm[i];
    tags[i].s0 = 0.0;
    tags[i].s1 = std::polar(1.0, 6.0 * ua(rng));
    tags[i].harmonics = 3;
    const double R = ur(rng), a = ua(rng);
    tags[i].position = Eigen::Vector3d(R * std::sin(a), 0.0, R * std::cos(a));
  }
  tr::FskSynthOptions o;
  o.seed = 5;
  const auto x = tr::synthesizeInterrogation(r, tags, {{Eigen::Vector3d(0, 0.5, 2.0), 10.0}, {Eigen::Vector3d(1, 0, 9), 30.0}}, o);
  const auto e = tr::processInterrogation(r, x, fm, {});
  ASSERT_EQ(e.size(), 100u);
  double worst = 0, rms = 0;
  int detected = 0;
  for (size_t i = 0; i < e.size(); ++i) {
    const double R = tags[i].position.norm();
    const double err = e[i].range_m - R;
    worst = std::max(worst, std::abs(err));
    rms += err * err / 100.0;
    detected += e[i].detected;
    EXPECT_TRUE(e[i].detected) << "tag " << i << " fm " << fm[i];
    EXPECT_LT(std::abs(err), 0.01) << "tag " << i << " fm " << fm[i] << " R " << R << " est " << e[i].range_m
                                   << " snr " << e[i].snr_db;
  }
  std::printf("100 tags: %d detected, range RMSE %.3e m, worst %.3e m\n", detected, std::sqrt(rms), worst);
}

TEST(FskProcess, MobileTagTracked) {
  const tr::FskRadar r = tr::fskRadarPreset("tinyrad");
  const double binHz = r.idSpacingHz();
  tr::FskTag mob, stat;
  mob.fm_hz = 4400 * binHz;
  mob.s0 = 0.0;
  mob.s1 = 1.0;
  mob.harmonics = 3;
  mob.position = Eigen::Vector3d(0.0, 0.0, 3.0);
  mob.velocity = Eigen::Vector3d(0.0, 0.0, 0.17);
  stat = mob;
  stat.fm_hz = 5736 * binHz;
  stat.velocity.setZero();
  stat.position = Eigen::Vector3d(0.3, 0.0, 5.5);
  tr::FskSynthOptions o;
  o.seed = 17;
  const auto x = tr::synthesizeInterrogation(r, {mob, stat}, {{Eigen::Vector3d(0, 0, 4.0), 10.0}}, o);
  tr::FskProcessParams p;
  p.update_periods = 128;
  const auto e = tr::processInterrogation(r, x, {mob.fm_hz, stat.fm_hz}, p);
  std::printf("mobile: dispersion %.2f Hz (mobile %d), static: dispersion %.2f Hz (mobile %d)\n", e[0].dispersion_hz,
              int(e[0].mobile), e[1].dispersion_hz, int(e[1].mobile));
  EXPECT_TRUE(e[0].mobile);
  EXPECT_FALSE(e[1].mobile);
  ASSERT_EQ(e[0].track.size(), 8u);
  double worst = 0;
  for (const auto& pt : e[0].track) {
    const double truth = (mob.position + mob.velocity * pt.t_s).norm();
    worst = std::max(worst, std::abs(pt.range_m - truth));
    std::printf("  t %.4f s: track %.5f m, truth %.5f m\n", pt.t_s, pt.range_m, truth);
    EXPECT_NEAR(pt.range_m, truth, 0.01);
  }
  std::printf("mobile track worst error %.3e m\n", worst);
}

TEST(FskProcess, InvalidParamsThrow) {
  tr::FskRadar r = outdoor(4);
  r.period_s = 32e-6;
  const std::vector<std::vector<cd>> x(1, std::vector<cd>(4 * 32));
  tr::FskProcessParams p;
  EXPECT_NO_THROW(tr::processInterrogation(r, x, {1e5}, p));
  EXPECT_THROW(tr::processInterrogation(r, x, {-1.0}, p), std::invalid_argument);
  EXPECT_THROW(tr::processInterrogation(r, {std::vector<cd>(10)}, {1e5}, p), std::invalid_argument);
  EXPECT_THROW(tr::processInterrogation(r, {}, {1e5}, p), std::invalid_argument);
  p.paper_pad = 0;
  EXPECT_THROW(tr::processInterrogation(r, x, {1e5}, p), std::invalid_argument);
  p = {};
  p.update_periods = 5;
  EXPECT_THROW(tr::processInterrogation(r, x, {1e5}, p), std::invalid_argument);
  p = {};
  p.search_ppm = -1;
  EXPECT_THROW(tr::processInterrogation(r, x, {1e5}, p), std::invalid_argument);
}
