// Rule framing: the first and the last bit are '1' (the slant-range decoder uses them to find
// the bit spacing; design/framing.cpp frameBits).
//   value = number of the two framing bits (first, last) that are '1'      limit = 2
//   pass when value >= 2 (a one-bit tag counts its bit once and fails: it has no framing pair).
#include "design/rules.h"

namespace tagforge::design {

RuleResult ruleFraming(const CheckInput& in) {
  const std::string& b = in.tag.bits;
  RuleResult r;
  r.id = std::string("framing");
  r.unit = std::string("bits");
  const bool first = !b.empty() && b.front() == '1';
  const bool last = b.size() >= 2 && b.back() == '1';
  r.value = (first ? 1 : 0) + (last ? 1 : 0);
  r.limit = 2;
  r.pass = r.value >= r.limit;
  r.message = std::to_string(static_cast<int>(r.value)) + " of the 2 framing bits are '1' (limit 2): bits \"" + b +
              "\", first '" + (b.empty() ? std::string("-") : b.substr(0, 1)) + "', last '" +
              (b.size() < 2 ? std::string("-") : b.substr(b.size() - 1)) + "'; payload capacity " +
              std::to_string(b.size() >= 2 ? b.size() - 2 : 0) + " bits";
  return r;
}

}  // namespace tagforge::design
