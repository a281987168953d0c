#include <algorithm>
#include <cmath>
#include <cstdio>

#include "report/sections.h"

namespace tagforge::report {

std::string fmtFixed(double v, int decimals) {
  if (!std::isfinite(v)) return std::isnan(v) ? "n/a" : (v > 0 ? "inf" : "-inf");
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s.size() > 1 && s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string fmtMm(double metres) { return fmtFixed(metres * 1e3, 1) + " mm"; }

std::string shortHash(const std::string& hex) { return hex.size() > 12 ? hex.substr(0, 12) : hex; }

void empiricalCdf(std::vector<double> v, std::vector<double>* xs, std::vector<double>* ps) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  std::sort(v.begin(), v.end());
  xs->clear(), ps->clear();
  const double n = static_cast<double>(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    // A staircase: the step up at each sample.
    xs->push_back(v[i]);
    ps->push_back(double(i) / n);
    xs->push_back(v[i]);
    ps->push_back(double(i + 1) / n);
  }
}

std::vector<double> uniqueSorted(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  std::vector<double> u;
  for (double x : v)
    if (u.empty() || std::abs(x - u.back()) > 1e-9 * std::max(1.0, std::abs(x))) u.push_back(x);
  return u;
}

}  // namespace tagforge::report
