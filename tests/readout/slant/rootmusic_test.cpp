#include "readout/slant/rootmusic.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <Eigen/Eigenvalues>

#include "readout/slant/range_fft.h"
#include "support/near.h"

namespace tr = tagforge::readout;
using cd = std::complex<double>;

namespace {

struct Tone {
  double freq;  // cycles / sample
  cd amp;       // base amplitude; per channel a phase ramp is applied
};

// channels x chirps sequences of N samples; channel l multiplies tone m by exp(j phase(m, l)) (an
// arbitrary deterministic array phase), noise of total power noise_power per sample.
tr::IfCube makeCube(int N, int channels, int chirps, const std::vector<Tone>& tones, double noise_power,
                    std::uint64_t seed = 12345) {
  tr::IfCube cube(N, channels, chirps);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, std::sqrt(noise_power / 2.0));
  for (int k = 0; k < chirps; ++k)
    for (int l = 0; l < channels; ++l) {
      cd* x = cube.seq(l, k);
      for (int n = 0; n < N; ++n) {
        cd v(0.0, 0.0);
        for (std::size_t m = 0; m < tones.size(); ++m) {
          const double ph = 0.37 * double(m + 1) * double(l) + 0.11 * double(k);
          v += tones[m].amp * std::polar(1.0, ph + 2.0 * std::numbers::pi * tones[m].freq * double(n));
        }
        x[n] = v + (noise_power > 0 ? cd(g(rng), g(rng)) : cd(0.0, 0.0));
      }
    }
  return cube;
}

cd expectedAmp(const Tone& t, std::size_t m, int l, int k) {
  return t.amp * std::polar(1.0, 0.37 * double(m + 1) * double(l) + 0.11 * double(k));
}

// Index of the point nearest in frequency (circular).
int nearest(const std::vector<tr::SpectralPoint>& pts, double f) {
  int best = -1;
  double bd = 1e9;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    double d = std::abs(pts[i].freq - f);
    d = std::min(d, 1.0 - d);
    if (d < bd) {
      bd = d;
      best = int(i);
    }
  }
  return best;
}

std::string describe(const std::vector<tr::SpectralPoint>& pts) {
  std::ostringstream os;
  os.precision(9);
  for (const auto& p : pts) os << " (f=" << p.freq << ", r=" << p.radius << ", P=" << p.power() << ")";
  return os.str();
}

// Checks every tone is found within ftol and its amplitudes within arel (relative, per column).
void expectTones(const std::vector<tr::SpectralPoint>& pts, const std::vector<Tone>& tones, int channels,
                 int chirps_used, double ftol, double arel) {
  for (std::size_t m = 0; m < tones.size(); ++m) {
    const int i = nearest(pts, tones[m].freq);
    ASSERT_GE(i, 0) << "no points; tone f=" << tones[m].freq;
    const auto& p = pts[std::size_t(i)];
    EXPECT_NEAR(p.freq, tones[m].freq, ftol) << "tone " << m << " f=" << tones[m].freq << "; points:" << describe(pts);
    ASSERT_EQ(p.amplitude.size(), channels * chirps_used);
    for (int k = 0; k < chirps_used; ++k)
      for (int l = 0; l < channels; ++l) {
        const cd want = expectedAmp(tones[m], m, l, k);
        const cd got = p.amplitude(k * channels + l);
        EXPECT_LE(std::abs(got - want), arel * std::abs(want))
            << "tone " << m << " f=" << tones[m].freq << " column (chirp " << k << ", channel " << l << "): got "
            << got << " want " << want;
      }
  }
}

const std::vector<Tone> kFive = {{0.05, {1.0, 0.0}},  {0.12, {0.0, 0.7}},  {-0.2, {0.5, 0.5}},
                                 {0.31, {-0.8, 0.1}}, {-0.41, {0.3, -0.2}}};

}  // namespace

