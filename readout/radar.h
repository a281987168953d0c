#pragma once
// FMCW radar parameters, presets and the link budget (MilliSign Eq. 1, 2, 12).
//
// | key (JSON)          | field              | unit | default (ti-iwr1443)   | valid range          |
// |---------------------|--------------------|------|------------------------|----------------------|
// | preset              | -                  | -    | none (all keys needed) | "ti-iwr1443"         |
// | center_frequency    | center_freq_hz     | Hz   | 79 GHz                 | [1 GHz, 1000 GHz]    |
// | bandwidth           | bandwidth_hz       | Hz   | 4 GHz                  | (0, 0.5 f_c]         |
// | chirp_duration      | chirp_duration_s   | s    | 110 us                 | (0, 10 ms]           |
// | sample_rate         | sample_rate_hz     | Hz   | 512 / 110 us = 4.6545 MHz (complex) | (0, 1 GHz] |
// | samples             | samples            | -    | 512 (complex, per chirp) | 1 .. 65536         |
// | chirps              | chirps             | -    | 32 (MilliSign N = 32)  | 1 .. 65536           |
// | chirps_integrated   | chirps_integrated  | -    | 1                      | 1 .. chirps          |
// | tx_power            | tx_power_w         | W    | 12 dBm                 | (0, 100 W]           |
// | antenna.peak_gain   | antenna.peak_gain  | -    | 10.5 dBi               | [0 dBi, 60 dBi]      |
// | antenna.beamwidth_e | antenna.beamwidth_e| rad  | 28 deg (3-dB, elevation) | (0, 180 deg]       |
// | antenna.beamwidth_h | antenna.beamwidth_h| rad  | 56 deg (3-dB, azimuth) | (0, 180 deg]         |
// | noise_figure        | noise_figure       | -    | 15 dB                  | [0 dB, 40 dB]        |
// | noise_bandwidth     | noise_bandwidth_hz | Hz   | = sample_rate          | (0, 1 GHz]           |
// | min_detectable_power| min_detectable_power_w | W | none (noise model)    | > 0; replaces SNR model |
// | temperature         | temperature_k      | K    | 290 (T0)               | (0, 1000]            |
// | losses              | losses             | -    | 0 dB                   | [0 dB, 60 dB]        | system/implementation losses
// | chirp_interval      | chirp_interval_s   | s    | 200 us                 | [chirp_duration, 1 s]| start-to-start, one TX chirp to the next |
// | mimo.tx             | mimo.tx            | lambda/2 | [[0,0],[2,1],[4,0]] | 1..16 [h, e] pairs  | TX phase centres (h: azimuth axis, e: elevation axis) |
// | mimo.rx             | mimo.rx            | lambda/2 | [[0,0],[1,0],[2,0],[3,0]] | 1..16 pairs   | RX phase centres |
//
// Presets: "ti-iwr1443" (below) and "generic" (a generic single-TX FMCW radar: 77 GHz,
// 1 GHz sweep over 50 us, 256 complex samples at 5.12 Msps (38.4 m unaliased), 64 chirps at
// 60 us, 1 TX x 4 RX (lambda/2), 10 dBm, 12 dBi, 30 x 60 deg beams, NF 12 dB; an illustrative
// configuration, not a product).
//
// MIMO (TDM): in chirp loop k the transmitters fire in turn, TX t at
// t = (k n_tx + t) chirp_interval; the virtual channel (t, r) has its phase centre at
// (tx_t + rx_r) lambda/2 in the radar's (h, e) plane (both elements counted once: the two-way
// phase is that of a monostatic element at the midpoint, doubled), ordered t-major. The
// ti-iwr1443 layout (IWR1443BOOST): TX1 and TX3 2 lambda apart make an 8-element lambda/2 row
// with the 4 RX; TX2 sits lambda/2 higher and one lambda (two elements) along: a second row of
// 4 virtual elements over row positions 2..5, giving elevation (MilliSign Sec. 3.2, 7.2.1).
// The chirp loop takes n_tx chirp intervals (600 us for the preset), a frame `chirps` loops.
//
// Antenna pattern (documented model): Gaussian main beam, identical for Tx and Rx,
//   G_dB(e, h) = G0_dB - 12 ((e / bw_e)^2 + (h / bw_h)^2)
// where e and h are the off-boresight angles in the E plane (elevation) and H plane (azimuth) and
// bw the full 3-dB beamwidths: at e = bw/2 the gain is 3 dB down. The design layer assumes the
// radar's boresight points at the tag (G = G0) unless told otherwise.
//
// Link budget (CONVENTIONS.md, Fields and signals):
//   P_r   = P_t G_t G_r lambda^2 sigma / ((4 pi)^3 r^4)                       (MilliSign Eq. 1)
//   N     = k T0 B_n F                                                        (thermal noise)
//   SNR   = P_r G_p / (N L),  G_p = samples * chirps_integrated, L = losses                  (processing gain:
//           coherent range-FFT gain of the samples of one chirp times coherent integration of
//           chirps_integrated chirps; the default 1 chirp matches a one-shot slant-range readout)
//   r_max = [P_t G_t G_r lambda^2 sigma G_p / ((4 pi)^3 N L SNR_min)]^(1/4)   (Eq. 2 with S_min = N L SNR_min / G_p)
// With min_detectable_power set, S_min is that power (SNR_min, G_p and L are then not used).
// L (default 0 dB) is where a measured calibration goes: the ideal budget above is optimistic
// (no radome, cable, window, beam-shape or Root-MUSIC-vs-FFT losses).
//
// ti-iwr1443 preset (documented assumptions, TI IWR1443 datasheet SWRS211 and the IWR1443BOOST
// EVM user guide; MilliSign Sec. 7.1): 76-81 GHz band, operated at f_c = 79 GHz with a 4 GHz
// sweep over T_c = 110 us (MilliSign); Tx output power 12 dBm (datasheet); Rx noise figure
// 15 dB (datasheet: 15 dB for 76-77 GHz, 16 dB at 77-81 GHz; 15 dB assumed); EVM patch-array
// antenna ~10.5 dBi peak gain with about +-14 deg (elevation) and +-28 deg (azimuth) 3-dB
// half-beamwidths (assumed from the EVM antenna plots); 512 complex ADC samples at
// 512 / 110 us = 4.6545 Msps, so the unaliased (complex IF) range is
// f_s c T_c / (2 B) = 4.6545e6 * 3e8 * 110e-6 / 8e9 = 19.2 m; 32 chirps per frame (MilliSign).
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "readout/hardware/impairments.h"

