#include "core/units.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <vector>

namespace tagforge {
namespace {

enum class Scale { Linear, DbPower };  // DbPower: 10^(x/10) * factor

struct UnitDef {
  const char* name;
  double factor;  // SI per unit (after dB conversion for DbPower)
  Scale scale;
};

const std::vector<UnitDef>& unitsFor(Quantity q) {
  static const std::vector<UnitDef> length = {{"m", 1.0, Scale::Linear},   {"cm", 1e-2, Scale::Linear},
                                              {"mm", 1e-3, Scale::Linear}, {"um", 1e-6, Scale::Linear},
                                              {"in", 0.0254, Scale::Linear}};
  static const std::vector<UnitDef> freq = {{"Hz", 1.0, Scale::Linear},
                                            {"kHz", 1e3, Scale::Linear},
                                            {"MHz", 1e6, Scale::Linear},
                                            {"GHz", 1e9, Scale::Linear}};
  static const std::vector<UnitDef> time = {{"s", 1.0, Scale::Linear},
                                            {"ms", 1e-3, Scale::Linear},
                                            {"us", 1e-6, Scale::Linear},
                                            {"ns", 1e-9, Scale::Linear}};
  static const std::vector<UnitDef> angle = {{"deg", kPi / 180.0, Scale::Linear},
                                             {"rad", 1.0, Scale::Linear}};
  static const std::vector<UnitDef> power = {{"W", 1.0, Scale::Linear},
                                             {"mW", 1e-3, Scale::Linear},
                                             {"dBm", 1e-3, Scale::DbPower},
                                             {"dBW", 1.0, Scale::DbPower}};
  static const std::vector<UnitDef> gain = {{"dBi", 1.0, Scale::DbPower}, {"dB", 1.0, Scale::DbPower}};
  static const std::vector<UnitDef> rcs = {{"m2", 1.0, Scale::Linear},
                                           {"m^2", 1.0, Scale::Linear},
                                           {"dBsm", 1.0, Scale::DbPower}};
  static const std::vector<UnitDef> density = {{"kg/m^3", 1.0, Scale::Linear},
                                               {"kg/m3", 1.0, Scale::Linear},
                                               {"g/cm^3", 1000.0, Scale::Linear},
                                               {"g/cm3", 1000.0, Scale::Linear}};
  static const std::vector<UnitDef> none = {};
  switch (q) {
    case Quantity::Length: return length;
    case Quantity::Frequency: return freq;
    case Quantity::Time: return time;
    case Quantity::Angle: return angle;
    case Quantity::Power: return power;
    case Quantity::Gain: return gain;
    case Quantity::Rcs: return rcs;
    case Quantity::Density: return density;
    case Quantity::Dimensionless: return none;
  }
  return none;
}

std::string trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

}  // namespace

const char* quantityName(Quantity q) {
  switch (q) {
    case Quantity::Length: return "length";
    case Quantity::Frequency: return "frequency";
    case Quantity::Time: return "time";
    case Quantity::Angle: return "angle";
    case Quantity::Power: return "power";
    case Quantity::Gain: return "gain";
    case Quantity::Rcs: return "radar cross section";
    case Quantity::Density: return "density";
    case Quantity::Dimensionless: return "number";
  }
  return "value";
}

const char* siUnit(Quantity q) {
  switch (q) {
    case Quantity::Length: return "m";
    case Quantity::Frequency: return "Hz";
    case Quantity::Time: return "s";
    case Quantity::Angle: return "rad";
    case Quantity::Power: return "W";
    case Quantity::Gain: return "";
    case Quantity::Rcs: return "m^2";
    case Quantity::Density: return "kg/m^3";
    case Quantity::Dimensionless: return "";
  }
  return "";
}

std::string acceptedUnits(Quantity q) {
  std::string out;
  for (const auto& u : unitsFor(q)) {
    if (!out.empty()) out += ", ";
    out += u.name;
  }
  return out.empty() ? std::string("none (a plain number)") : out;
}

std::string formatQuantity(double si, Quantity q) {
  char buf[64];
  switch (q) {
    case Quantity::Length: std::snprintf(buf, sizeof buf, "%.6g mm", si * 1e3); break;
    case Quantity::Frequency: std::snprintf(buf, sizeof buf, "%.6g GHz", si * 1e-9); break;
    case Quantity::Time: std::snprintf(buf, sizeof buf, "%.6g us", si * 1e6); break;
    case Quantity::Angle: std::snprintf(buf, sizeof buf, "%.6g deg", radToDeg(si)); break;
    default: std::snprintf(buf, sizeof buf, "%.6g %s", si, siUnit(q)); break;
  }
  return buf;
}

double bareToSi(double value, Quantity q) {
  return q == Quantity::Angle ? degToRad(value) : value;
}

double parseQuantity(std::string_view text_in, Quantity q) {
  const std::string text = trim(text_in);
  if (text.empty()) throw std::invalid_argument("empty " + std::string(quantityName(q)) + " string");
  const char* begin = text.c_str();
  char* end = nullptr;
  // Only plain decimal numbers: strtod would also take "nan", "inf" and hex floats.
  const char c0 = begin[0];
  if (!(std::isdigit(static_cast<unsigned char>(c0)) || c0 == '-' || c0 == '+' || c0 == '.'))
    throw std::invalid_argument("'" + text + "' does not start with a number");
  const double value = std::strtod(begin, &end);
  if (end == begin) throw std::invalid_argument("'" + text + "' does not start with a number");
  const std::string numPart(begin, static_cast<size_t>(end - begin));
  for (char c : numPart)
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.' ||
          c == 'e' || c == 'E'))
      throw std::invalid_argument("'" + text + "' is not a finite decimal number");
  if (!std::isfinite(value)) throw std::invalid_argument("'" + text + "' is not a finite number");
  const std::string unit = trim(std::string_view(end));
  if (unit.empty()) return bareToSi(value, q);
  for (const auto& u : unitsFor(q)) {
    if (unit == u.name) {
      const double si = u.scale == Scale::Linear ? value * u.factor
                                                 : std::pow(10.0, value / 10.0) * u.factor;
      if (!std::isfinite(si)) throw std::invalid_argument("'" + text + "' overflows");
      return si;
    }
  }
  throw std::invalid_argument("unknown " + std::string(quantityName(q)) + " unit '" + unit +
                              "' in '" + text + "'; allowed: " + acceptedUnits(q));
}