TEST(RootMusicAutocorrelation, RecursionEqualsDirectDefinition) {
  const tr::IfCube cube = makeCube(256, 12, 2, kFive, 0.01);
  for (bool fb : {false, true}) {
    for (int M : {2, 17, 100, 255}) {
      const Eigen::MatrixXcd R = tr::autocorrelation(cube, M, fb);
      const Eigen::MatrixXcd Rd = tr::autocorrelationDirect(cube, M, fb);
      // Also an independent loop straight from Eq. 15 for a few entries.
      const int K = 256 - M + 1;
      double worst = 0.0;
      for (int i = 0; i < M; i += std::max(1, M / 7))
        for (int j = 0; j < M; j += std::max(1, M / 5)) {
          if (fb) break;
          cd acc(0.0, 0.0);
          for (int s = 0; s < cube.sequences(); ++s) {
            const cd* x = cube.data.data() + std::size_t(s) * 256;
            for (int k = 0; k < K; ++k) acc += x[k + i] * std::conj(x[k + j]);
          }
          acc /= double(cube.sequences()) * K;
          worst = std::max(worst, std::abs(R(i, j) - acc) / std::abs(R(0, 0)));
        }
      const double rel = (R - Rd).norm() / Rd.norm();
      EXPECT_LE(rel, 1e-10) << "M=" << M << " fb=" << fb;
      EXPECT_LE(worst, 1e-10) << "M=" << M << " vs explicit Eq. 15";
      EXPECT_LE((R - R.adjoint()).norm(), 1e-14 * R.norm()) << "Hermitian, M=" << M;
    }
  }
}

TEST(RootMusicAutocorrelation, ForwardBackwardIsPersymmetric) {
  const tr::IfCube cube = makeCube(128, 4, 1, kFive, 0.1);
  const int M = 40;
  const Eigen::MatrixXcd R = tr::autocorrelation(cube, M, true);
  double worst = 0.0;
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < M; ++j) worst = std::max(worst, std::abs(R(i, j) - R(M - 1 - j, M - 1 - i)));
  EXPECT_LE(worst, 1e-14 * R.norm());
  // J conj(R) J == R
  double worst2 = 0.0;
  for (int i = 0; i < M; ++i)
    for (int j = 0; j < M; ++j) worst2 = std::max(worst2, std::abs(R(i, j) - std::conj(R(M - 1 - i, M - 1 - j))));
  EXPECT_LE(worst2, 1e-14 * R.norm());
}

TEST(RootMusicSubspace, MdlAndAicFindTheToneCountAtHighSnr) {
  for (int N : {256, 512}) {
    const tr::IfCube cube = makeCube(N, 12, 1, kFive, 1e-3);  // >= 20 dB per tone per sample
    const int M = 100;
    const Eigen::MatrixXcd R = tr::autocorrelation(cube, M, true);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(R, Eigen::EigenvaluesOnly);
    const Eigen::VectorXd ev = es.eigenvalues().reverse();
    const int S = 12 * (N - M + 1);
    EXPECT_EQ(tr::subspaceSize(ev, S, tr::SubspaceRule::Mdl, 50), 5) << "N=" << N;
    // AIC is not consistent and tends to overestimate (Wax & Kailath 1985): allow + 2.
    const int aic = tr::subspaceSize(ev, S, tr::SubspaceRule::Aic, 50);
    EXPECT_GE(aic, 5) << "N=" << N;
    EXPECT_LE(aic, 7) << "N=" << N;
    EXPECT_EQ(tr::subspaceSize(ev, S, tr::SubspaceRule::Mdl, 3), 3) << "cap";
  }
  // Pure white noise: no signal.
  Eigen::VectorXd flat = Eigen::VectorXd::Ones(20);
  EXPECT_EQ(tr::subspaceSize(flat, 1000, tr::SubspaceRule::Mdl, 10), 0);
}

TEST(RootMusic, NoiselessTonesExact) {
  for (int N : {256, 512}) {
    const tr::IfCube cube = makeCube(N, 12, 1, kFive, 0.0);
    tr::RootMusicParams p;
    p.subspace = tr::SubspaceRule::Fixed;
    p.signal_size = 5;
    tr::RootMusicResult det;
    const auto pts = tr::rootMusicPoints(cube, p, &det);
    ASSERT_EQ(pts.size(), 5u) << describe(pts);
    expectTones(pts, kFive, 12, 1, 1e-7, 1e-5);
    for (const auto& pt : pts) EXPECT_GT(pt.radius, 1.0 - 1e-6) << describe(pts);
  }
}

