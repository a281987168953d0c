// Rule pitch: neighbouring bits are at least one range bin apart in slant range at every look
// direction of the required region (MilliSign Eq. 4, 11):
//   value = d_x (m)      limit = R_res / (sin(theta_min) cos(phi_max)),  R_res = c / (2 B),
//   phi_max = max(|phi_min|, |phi_max|) of the read region; pass when value >= limit (rel. 1e-9).
#include <cmath>

#include "design/rules.h"

namespace tagforge::design {

RuleResult rulePitch(const CheckInput& in) {
  const ReadRegion& g = in.requirements.region;
  const double rres = in.requirements.radar.rangeResolution();
  RuleResult r;
  r.id = std::string("pitch");
  r.unit = std::string("m");
  r.value = in.tag.d_x;
  r.limit = rres / (std::sin(g.theta_min) * std::cos(g.phiAbsMax()));
  r.pass = r.value >= r.limit * (1 - 1e-9);
  r.message = "bit pitch d_x = " + ruleFmt("%.3f", r.value * 1e3) + " mm " + (r.pass ? ">=" : "<") +
              " limit R_res / (sin(theta_min) cos(phi_max)) = " + ruleFmt("%.3f", rres * 1e3) + " mm / (sin " +
              ruleFmt("%.1f", radToDeg(g.theta_min)) + " deg * cos " + ruleFmt("%.1f", radToDeg(g.phiAbsMax())) +
              " deg) = " + ruleFmt("%.3f", r.limit * 1e3) + " mm";
  return r;
}

}  // namespace tagforge::design
