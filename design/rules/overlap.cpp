// Rule overlap: no CR overlaps its neighbours at the pitch. The mounted CR's bounding box
// (design/steps.h mountedCrBox: CONVENTIONS' mounting with the tilt; the EM surface, walls not
// included, as the design step sizes it) has length L_x along x and width W_y along y:
//   clearance_x = d_x - L_x (neighbouring bits),  clearance_y = p_y - W_y (neighbouring rows,
//   only when n_y > 1)
//   value = min(clearance_x, clearance_y) (m)      limit = 0; pass when value >= -1e-9 m.
// (Checked for every pair of neighbouring positions, whatever the bits: a '0' may become '1'.)
#include <algorithm>
#include <limits>

#include "design/rules.h"
#include "design/steps.h"

namespace tagforge::design {

RuleResult ruleOverlap(const CheckInput& in) {
  const geometry::CrArrayParams& t = in.tag;
  const Eigen::AlignedBox3d box = mountedCrBox(t.a1, t.a2, t.a3, t.tilt);
  const double lx = box.max().x() - box.min().x(), wy = box.max().y() - box.min().y();
  const double cx = t.bits.size() > 1 ? t.d_x - lx : std::numeric_limits<double>::infinity();
  const double cy = t.n_y > 1 ? t.p_y - wy : std::numeric_limits<double>::infinity();
  RuleResult r;
  r.id = std::string("overlap");
  r.unit = std::string("m");
  r.value = std::min(cx, cy);
  if (!std::isfinite(r.value)) r.value = 0.0;  // one CR: nothing to overlap
  r.limit = 0.0;
  r.pass = r.value >= -1e-9;
  r.message = "smallest clearance between neighbouring CRs " + ruleFmt("%.3f", r.value * 1e3) + " mm " +
              (r.pass ? ">=" : "<") + " limit 0 mm (d_x " + ruleFmt("%.3f", t.d_x * 1e3) + " mm vs CR length " +
              ruleFmt("%.3f", lx * 1e3) + " mm; p_y " + ruleFmt("%.3f", t.p_y * 1e3) + " mm vs CR width " +
              ruleFmt("%.3f", wy * 1e3) + " mm, n_y " + std::to_string(t.n_y) + ")";
  return r;
}

}  // namespace tagforge::design