namespace tagforge::readout {

inline constexpr double kBoltzmann = 1.380649e-23;  // J/K
inline constexpr double kT0 = 290.0;                // K, standard noise temperature

struct AntennaPattern {
  double peak_gain = 1.0;    // linear (not dBi)
  double beamwidth_e = 0.0;  // rad, full 3-dB beamwidth in the E plane (elevation)
  double beamwidth_h = 0.0;  // rad, full 3-dB beamwidth in the H plane (azimuth)
  // Gain (linear) at off-boresight angles e (E plane) and h (H plane), rad.
  double gain(double off_e, double off_h) const;
};

struct VirtualElement {
  int tx = 0, rx = 0;
  double h = 0.0, e = 0.0;  // phase centre tx + rx, in the radar's (h, e) plane, m (lambda/2 units * lambda/2)
};

struct MimoLayout {
  std::vector<std::array<double, 2>> tx;  // [h, e] in units of lambda/2
  std::vector<std::array<double, 2>> rx;
};

struct RadarParams {
  std::string name;  // preset name or "custom"
  double center_freq_hz = 0.0;
  double bandwidth_hz = 0.0;
  double chirp_duration_s = 0.0;
  double sample_rate_hz = 0.0;  // complex samples per second
  int samples = 0;              // complex ADC samples per chirp
  int chirps = 1;               // chirps per frame
  int chirps_integrated = 1;    // chirps summed coherently for detection
  double tx_power_w = 0.0;
  AntennaPattern antenna;
  double noise_figure = 1.0;    // linear (not dB)
  double noise_bandwidth_hz = 0.0;
  double temperature_k = kT0;
  double losses = 1.0;          // linear (not dB), >= 1
  std::optional<double> min_detectable_power_w;
  double chirp_interval_s = 0.0;  // start-to-start of consecutive (TDM) chirps
  MimoLayout mimo;
  // Hardware impairments (readout/hardware/impairments.h). A default RadarParams and the JSON
  // value "impairments": "none" are the ideal chain; the "ti-iwr1443" preset carries the
  // calibrated defaults (docs/readout.md, error budget).
  hardware::Impairments impairments;

