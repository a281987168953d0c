// Rule footprint: the base plate fits the fabrication limit (geometry::crArrayFootprint:
// (bits - 1) d_x + CR length along x, (n_y - 1) p_y + CR width along y, plus the margin each side).
//   value = max(footprint_x / max_footprint_x, footprint_y / max_footprint_y) (-)      limit = 1
//   pass when value <= 1 + 1e-9.
#include <algorithm>

#include "design/rules.h"

namespace tagforge::design {

RuleResult ruleFootprint(const CheckInput& in) {
  geometry::CrArrayParams t = in.tag;
  const Eigen::AlignedBox3d fp = geometry::crArrayFootprint(t);
  const double fx = fp.max().x() - fp.min().x(), fy = fp.max().y() - fp.min().y();
  const FabricationLimits& L = in.requirements.fabrication;
  RuleResult r;
  r.id = std::string("footprint");
  r.unit = std::string("-");
  r.value = std::max(fx / L.max_footprint_x, fy / L.max_footprint_y);
  r.limit = 1.0;
  r.pass = r.value <= 1.0 + 1e-9;
  r.message = "footprint " + ruleFmt("%.1f", fx * 1e3) + " x " + ruleFmt("%.1f", fy * 1e3) + " mm vs limit " +
              ruleFmt("%.1f", L.max_footprint_x * 1e3) + " x " + ruleFmt("%.1f", L.max_footprint_y * 1e3) +
              " mm: largest ratio " + ruleFmt("%.3f", r.value) + (r.pass ? " <= " : " > ") + "limit 1";
  return r;
}

}  // namespace tagforge::design