TEST(RootMusic, NoisyTonesMdl30dB) {
  // Per-tone SNR 30 dB for the weakest (|a| = 0.36, noise power 1.3e-4).
  for (int N : {256, 512}) {
    const tr::IfCube cube = makeCube(N, 12, 2, kFive, 1.3e-4, 777);
    tr::RootMusicParams p;
    p.chirps_used = 2;
    tr::RootMusicResult det;
    const auto pts = tr::rootMusicPoints(cube, p, &det);
    EXPECT_EQ(det.signal_size, 5) << "N=" << N;
    ASSERT_EQ(pts.size(), 5u) << "N=" << N << describe(pts);
    expectTones(pts, kFive, 12, 2, 1e-4, 0.01);
    // Roots sorted closest-to-circle first.
    for (std::size_t i = 1; i < det.roots.size(); ++i) EXPECT_GE(std::abs(det.roots[i - 1]), std::abs(det.roots[i]));
  }
}

TEST(RootMusic, SuperResolutionWhereFftFails) {
  const int N = 256;
  for (double sep_bins : {0.5, 0.8}) {
    const double f0 = 0.1;
    const std::vector<Tone> two = {{f0, {1.0, 0.0}}, {f0 + sep_bins / N, {0.0, 0.9}}};
    const tr::IfCube cube = makeCube(N, 12, 1, two, 1e-3, 99);  // 30 dB
    tr::RangeFftParams fp;
    fp.window = tr::Window::Rect;
    fp.zero_pad = 16;
    fp.threshold_db = 10.0;
    const auto fpts = tr::fftPoints(cube, fp);
    int near_pair = 0;
    for (const auto& q : fpts)
      if (q.freq > f0 - 0.5 / N && q.freq < f0 + (sep_bins + 0.5) / N) ++near_pair;  // sidelobes are >= 1.4 bins out
    EXPECT_EQ(near_pair, 1) << "FFT should not resolve " << sep_bins << " bins:" << describe(fpts);

    tr::RootMusicParams p;
    tr::RootMusicResult det;
    const auto pts = tr::rootMusicPoints(cube, p, &det);
    EXPECT_EQ(det.signal_size, 2) << "sep " << sep_bins;
    ASSERT_EQ(pts.size(), 2u) << "sep " << sep_bins << describe(pts);
    expectTones(pts, two, 12, 1, 2e-4, 0.05);
  }
}

TEST(RootMusicRooting, NearCircleEqualsCompanion) {
  struct Case {
    int N, M;
    std::vector<Tone> tones;
    double noise;
  };
  std::vector<Case> cases;
  cases.push_back({256, 100, kFive, 1e-3});
  cases.push_back({256, 100, {{0.1, {1.0, 0.0}}, {0.1 + 0.7 / 256, {0.0, 1.0}}}, 1e-3});  // 0.7 bins, 30 dB
  cases.push_back({256, 100, {{-0.3, {1.0, 0.0}}, {-0.3 + 0.5 / 256, {0.8, 0.0}}, {0.2, {0.5, 0.0}}}, 1e-2});
  cases.push_back({512, 100, kFive, 1e-2});
  cases.push_back({256, 60, kFive, 1e-1});
  std::vector<Tone> ten;
  for (int m = 0; m < 10; ++m) ten.push_back({-0.45 + 0.093 * m, std::polar(0.3 + 0.07 * m, 0.5 * m)});
  cases.push_back({256, 100, ten, 1e-2});
  for (double min_r : {0.9, 0.97, 0.5}) {
    for (std::size_t ci = 0; ci < cases.size(); ++ci) {
      const Case& c = cases[ci];
      const tr::IfCube cube = makeCube(c.N, 12, 1, c.tones, c.noise, 4242 + ci);
      const Eigen::MatrixXcd R = tr::autocorrelation(cube, c.M, true);
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(R);
      const auto a = tr::noisePolynomial(es.eigenvectors(), int(c.tones.size()));
      bool fell = false;
      const auto zc = tr::companionRoots(a, min_r);
      const auto zn = tr::nearCircleRoots(a, min_r, &fell);
      EXPECT_FALSE(fell) << "case " << ci << " min_radius " << min_r << " needed the companion fallback";
      ASSERT_EQ(zn.size(), zc.size()) << "case " << ci << " min_radius " << min_r;
      for (const cd& z : zc) {
        double bd = 1e9;
        cd bz;
        for (const cd& w : zn)
          if (std::abs(w - z) < bd) {
            bd = std::abs(w - z);
            bz = w;
          }
        // Companion roots close to min_radius may be classified differently by rounding; none here.
        EXPECT_LE(bd, 1e-8) << "case " << ci << " companion root " << z << " nearest near-circle " << bz;
      }
    }
  }
}

