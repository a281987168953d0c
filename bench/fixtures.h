#pragma once
// Shared benchmark inputs.
#include "geometry/generators.h"

namespace tagforge::bench {

// The MilliSign 8-bit tag of examples/millisign_8bit.json.
inline geometry::CrArrayParams millisignParams() {
  geometry::CrArrayParams p;
  p.bits = "11000101";
  p.d_x = 75e-3;
  p.n_y = 8;
  p.p_y = 36e-3;
  p.a1 = p.a2 = 23e-3;
  p.a3 = 69.1e-3;
  return p;
}

}  // namespace tagforge::bench
