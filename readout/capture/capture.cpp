// Capture cubes <-> the engines' frames (conventions in capture.h).
#include "readout/capture/capture.h"

#include <fftw3.h>

#include <mutex>

#include "core/error.h"

namespace tagforge::readout {

namespace {

// FFTW's planner is not thread-safe; the capture code plans from one thread at a time.
std::mutex& planMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

void analyticSignal(std::vector<cd>& x) {
  const int n = static_cast<int>(x.size());
  if (n < 2) return;
  fftw_complex* buf = fftw_alloc_complex(std::size_t(n));
  if (!buf) throw std::bad_alloc();
  fftw_plan fwd, inv;
  {
    std::lock_guard<std::mutex> lock(planMutex());
    fwd = fftw_plan_dft_1d(n, buf, buf, FFTW_FORWARD, FFTW_ESTIMATE);
    inv = fftw_plan_dft_1d(n, buf, buf, FFTW_BACKWARD, FFTW_ESTIMATE);
  }
  cd* b = reinterpret_cast<cd*>(buf);
  for (int i = 0; i < n; ++i) b[i] = cd(x[size_t(i)].real(), 0.0);
  fftw_execute(fwd);
  // Bins 1 .. ceil(n/2)-1 doubled, DC (and Nyquist for even n) kept, the rest zeroed; 1/n for the
  // unnormalised inverse.
  const double s = 1.0 / n;
  b[0] *= s;
  for (int i = 1; i < (n + 1) / 2; ++i) b[i] *= 2.0 * s;
  if (n % 2 == 0) b[n / 2] *= s;
  for (int i = n / 2 + 1; i < n; ++i) b[i] = 0.0;
  fftw_execute(inv);
  for (int i = 0; i < n; ++i) x[size_t(i)] = b[i];
  {
    std::lock_guard<std::mutex> lock(planMutex());
    fftw_destroy_plan(fwd);
    fftw_destroy_plan(inv);
  }
  fftw_free(buf);
}

void appendSlantFrame(CaptureCube& cube, const IfCube& frame) {
  if (cube.frames == 0) {
    cube.chirps = frame.chirps;
    cube.channels = frame.channels;
    cube.samples = frame.samples;
  }
  TF_CHECK_EQ(cube.chirps, frame.chirps);
  TF_CHECK_EQ(cube.channels, frame.channels);
  TF_CHECK_EQ(cube.samples, frame.samples);
  const double inv = 1.0 / cube.scale;
  cube.data.reserve(cube.data.size() + frame.data.size());
  // IfCube is [chirp][channel][sample] already: the frame appends in order.
  for (const cd& v : frame.data) {
    const cd w = (cube.if_sign > 0 ? std::conj(v) : v) * inv;
    cube.data.push_back(cf(static_cast<float>(w.real()), static_cast<float>(w.imag())));
  }
  cube.frames++;
}

IfCube slantFrame(const CaptureCube& cube, int f) {
  TF_CHECK(f >= 0 && f < cube.frames);
  IfCube out(cube.samples, cube.channels, cube.chirps);
  std::vector<cd> seq(size_t(cube.samples));
  for (int k = 0; k < cube.chirps; ++k)
    for (int l = 0; l < cube.channels; ++l) {
      const cf* x = &cube.at(f, k, l, 0);
      for (int n = 0; n < cube.samples; ++n) seq[size_t(n)] = cd(x[n].real(), x[n].imag()) * cube.scale;
      int sign = cube.if_sign;
      if (cube.real_sampled) {
        analyticSignal(seq);  // the real IF's positive-frequency half: the TI / TinyRad sign
        sign = +1;
      }
      cd* y = out.seq(l, k);
      for (int n = 0; n < cube.samples; ++n) y[n] = sign > 0 ? std::conj(seq[size_t(n)]) : seq[size_t(n)];
    }
  return out;
}

void appendFskInterrogation(CaptureCube& cube, const std::vector<std::vector<cd>>& iq, int chirps) {
  TF_CHECK(!iq.empty() && chirps > 0);
  const int total = static_cast<int>(iq[0].size());
  TF_CHECK_EQ(total % chirps, 0);
  if (cube.frames == 0) {
    cube.chirps = chirps;
    cube.channels = static_cast<int>(iq.size());
    cube.samples = total / chirps;
  }
  TF_CHECK_EQ(cube.channels, static_cast<int>(iq.size()));
  TF_CHECK_EQ(cube.chirps * cube.samples, total);
  const double inv = 1.0 / cube.scale;
  const std::size_t base = cube.data.size();
  cube.data.resize(base + std::size_t(chirps) * cube.channels * cube.samples);
  cube.frames++;
  const int f = cube.frames - 1;
  for (int l = 0; l < cube.channels; ++l)
    for (int k = 0; k < chirps; ++k)
      for (int n = 0; n < cube.samples; ++n) {
        const cd v = iq[size_t(l)][size_t(k) * size_t(cube.samples) + size_t(n)];
        const cd w = (cube.if_sign < 0 ? std::conj(v) : v) * inv;
        cube.at(f, k, l, n) = cf(static_cast<float>(w.real()), static_cast<float>(w.imag()));
      }
}

std::vector<std::vector<cd>> fskInterrogation(const CaptureCube& cube, int f) {
  TF_CHECK(f >= 0 && f < cube.frames);
  std::vector<std::vector<cd>> out(size_t(cube.channels), std::vector<cd>(size_t(cube.chirps) * size_t(cube.samples)));
  for (int l = 0; l < cube.channels; ++l) {
    std::vector<cd>& y = out[size_t(l)];
    for (int k = 0; k < cube.chirps; ++k)
      for (int n = 0; n < cube.samples; ++n) {
        const cf v = cube.at(f, k, l, n);
        y[size_t(k) * size_t(cube.samples) + size_t(n)] = cd(v.real(), v.imag()) * cube.scale;
      }
    int sign = cube.if_sign;
    if (cube.real_sampled) {
      analyticSignal(y);
      sign = +1;
    }
    if (sign < 0)
      for (cd& v : y) v = std::conj(v);
  }
  return out;
}

}  // namespace tagforge::readout
