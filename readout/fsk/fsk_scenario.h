#pragma once
// An fsk scenario: radars, FSK tags (ideal retro-reflectors or Van Atta tags from a vaa_tag spec),
// clutter, processing, and how to localize; run over trials (`tagforge readout fsk`).
//
// | key                      | unit  | default            | valid range / meaning                                  |
// |--------------------------|-------|--------------------|--------------------------------------------------------|
// | radar / radars[i]        | -     | {"preset": "tinyrad"} | fsk.h radar table; several radars interrogate independently (retro-reflection keeps them apart) |
// | mode                     | -     | by radar count     | "range" (1 radar), "2d" (2), "3d" (>= 3), "range_angle" (1 radar, rx_count >= 2) |
// | tags[i].id               | -     | i                  | integer                                                |
// | tags[i].fm               | Hz    | -                  | (0, f_s / 2): nominal modulation frequency (the ID)    |
// | tags[i].ppm              | ppm   | 0                  | [-5000, 5000] oscillator offset                        |
// | tags[i].ppm_per_k, delta_t | ppm/K, K | 0, 0         | temperature drift                                      |
// | tags[i].position         | m     | -                  | [x, y, z]                                              |
// | tags[i].velocity         | m/s   | [0, 0, 0]          | |v| <= 50                                              |
// | tags[i].rcs              | dBsm  | -10 dBsm           | ideal tag: s0 = 0, s1 = sqrt(sigma) (on/off keying)    |
// | tags[i].vaa              | -     | -                  | vaa_tag spec (object or path): s0, s1 from the Van Atta antenna mode in states 0/1 at each radar's look direction (the structural mode is common to both states and lands on the clutter comb) |
// | tags[i].transform        | -     | identity           | the VAA tag's placement rotation ({"rotate_deg"})      |
// | tags[i].temperature      | C     | -                  | [-40, 85]: the control board's temperature; f_m offset of Fig. 20's oscillator (fsk_impairments.h) |
// | tags[i].delay_offset     | m     | 0                  | [-10, 10]: the board's range offset (Hawkeye Sec. 5: PCB / soldering) |
// | tags[i].blockers         | -     | []                 | sheets between radar and tag: {"material": "plywood" (5 mm) | "cardboard" (3.25 mm) | "custom", "thickness", "permittivity", "conductivity" (S/m)} |
// | tag_grid                 | -     | -                  | {"nx", "ny", "x": [lo, hi], "y": [lo, hi], "z", "fm": [lo, hi], "rcs" or "vaa" (+ "transform")}: nx*ny ideal or Van Atta tags, f_m from chooseModulationFrequencies |
// | clutter[i]               | -     | -                  | {"position", "rcs"} static scatterers                  |
// | processing               | -     | fsk.h defaults     | {"estimator": "paper"|"refined", "fm_elimination", "search_ppm", "detect_threshold", "update_periods", "fm_baseline" (Fig. 20's no-elimination baseline), "calibrate_offsets" (m: known distance, 0 = off), "calibration_trials"} |
// | initial                  | m     | see below          | initial guess for multilateration ([x, y] or [x, y, z]) |
//
// Default initial guess: the radars' centroid moved along their mean boresight by the mean
// measured range (selects the mirror solution in front of the radars).
#include <functional>
#include <string>
#include <vector>

#include "readout/fsk/fsk.h"

namespace tagforge::readout {

enum class FskMode { Range, TwoD, ThreeD, RangeAngle };

struct FskScenarioTag {
  FskTag tag;                       // position, velocity, fm, ppm; s0/s1 for ideal tags
  bool vaa = false;
  std::string vaa_spec_json;        // the spec (dumped) when vaa
  std::string vaa_file;
  Eigen::Matrix3d worldFromTag = Eigen::Matrix3d::Identity();
};

struct FskScenario {
  std::string file;
  std::vector<FskRadar> radars;
  FskMode mode = FskMode::Range;
  std::vector<FskScenarioTag> tags;
  std::vector<FskClutter> clutter;
  FskProcessParams processing;
  std::optional<Eigen::VectorXd> initial;
  double calibration_distance_m = 0.0;  // > 0: calibrate every tag's board offset at this distance
  int calibration_trials = 4;
};

FskScenario parseFskScenario(const Json& j, const std::string& file);
FskScenario loadFskScenario(const std::string& path);

struct FskTagResult {
  int id = 0;
  double fm_nominal_hz = 0.0, fm_hz = 0.0;
  bool detected = false;          // in every trial, by every radar needed
  Eigen::VectorXd estimate;       // range (1) or position (2/3), mean over trials; range_angle:
                                  // (along array_axis, along boresight) from the radar
  Eigen::VectorXd truth;          // a moving tag: at the middle of the interrogation
  double error_m = 0.0;           // RMS over trials of |estimate - truth|
  double crb_m = 0.0;             // range CRB (radar 0), for reference
  double range_fft_error_m = 0.0; // RMS error of the plain FMCW FFT peak (radar 0)
  bool mobile = false;
  std::vector<FskTrackPoint> track;  // radar 0, last trial
  double track_rms_error_m = 0.0;     // of that track against the moving truth
  std::vector<double> errors;     // per trial
};

struct FskRunResult {
  std::vector<FskTagResult> tags;
  int detected = 0, total = 0;
  double median_error_m = 0.0, p90_error_m = 0.0;
  double seconds = 0.0;           // processing (FFT, estimation, localization) wall time, all trials
  double synth_seconds = 0.0;
  int trials = 1;
  std::string mode;
  int interrogation_samples = 0;  // per radar and channel
};

// Recorded IF (readout/capture/capture.h): the interrogation of (trial, radar) comes from `source`
// instead of the synthesis; `sink` sees every interrogation before it is processed.
struct FskRunIo {
  std::function<std::vector<std::vector<cd>>(int trial, size_t radar)> source;
  std::function<void(int trial, size_t radar, const std::vector<std::vector<cd>>&)> sink;
};

// Hawkeye Sec. 5's per-board calibration: the tag alone at known_distance_m on the radar's
// boresight (no clutter), `trials` interrogations; returns mean(read range) - known distance (m),
// to be subtracted from that radar's ranges of this tag (0 when no trial detects it).
double calibrateRangeOffset(const FskRadar& radar, FskTag tag, double known_distance_m, int trials, uint64_t seed,
                            const FskProcessParams& params);

FskRunResult runFskScenario(const FskScenario& s, int trials, uint64_t seed, const FskRunIo& io = {});

}  // namespace tagforge::readout
