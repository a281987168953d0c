// Rule readout: the slant-range readout (readout/slant.h, Root-MUSIC + DBSCAN) decodes the tag at
// the maximum range from every corner and edge midpoint of the required read region:
//   points: theta in {theta_min, (theta_min + theta_max)/2, theta_max} x phi in {phi_min, 0 or the
//   middle, phi_max} (deduplicated), r = max_range, K = readout_frames frames each (seed 1), the
//   CR amplitudes from SBR of the mounted CR per look direction, the requirements' radar;
//   value = the lowest detection rate over the points; limit = readout_min_rate (0.9, the
//   MilliSign Fig. 11d boundary); pass when value >= limit.
// This is the end-to-end check the link-budget rule approximates: it sees the CR's pattern at
// each bit's own look angle, the rows' array factor, the radar's beam, the bits' spacing against
// the range resolution, and the decoder.
#include <cmath>
#include <set>

#include "design/rules.h"
#include "readout/slant.h"

namespace tagforge::design {

RuleResult ruleReadout(const CheckInput& in) {
  const Requirements& q = in.requirements;
  const ReadRegion& g = q.region;
  std::vector<double> thetas = {g.theta_min, 0.5 * (g.theta_min + g.theta_max), g.theta_max};
  std::vector<double> phis = {g.phi_min, (g.phi_min <= 0.0 && g.phi_max >= 0.0) ? 0.0 : 0.5 * (g.phi_min + g.phi_max),
                              g.phi_max};
  std::set<std::pair<long long, long long>> seen;
  readout::Scene scene;
  readout::SceneTag tag;
  tag.name = "tag";
  tag.cr = in.tag;
  tag.model = readout::sbrCrModel(in.tag, in.options.rays_per_lambda);
  scene.tags.push_back(tag);
  readout::SlantProcessing proc;
  proc.max_range_m = q.radar.maxUnaliasedRange();
  readout::SlantRun run;
  run.frames = in.options.readout_frames;
  run.seed = 1;
  RuleResult r;
  r.id = "readout";
  r.unit = "";
  r.limit = in.options.readout_min_rate;
  r.value = 1.0;
  std::string worst;
  int points = 0;
  if (g.max_range >= q.radar.maxUnaliasedRange()) {
    r.value = 0.0;
    r.pass = false;
    r.message = "the maximum range " + ruleFmt("%.2f", g.max_range) + " m is beyond the radar's unaliased range " +
                ruleFmt("%.2f", q.radar.maxUnaliasedRange()) + " m";
    return r;
  }
  for (double th : thetas)
    for (double ph : phis) {
      if (!seen.insert({std::llround(th * 1e9), std::llround(ph * 1e9)}).second) continue;
      ++points;
      const readout::SlantReadout res = readout::readSlant(q.radar, scene, proc, g.max_range, th, ph, run);
      const readout::TagReadout& t = res.tags.front();
      if (t.detection_rate < r.value || worst.empty()) {
        if (t.detection_rate < r.value || worst.empty()) r.value = std::min(r.value, t.detection_rate);
        worst = "theta " + ruleFmt("%.1f", radToDeg(th)) + " deg, phi " + ruleFmt("%.1f", radToDeg(ph)) +
                " deg: rate " + ruleFmt("%.3g", t.detection_rate) + ", SNR " + ruleFmt("%.1f", t.snr_db) +
                " dB, decoded \"" + t.decoded + "\"";
      }
    }
  r.pass = r.value >= r.limit - 1e-12;
  r.message = "lowest detection rate " + ruleFmt("%.3g", r.value) + (r.pass ? " >= " : " < ") + ruleFmt("%.3g", r.limit) +
              " over " + std::to_string(points) + " look positions at " + ruleFmt("%.2f", g.max_range) + " m (" +
              std::to_string(run.frames) + " frames each, Root-MUSIC + DBSCAN); worst " + worst;
  return r;
}

}  // namespace tagforge::design
