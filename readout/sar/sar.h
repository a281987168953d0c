#pragma once
// SAR positioning of passive UHF-RFID tags from a flying reader (`tagforge readout sar`).
// A drone carries the reader along a GNSS-measured trajectory; each tag's position is the peak of
// the matching function C_AP (Eq. 9 of the drone-SAR paper) between the measured and the nominal
// normalised phasor histories (Eq. 6-8). See docs/readout-sar.md.
//
// Scenario JSON (numbers SI, angles in degrees; strings with units accepted):
//
// | key                          | unit | default          | valid range / meaning                                      |
// |------------------------------|------|------------------|------------------------------------------------------------|
// | frequency                    | Hz   | 867.5 MHz        | [100 MHz, 10 GHz]                                          |
// | reader.apc_offset            | m    | [0, 0, 0]        | antenna phase centre minus GNSS antenna (world frame), |.| <= 5 m |
// | reader.max_range             | m    | inf              | > 0: a tag is read only within this distance               |
// | reader.max_theta             | deg  | 90               | (0, 90]: ... and within this angle from boresight (down)   |
// | trajectory.waypoints         | m    | -                | >= 2 points [x, y, z]: a polyline (L-shape, ...)           |
// | trajectory.lawnmower         | -    | -                | {"x": [lo, hi], "y": [lo, hi], "z", "lanes" >= 2}: square-wave path, lanes along x |
// | trajectory.steps             | m    | ["1 cm", "9 cm"] | [lo, hi] with 0 < lo <= hi <= 10 m, or one value: step between readings, uniform |
// | trajectory.readings          | -    | 0                | 0: step until the path ends; >= 2: exactly this many, the drawn steps rescaled to span the path |
// | trajectory.speed             | m/s  | -                | per waypoint (piecewise linear), (0, 50]; needs read_rate; replaces steps |
// | trajectory.read_rate         | Hz   | -                | (0, 10 kHz]: mean reading rate; intervals uniform in [0.2, 1.8] / rate |
// | trajectory.fluctuation       | m    | none             | {"dx", "dy", "dz" (max excursion, [0, 5] m), "wavelength": [lo, hi] (default [0.5, 2] m)} |
// | errors.gnss                  | m    | 0                | [0, 1]: GNSS error uniform in +-gnss per axis and reading  |
// | errors.rssi_sigma            | dB   | 0                | [0, 20]: RSSI noise; amplitude = sqrt(10^(RSSI/10))        |
// | errors.phase_sigma           | deg  | 0                | [0, 180] (e.g. "0.1 rad"): reader phase noise              |
// | tags[i].position             | m    | -                | [x, y, z]                                                  |
// | tag_grid                     | -    | -                | {"nx", "ny" (1..100), "x": [lo, hi], "y": [lo, hi], "z"}   |
// | grid.x, grid.y               | m    | [-1 m, 1 m]      | [lo, hi] hypothesis box                                    |
// | grid.z                       | m    | 2-D              | [lo, hi]: a 3-D search; absent: the plane z = tag z (known ground level) |
// | grid.step                    | m    | 1 cm             | [0.1 mm, 1 m]; or per axis [dx, dy(, dz)]                  |
// | grid.relative                | -    | true             | the box is offset by each tag's true position              |
// | search                       | -    | coarse_to_fine   | "coarse_to_fine" or "full"                                 |
// | coarse_factor                | -    | auto             | 1..64: coarse stride in cells; auto = floor(lambda/8 / step) |
// | trials, seed                 | -    | 1, 1             | defaults for --trials / --seed                             |
// | max_error                    | m    | none             | > 0: exit 1 when a tag's mean error exceeds it             |
#include <complex>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/json_reader.h"

