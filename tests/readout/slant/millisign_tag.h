#pragma once
// The MilliSign tag of the slant tests (examples/millisign_8bit.json: d_x 75 mm, n_y = 8 at 36 mm,
// CR 23 / 23 / 69.1 mm), with any bit string.
#include <string>

#include "geometry/generators.h"

namespace tagforge::readout::test {

inline geometry::CrArrayParams millisignTag(const std::string& bits = "11000101") {
  geometry::CrArrayParams p;
  p.bits = bits;
  p.d_x = 0.075;
  p.n_y = 8;
  p.p_y = 0.036;
  p.a1 = p.a2 = 0.023;
  p.a3 = 0.0691;
  return p;
}

}  // namespace tagforge::readout::test
