// Step 2: side ratio s1 = a3 / a1 (a1 = a2 = a from the CR size). For each candidate s1 the
// mounted CR (CONVENTIONS' mounting, tilt fixed by the requirements) is swept with SBR:
//   theta cut at phi = 0, theta = 0, step, ... < 90 deg: the triple-bounce maximum is taken from
//     theta >= theta_exclude (near theta = 0 the two 45-degree faces form a dihedral whose
//     double-bounce spike is not the operating lobe), theta_min..theta_max is the contiguous
//     range around it within window_db of the maximum (MilliSign Sec. 5.2: "within 5 dB");
//   phi cut at theta_peak, phi in [-span, span]: phi_min..phi_max contiguous around phi = 0
//     within window_db of the same maximum (or of the phi cut's own, if larger).
// With tilt_values the search runs over s1 x tilt (the tilt rotates the CR about the tag's y
// axis, raising a3); candidates taller than max_cr_height are skipped. Ties in phi_width go to
// the smaller tilt, then the smaller s1.
// A candidate covers the region when its theta cut covers the required theta range (theta_min <=
// required min, theta_max >= required max) AND every point of the region grid (theta x phi,
// region_step, ends included) lies within window_db of the maximum: the phi = 0 cut alone misses
// the region's corners (high theta, large |phi|), where the CR is weakest. Among the covering
// candidates the widest phi_width wins (MilliSign Fig. 5d: theta_max and phi_width trade off). If
// none covers, the one whose weakest region point is closest to the maximum is chosen and the
// reason says so.
//
// | option        | unit | default                     | valid range |
// |---------------|------|-----------------------------|-------------|
// | s1_values     | -    | 1, 1.5, 2, 2.5, 3, 3.5, 4   | (0, 20]     |
// | theta_step    | rad  | 3 deg                       | (0, 10 deg] |
// | phi_step      | rad  | 3 deg                       | (0, 10 deg] |
// | phi_span      | rad  | 60 deg                      | (0, 89 deg] |
// | window_db     | dB   | 5                           | > 0         |
// | theta_exclude | rad  | 10 deg                      | [0, 30 deg] |
// | pol           | -    | VV (MilliSign: vertical)    | VV, HH      |
// | sbr           | -    | SbrOptions defaults         | em/sbr.h    |
// | tilt_values   | rad  | empty (the given tilt only) | [0, 45 deg] |
// | max_cr_height | m    | infinite                    | > 0         |
// | region_step   | rad  | 5 deg                       | (0, 10 deg] |
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "design/steps.h"
#include "em/sweep.h"
#include "geometry/generators.h"

