#pragma once
// x[n] += start * step^n * step2^(n(n-1)/2) for n < count: a tone with a linear frequency ramp
// (quadratic phase) by recurrence, shared by the slant and fsk IF synthesis. Real arithmetic: the
// same products and sums as std::complex operator* (ac - bd, ad + bc) without the __muldc3 call
// GCC emits for it (no -ffast-math); the operands are finite, so the result is bit-identical.
#include <complex>

namespace tagforge::readout {

inline void addQuadraticPhasor(std::complex<double>* x, int count, std::complex<double> start,
                               std::complex<double> step, std::complex<double> step2) {
  double pr = start.real(), pi = start.imag(), sr = step.real(), si = step.imag();
  const double s2r = step2.real(), s2i = step2.imag();
  for (int n = 0; n < count; ++n) {
    x[n] = std::complex<double>(x[n].real() + pr, x[n].imag() + pi);
    const double npr = pr * sr - pi * si, npi = pr * si + pi * sr;
    pr = npr;
    pi = npi;
    const double nsr = sr * s2r - si * s2i, nsi = sr * s2i + si * s2r;
    sr = nsr;
    si = nsi;
  }
}

}  // namespace tagforge::readout
