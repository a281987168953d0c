#include "em/types.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace tagforge::em {

const char* polName(Pol p) {
  switch (p) {
    case Pol::VV: return "VV";
    case Pol::HH: return "HH";
    case Pol::VH: return "VH";
    case Pol::HV: return "HV";
  }
  return "?";
}

Pol parsePol(const std::string& s) {
  std::string u = s;
  std::transform(u.begin(), u.end(), u.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  for (Pol p : kAllPols)
    if (u == polName(p)) return p;
  throw std::invalid_argument("unknown polarization '" + s + "'; allowed: VV, HH, VH, HV");
}

}  // namespace tagforge::em
