// Forward model of the fsk engine (HD-FMCW, tinyrad profiles): runFskScenario with common random
// numbers, and the same measurement on TinyRad captures.
//
// | setting        | unit | default | valid     | meaning |
// |----------------|------|---------|-----------|---------|
// | model.frames   | -    | 16      | 1 .. 1e5  | interrogations M per evaluation (runFskScenario's trials) |
// | model.seed     | -    | 1       | >= 0      | the same at every evaluation: trial t's noise is mixSeed(seed, t, 0) (fsk_scenario.cpp) |
// The data set's scenario holds one radar and one tag; the profile is the scenario's "radar"
// object. For a pose [r] the tag sits at radar.position + r boresight (fsk.h: the radar's position
// and boresight from the trial profile). Every interrogation is processed by processInterrogation
// (the engine's own stage) and gives, for the tag: its comb SNR (dB), detected or not, its range.
// Observables over the M interrogations: snr_db = mean comb SNR (dB), detection_rate = detected /
// M, range_error_m = mean |range - truth| over the detected ones (half a range bin c / 4B if none).
#include <cmath>

#include "readout/calibrate/calibrate.h"

namespace tagforge::readout::calibrate {

FskRadar parseFskProfile(const Json& profile) {
  ObjectReader r(profile, "radar profile", "");
  FskRadar p = parseFskRadar(r);
  r.finish();
  return p;
}

Json fskScenarioAt(const Dataset& d, const Json& profile, const Pose& pose) {
  const FskRadar radar = parseFskProfile(profile);
  Json sc = d.tag_spec;
  sc.erase("radars");
  sc["radar"] = profile;
  sc["mode"] = "range";
  const Eigen::Vector3d p = radar.position + pose.r_m * radar.boresight;
  sc["tags"][0]["position"] = {p.x(), p.y(), p.z()};
  return sc;
}

FskMeasured measureFsk(const FskScenario& sc, int trials, uint64_t seed,
                       const std::function<std::vector<std::vector<cd>>(int)>& source) {
  FskMeasured m;
  const FskRadar& radar = sc.radars[0];
  const double truth = (sc.tags[0].tag.position - radar.position).norm();
  const std::vector<double> nominal = {sc.tags[0].tag.fm_hz};
  FskRunIo io;
  if (source) io.source = [&](int t, size_t) { return source(t); };
  io.sink = [&](int, size_t, const std::vector<std::vector<cd>>& iq) {
    const auto est = processInterrogation(radar, iq, nominal, sc.processing);
    const FskTagEstimate& e = est[0];
    m.snr_db.push_back(e.snr_db);
    if (e.detected) {
      ++m.detected;
      m.abs_errors.push_back(std::abs(e.range_m - truth));
    }
  };
  FskScenario one = sc;
  (void)runFskScenario(one, trials, seed, io);
  m.trials = trials;
  return m;
}

std::vector<double> fskObservables(const FskMeasured& m, const std::vector<Observation>& obs, double range_bin_m) {
  std::vector<double> out;
  double snr = 0, err = 0;
  for (double s : m.snr_db) snr += s / double(std::max<size_t>(m.snr_db.size(), 1));
  for (double e : m.abs_errors) err += e / double(m.abs_errors.size());
  if (m.abs_errors.empty()) err = 0.5 * range_bin_m;
  for (const auto& o : obs) {
    switch (o.kind) {
      case Observable::Snr: out.push_back(std::isfinite(snr) ? snr : -60.0); break;
      case Observable::DetectionRate: out.push_back(double(m.detected) / std::max(m.trials, 1)); break;
      case Observable::RangeError: out.push_back(err); break;
      default: TF_CHECK(false);  // the loaders accept no angle errors for fsk
    }
  }
  return out;
}

namespace {

class FskModel : public ForwardModel {
 public:
  explicit FskModel(const Dataset& d) : d_(d) {}
  std::vector<double> predict(const Json& profile, const Measurement& m) const override {
    const FskScenario sc = parseFskScenario(fskScenarioAt(d_, profile, m.pose), "radar profile");
    const FskMeasured meas = measureFsk(sc, d_.model.frames, d_.model.seed, {});
    return fskObservables(meas, m.obs, kSpeedOfLight / (2.0 * sc.radars[0].bandwidth_hz));
  }
  std::string describe() const override { return "fsk: runFskScenario + processInterrogation (common random numbers)"; }

 private:
  const Dataset& d_;
};

}  // namespace

std::unique_ptr<ForwardModel> makeFskModel(const Dataset& d) { return std::make_unique<FskModel>(d); }

}  // namespace tagforge::readout::calibrate
