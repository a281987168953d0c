// Fit parameters: JSON pointers into the radar profile with a unit, a start value and bounds
// (the --fit syntax is in calibrate.h).
//
// | part      | unit       | default                         | valid                                   | source |
// |-----------|------------|---------------------------------|-----------------------------------------|--------|
// | INIT      | INIT's own | the profile's value at POINTER  | finite, within [LO, HI]                 | user   |
// | LO, HI    | INIT's     | unbounded                       | LO < HI                                 | user   |
// | STEP      | INIT's     | step_fraction (HI - LO); 0.1 dB; 1e-3 max(|x|, 1) | (0, (HI - LO) / 2]    | docs/calibrate.md |
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "readout/calibrate/calibrate.h"

namespace tagforge::readout::calibrate {

namespace {

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

// "3dB" -> (3, "dB"); "0.5" -> (0.5, ""); "-12 dBm" -> (-12, "dBm").
bool splitNumberUnit(const std::string& text, double* value, std::string* unit) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || !std::isfinite(v)) return false;
  *value = v;
  *unit = trim(std::string(end));
  return true;
}

bool isDbUnit(const std::string& u) { return u.rfind("dB", 0) == 0; }

// Every --fit unit must be one the engine's parser accepts for some quantity: the parse of the
// applied profile checks it for the key it names (an angle in "dB" is refused there).
}  // namespace

Json parameterValueJson(double value, const std::string& unit) {
  if (unit.empty()) return value;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g %s", value, unit.c_str());
  return std::string(buf);
}

std::vector<FitParameter> parseFitList(const std::string& text, const Json& profile, double step_fraction) {
  std::vector<FitParameter> out;
  if (trim(text).empty()) throw InputError("--fit", "", "give the parameters to fit, e.g. --fit /losses=0dB:0dB:30dB");
  size_t start = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    const std::string item = trim(text.substr(start, comma - start));
    start = comma + 1;
    if (item.empty()) throw InputError("--fit", "", "empty parameter in \"" + text + "\"");
    FitParameter p;
    // POINTER[=INIT][:LO:HI[:STEP]]
    std::string head = item, lo, hi, step;
    const size_t c1 = item.find(':');
    if (c1 != std::string::npos) {
      const size_t c2 = item.find(':', c1 + 1);
      const size_t c3 = c2 == std::string::npos ? c2 : item.find(':', c2 + 1);
      if (c2 == std::string::npos || (c3 != std::string::npos && item.find(':', c3 + 1) != std::string::npos))
        throw InputError("--fit", "", "\"" + item + "\": bounds are written POINTER[=INIT]:LO:HI[:STEP]");
      head = item.substr(0, c1);
      lo = item.substr(c1 + 1, c2 - c1 - 1);
      hi = c3 == std::string::npos ? item.substr(c2 + 1) : item.substr(c2 + 1, c3 - c2 - 1);
      if (c3 != std::string::npos) step = item.substr(c3 + 1);
    }
    std::string init;
    const size_t eq = head.find('=');
    if (eq != std::string::npos) {
      init = head.substr(eq + 1);
      head = head.substr(0, eq);
    }
    p.pointer = trim(head);
    if (p.pointer.empty() || p.pointer[0] != '/')
      throw InputError("--fit", "", "\"" + item + "\": a parameter is a JSON pointer into the radar profile, starting with '/' (e.g. /losses)");
    Json::json_pointer ptr;
    try {
      ptr = Json::json_pointer(p.pointer);
    } catch (const std::exception& e) {
      throw InputError("--fit", "", "\"" + p.pointer + "\": not a JSON pointer: " + e.what());
    }
    for (const auto& q : out)
      if (q.pointer == p.pointer) throw InputError("--fit", "", "\"" + p.pointer + "\" is given twice");
    // The parents must be objects (or absent: created); the pointer must not index an array.
    {
      const Json* node = &profile;
      std::string walked;
      Json::json_pointer acc;
      std::vector<std::string> tokens;
      for (Json::json_pointer t = ptr; !t.empty(); t = t.parent_pointer()) tokens.insert(tokens.begin(), t.back());
      for (size_t i = 0; i + 1 < tokens.size() && node; ++i) {
        if (!node->is_object())
          throw InputError("--fit", "", "\"" + p.pointer + "\": the profile's " + (walked.empty() ? "top level" : walked) +
                                            " is " + jsonTypeName(*node) + ", not an object");
        walked += "/" + tokens[i];
        node = node->contains(tokens[i]) ? &(*node)[tokens[i]] : nullptr;
      }
      if (node && !node->is_object())
        throw InputError("--fit", "", "\"" + p.pointer + "\": the profile's " + (walked.empty() ? "top level" : walked) +
                                          " is " + jsonTypeName(*node) + ", not an object");
    }
    if (!init.empty()) {
      if (!splitNumberUnit(init, &p.initial, &p.unit))
        throw InputError("--fit", "", "\"" + item + "\": INIT must be a number with an optional unit (\"3dB\", \"12 dBm\", \"0.5\")");
    } else if (profile.contains(ptr)) {
      const Json& v = profile.at(ptr);
      if (v.is_number()) {
        p.initial = v.get<double>();
      } else if (!v.is_string() || !splitNumberUnit(v.get<std::string>(), &p.initial, &p.unit)) {
        throw InputError("--fit", "", "\"" + p.pointer + "\": the profile's value there is " + jsonTypeName(v) +
                                          ", not a number or a \"VALUE UNIT\" string; give a start value (" + p.pointer + "=VALUE)");
      }
    } else {
      throw InputError("--fit", "", "\"" + p.pointer + "\": the profile does not set it; give the start value with its unit (e.g. " +
                                        p.pointer + "=0dB)");
    }
    auto bound = [&](const std::string& s, const char* which) {
      double v;
      std::string u;
      if (!splitNumberUnit(s, &v, &u))
        throw InputError("--fit", "", "\"" + item + "\": " + which + " bound \"" + s + "\" is not a number with an optional unit");
      if (!u.empty() && u != p.unit)
        throw InputError("--fit", "", "\"" + item + "\": the " + which + " bound is in \"" + u + "\", the start value in \"" + p.unit +
                                          "\" (write both in one unit)");
      return v;
    };
    if (c1 != std::string::npos) {
      p.lo = bound(lo, "lower");
      p.hi = bound(hi, "upper");
      if (!(p.lo < p.hi)) throw InputError("--fit", "", "\"" + item + "\": LO must be below HI");
      if (p.initial < p.lo || p.initial > p.hi)
        throw InputError("--fit", "", "\"" + item + "\": the start value " + std::to_string(p.initial) + " lies outside [LO, HI]");
    }
    p.step = p.bounded() ? step_fraction * (p.hi - p.lo) : isDbUnit(p.unit) ? 0.1 : 1e-3 * std::max(std::abs(p.initial), 1.0);
    if (!step.empty()) {
      p.step = bound(step, "step");
      if (!(p.step > 0.0) || p.step > 0.5 * (p.hi - p.lo)) throw InputError("--fit", "", "\"" + item + "\": STEP must lie in (0, (HI - LO) / 2]");
    }
    out.push_back(p);
    if (comma == text.size()) break;
  }
  return out;
}

Json applyParameters(const Json& profile, const std::vector<FitParameter>& params, const std::vector<double>& x) {
  Json j = profile;
  for (size_t i = 0; i < params.size(); ++i) j[Json::json_pointer(params[i].pointer)] = parameterValueJson(x[i], params[i].unit);
  return j;
}

}  // namespace tagforge::readout::calibrate
