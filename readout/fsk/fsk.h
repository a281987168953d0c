#pragma once
// HD-FMCW backscatter ranging of FSK-modulated tags (Hawkeye Sec. 4, OmniScatter's HD-FMCW):
// shared types of the fsk engine. The stages live in one file each:
//   fsk_radar.cpp    presets ("tinyrad", "tinyrad-outdoor") and their JSON overrides
//   fsk_synth.cpp    the periodic interrogation's complex IF (tags, clutter, noise)
//   fsk_impairments.cpp  link loss, room image sources, sheets, the tag oscillator (fsk_impairments.h)
//   fsk_process.cpp  comb analysis: f_m detection, clutter nulling, one period, f_r estimators, CRB, tracking
//   localize.cpp     multilateration (Gauss-Newton / Levenberg-Marquardt) and range + AoA
//
// Signal model. The radar repeats a sawtooth chirp of period T (slope S = B / T) N times; the
// complex IF is sampled at f_s, N_s = T f_s samples per chirp, N N_s in all. A static scatterer at
// range R gives, in every chirp, the tone e^{j 2 pi f_r t} with f_r = 2 R S / c (+ a constant phase):
// the IF is periodic with period T, so its DFT over the interrogation (bins 1/(N T)) has lines only
// on the multiples of 1/T (every N-th bin), under the envelope sinc(pi T (f - f_r)). A tag switching
// between two reflection states s0, s1 with a 50 % square wave at f_m multiplies its echo by
//   g(t) = (s0 + s1)/2 + (s1 - s0) (2/pi) sum_{odd h} sin(2 pi h f_m t) / h,
// so its lines appear at k/T +- h f_m (amplitude |s1 - s0| / (pi h) relative to a unit echo), off
// the clutter comb. Sign convention: this engine uses positive IF frequency for positive range
// (TinyRad's IF), f_r = +2 R S / c.
#include <complex>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/json_reader.h"
#include "readout/fsk/fsk_impairments.h"

namespace tagforge::readout {

using cd = std::complex<double>;

// ---- fsk_radar.cpp
// | key (JSON)       | field           | unit | default (tinyrad)     | valid range               |
// |------------------|-----------------|------|-----------------------|---------------------------|
// | preset           | -               | -    | -                     | "tinyrad" | "tinyrad-outdoor" | "tinyrad-hawkeye" |
// | start_frequency  | f_start_hz      | Hz   | 24.0 GHz              | [1 GHz, 1 THz]            |
// | bandwidth        | bandwidth_hz    | Hz   | 250 MHz               | (0, 10 GHz]               |
// | chirp_period     | period_s        | s    | 32 us (outdoor 8.192 ms, hawkeye 8.191 ms) | (0, 1 s]  |
// | sample_rate      | sample_rate_hz  | Hz   | 1 MHz                 | (0, 1 GHz]; period * rate integer |
// | chirps           | chirps          | -    | 1025 (outdoor 2048)   | 2 .. 1e6                  |
// | tx_power         | tx_power_w      | W    | 8 dBm                 | (0, 10 W]                 |
// | gain_tx, gain_rx | gain_tx, gain_rx| -    | 13 dBi each           | [0, 40] dBi               |
// | noise_figure     | noise_figure    | -    | 12 dB                 | [0, 40] dB                |
// | rx_count         | rx_count        | -    | 1                     | 1 .. 16 (lambda/2 line along the radar's x axis, for AoA) |
// | position         | position        | m    | [0, 0, 0]             | radar's phase centre, world |
// | boresight        | boresight       | -    | [0, 0, 1]             | unit vector, world          |
// | array_axis       | array_axis      | -    | [1, 0, 0]             | unit, normal to boresight   |
// | impairments      | impairments     | -    | "none"                | "none" | "hawkeye" | object (fsk_impairments.h) |
struct FskRadar {
  std::string name = "custom";
  double f_start_hz = 24.0e9;
  double bandwidth_hz = 250e6;
  double period_s = 32e-6;
  double sample_rate_hz = 1e6;
  int chirps = 1025;
  double tx_power_w = 0.0;
  double gain_tx = 1.0, gain_rx = 1.0;  // linear
  double noise_figure = 1.0;            // linear
  double temperature_k = 290.0;
  int rx_count = 1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d boresight = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d array_axis = Eigen::Vector3d::UnitX();
  FskImpairments impairments;  // "none": the ideal chain

