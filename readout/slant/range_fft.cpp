#include "readout/slant/range_fft.h"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

namespace tagforge::readout {

namespace {

std::mutex& plannerMutex() {
  static std::mutex m;
  return m;
}

void validate(const IfCube& cube, const RangeFftParams& params) {
  if (cube.samples < 1 || cube.channels < 1 || cube.chirps < 1)
    throw std::invalid_argument("range_fft: IfCube needs samples, channels, chirps >= 1 (got " +
                                std::to_string(cube.samples) + ", " + std::to_string(cube.channels) + ", " +
                                std::to_string(cube.chirps) + ")");
  if (cube.data.size() != std::size_t(cube.samples) * std::size_t(cube.channels) * std::size_t(cube.chirps))
    throw std::invalid_argument("range_fft: IfCube data size " + std::to_string(cube.data.size()) +
                                " != samples * channels * chirps");
  if (params.zero_pad < 1 || params.zero_pad > 64)
    throw std::invalid_argument("range_fft: zero_pad must be in 1 .. 64, got " + std::to_string(params.zero_pad));
  if (params.chirps_used < 1 || params.chirps_used > cube.chirps)
    throw std::invalid_argument("range_fft: chirps_used must be in 1 .. chirps = " + std::to_string(cube.chirps) +
                                ", got " + std::to_string(params.chirps_used));
  if (!std::isfinite(params.threshold_db))
    throw std::invalid_argument("range_fft: threshold_db must be finite");
}

int fftSize(const IfCube& cube, const RangeFftParams& params) {
  const long want = long(params.zero_pad) * long(cube.samples);
  long n = 1;
  while (n < want) n *= 2;
  return int(n);
}

// Windowed, zero-padded FFT of every sequence, each scaled by 1 / (coherent gain). Returns the
// spectra, sequence s at [s * nfft, (s + 1) * nfft).
std::vector<cd> spectra(const IfCube& cube, const RangeFftParams& params, int nfft) {
  const int N = cube.samples;
  const int S = cube.sequences();
  const std::vector<double> w = windowCoefficients(params.window, N);
  double gain = 0.0;
  for (double v : w) gain += v;
  if (!(gain > 0.0)) throw std::invalid_argument("range_fft: window has zero coherent gain");
  const double inv = 1.0 / gain;

  fftw_complex* buf = fftw_alloc_complex(std::size_t(S) * std::size_t(nfft));
  if (!buf) throw std::bad_alloc();
  fftw_plan plan;
  {
    std::lock_guard<std::mutex> lock(plannerMutex());
    int n[1] = {nfft};
    plan = fftw_plan_many_dft(1, n, S, buf, nullptr, 1, nfft, buf, nullptr, 1, nfft, FFTW_FORWARD, FFTW_ESTIMATE);
  }
  cd* B = reinterpret_cast<cd*>(buf);
  for (int s = 0; s < S; ++s) {
    const cd* x = cube.data.data() + std::size_t(s) * std::size_t(N);
    cd* y = B + std::size_t(s) * std::size_t(nfft);
    for (int n = 0; n < N; ++n) y[n] = x[n] * (w[std::size_t(n)] * inv);
    std::fill(y + N, y + nfft, cd(0.0, 0.0));
  }
  fftw_execute(plan);
  {
    std::lock_guard<std::mutex> lock(plannerMutex());
    fftw_destroy_plan(plan);
  }
  std::vector<cd> out(B, B + std::size_t(S) * std::size_t(nfft));
  fftw_free(buf);
  return out;
}

std::vector<double> meanPower(const std::vector<cd>& Y, int S, int nfft) {
  std::vector<double> p(std::size_t(nfft), 0.0);
  for (int s = 0; s < S; ++s)
    for (int b = 0; b < nfft; ++b) p[std::size_t(b)] += std::norm(Y[std::size_t(s) * std::size_t(nfft) + std::size_t(b)]);
  for (double& v : p) v /= double(S);
  return p;
}

}  // namespace

std::vector<double> windowCoefficients(Window w, int n) {
  if (n < 1) throw std::invalid_argument("windowCoefficients: n must be >= 1, got " + std::to_string(n));
  std::vector<double> c(std::size_t(n), 1.0);
  if (n == 1 || w == Window::Rect) return c;
  const double twoPi = 2.0 * std::numbers::pi;
  for (int i = 0; i < n; ++i) {
    // Symmetric: evaluate the half that is closer to its end and mirror, so c[i] == c[n-1-i] exactly.
    const int k = std::min(i, n - 1 - i);
    const double t = twoPi * double(k) / double(n - 1);
    double v = 1.0;
    switch (w) {
      case Window::Rect: v = 1.0; break;
      case Window::Hann: v = 0.5 - 0.5 * std::cos(t); break;
      case Window::Hamming: v = 0.54 - 0.46 * std::cos(t); break;
      case Window::Blackman: v = 0.42 - 0.5 * std::cos(t) + 0.08 * std::cos(2.0 * t); break;
    }
    c[std::size_t(i)] = std::max(v, 0.0);  // Blackman's endpoints are -1.4e-17 in floating point
  }
  return c;
}

std::vector<double> rangeProfile(const IfCube& cube, const RangeFftParams& params, int* nfft) {
  validate(cube, params);
  const int L = fftSize(cube, params);
  if (nfft) *nfft = L;
  const std::vector<cd> Y = spectra(cube, params, L);
  return meanPower(Y, cube.sequences(), L);
}

std::vector<SpectralPoint> fftPoints(const IfCube& cube, const RangeFftParams& params) {
  validate(cube, params);
  const int L = fftSize(cube, params);
  const int S = cube.sequences();
  const std::vector<cd> Y = spectra(cube, params, L);
  const std::vector<double> prof = meanPower(Y, S, L);

  std::vector<double> sorted = prof;
  auto mid = sorted.begin() + std::ptrdiff_t(sorted.size() / 2);
  std::nth_element(sorted.begin(), mid, sorted.end());
  const double median = *mid;
  const double thr = median * std::pow(10.0, params.threshold_db / 10.0);

  const int cols = params.chirps_used * cube.channels;
  std::vector<SpectralPoint> out;
  for (int b = 0; b < L; ++b) {
    const double v = prof[std::size_t(b)];
    const double vm = prof[std::size_t((b - 1 + L) % L)], vp = prof[std::size_t((b + 1) % L)];
    if (!(v > thr) || !(v >= vm) || !(v > vp)) continue;
    double delta = 0.0;
    if (vm > 0.0 && vp > 0.0) {
      const double lm = std::log(vm), l0 = std::log(v), lp = std::log(vp);
      const double den = lm - 2.0 * l0 + lp;
      if (den < 0.0) delta = std::clamp(0.5 * (lm - lp) / den, -0.5, 0.5);
    }
    SpectralPoint sp;
    double f = (double(b) + delta) / double(L);
    f -= std::floor(f + 0.5);
    if (f >= 0.5) f -= 1.0;
    sp.freq = f;
    sp.radius = 1.0;
    sp.amplitude.resize(cols);
    for (int c = 0; c < cols; ++c) sp.amplitude(c) = Y[std::size_t(c) * std::size_t(L) + std::size_t(b)];
    out.push_back(std::move(sp));
  }
  std::sort(out.begin(), out.end(), [](const SpectralPoint& x, const SpectralPoint& y) { return x.power() > y.power(); });
  return out;
}

}  // namespace tagforge::readout
