// Rule cr-size: every CR edge is above the Rayleigh region (MilliSign Sec. 5.1).
//   value = min(a1, a2, a3) (m)      limit = min_edge_lambdas * lambda = 4 c / f_c (m)
//   pass when value >= limit (relative tolerance 1e-9).
#include <algorithm>

#include "design/rules.h"

namespace tagforge::design {

RuleResult ruleCrSize(const CheckInput& in) {
  const geometry::CrArrayParams& t = in.tag;
  const double lambda = in.requirements.radar.wavelength();
  RuleResult r;
  r.id = std::string("cr-size");
  r.unit = std::string("m");
  r.value = std::min({t.a1, t.a2, t.a3});
  r.limit = in.options.min_edge_lambdas * lambda;
  r.pass = r.value >= r.limit * (1 - 1e-9);
  r.message = "smallest CR edge min(a1, a2, a3) = " + ruleFmt("%.3f", r.value * 1e3) + " mm (" +
              ruleFmt("%.3f", r.value / lambda) + " lambda) " + (r.pass ? ">=" : "<") + " limit " +
              ruleFmt("%.3g", in.options.min_edge_lambdas) + " lambda = " + ruleFmt("%.3f", r.limit * 1e3) +
              " mm (lambda " + ruleFmt("%.4f", lambda * 1e3) + " mm)";
  return r;
}

}  // namespace tagforge::design