namespace tagforge::design {

namespace {

double dbsm(const em::Complex& s) { return 10.0 * std::log10(std::max(std::norm(s), 1e-30)); }

std::vector<double> grid(double lo, double hi, double step) {
  std::vector<double> g;
  const int n = static_cast<int>(std::floor((hi - lo) / step + 1e-9));
  for (int i = 0; i <= n; ++i) g.push_back(lo + i * step);
  return g;
}
}  // namespace

OperatingRange operatingRange(double a, double s1, double tilt, double freq_hz, const SideRatioOptions& opt,
                              std::vector<double>* theta_grid, std::vector<double>* phi_grid) {
  TF_CHECK_GT(opt.theta_step, 0.0);
  TF_CHECK_GT(opt.phi_step, 0.0);
  const geometry::Mesh m = geometry::makeMountedCr(a, a, s1 * a, tilt);
  const em::SbrSolver solver(m, opt.sbr);
  OperatingRange out;
  out.s1 = s1;
  out.tilt = tilt;

  em::SweepSpec sw;
  sw.freqs_hz = {freq_hz};
  sw.theta = grid(0.0, degToRad(89.9), opt.theta_step);
  sw.phi = {0.0};
  sw.pols = {opt.pol};
  const em::SweepResult rt = em::runSweep(solver, sw);
  for (size_t t = 0; t < sw.theta.size(); ++t) out.theta_cut_dbsm.push_back(dbsm(rt.map.at(0, t, 0, 0)));
  size_t first = 0;
  while (first < sw.theta.size() && sw.theta[first] < opt.theta_exclude - 1e-12) ++first;
  TF_CHECK_LT(first, sw.theta.size());
  const auto& db = out.theta_cut_dbsm;
  const size_t peak = static_cast<size_t>(std::max_element(db.begin() + static_cast<long>(first), db.end()) - db.begin());
  out.theta_peak = sw.theta[peak];
  out.peak_dbsm = db[peak];
  size_t lo = peak, hi = peak;
  while (lo > first && db[lo - 1] >= out.peak_dbsm - opt.window_db) --lo;
  while (hi + 1 < db.size() && db[hi + 1] >= out.peak_dbsm - opt.window_db) ++hi;
  out.theta_min = sw.theta[lo];
  out.theta_max = sw.theta[hi];
  if (theta_grid) *theta_grid = sw.theta;
  out.theta_map = rt.map;

  em::SweepSpec sp = sw;
  sp.theta = {out.theta_peak};
  sp.phi = grid(-opt.phi_span, opt.phi_span, opt.phi_step);
  const em::SweepResult rp = em::runSweep(solver, sp);
  for (size_t p = 0; p < sp.phi.size(); ++p) out.phi_cut_dbsm.push_back(dbsm(rp.map.at(0, 0, p, 0)));
  const auto& dp = out.phi_cut_dbsm;
  size_t centre = 0;
  for (size_t p = 0; p < sp.phi.size(); ++p)
    if (std::abs(sp.phi[p]) < std::abs(sp.phi[centre])) centre = p;
  const double ref = std::max(out.peak_dbsm, *std::max_element(dp.begin(), dp.end()));
  size_t plo = centre, phi_hi = centre;
  while (plo > 0 && dp[plo - 1] >= ref - opt.window_db) --plo;
  while (phi_hi + 1 < dp.size() && dp[phi_hi + 1] >= ref - opt.window_db) ++phi_hi;
  out.phi_min = sp.phi[plo];
  out.phi_max = sp.phi[phi_hi];
  out.phi_width = out.phi_max - out.phi_min;
  if (phi_grid) *phi_grid = sp.phi;
  out.phi_map = rp.map;
  return out;
}

SideRatioResult chooseSideRatio(double a, double freq_hz, const ReadRegion& region, double tilt,
                                const SideRatioOptions& opt) {
  TF_CHECK(!opt.s1_values.empty());
  SideRatioResult r;
  const double tol = 1e-9;
  const std::vector<double> tilts = opt.tilt_values.empty() ? std::vector<double>{tilt} : opt.tilt_values;
  for (double t : tilts)
    for (double s1 : opt.s1_values) {
      if (mountedCrBox(a, a, s1 * a, t).max().z() > opt.max_cr_height) {
        ++r.skipped_height;
        continue;
      }
      OperatingRange o = operatingRange(a, s1, t, freq_hz, opt, &r.theta_grid, &r.phi_grid);
      ArraySizeOptions ro;
      ro.theta_step = ro.phi_step = opt.region_step;
      ro.pol = opt.pol;
      ro.sbr = opt.sbr;
      const double worst = crWorstRcs(a, a, s1 * a, t, freq_hz, region, ro, &o.region_theta_worst,
                                      &o.region_phi_worst, &o.region_map);
      o.region_min_dbsm = 10.0 * std::log10(std::max(worst, 1e-30));
      o.region_min_rel_db = o.region_min_dbsm - o.peak_dbsm;
      o.covers = o.theta_min <= region.theta_min + tol && o.theta_max >= region.theta_max - tol &&
                 o.region_min_rel_db >= -opt.window_db - tol;
      r.curve.push_back(std::move(o));
    }
  if (r.curve.empty())
    throw InputError("", "/fabrication/max_height",
                     "no CR candidate fits the height limit (every s1 and tilt candidate is taller)");
  // Prefer covering candidates with the widest phi_width; among equal widths the smaller s1.
  bool anyCovers = false;
  for (size_t i = 0; i < r.curve.size(); ++i) {
    const auto& c = r.curve[i];
    if (!c.covers) continue;
    if (!anyCovers || c.phi_width > r.curve[r.chosen].phi_width + tol) r.chosen = i;
    anyCovers = true;
  }
  if (!anyCovers) {
    double best = -1e9;
    for (size_t i = 0; i < r.curve.size(); ++i)
      if (r.curve[i].region_min_rel_db > best + tol) {
        best = r.curve[i].region_min_rel_db;
        r.chosen = i;
      }
  }
  const OperatingRange& c = r.curve[r.chosen];
  r.s1 = c.s1;
  r.tilt = c.tilt;
  char buf[900];
  std::snprintf(buf, sizeof buf,
                "%s: s1 = %.3g, tilt %.0f deg gives theta %.0f..%.0f deg (peak %.1f dBsm at %.0f deg) and phi_width %.0f deg "
                "(phi %.0f..%.0f deg) within %.3g dB of the triple-bounce maximum; over the required region (theta "
                "%.0f..%.0f deg, phi %.0f..%.0f deg, %.3g-deg grid) its weakest point is %.1f dBsm (%+.2f dB) at theta "
                "%.1f, phi %.1f deg; %zu candidates swept (MilliSign Sec. 5.2, Fig. 5d)",
                anyCovers ? "widest phi_width among the s1 whose operating range holds the required region"
                          : "NO candidate's operating range holds the whole required region; the one whose weakest "
                            "region point is closest to the maximum",
                c.s1, radToDeg(c.tilt), radToDeg(c.theta_min), radToDeg(c.theta_max), c.peak_dbsm, radToDeg(c.theta_peak),
                radToDeg(c.phi_width), radToDeg(c.phi_min), radToDeg(c.phi_max), opt.window_db,
                radToDeg(region.theta_min), radToDeg(region.theta_max), radToDeg(region.phi_min), radToDeg(region.phi_max),
                radToDeg(opt.region_step), c.region_min_dbsm, c.region_min_rel_db, radToDeg(c.region_theta_worst),
                radToDeg(c.region_phi_worst), r.curve.size());
  r.reason = buf;
  if (r.skipped_height) r.reason += "; " + std::to_string(r.skipped_height) + " candidates skipped (taller than the height limit)";
  return r;
}

}  // namespace tagforge::design
