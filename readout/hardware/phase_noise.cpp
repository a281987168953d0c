// Synthesizer phase noise with range correlation (formulas in phase_noise.h).
#include "readout/hardware/phase_noise.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include <fftw3.h>

#include "core/error.h"
#include "core/units.h"
#include "readout/hardware/fftw_lock.h"

namespace tagforge::readout::hardware {

double PhaseNoiseMask::ssb(double f) const {
  TF_CHECK(!points.empty());
  f = std::abs(f);
  if (f <= points.front().first) return std::pow(10.0, points.front().second / 10.0);
  if (f >= points.back().first) return std::pow(10.0, points.back().second / 10.0);
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (f <= points[i].first) {
      const double x0 = std::log10(points[i - 1].first), x1 = std::log10(points[i].first);
      const double w = (std::log10(f) - x0) / (x1 - x0);
      return std::pow(10.0, ((1 - w) * points[i - 1].second + w * points[i].second) / 10.0);
    }
  }
  return std::pow(10.0, points.back().second / 10.0);
}

double residualPhaseVariance(const PhaseNoiseMask& mask, double tau, double f_lo, double f_hi) {
  TF_CHECK(f_lo > 0.0 && f_hi > f_lo);
  // Integrate in u = ln f: int g(f) df = int g(e^u) e^u du, midpoint rule on 4000 cells.
  const int n = 4000;
  const double u0 = std::log(f_lo), du = (std::log(f_hi) - u0) / n;
  double acc = 0.0;
  for (int i = 0; i < n; ++i) {
    const double f = std::exp(u0 + (i + 0.5) * du);
    const double s = std::sin(kPi * f * tau);
    acc += 2.0 * mask.ssb(f) * 4.0 * s * s * f * du;
  }
  return acc;
}

PhaseNoiseGenerator::PhaseNoiseGenerator(PhaseNoiseMask mask, int samples, double dt)
    : mask_(std::move(mask)), n_(samples), dt_(dt) {
  TF_CHECK(samples >= 1 && dt > 0.0);
  nfft_ = 1;
  while (nfft_ < 2 * samples) nfft_ *= 2;
  const double df = 1.0 / (nfft_ * dt_);
  sigma_.assign(std::size_t(nfft_), 0.0);
  omega_.assign(std::size_t(nfft_), 0.0);
  for (int k = 1; k < nfft_; ++k) {
    const int kk = k <= nfft_ / 2 ? k : k - nfft_;
    const double f = kk * df;
    omega_[std::size_t(k)] = 2.0 * kPi * f;
    if (k == nfft_ / 2) continue;  // Nyquist bin left empty (keeps the spectrum Hermitian)
    sigma_[std::size_t(k)] = std::sqrt(0.5 * mask_.ssb(f) * df);
  }
}

void PhaseNoiseGenerator::draw(std::mt19937_64& rng, PhaseNoiseRealization& out) const {
  const std::size_t nf = std::size_t(nfft_);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<std::complex<double>> c(nf, 0.0);
  for (int k = 1; k < nfft_ / 2; ++k) {
    const double s = sigma_[std::size_t(k)];
    const std::complex<double> v(s * g(rng), s * g(rng));
    c[std::size_t(k)] = v;
    c[nf - std::size_t(k)] = std::conj(v);
  }
  fftw_complex* buf = fftw_alloc_complex(nf);
  if (!buf) throw std::bad_alloc();
  fftw_plan plan;
  {
    std::lock_guard<std::mutex> lock(fftwPlannerMutex());
    plan = fftw_plan_dft_1d(nfft_, buf, buf, FFTW_BACKWARD, FFTW_ESTIMATE);
  }
  auto* b = reinterpret_cast<std::complex<double>*>(buf);
  std::vector<double>* dst[3] = {&out.d1, &out.d2, &out.d3};
  for (int order = 1; order <= 3; ++order) {
    for (std::size_t k = 0; k < nf; ++k) b[k] = c[k] * std::pow(std::complex<double>(0.0, omega_[k]), order);
    fftw_execute(plan);
    std::vector<double>& d = *dst[order - 1];
    d.resize(std::size_t(n_));
    for (int i = 0; i < n_; ++i) d[std::size_t(i)] = b[i].real();
  }
  {
    std::lock_guard<std::mutex> lock(fftwPlannerMutex());
    fftw_destroy_plan(plan);
  }
  fftw_free(buf);
}

}  // namespace tagforge::readout::hardware
