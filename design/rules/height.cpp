// Rule height: the tag fits the height limit (as design.cpp computes it, conservatively):
//   value = base_thickness + CR top above the base (mountedCrBox max z) + wall_thickness (m)
//   limit = fabrication.max_height (m); pass when value <= limit (rel. 1e-9).
#include "design/rules.h"
#include "design/steps.h"

namespace tagforge::design {

RuleResult ruleHeight(const CheckInput& in) {
  const geometry::CrArrayParams& t = in.tag;
  const Eigen::AlignedBox3d box = mountedCrBox(t.a1, t.a2, t.a3, t.tilt);
  RuleResult r;
  r.id = std::string("height");
  r.unit = std::string("m");
  r.value = t.base_thickness + box.max().z() + in.fabrication.wall_thickness;
  r.limit = in.requirements.fabrication.max_height;
  r.pass = r.value <= r.limit * (1 + 1e-9);
  r.message = "height base " + ruleFmt("%.2f", t.base_thickness * 1e3) + " + CR top " +
              ruleFmt("%.2f", box.max().z() * 1e3) + " + wall " + ruleFmt("%.2f", in.fabrication.wall_thickness * 1e3) +
              " = " + ruleFmt("%.2f", r.value * 1e3) + " mm " + (r.pass ? "<=" : ">") + " limit " +
              ruleFmt("%.2f", r.limit * 1e3) + " mm";
  return r;
}

}  // namespace tagforge::design