namespace tagforge::readout {

struct SarReader {
  double frequency_hz = 867.5e6;
  Eigen::Vector3d apc_offset = Eigen::Vector3d::Zero();
  double max_range_m = std::numeric_limits<double>::infinity();
  double max_theta_rad = 1.5707963267948966;
  double wavelength() const;
  // HPBW of the two-way power pattern f(theta)^2 with f = cos^2: 2 acos(2^(-1/4)) = 65.5 deg.
  static double hpbw();
  // Spatial sampling limit (Eq. 11): lambda / (4 sin(HPBW / 2)).
  double samplingLimit() const;
};

struct SarFluctuation {
  double dx = 0.0, dy = 0.0, dz = 0.0;  // maximum excursion (m)
  double wavelength_lo = 0.5, wavelength_hi = 2.0;
};

struct SarTrajectory {
  std::vector<Eigen::Vector3d> waypoints;  // GNSS antenna path
  double step_lo = 0.01, step_hi = 0.09;
  int readings = 0;
  std::vector<double> speed;  // m/s per waypoint (optional)
  double read_rate_hz = 0.0;
  SarFluctuation fluctuation;
  double length() const;
};

struct SarErrors {
  double gnss_m = 0.0, rssi_db = 0.0, phase_rad = 0.0;
};

// The hypothesis box (per axis lo, step, count); dims 2 searches the plane z = lo[2].
struct SarBox {
  int dims = 2;
  double lo[3] = {0, 0, 0}, step[3] = {0.01, 0.01, 0.01};
  int n[3] = {1, 1, 1};
  size_t size() const { return size_t(n[0]) * size_t(n[1]) * size_t(n[2]); }
  Eigen::Vector3d at(int i, int j, int k) const { return {lo[0] + i * step[0], lo[1] + j * step[1], lo[2] + k * step[2]}; }
  Eigen::Vector3d at(size_t idx) const;
};

struct SarGridSpec {
  bool relative = true;
  int dims = 2;
  double lo[3] = {-1, -1, 0}, hi[3] = {1, 1, 0}, step[3] = {0.01, 0.01, 0.01};
  // The box for a tag at `tag` (relative: offset by it; 2-D: the plane z = tag z + lo[2]).
  SarBox boxFor(const Eigen::Vector3d& tag) const;
};

struct SarScenario {
  std::string file;
  SarReader reader;
  SarTrajectory trajectory;
  SarErrors errors;
  std::vector<Eigen::Vector3d> tags;
  SarGridSpec grid;
  bool coarse_to_fine = true;
  int coarse_factor = 0;  // 0: auto
  int trials = 1;
  uint64_t seed = 1;
  std::optional<double> max_error_m;
};

SarScenario parseSarScenario(const Json& j, const std::string& file);
SarScenario loadSarScenario(const std::string& path);
// Parses the --grid string "X0:X1:DX,Y0:Y1:DY[,Z0:Z1:DZ]" (absolute box, metres; units allowed).
// Throws InputError naming --grid.
SarGridSpec parseSarGridOption(const std::string& text);

// The true GNSS-antenna positions of the readings along the trajectory, and the sampling check.
struct SarPath {
  std::vector<Eigen::Vector3d> gnss;
  int violations = 0;        // consecutive reader-antenna steps beyond samplingLimit()
  double max_step_m = 0.0;
};
SarPath generateSarPath(const SarTrajectory& t, const SarReader& reader, uint64_t seed);

// One tag's measured history: the reader antenna positions known to the processor (measured GNSS
// + offset) and the measured complex signal s_n = A_n exp(-j phi_n).
struct SarReadings {
  std::vector<double> x, y, z, re, im;
  double sum_y2 = 0.0;
  size_t size() const { return x.size(); }
};
SarReadings simulateSarReadings(const SarReader& reader, const SarErrors& err, const SarPath& path,
                                const Eigen::Vector3d& tag, uint64_t seed);
// Eq. 6-7: the normalised phasor history Delta s_n = s_n / s_1.
std::vector<std::complex<double>> sarNormalisedHistory(const SarReadings& r);

// Eq. 9 at one hypothesis (k = 4 pi / lambda).
double sarMatch(const SarReadings& r, const Eigen::Vector3d& p, double k);
// Eq. 9 over the whole box (OpenMP over hypotheses), index = i + n0 (j + n1 k).
std::vector<double> sarImage(const SarReadings& r, const SarBox& box, double k);

struct SarPeak {
  size_t index = 0;
  double c = -1.0;
};
// Highest cell; ties go to the lowest index.
SarPeak sarArgmax(const std::vector<double>& image);
// Coarse lattice (every `factor` cells), then full-resolution hill climbing from the best coarse
// local maxima; returns the full-grid peak cell when the coarse lattice resolves the mainlobe.
// evaluations: hypotheses evaluated (optional).
SarPeak sarCoarseToFine(const SarReadings& r, const SarBox& box, double k, int factor, size_t* evaluations = nullptr);

struct SarMetrics {
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();
  double peak = 0.0;
  double w_maj = 0.0, w_min = 0.0, w_x = 0.0, w_y = 0.0;  // -3 dB (C >= C_peak / 2) chords through the peak
  double sidelobe = 0.0, pslr = 0.0;
};

struct SarLocalizeOptions {
  bool coarse_to_fine = true;
  int coarse_factor = 0;
  bool keep_image = false;
};
struct SarLocalization {
  SarMetrics metrics;
  std::vector<double> image;  // the full image when keep_image (forces a full-grid search)
  size_t evaluations = 0;
};
SarLocalization sarLocalize(const SarReadings& r, const SarBox& box, double k, const SarLocalizeOptions& o);
int sarAutoCoarseFactor(const SarBox& box, double wavelength);

// CSV "x_m,y_m[,z_m],c".
std::string sarImageCsv(const SarBox& box, const std::vector<double>& image);

struct SarTagResult {
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();  // mean over trials
  double error_m = 0.0;  // mean over trials of |estimate - truth| (the searched coordinates)
  double peak = 0, w_maj = 0, w_min = 0, w_x = 0, w_y = 0, sidelobe = 0, pslr = 0;  // means over trials
  int readings = 0;      // trial 0
  bool localized = true; // enough readings (>= 3) in every trial
  std::vector<double> errors;
};

struct SarRunResult {
  std::vector<SarTagResult> tags;
  double mean_error_m = 0, std_error_m = 0, max_error_m = 0;  // over tags x trials
  double seconds = 0;       // localization wall time (all tags, all trials)
  size_t evaluations = 0;   // hypotheses x readings
  int trials = 1;
  int sampling_violations = 0;
  double max_step_m = 0;
  double sampling_limit_m = 0;
  int dims = 2;
  SarBox image_box;          // tag 0, trial 0 (when keep_image)
  std::vector<double> image;
};

SarRunResult runSarScenario(const SarScenario& s, int trials, uint64_t seed, bool keep_image = false);

}  // namespace tagforge::readout
