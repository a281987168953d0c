// Rule readout: the slant-range readout (readout/slant/slant.h, Root-MUSIC + DBSCAN) decodes the tag at
// the maximum range from every look angle of the required read region:
//   grid: theta_min..theta_max x phi_min..phi_max in steps of at most readout_step (5 deg, ends
//   included), r = max_range, K = readout_frames frames each (readability map seeds from 1), the
//   CR amplitudes from SBR of the mounted CR per look direction, the requirements' radar;
//   value = the lowest detection rate over the points; limit = readout_min_rate (0.9, the
//   MilliSign Fig. 11d boundary); pass when value >= limit.
// This is the end-to-end check the link-budget rule approximates: it sees the CR's pattern at
// each bit's own look angle, the rows' array factor, the radar's beam, the bits' spacing against
// the range resolution, and the decoder.
#include <cmath>
#include <set>

#include "design/rules.h"
#include "readout/slant/readability.h"

namespace tagforge::design {

RuleResult ruleReadout(const CheckInput& in) {
  const Requirements& q = in.requirements;
  const ReadRegion& g = q.region;
  auto grid = [&](double lo, double hi) {
    std::vector<double> v;
    const int n = hi - lo <= 1e-12 ? 0 : std::max(1, static_cast<int>(std::ceil((hi - lo) / in.options.readout_step - 1e-9)));
    for (int i = 0; i <= n; ++i) v.push_back(n == 0 ? lo : lo + (hi - lo) * i / n);
    return v;
  };
  readout::ReadabilityGrid rg;
  rg.ranges_m = {g.max_range};
  rg.thetas = grid(g.theta_min, g.theta_max);
  rg.phis = grid(g.phi_min, g.phi_max);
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
  if (g.max_range >= q.radar.maxUnaliasedRange()) {
    r.value = 0.0;
    r.pass = false;
    r.message = "the maximum range " + ruleFmt("%.2f", g.max_range) + " m is beyond the radar's unaliased range " +
                ruleFmt("%.2f", q.radar.maxUnaliasedRange()) + " m";
    return r;
  }
  const std::vector<readout::SlantReadout> rows = readout::readabilityMap(q.radar, scene, proc, rg, run);
  const readout::SlantReadout* worst = nullptr;
  int below = 0;
  for (const auto& row : rows) {
    if (!worst || row.tags[0].detection_rate < worst->tags[0].detection_rate) worst = &row;
    below += row.tags[0].detection_rate < r.limit - 1e-12 ? 1 : 0;
  }
  const readout::TagReadout& t = worst->tags[0];
  r.value = t.detection_rate;
  r.pass = r.value >= r.limit - 1e-12;
  r.message = "lowest detection rate " + ruleFmt("%.3g", r.value) + (r.pass ? " >= " : " < ") + ruleFmt("%.3g", r.limit) +
              " over " + std::to_string(rows.size()) + " look angles (theta x phi grid, " +
              ruleFmt("%.3g", radToDeg(in.options.readout_step)) + " deg, ends included) at " +
              ruleFmt("%.2f", g.max_range) + " m, " + std::to_string(run.frames) +
              " frames each (Root-MUSIC + DBSCAN); " + std::to_string(below) + " below the limit; worst theta " +
              ruleFmt("%.1f", radToDeg(worst->theta)) + " deg, phi " + ruleFmt("%.1f", radToDeg(worst->phi)) +
              " deg: SNR " + ruleFmt("%.1f", t.snr_db) + " dB, decoded \"" + t.decoded + "\"";
  return r;
}

}  // namespace tagforge::design