std::vector<double> parseValueList(std::string_view text, Quantity q) {
  const std::string t = trim(text);
  if (t.empty()) throw std::invalid_argument("empty list");
  std::vector<double> out;
  if (t.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    size_t start = 0;
    for (size_t i = 0; i <= t.size(); ++i)
      if (i == t.size() || t[i] == ':') {
        parts.push_back(t.substr(start, i - start));
        start = i + 1;
      }
    if (parts.size() != 3) throw std::invalid_argument("'" + t + "': a range is start:stop:step");
    const double a = parseQuantity(parts[0], q), b = parseQuantity(parts[1], q), step = parseQuantity(parts[2], q);
    if (!(step > 0)) throw std::invalid_argument("'" + t + "': the step must be > 0");
    if (b < a) throw std::invalid_argument("'" + t + "': stop is below start");
    const double n = (b - a) / step;
    if (n > 1e7) throw std::invalid_argument("'" + t + "': more than 10^7 values");
    const auto count = static_cast<size_t>(std::floor(n + 1e-9)) + 1;
    for (size_t i = 0; i < count; ++i) out.push_back(a + static_cast<double>(i) * step);
    // Land exactly on stop when it lies on the grid (avoids 64.99999 for 30:65:5).
    if (std::abs(out.back() - b) <= 1e-9 * step) out.back() = b;
    return out;
  }
  size_t start = 0;
  for (size_t i = 0; i <= t.size(); ++i)
    if (i == t.size() || t[i] == ',') {
      out.push_back(parseQuantity(t.substr(start, i - start), q));
      start = i + 1;
    }
  return out;
}

}  // namespace tagforge
