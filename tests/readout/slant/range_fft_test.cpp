#include "readout/slant/range_fft.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "support/near.h"

namespace tr = tagforge::readout;
using cd = std::complex<double>;

namespace {

tr::IfCube toneCube(int N, int channels, int chirps, const std::vector<std::pair<double, cd>>& tones, double noise,
                    std::uint64_t seed = 5) {
  tr::IfCube cube(N, channels, chirps);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, std::sqrt(noise / 2.0));
  for (int k = 0; k < chirps; ++k)
    for (int l = 0; l < channels; ++l) {
      cd* x = cube.seq(l, k);
      for (int n = 0; n < N; ++n) {
        cd v(0.0, 0.0);
        for (const auto& [f, a] : tones) v += a * std::polar(1.0, 0.3 * l + 2.0 * std::numbers::pi * f * n);
        x[n] = v + (noise > 0 ? cd(g(rng), g(rng)) : cd(0.0, 0.0));
      }
    }
  return cube;
}

}  // namespace

TEST(RangeFftWindow, Coefficients) {
  for (int n : {2, 7, 64, 255}) {
    for (tr::Window w : {tr::Window::Rect, tr::Window::Hann, tr::Window::Hamming, tr::Window::Blackman}) {
      const auto c = tr::windowCoefficients(w, n);
      ASSERT_EQ(int(c.size()), n);
      for (int i = 0; i < n; ++i) {
        EXPECT_EQ(c[std::size_t(i)], c[std::size_t(n - 1 - i)]) << "symmetric, n=" << n << " i=" << i;
        EXPECT_GE(c[std::size_t(i)], 0.0);
        EXPECT_LE(c[std::size_t(i)], 1.0 + 1e-15);
      }
    }
    const auto h = tr::windowCoefficients(tr::Window::Hann, n);
    EXPECT_EQ(h.front(), 0.0);
    EXPECT_EQ(h.back(), 0.0);
    const auto hm = tr::windowCoefficients(tr::Window::Hamming, n);
    EXPECT_NEAR(hm.front(), 0.08, 1e-15);
  }
  const auto h7 = tr::windowCoefficients(tr::Window::Hann, 7);
  EXPECT_NEAR(h7[3], 1.0, 1e-15);
  EXPECT_NEAR(h7[1], 0.25, 1e-15);
  EXPECT_EQ(tr::windowCoefficients(tr::Window::Hann, 1), std::vector<double>{1.0});
}

TEST(RangeFft, ProfileNormalisationToneOnBin) {
  const int N = 256;
  for (tr::Window w : {tr::Window::Rect, tr::Window::Hann, tr::Window::Hamming, tr::Window::Blackman}) {
    tr::RangeFftParams p;
    p.window = w;
    p.zero_pad = 4;
    const int bin = 100;  // of nfft = 1024
    const cd a(0.6, -0.3);
    const tr::IfCube cube = toneCube(N, 3, 2, {{bin / 1024.0, a}}, 0.0);
    int nfft = 0;
    const auto prof = tr::rangeProfile(cube, p, &nfft);
    ASSERT_EQ(nfft, 1024);
    EXPECT_NEAR_REL(prof[bin], std::norm(a), 1e-12);
    // Negative frequency lands on nfft - b.
    const tr::IfCube neg = toneCube(N, 1, 1, {{-37 / 1024.0, a}}, 0.0);
    const auto pn = tr::rangeProfile(neg, p);
    EXPECT_NEAR_REL(pn[1024 - 37], std::norm(a), 1e-12);
  }
  tr::RangeFftParams p;
  p.zero_pad = 3;
  int nfft = 0;
  tr::rangeProfile(toneCube(100, 1, 1, {{0.1, {1, 0}}}, 0.0), p, &nfft);
  EXPECT_EQ(nfft, 512);  // 300 -> next power of two
}

TEST(RangeFft, FftPointsFindsSeparatedTones) {
  const int N = 256;
  const std::vector<std::pair<double, cd>> tones = {{0.05, {1.0, 0.0}}, {0.2, {0.0, 0.5}}, {-0.3, {0.3, 0.3}}};
  // Noise floor per bin 1e-2 * 1.5 / N = 6e-5: Hann sidelobes of the strongest tone (-31 dB) stay
  // below median + 15 dB, the weakest tone (0.18) is 35 dB above it.
  const tr::IfCube cube = toneCube(N, 12, 2, tones, 1e-2);
  tr::RangeFftParams p;
  p.chirps_used = 2;
  const auto pts = tr::fftPoints(cube, p);
  ASSERT_GE(pts.size(), 3u);
  for (const auto& [f, a] : tones) {
    bool ok = false;
    for (const auto& q : pts)
      if (std::abs(q.freq - f) < 0.05 / N) {  // parabolic refinement on log power (Hann): < 0.05 bin
        ok = true;
        EXPECT_EQ(q.amplitude.size(), 24);
        EXPECT_EQ(q.radius, 1.0);
        EXPECT_NEAR_DB(q.power(), std::norm(a), 1.6);  // Hann scalloping <= 1.42 dB
      }
    EXPECT_TRUE(ok) << "tone at " << f << " not found";
  }
  // Only the three tones exceed the threshold.
  EXPECT_EQ(pts.size(), 3u);
  // Sorted by power, strongest first.
  EXPECT_NEAR(pts[0].freq, 0.05, 0.05 / N);
}

TEST(RangeFft, InvalidParametersThrow) {
  const tr::IfCube cube = toneCube(32, 2, 2, {{0.1, {1, 0}}}, 0.0);
  tr::RangeFftParams p;
  p.zero_pad = 0;
  EXPECT_THROW(tr::rangeProfile(cube, p), std::invalid_argument);
  p.zero_pad = 65;
  EXPECT_THROW(tr::rangeProfile(cube, p), std::invalid_argument);
  p = {};
  p.chirps_used = 3;
  EXPECT_THROW(tr::fftPoints(cube, p), std::invalid_argument);
  p.chirps_used = 0;
  EXPECT_THROW(tr::fftPoints(cube, p), std::invalid_argument);
  EXPECT_THROW(tr::windowCoefficients(tr::Window::Hann, 0), std::invalid_argument);
  tr::IfCube bad = cube;
  bad.data.pop_back();
  EXPECT_THROW(tr::rangeProfile(bad, {}), std::invalid_argument);
}