  int samplesPerChirp() const;           // N_s = T f_s (rounded; validated integer)
  double slope() const;                  // S = B / T
  double centreFrequency() const;        // f_start + B / 2
  double wavelength() const;             // at the centre frequency
  double rangeOfBeat(double f_hz) const; // R = f c / (2 S)
  double beatOfRange(double r_m) const;
  double maxRange() const;               // complex IF: f_s c / (2 S)
  double maxRangeReal() const;           // real IF (the EVAL-TINYRAD's ADC): f_s c / (4 S), the Nyquist beat
  double idSpacingHz() const;            // 1 / (N T): the spacing of distinguishable f_m values
  double interrogationS() const;         // N T
};

FskRadar fskRadarPreset(const std::string& name);
std::vector<std::string> fskRadarPresetNames();
FskRadar parseFskRadar(ObjectReader& r);

// ---- fsk_synth.cpp
struct FskTag {
  int id = 0;
  double fm_hz = 0.0;             // nominal modulation frequency (the tag ID)
  double ppm = 0.0;               // oscillator offset (parts per million)
  double ppm_per_k = 0.0;         // temperature coefficient
  double delta_t_k = 0.0;         // temperature offset from the calibration point
  cd s0 = 0.0, s1 = 1.0;          // complex scattering amplitudes of the two states (sigma = |s|^2)
  int harmonics = 7;              // odd harmonics of the square wave synthesised (1, 3, ..., harmonics);
                                  // 0: the exact sampled square wave (all harmonics, aliased)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s (constant over the interrogation)
  double delay_offset_m = 0.0;    // the board's range offset (PCB / soldering; Hawkeye Sec. 5)
  cd blockage = 1.0;              // two-way transmission of sheets between radar and tag (T^2)
  double blockage_delay_s = 0.0;  // their two-way excess delay
  double actualFm() const { return fm_hz * (1.0 + 1e-6 * (ppm + ppm_per_k * delta_t_k)); }
};

struct FskClutter {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double rcs_m2 = 1.0;
};

struct FskSynthOptions {
  bool noise = true;
  uint64_t seed = 1;
  double t0 = 0.0;  // s, interrogation start (tag positions are at t = 0)
};

// The interrogation's complex IF, [rx][sample], N N_s samples per receive channel. Amplitudes
// from the radar equation with the radar's gains (sqrt(P_t G_t G_r lambda^2 / (4 pi)^3) / R^2),
// thermal noise k T f_s F per complex sample.
std::vector<std::vector<cd>> synthesizeInterrogation(const FskRadar& radar, const std::vector<FskTag>& tags,
                                                     const std::vector<FskClutter>& clutter,
                                                     const FskSynthOptions& options);

// ---- fsk_process.cpp
enum class FrEstimator { Paper, Refined };

struct FskProcessParams {
  FrEstimator estimator = FrEstimator::Refined;
  int paper_pad = 128;              // the paper's T_pad / T
  bool fm_elimination = true;       // detect f_m on the fly (false: trust the nominal f_m's comb lines)
  bool fm_baseline = false;         // Hawkeye Fig. 20's "without f_m elimination": locate the tag's comb but remove
                                    // the nominal f_m, so an oscillator offset df_m reads as df_m c T / (2 B) of range
  double search_ppm = 1000.0;       // search window around a nominal f_m (ppm of f_m)
  double detect_threshold_db = 12.0; // tag comb power over the median folded power
  double mobile_dispersion_hz = 1.4; // Hawkeye: >= 1.4 Hz spread marks a mobile tag
  int update_periods = 0;           // > 0: track f_r(t) in windows of this many periods
  // The IF was sampled real (one ADC per channel, as the EVAL-TINYRAD's) and made analytic: every
  // tag line then carries f_m + f_r and f_m - f_r equally, so one period holds +f_r and -f_r. The
  // estimator fits both tones (+-f, f in (0, min(f_m, f_s/2 - f_m))) instead of one tone over the
  // whole band, whose peak is +f_r or the mirror f_s - f_r with equal probability.
  bool real_if = false;
};

struct FskTrackPoint {
  double t_s = 0.0;       // window centre
  double range_m = 0.0;
};

struct FskTagEstimate {
  int id = -1;
  double fm_nominal_hz = 0.0;
  double fm_hz = 0.0;         // detected (with its fractional-bin refinement)
  bool detected = false;      // comb above threshold AND a range inside the radar's unambiguous interval
  bool out_of_range = false;  // the comb was there but the range lies outside [0, maximum range]
  double snr_db = 0.0;        // tag comb power over the noise bins' (per bin)
  double fr_hz = 0.0;
  double range_m = 0.0;
  double range_fft_m = 0.0;   // plain FMCW: FFT peak of one chirp (no zero padding), for comparison
  double crb_range_m = 0.0;   // Cramer-Rao bound (standard deviation) for this SNR
  bool mobile = false;
  double dispersion_hz = 0.0;
  std::vector<FskTrackPoint> track;
  std::vector<cd> rx_phasor;  // the tag's one-period amplitude per receive channel (for AoA)
};

// Processes one interrogation for the given nominal tag IDs (f_m values).
std::vector<FskTagEstimate> processInterrogation(const FskRadar& radar, const std::vector<std::vector<cd>>& if_rx,
                                                 const std::vector<double>& nominal_fm_hz,
                                                 const FskProcessParams& params);

// Cramer-Rao bound on the frequency (Hz, standard deviation) of one complex tone of n samples at
// sample rate fs with per-sample SNR |A|^2 / sigma^2 (linear): var = 6 fs^2 / ((2 pi)^2 SNR n (n^2 - 1)).
double toneFrequencyCrb(double snr_per_sample, int n, double fs);

// Modulation frequencies for n tags in [lo, hi] whose first `harmonics` odd harmonics, and their
// mirrors, land on distinct comb offsets at least `guard_bins` bins (1/(N T)) from each other and
// from the clutter comb.
std::vector<double> chooseModulationFrequencies(const FskRadar& radar, int n, double lo_hz, double hi_hz,
                                                int harmonics = 3, int guard_bins = 3);

// ---- localize.cpp
struct LocalizeResult {
  Eigen::VectorXd position;   // 2 or 3 components
  Eigen::MatrixXd covariance; // from the range standard deviations: (J^T W J)^-1
  int iterations = 0;
  double rms_residual_m = 0.0;
  bool converged = false;
};

// Multilateration: minimise sum ((|x - p_i| - r_i) / sigma_i)^2 over x by Levenberg-Marquardt
// from `initial`. Dimension d = initial.size() (2 or 3); every anchor has d components; >= d anchors;
// sigmas > 0 (m), ranges >= 0 (m). When the anchors span only a line (2-D) / plane (3-D), always the
// case for exactly d anchors, the mirror ambiguity is resolved by the initial guess's side: the
// iterates never cross that line/plane. covariance = (J^T J)^-1 of the sigma-weighted Jacobian at the
// solution (m^2); rms_residual_m is unweighted. Throws std::invalid_argument for inconsistent sizes,
// d not 2/3, too few anchors, sigma <= 0, non-finite input, anchors spanning < d-1 dimensions, the
// guess at an anchor or on the anchors' line/plane (mirror case). Degeneracy at the solution
// (singular J^T J, e.g. on the anchors' line/plane) or no convergence in 100 iterations gives
// converged = false (covariance +inf when singular).
LocalizeResult multilaterate(const std::vector<Eigen::VectorXd>& anchors, const std::vector<double>& ranges,
                             const std::vector<double>& sigmas, const Eigen::VectorXd& initial);

// Single radar, 2-D: position from range r and angle of arrival theta (rad, from boresight toward
// the array axis), in the radar's (array_axis, boresight) plane, with the covariance from sigma_r
// and sigma_theta.
LocalizeResult rangeAngle2d(double r, double theta, double sigma_r, double sigma_theta);

// Angle of arrival (rad, in [-pi/2, pi/2]) from the per-channel phasors of a lambda/2 line. Convention:
// channel q sits at +q lambda/2 along array_axis and sees a target at theta (from boresight toward
// array_axis) with phase e^{+j pi q sin(theta)}; estimate asin(clamp(arg(sum c_{q+1} conj(c_q)) / pi)).
// Throws std::invalid_argument for fewer than 2 channels, non-finite or all-zero phasors.
double angleOfArrival(const std::vector<cd>& rx_phasor);

}  // namespace tagforge::readout
