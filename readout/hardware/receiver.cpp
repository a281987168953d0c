// Receiver chain models (parameter table and formulas in receiver.h).
#include "readout/hardware/receiver.h"

#include <algorithm>
#include <cmath>

#include "core/units.h"
#include "readout/radar.h"

namespace tagforge::readout::hardware {

namespace {



// prod_k (-p_k) / (s - p_k), the unit-corner Butterworth low-pass at normalized s.
cd butterworthLowPass(cd s, int n) {
  cd h = 1.0;
  for (int k = 1; k <= n; ++k) {
    const cd p = std::polar(1.0, kPi * (2.0 * k + n - 1.0) / (2.0 * n));
    h *= -p / (s - p);
  }
  return h;
}

}  // namespace

cd IfFilter::response(double f) const {
  const double fa = std::abs(f);
  cd h = 1.0;
  if (lpf_corner_hz > 0.0) h *= butterworthLowPass(cd(0.0, fa / lpf_corner_hz), lpf_order);
  if (hpf_corner_hz > 0.0) {
    if (fa == 0.0) return 0.0;
    h *= butterworthLowPass(1.0 / cd(0.0, fa / hpf_corner_hz), hpf_order);
  }
  return f < 0.0 ? std::conj(h) : h;
}

int Adc::apply(cd* x, int n) const {
  if (bits <= 0) return 0;
  const double step = 2.0 * full_scale / std::ldexp(1.0, bits);
  const double top = full_scale - 0.5 * step;
  int clipped = 0;
  auto q = [&](double v) {
    if (v > full_scale || v < -full_scale) ++clipped;
    const double r = (std::floor(v / step) + 0.5) * step;  // mid-rise
    return std::clamp(r, -top, top);
  };
  for (int i = 0; i < n; ++i) x[i] = cd(q(x[i].real()), q(x[i].imag()));
  return clipped;
}

cd IqImbalance::mu() const { return 0.5 * (1.0 + gain * std::polar(1.0, -phase)); }
cd IqImbalance::nu() const { return 0.5 * (1.0 - gain * std::polar(1.0, phase)); }
double IqImbalance::imageRejection() const { return std::norm(mu()) / std::max(std::norm(nu()), 1e-300); }

void IqImbalance::apply(cd* x, int n) const {
  const cd m = mu(), v = nu();
  for (int i = 0; i < n; ++i) x[i] = m * x[i] + v * std::conj(x[i]);
}

double thermalNoisePower(double t, double b, double f) { return kBoltzmann * t * b * f; }

}  // namespace tagforge::readout::hardware