TEST(RootMusic, InvalidParametersThrow) {
  const tr::IfCube cube = makeCube(64, 2, 2, kFive, 0.0);
  auto run = [&](auto mutate) {
    tr::RootMusicParams p;
    p.order = 20;
    mutate(p);
    return tr::rootMusicPoints(cube, p);
  };
  EXPECT_THROW(run([](tr::RootMusicParams& p) { p.order = 1; }), std::invalid_argument);
  EXPECT_THROW(run([](tr::RootMusicParams& p) { p.order = 64; }), std::invalid_argument);
  EXPECT_NO_THROW(run([](tr::RootMusicParams& p) { p.order = 63; }));
  EXPECT_THROW(run([](tr::RootMusicParams& p) {
                 p.subspace = tr::SubspaceRule::Fixed;
                 p.signal_size = 0;
               }),
               std::invalid_argument);
  EXPECT_THROW(run([](tr::RootMusicParams& p) {
                 p.subspace = tr::SubspaceRule::Fixed;
                 p.signal_size = 20;
               }),
               std::invalid_argument);
  EXPECT_THROW(run([](tr::RootMusicParams& p) { p.min_radius = 0.0; }), std::invalid_argument);
  EXPECT_THROW(run([](tr::RootMusicParams& p) { p.min_radius = 1.01; }), std::invalid_argument);
  EXPECT_THROW(run([](tr::RootMusicParams& p) { p.chirps_used = 0; }), std::invalid_argument);
  EXPECT_THROW(run([](tr::RootMusicParams& p) { p.chirps_used = 3; }), std::invalid_argument);
  EXPECT_THROW(run([](tr::RootMusicParams& p) { p.max_signal_size = 20; }), std::invalid_argument);
  try {
    run([](tr::RootMusicParams& p) { p.order = 100; });
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("order"), std::string::npos) << e.what();
  }
  EXPECT_THROW(tr::fitAmplitudes(cube, {cd(1.0, 0.0)}, 3), std::invalid_argument);
}

TEST(RootMusicRooting, FastSignalSubspaceEqualsFullEigenSolver) {
  // rootMusic() gets the signal eigenvectors by tridiagonal inverse iteration; compare with the
  // roots from the full Hermitian eigen-solver, including two nearly equal-power close tones.
  std::vector<Tone> ten;
  for (int m = 0; m < 10; ++m) ten.push_back({-0.45 + 0.093 * m, std::polar(0.3 + 0.07 * m, 0.5 * m)});
  const std::vector<std::vector<Tone>> sets = {kFive, ten, {{0.1, {1.0, 0.0}}, {0.1 + 0.7 / 256, {0.0, 1.0}}}};
  for (std::size_t ci = 0; ci < sets.size(); ++ci) {
    const tr::IfCube cube = makeCube(256, 12, 1, sets[ci], 1e-3, 31 + ci);
    const int M = 100;
    const Eigen::MatrixXcd R = tr::autocorrelation(cube, M, true);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(R);
    const int p = int(sets[ci].size());
    auto ref = tr::companionRoots(tr::noisePolynomial(es.eigenvectors(), p), 0.9);
    ref.resize(std::size_t(p));
    tr::RootMusicParams prm;
    prm.subspace = tr::SubspaceRule::Fixed;
    prm.signal_size = p;
    prm.rooting = tr::Rooting::Companion;
    const auto got = tr::rootMusic(R, 12 * (256 - M + 1), prm);
    ASSERT_EQ(got.roots.size(), ref.size()) << "case " << ci;
    EXPECT_LE((got.eigenvalues - es.eigenvalues().reverse()).norm(), 1e-12 * es.eigenvalues().norm());
    for (std::size_t i = 0; i < ref.size(); ++i)
      EXPECT_LE(std::abs(got.roots[i] - ref[i]), 1e-8) << "case " << ci << " root " << i << ": " << got.roots[i]
                                                      << " vs full solver " << ref[i];
  }
}
