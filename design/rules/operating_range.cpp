// Rule operating-range: the required theta/phi region lies inside the operating range of the
// design's CR, the directions within window_db (5 dB, MilliSign Sec. 5.2) of its triple-bounce
// maximum. Recomputed here with the RCS engine (SBR, VV) for the mounted CR of the design:
//   peak = operatingRange(a1, s1 = a3/a1, tilt).peak_dbsm (phi = 0 cut, 1-deg steps, theta >= 10 deg)
//   worst = crWorstRcs over the required region (2.5-deg grid, both ends included)
//   value = 10 log10(worst) - peak (dB)      limit = -window_db = -5 dB; pass when value >= limit.
// Testing the whole region grid (not only the theta cut at phi = 0 and the phi cut at the peak
// that operatingRange returns, which the message also reports) also catches weak corners.
// computeCrRcs is shared with link-budget (same weakest direction).
#include <cmath>

#include "design/rules.h"
#include "design/steps.h"

namespace tagforge::design {

CrRcs computeCrRcs(const CheckInput& in) {
  const geometry::CrArrayParams& t = in.tag;
  const CheckOptions& c = in.options;
  const em::SbrOptions sbr{c.rays_per_lambda, c.max_bounces, 0};
  const double f = in.requirements.radar.center_freq_hz;
  SideRatioOptions so;
  so.theta_step = so.phi_step = c.theta_step;
  so.window_db = c.window_db;
  so.sbr = sbr;
  // operatingRange models a1 = a2 (the design's CR); a2 is taken equal to a1 there.
  const OperatingRange o = operatingRange(t.a1, t.a3 / t.a1, t.tilt, f, so);
  CrRcs r;
  r.peak_dbsm = o.peak_dbsm;
  r.theta_min = o.theta_min;
  r.theta_max = o.theta_max;
  r.phi_min = o.phi_min;
  r.phi_max = o.phi_max;
  ArraySizeOptions ao;
  ao.theta_step = ao.phi_step = c.region_step;
  ao.sbr = sbr;
  r.worst_m2 = crWorstRcs(t.a1, t.a2, t.a3, t.tilt, f, in.requirements.region, ao, &r.theta_worst, &r.phi_worst);
  return r;
}

RuleResult ruleOperatingRange(const CheckInput& in, const CrRcs& rcs) {
  const ReadRegion& g = in.requirements.region;
  RuleResult r;
  r.id = std::string("operating-range");
  r.unit = std::string("dB");
  const double worstDb = 10.0 * std::log10(std::max(rcs.worst_m2, 1e-30));
  r.value = worstDb - rcs.peak_dbsm;
  r.limit = -in.options.window_db;
  r.pass = r.value >= r.limit - 1e-9;
  r.message = "weakest CR RCS in the required region (theta " + ruleFmt("%.1f", radToDeg(g.theta_min)) + ".." +
              ruleFmt("%.1f", radToDeg(g.theta_max)) + " deg, phi " + ruleFmt("%.1f", radToDeg(g.phi_min)) + ".." +
              ruleFmt("%.1f", radToDeg(g.phi_max)) + " deg) " + ruleFmt("%.2f", worstDb) + " dBsm at theta " +
              ruleFmt("%.1f", radToDeg(rcs.theta_worst)) + " deg, phi " + ruleFmt("%.1f", radToDeg(rcs.phi_worst)) +
              " deg: " + ruleFmt("%.2f", r.value) + " dB relative to the maximum " + ruleFmt("%.2f", rcs.peak_dbsm) +
              " dBsm, " + (r.pass ? ">=" : "<") + " limit " + ruleFmt("%.3g", r.limit) +
              " dB (cuts: theta " + ruleFmt("%.0f", radToDeg(rcs.theta_min)) + ".." +
              ruleFmt("%.0f", radToDeg(rcs.theta_max)) + " deg at phi 0, phi " + ruleFmt("%.0f", radToDeg(rcs.phi_min)) +
              ".." + ruleFmt("%.0f", radToDeg(rcs.phi_max)) + " deg at the peak)";
  return r;
}

}  // namespace tagforge::design
