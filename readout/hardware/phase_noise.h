#pragma once
// Synthesizer phase noise from an L(f) mask, with its range correlation (engine-neutral).
//
// | key (JSON "impairments.phase_noise") | unit   | default (ti-iwr1443)                    | valid range | source |
// |------------|--------|-----------------------------------------|-------------|--------|
// | mask       | [Hz, dBc/Hz] pairs | [[10 kHz, -82], [100 kHz, -86], [1 MHz, -93], [10 MHz, -118]] | 1..32 pairs, offsets increasing in (0, 1 GHz], L in [-200, -20] dBc/Hz | 1 MHz point: IWR1443 datasheet SWRS211, RF specification, "phase noise at 1 MHz offset, 77-81 GHz: -93 dBc/Hz"; the in-loop shoulder and the -20 dB/dec fall beyond the ~1 MHz PLL bandwidth are the usual fractional-N shape (TI SWRA553-class app notes; assumed) |
//
// Model. L(f) (single-sideband, 1/Hz) interpolates the mask linearly in (log f, dB), flat beyond
// its ends. The LO phase phi(t) is a stationary Gaussian process with one-sided PSD S_phi = 2 L(f).
// FMCW de-chirping mixes the echo, delayed by tau, with the LO: the IF carries the residual phase
//   dphi(t) = phi(t) - phi(t - tau),   S_dphi(f) = 4 sin^2(pi f tau) S_phi(f)     (range correlation)
// (Budge & Burt, "Range correlation effects in radars", IEEE Radar Conf. 1993), so
//   var(dphi) = 2 int_{f_lo}^{f_hi} L(f) 4 sin^2(pi f tau) df             (residualPhaseVariance)
// Realization: per chirp, the spectrum c_k (E|c_k|^2 = L(f_k) df, Hermitian, |f_k| <= f_s/2: the
// receiver's anti-alias filter removes the rest) is drawn on a grid of 2N bins and the first
// three derivatives of phi come from three inverse FFTs; for any delay tau
//   dphi(t_n) = tau phi'(t_n) - tau^2/2 phi''(t_n) + tau^3/6 phi'''(t_n)
// (Taylor in tau; the next term is (2 pi f tau)^4 / 24 of the spectrum, < 1 % of dphi for
// |f tau| < 0.1, i.e. every range a 79 GHz radar reads with f_s <= 10 MHz). One realization
// serves every scatterer and channel of a chirp (a common LO), so the correlation between
// scatterers at different ranges is exact.
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

namespace tagforge::readout::hardware {

struct PhaseNoiseMask {
  std::vector<std::pair<double, double>> points;  // (offset Hz, L dBc/Hz), offsets increasing
  double ssb(double f_hz) const;                  // L(f), linear (1/Hz)
};

// 2 int L(f) 4 sin^2(pi f tau) df over [f_lo, f_hi] (rad^2), by log-spaced quadrature.
double residualPhaseVariance(const PhaseNoiseMask& mask, double tau_s, double f_lo_hz, double f_hi_hz);

struct PhaseNoiseRealization {
  std::vector<double> d1, d2, d3;  // phi', phi'', phi''' at t_n = n dt (rad/s^k)
  // phi(t_n) - phi(t_n - tau), rad.
  double residual(int n, double tau_s) const {
    const std::size_t i = std::size_t(n);
    return tau_s * (d1[i] - 0.5 * tau_s * (d2[i] - tau_s * d3[i] / 3.0));
  }
};

class PhaseNoiseGenerator {
 public:
  PhaseNoiseGenerator(PhaseNoiseMask mask, int samples, double dt_s);
  // One chirp's realization (samples values), from rng.
  void draw(std::mt19937_64& rng, PhaseNoiseRealization& out) const;
  int samples() const { return n_; }

 private:
  PhaseNoiseMask mask_;
  int n_ = 0, nfft_ = 0;
  double dt_ = 0.0;
  std::vector<double> sigma_;  // per bin k in [0, nfft): sqrt(L(|f_k|) df / 2) per real/imag part
  std::vector<double> omega_;  // 2 pi f_k
};

}  // namespace tagforge::readout::hardware
