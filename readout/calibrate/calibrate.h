#pragma once
// `tagforge calibrate`: fit radar-profile parameters, named by JSON pointer, to measurements of a
// known tag at known poses (docs/calibrate.md).
//
// The fit is generic over the profile's keys: a parameter is a JSON pointer into the radar profile
// (`/losses`, `/noise_figure`, `/antenna/peak_gain`, and whatever keys the engine's parser reads,
// e.g. `/impairments/...`), a value with a unit suffix ("6 dB", "12 dBm", "28 deg", or none), and
// optional bounds. The forward model for a trial vector x: write x into a copy of the profile JSON
// (as "VALUE UNIT" strings, so the engine's own parser converts them), parse it with that parser
// (parseRadar / parseFskRadar), evaluate the engine's metric at each measured pose.
//
// Parameter spec (CLI `--fit`, comma-separated list):  POINTER[=INIT][:LO:HI[:STEP]]
// | part    | meaning                                                        | default                       |
// |---------|----------------------------------------------------------------|-------------------------------|
// | POINTER | RFC 6901 pointer into the profile object                       | required                      |
// | INIT    | start value with its unit ("3dB", "12 dBm", "0.5"); the unit is the unit the fit works in | the profile's value at POINTER (if a number or "VALUE UNIT" string) |
// | LO, HI  | bounds in INIT's unit (a unit, if written, must be INIT's)      | unbounded                     |
// | STEP    | finite-difference step in INIT's unit                          | 1 % (link budget) or 5 % (Monte-Carlo) of HI - LO; unbounded: 0.1 for dB units, else 1e-3 max(|x|, 1) |
//
// Measurement kinds (Observable) and their forward models, one file each:
//   link_snr.cpp  snr_db with snr_metric "link_budget": the per-bit SNR of the radar.h link budget
//                 at the pose (deterministic, fast);
//   slant_mc.cpp  snr_db with snr_metric "readout" (MilliSign's coding-peak SNR), detection_rate,
//                 range_error, azimuth_error, elevation_error: the slant engine (readSlant) over a
//                 fixed number of frames with a fixed seed (common random numbers);
//   fsk_mc.cpp    the fsk engine (tinyrad profiles): snr_db (comb SNR), detection_rate, range_error
//                 from runFskScenario + processInterrogation over M interrogations (common random numbers).
// Inputs: table.cpp (JSON or CSV table), manifest.cpp (captures of the tag at known poses, measured
// through the same engine). The fit: fit.cpp (Ceres Levenberg-Marquardt, ceres::Covariance).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "geometry/generators.h"
#include "readout/fsk/fsk_scenario.h"
#include "readout/radar.h"
#include "readout/slant/scene.h"
#include "readout/slant/slant.h"