  double wavelength() const;            // c / f_c
  double rangeResolution() const;       // c / (2 B)
  double maxUnaliasedRange() const;     // f_s c T_c / (2 B) (complex sampling)
  double processingGain() const;        // samples * chirps_integrated (linear)
  double chirpSlope() const;            // B / T_c, Hz/s
  // Range (m) of a normalised IF frequency (cycles/sample) for this radar's IF sign convention
  // (the IF is the stop-and-go response e^{-j 2 pi f(t) d / c}: range maps to negative
  // frequency), wrapped into [0, maxUnaliasedRange()).
  double rangeOfFreq(double freq_cycles_per_sample) const;
  double freqOfRange(double range_m) const;  // inverse, wrapped into [-0.5, 0.5)
  std::vector<VirtualElement> virtualArray() const;  // t-major: channel = t * n_rx + r
  int txCount() const { return static_cast<int>(mimo.tx.size()); }
  int rxCount() const { return static_cast<int>(mimo.rx.size()); }
};

// The ti-iwr1443 preset's calibrated impairments (docs/readout.md).
hardware::Impairments iwr1443Impairments();
// The radar with every impairment off (the ideal chain).
RadarParams idealRadar(RadarParams p);

// The antenna model used by synthesis and link budgets: the "antenna" keys with the impairment
// block's pattern (patch array) when enabled, else the ideal Gaussian.
hardware::AntennaModel antennaModel(const RadarParams& radar);
// Total extra loss of the impaired budget (linear >= 1): radome x implementation, and the noise
// figure excess of the receiver block over the radar's "noise_figure".
double impairmentLoss(const RadarParams& radar);
// The noise figure the synthesis uses (the receiver block's when enabled).
double effectiveNoiseFigure(const RadarParams& radar);

// Known presets: "ti-iwr1443", "generic". Throws std::invalid_argument for an unknown name (the message
// lists the known ones).
RadarParams radarPreset(const std::string& name);
std::vector<std::string> radarPresetNames();

// A radar JSON object: {"preset": NAME, ...overrides} or every key of the table. Unknown keys
// are rejected (InputError with their pointer).
RadarParams parseRadar(ObjectReader& r);
// The radar as JSON (SI numbers), for design outputs.
Json radarJson(const RadarParams& p);

// The impaired link budget at a pose (the pattern toward the target, the impairment losses, the
// receiver's noise figure): P_r G_p / (N L L_imp), gains from antennaModel at the target's
// off-boresight direction u = (u_h, u_e, u_b) in the radar frame. With impairments "none" and
// u = boresight this is snr() with the peak gain.
double impairedSnr(const RadarParams& radar, double sigma_m2, double r_m, double u_h, double u_e, double u_b);
// The paper's coding-peak SNR (mu1 - mu0)^2 / sigma^2 (readout/slant/slant.h) predicted from the
// per-column link-budget SNR of one bit (snr_budget = P_r,bit G_p / N, linear; G_p = samples),
// the C = channels x chirps columns the amplitudes are fitted over, and the relative spread rho
// of the coding peaks' true amplitudes (pattern, CR-to-CR and bit-to-bit differences):
//   mu1 = |A|, mu0 ~ |A| / sqrt(snr_budget) (noise roots' LS amplitude), sigma^2 = sigma_th^2 + (rho mu1)^2,
//   sigma_th^2 = |A|^2 / (2 C snr_budget)  (the amplitude of a mean over C columns, in-phase noise),
//   SNR_coding = (1 - snr_budget^-1/2)^2 / (1 / (2 C snr_budget) + rho^2)      (docs/readout.md, "One SNR").
double codingSnrFromBudget(double snr_budget, double columns, double rho);

// MilliSign Eq. 1 (W). gain_tx, gain_rx linear; sigma m^2; r m.
double receivedPower(const RadarParams& radar, double sigma_m2, double r_m, double gain_tx, double gain_rx);
// k T B_n F (W).
double noisePower(const RadarParams& radar);
// SNR after processing gain and losses (linear): P_r G_p / (N L); with min_detectable_power set, P_r / S_min.
double snr(const RadarParams& radar, double sigma_m2, double r_m, double gain_tx, double gain_rx);
// The minimum detectable power for an SNR threshold (linear): N L SNR_min / G_p, or
// min_detectable_power when set.
double minDetectablePower(const RadarParams& radar, double snr_threshold);
// Eq. 2: the range at which snr() equals snr_threshold (linear).
double maxRange(const RadarParams& radar, double sigma_m2, double snr_threshold, double gain_tx, double gain_rx);
// Eq. 2 solved for sigma: the RCS needed to reach snr_threshold at r_m.
double requiredRcs(const RadarParams& radar, double r_m, double snr_threshold, double gain_tx, double gain_rx);

inline double toDb(double linear) { return 10.0 * std::log10(linear); }
inline double fromDb(double db) { return std::pow(10.0, db / 10.0); }

}  // namespace tagforge::readout
