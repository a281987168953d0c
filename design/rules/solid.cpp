// Rule solid: the fabrication solid (geometry::unionPieces of crArrayPieces, CGAL corefinement)
// is closed, manifold and free of self-intersections; a failure of the union counts as a failed
// rule (its message is reported).
//   value = 1 if closed && manifold && !self_intersecting, else 0      limit = 1
#include <exception>

#include "design/rules.h"
#include "geometry/solid.h"

namespace tagforge::design {

RuleResult ruleSolid(const CheckInput& in) {
  RuleResult r;
  r.id = std::string("solid");
  r.unit = std::string("-");
  r.limit = 1.0;
  try {
    const geometry::Solid s = geometry::unionPieces(geometry::crArrayPieces(in.tag, in.fabrication));
    const geometry::SolidReport& q = s.report;
    r.pass = q.closed && q.manifold && !q.self_intersecting;
    r.value = r.pass ? 1.0 : 0.0;
    r.message = std::string("fabrication solid: closed ") + (q.closed ? "yes" : "NO") + ", manifold " +
                (q.manifold ? "yes" : "NO") + ", self-intersecting " + (q.self_intersecting ? "YES" : "no") +
                ", volume " + ruleFmt("%.4g", q.volume_m3 * 1e6) + " cm^3, mass " + ruleFmt("%.4g", q.mass_kg * 1e3) +
                " g: value " + ruleFmt("%.0f", r.value) + ", limit 1";
  } catch (const std::exception& e) {
    r.pass = false;
    r.value = 0.0;
    r.message = std::string("fabrication solid could not be built (value 0, limit 1): ") + e.what();
  }
  return r;
}

}  // namespace tagforge::design
