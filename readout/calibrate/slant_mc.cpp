// Forward model: the slant engine's metrics by Monte-Carlo with common random numbers.
//
// | setting        | unit | default | valid      | meaning |
// |----------------|------|---------|------------|---------|
// | model.frames   | -    | 16      | 1 .. 1e5   | frames M per evaluation (readSlant's K) |
// | model.seed     | -    | 1       | >= 0       | the same seed at every evaluation: frame f's noise is mixSeed(seed, f) (slant.h) |
// Every evaluation runs readSlant (synthesis, Root-MUSIC or FFT, DBSCAN, decode) at the measured
// pose with the trial profile, the same M frames and the same noise seeds: the objective is a
// deterministic function of the parameters (common random numbers), smooth wherever the decode
// does not flip (the noise draws are the same standard normals scaled by sqrt(k T B F)), and the
// same for any thread count (readSlant's frames are seeded per frame, not per thread).
// Observables (TagReadout, slant.h): snr_db (coding-peak SNR, snr_metric "readout"), detection_rate,
// range_error_m, azimuth_error_deg, elevation_error_deg (means over decoded frames). A pose the model
// never decodes predicts SNR -60 dB at most below and, for the errors, half a range bin (c / 4B) and
// 30 deg: finite stand-ins that keep the objective defined (docs/calibrate.md, Known gaps).
// SNR rows with snr_metric "link_budget" go to the link budget (link_snr.cpp) instead.
#include <cmath>

#include "readout/calibrate/calibrate.h"

namespace tagforge::readout::calibrate {

std::vector<double> slantObservables(const TagReadout& t, const std::vector<Observation>& obs, double range_bin_m) {
  std::vector<double> out;
  for (const auto& o : obs) {
    double v = 0.0;
    switch (o.kind) {
      case Observable::Snr: v = std::isfinite(t.snr_db) ? t.snr_db : -60.0; break;
      case Observable::DetectionRate: v = t.detection_rate; break;
      case Observable::RangeError: v = std::isfinite(t.range_error_m) ? t.range_error_m : 0.5 * range_bin_m; break;
      case Observable::AzimuthError: v = std::isfinite(t.azimuth_error_deg) ? t.azimuth_error_deg : 30.0; break;
      case Observable::ElevationError: v = std::isfinite(t.elevation_error_deg) ? t.elevation_error_deg : 30.0; break;
    }
    out.push_back(v);
  }
  return out;
}

TagReadout runSlantAt(const RadarParams& radar, const SlantTagContext& ctx, const Pose& pose, int frames, uint64_t seed,
                      const std::function<IfCube(int)>& source) {
  Scene scene = ctx.scene;  // shares the CR models (their SBR cache)
  scene.boresight_offset_e = pose.offset_e;
  scene.boresight_offset_h = pose.offset_h;
  SlantProcessing proc = ctx.proc;
  if (!ctx.proc_from_file) proc.max_range_m = radar.maxUnaliasedRange();
  SlantRun run;
  run.frames = frames;
  run.seed = seed;
  run.frame_source = source;
  const SlantReadout res = readSlant(radar, scene, proc, pose.r_m, pose.theta, pose.phi, run);
  return res.tags.front();
}

namespace {

class SlantModel : public ForwardModel {
 public:
  SlantModel(const Dataset& d, const RadarParams& base) : d_(d), ctx_(makeSlantContext(d, base)) {}
  std::vector<double> predict(const Json& profile, const Measurement& m) const override {
    RadarParams radar = parseSlantProfile(profile);
    if (m.radar_for) radar = m.radar_for(radar);
    std::vector<double> out(m.obs.size(), 0.0);
    std::vector<Observation> mc;
    std::vector<size_t> mcIndex;
    for (size_t i = 0; i < m.obs.size(); ++i) {
      if (m.obs[i].kind == Observable::Snr && d_.snr_metric == SnrMetric::LinkBudget) {
        out[i] = linkBudgetSnrDb(radar, ctx_.scene, m.pose);
      } else {
        mc.push_back(m.obs[i]);
        mcIndex.push_back(i);
      }
    }
    if (!mc.empty()) {
      const TagReadout t = runSlantAt(radar, ctx_, m.pose, d_.model.frames, d_.model.seed, {});
      const auto v = slantObservables(t, mc, radar.rangeResolution());
      for (size_t j = 0; j < v.size(); ++j) out[mcIndex[j]] = v[j];
    }
    return out;
  }
  std::string describe() const override {
    return d_.snr_metric == SnrMetric::LinkBudget ? "slant: link budget for SNR, readSlant Monte-Carlo (common random numbers) for the rest"
                                                  : "slant: readSlant Monte-Carlo (common random numbers)";
  }

 private:
  const Dataset& d_;
  SlantTagContext ctx_;
};

}  // namespace

std::unique_ptr<ForwardModel> makeSlantModel(const Dataset& d, const RadarParams& base) {
  return std::make_unique<SlantModel>(d, base);
}

}  // namespace tagforge::readout::calibrate