namespace tagforge::readout::calibrate {

// ---- parameters.cpp
struct FitParameter {
  std::string pointer;  // into the profile
  std::string unit;     // "" (bare number) or a unit word the engine's parser accepts ("dB", "dBm", "deg", ...)
  double initial = 0.0; // in `unit`
  double lo = -1e300, hi = 1e300;
  double step = 0.0;    // finite-difference step (in `unit`)
  bool bounded() const { return lo > -1e299 || hi < 1e299; }
};

// Parses the --fit list against the base profile (for the defaults of INIT). InputError("--fit", ...)
// for a bad spec, a pointer that does not name an object member of the profile's tree (missing
// parents are created), an INIT outside the bounds, or no INIT where the profile has no value.
// step_fraction: the finite-difference step of a bounded parameter without STEP, as a fraction of
// HI - LO (0.01 for the deterministic link budget; Monte-Carlo objectives want a step spanning
// several decode flips: kMonteCarloStepFraction).
inline constexpr double kLinkStepFraction = 0.01, kMonteCarloStepFraction = 0.05;
std::vector<FitParameter> parseFitList(const std::string& text, const Json& profile, double step_fraction = kLinkStepFraction);
// The profile with the values x (one per parameter, in its unit) written at their pointers.
Json applyParameters(const Json& profile, const std::vector<FitParameter>& params, const std::vector<double>& x);
// "6.02 dB" / "0.5": the JSON value written for a parameter value.
Json parameterValueJson(double value, const std::string& unit);

// ---- measurements (table.cpp, manifest.cpp)
enum class Observable { Snr, DetectionRate, RangeError, AzimuthError, ElevationError };
const char* observableName(Observable o);  // "snr_db", "detection_rate", "range_error_m", ...

struct Observation {
  Observable kind = Observable::Snr;
  double value = 0.0;   // SI (m) for range errors, degrees for angle errors, dB for SNR, [0, 1] for rates
  double sigma = 1.0;   // same unit; > 0
  bool sigma_known = true;  // false: unit weight, the covariance is scaled by the residual variance
  std::string where;    // "file: /measurements/3/snr_db" or "file:4:7" (line:column) for messages
};

struct Pose {
  double r_m = 0.0, theta = 0.0, phi = 0.0;       // radar position in the tag frame (m, rad)
  double offset_e = 0.0, offset_h = 0.0;          // boresight turned off the tag (rad), slant engine
};

struct Measurement {
  Pose pose;
  std::vector<Observation> obs;
  std::string where;
  // Captures: the radar the engine used for this capture from the profile's radar (the capture's
  // chirp configuration over the profile's link-budget keys), and its frame source.
  std::function<RadarParams(const RadarParams& profile)> radar_for;
  std::function<IfCube(int frame)> frames;
  int capture_frames = 0;
};

enum class Engine { Slant, Fsk };
enum class SnrMetric { LinkBudget, Readout };

struct ModelSettings {
  int frames = 16;          // Monte-Carlo frames (slant) or interrogations (fsk) per evaluation
  uint64_t seed = 1;        // common random numbers: the same seed for every evaluation
  double rays_per_lambda = 10.0;
  std::string scene, processing, cr_map;  // slant: optional files (paths as given)
  SlantProcessing proc_override;
  bool has_engine = false;
  readout::Engine slant_engine = readout::Engine::RootMusic;
};

struct Dataset {
  Engine engine = Engine::Slant;
  SnrMetric snr_metric = SnrMetric::LinkBudget;
  std::string file;         // the table or manifest
  Json tag_spec;            // slant: cr_array_tag spec (object); fsk: the scenario (object)
  std::string tag_file;     // where the spec came from (relative paths in it)
  std::optional<Json> radar;  // base profile from the input (the CLI's --radar wins)
  ModelSettings model;
  std::vector<Measurement> rows;
  size_t observationCount() const;
};

struct TableOptions {
  std::string tag;          // --tag (CSV needs it; overrides the JSON's "tag")
  std::optional<std::string> snr_metric;
  std::optional<int> frames;
  std::optional<uint64_t> seed;
  std::optional<double> rays_per_lambda;
  Engine engine = Engine::Slant;
  bool engine_given = false;
};

// True when some observation of the data set goes through the Monte-Carlo engine.
bool usesMonteCarlo(const Dataset& d);
// A measurement table, JSON (".json") or CSV (anything else); InputError with the file and the
// JSON pointer or CSV line:column.
Dataset loadTable(const std::string& path, const TableOptions& opt);
// A capture manifest: the captures are read and measured by the engine here (the base profile is
// the one the engine runs with while measuring).
Dataset loadManifest(const std::string& path, const TableOptions& opt, const std::optional<Json>& cli_radar);

// ---- forward models
class ForwardModel {
 public:
  virtual ~ForwardModel() = default;
  // Predicted value of every observation of `m` (in order), for this profile. Throws InputError
  // if the profile does not parse (the fit treats that as an infeasible step).
  virtual std::vector<double> predict(const Json& profile, const Measurement& m) const = 0;
  virtual std::string describe() const = 0;
};

// The model for a data set (the base profile sets the processing defaults and the CR models):
// slant: link budget for SNR rows with snr_metric "link_budget", readSlant for the rest; fsk: fsk_mc.cpp.
std::unique_ptr<ForwardModel> makeModel(const Dataset& d, const Json& base_profile);

// link_snr.cpp
struct SlantTagContext {
  geometry::CrArrayParams tag;
  Scene scene;  // tag 0 first with its CR model; the optional scene file's clutter
  SlantProcessing proc;
  bool proc_from_file = false;
};
SlantTagContext makeSlantContext(const Dataset& d, const RadarParams& radar);
// Per-bit link-budget SNR (dB) at a pose: the mean over the tag's '1' bits (linear).
double linkBudgetSnrDb(const RadarParams& radar, const Scene& scene, const Pose& pose);
// Parses a profile with the engine's parser (file "radar profile", pointers into it).
RadarParams parseSlantProfile(const Json& profile);

// slant_mc.cpp
std::unique_ptr<ForwardModel> makeSlantModel(const Dataset& d, const RadarParams& base);
// readSlant at a pose with `frames` frames and `seed` (source: a capture's frames, or synthesis).
TagReadout runSlantAt(const RadarParams& radar, const SlantTagContext& ctx, const Pose& pose, int frames, uint64_t seed,
                      const std::function<IfCube(int)>& source);
// The observables of a readout, in the order of `obs` (finite stand-ins when never decoded).
std::vector<double> slantObservables(const TagReadout& t, const std::vector<Observation>& obs, double range_bin_m);

// fsk_mc.cpp
std::unique_ptr<ForwardModel> makeFskModel(const Dataset& d);
FskRadar parseFskProfile(const Json& profile);
// The data set's scenario with the profile as its radar and the tag at the pose's range.
Json fskScenarioAt(const Dataset& d, const Json& profile, const Pose& pose);
struct FskMeasured {
  std::vector<double> snr_db;      // per interrogation
  std::vector<double> abs_errors;  // |range - truth| of the detected ones
  int detected = 0, trials = 0;
};
// The tag's comb SNR, detection and range error over `trials` interrogations: synthesized with
// `seed`, or from `source` (a capture).
FskMeasured measureFsk(const FskScenario& sc, int trials, uint64_t seed,
                       const std::function<std::vector<std::vector<cd>>(int)>& source);
std::vector<double> fskObservables(const FskMeasured& m, const std::vector<Observation>& obs, double range_bin_m);

// ---- fit.cpp
struct ParameterResult {
  std::string pointer, unit;
  double initial = 0.0, value = 0.0;
  double sigma = 0.0;       // 1-sigma (NaN: not identifiable)
  bool at_bound = false;
};
struct ResidualRow {
  std::string where, kind;
  Pose pose;
  double measured = 0.0, predicted = 0.0, sigma = 1.0, normalized = 0.0;  // (pred - meas) / sigma
};
struct FitResult {
  std::vector<ParameterResult> params;
  std::vector<std::vector<double>> covariance;  // in the parameters' units
  std::vector<std::vector<double>> correlation;
  bool identifiable = true;
  std::vector<double> null_direction;  // unit vector of the worst-determined combination (when not)
  double chi2 = 0.0;
  int dof = 0;
  double reduced_chi2 = 0.0;
  bool covariance_scaled = false;  // by reduced chi^2 (some sigmas unknown)
  int iterations = 0, evaluations = 0;
  bool converged = false;
  std::string termination;
  std::vector<ResidualRow> residuals;
  Json profile;  // the base profile with the fitted values
};
struct FitOptions {
  int max_iterations = 50;
};
FitResult fit(const Dataset& d, const ForwardModel& model, const Json& profile, const std::vector<FitParameter>& params,
              const FitOptions& opt = {});
Json fitResultJson(const FitResult& r);

}  // namespace tagforge::readout::calibrate
