#pragma once
// Receiver chain of an FMCW radar (engine-neutral: acts on complex IF tones and sample buffers).
//
// | key (JSON "impairments.receiver") | unit | default (ti-iwr1443) | valid range | source |
// |-----------------|------|----------------------|-------------|--------|
// | noise_figure    | dB   | 16 dB                | [0, 40] dB  | IWR1443 datasheet SWRS211: NF 15 dB (76-77 GHz), 16 dB (77-81 GHz); the preset runs at 77-81 GHz |
// | hpf_corner      | Hz   | 175 kHz              | [0, 10 MHz] (0: none) | SWRS211: IF high-pass corner options 175/235/350/700 kHz (first order) |
// | hpf_order       | -    | 1                    | 1 .. 8      | SWRS211 (first-order HPF1) |
// | lpf_corner      | Hz   | 15 MHz               | [0, 1 GHz] (0: none) | SWRS211: IF bandwidth 15 MHz |
// | lpf_order       | -    | 4                    | 1 .. 8      | assumed (Butterworth anti-alias) |
// | adc_bits        | -    | 12                   | 2 .. 24 (0: no quantization) | SWRS211: 12-bit delta-sigma ADC |
// | adc_headroom    | dB   | 40 dB                | [0, 120] dB | full scale (per I/Q rail, peak) over the thermal-noise rms per rail; assumed: TI's RX gain (24-48 dB) is set so that noise spans a few LSB and near targets do not clip |
// | iq_gain         | dB   | 0.1 dB               | [-6, 6] dB  | residual after TI's IQ-mismatch calibration, image rejection ~40 dB (assumed; SWRA5xx-class app notes give 30-45 dB) |
// | iq_phase        | deg  | 1 deg                | [-30, 30] deg | as iq_gain |
// | dc_offset       | dB   | -10 dB               | [-200, 40] dB | per-rail DC over the thermal-noise rms per rail (assumed; removed by any DC/range-0 gate) |
//
// Models:
//   IF filter: Butterworth, H(f) = H_hp(f) H_lp(f), H_lp(j W) = prod_k (-p_k)/(j W - p_k),
//     W = f / f_lp, p_k = exp(j pi (2k + n - 1) / (2n)); H_hp the same with j W -> 1/(j W), W = f / f_hp.
//     Applied per tone at its physical beat frequency |f_b| (a tone at -f_b gets conj(H(f_b))).
//   ADC: each rail clipped to +-full_scale and rounded to 2 full_scale / 2^bits steps (mid-rise).
//   IQ imbalance (Q rail gain g, phase error e): y = mu x + nu conj(x),
//     mu = (1 + g e^{-j e}) / 2, nu = (1 - g e^{+j e}) / 2; image rejection |mu|^2 / |nu|^2.
//   DC offset: y += d (1 + j).
//   Noise: thermal k T B_n F per complex sample (F the noise figure).
#include <complex>

namespace tagforge::readout::hardware {

using cd = std::complex<double>;

struct IfFilter {
  double hpf_corner_hz = 0.0;  // 0: no high-pass
  int hpf_order = 1;
  double lpf_corner_hz = 0.0;  // 0: no low-pass
  int lpf_order = 4;
  // Complex response at a beat frequency f (Hz, sign as in the sampled IF).
  cd response(double f_hz) const;
};

struct Adc {
  int bits = 0;              // 0: no quantization or clipping
  double full_scale = 0.0;   // per rail, same unit as the samples (sqrt(W))
  // Clips and quantizes n samples in place; returns the number of clipped rails.
  int apply(cd* x, int n) const;
};

struct IqImbalance {
  double gain = 1.0;   // Q rail over I rail, linear amplitude
  double phase = 0.0;  // rad
  cd mu() const;
  cd nu() const;
  double imageRejection() const;  // |mu|^2 / |nu|^2 (linear)
  void apply(cd* x, int n) const;
};

// k T B F (W).
double thermalNoisePower(double temperature_k, double bandwidth_hz, double noise_figure);

}  // namespace tagforge::readout::hardware
