// UHF-RFID SAR scenario run in-process: the matching function C_AP of tag 0 (trial 0) over the
// hypothesis plane with the true and estimated positions, and the error CDF over tags x trials.
#include <algorithm>
#include <cmath>

#include "report/sections.h"
#include "report/svg_plot.h"

namespace tagforge::report {

Section sarSection(const readout::SarScenario& sc, const readout::SarRunResult& r, uint64_t seed, const std::string& source) {
  Section s{"sar", "UHF-RFID SAR localization (sar scenario " + source + ")", {}};
  const std::string how = "tagforge readout sar of " + source + ": reader at " + fmtNum(sc.reader.frequency_hz / 1e6, 5) + " MHz, " +
                          std::to_string(r.dims) + "-D search, " + std::to_string(r.tags.size()) + " tag(s) x " +
                          std::to_string(r.trials) + " trial(s), seed " + std::to_string(seed) + ", errors GNSS " +
                          fmtNum(sc.errors.gnss_m * 100, 3) + " cm, RSSI " + fmtNum(sc.errors.rssi_db, 3) + " dB, phase " +
                          fmtNum(sc.errors.phase_rad, 3) + " rad";
  s.add(Paragraph{how + ": mean error " + fmtFixed(r.mean_error_m * 100, 2) + " cm, std " + fmtFixed(r.std_error_m * 100, 2) +
                  " cm, max " + fmtFixed(r.max_error_m * 100, 2) + " cm; " + std::to_string(r.sampling_violations) +
                  " steps beyond the sampling limit " + fmtFixed(r.sampling_limit_m * 100, 2) + " cm."});
  const readout::SarBox& b = r.image_box;
  if (!r.image.empty() && b.n[0] >= 2 && b.n[1] >= 2 && !r.tags.empty()) {
    const auto& t0 = r.tags.front();
    // The z slice nearest the truth (3-D boxes).
    int k = 0;
    if (b.dims == 3 && b.n[2] > 1)
      k = std::clamp(static_cast<int>(std::lround((t0.truth.z() - b.lo[2]) / b.step[2])), 0, b.n[2] - 1);
    std::vector<double> xs, ys, z(size_t(b.n[0]) * size_t(b.n[1]));
    for (int i = 0; i < b.n[0]; ++i) xs.push_back(b.lo[0] + i * b.step[0]);
    for (int j = 0; j < b.n[1]; ++j) ys.push_back(b.lo[1] + j * b.step[1]);
    for (int j = 0; j < b.n[1]; ++j)
      for (int i = 0; i < b.n[0]; ++i)
        z[size_t(j) * b.n[0] + i] = r.image[size_t(i) + size_t(b.n[0]) * (size_t(j) + size_t(b.n[1]) * size_t(k))];
    // Decimate very large images to at most ~200 x 200 cells (every di-th sample) to keep the page small.
    const int di = std::max(1, (b.n[0] + 199) / 200), dj = std::max(1, (b.n[1] + 199) / 200);
    std::vector<double> xd, yd, zd;
    for (int i = 0; i < b.n[0]; i += di) xd.push_back(xs[size_t(i)]);
    for (int j = 0; j < b.n[1]; j += dj) yd.push_back(ys[size_t(j)]);
    for (int j = 0; j < b.n[1]; j += dj)
      for (int i = 0; i < b.n[0]; i += di) zd.push_back(z[size_t(j) * b.n[0] + i]);
    Plot p("x (m)", "y (m)", 720, 560);
    p.title("Matching function C_AP of tag 0").equalAspect();
    p.heatMap({xd, yd, zd, "C_AP (-)", 0, 0});
    double zmax = 0;
    for (double v : z) zmax = std::max(zmax, v);
    p.contour(xd, yd, zd, 0.5 * zmax, "C = C_peak / 2", {7, false, 1.4});
    p.scatter({t0.truth.x()}, {t0.truth.y()}, "true position", {2, MarkerShape::Circle, 6, false});
    p.scatter({t0.estimate.x()}, {t0.estimate.y()}, "estimate", {1, MarkerShape::Cross, 6, true});
    s.add(Figure{p.svg(), "Matching function C_AP (Eq. 9) of tag 0 in trial 0 over the hypothesis box (" + std::to_string(b.n[0]) + " x " +
                              std::to_string(b.n[1]) + " cells of " + fmtNum(b.step[0] * 100, 3) + " x " + fmtNum(b.step[1] * 100, 3) +
                              " cm" + (b.dims == 3 ? ", slice z = " + fmtNum(b.lo[2] + k * b.step[2], 4) + " m" : "") +
                              (di > 1 || dj > 1 ? ", shown every " + std::to_string(di) + " x " + std::to_string(dj) + " cells" : "") +
                              "), with the -3 dB contour, the true and the estimated position (mean over trials). " + how + "."});
  }
  std::vector<double> errs;
  for (const auto& t : r.tags)
    for (double e : t.errors) errs.push_back(e * 100);
  if (!errs.empty()) {
    std::vector<double> x, p;
    empiricalCdf(errs, &x, &p);
    Plot c("localization error (cm)", "CDF (-)");
    c.title("Localization error CDF");
    c.line(x, p, "SAR, " + std::to_string(errs.size()) + " tag-trials", {0, false, 2});
    if (sc.max_error_m) c.vline(*sc.max_error_m * 100, "max_error " + fmtNum(*sc.max_error_m * 100, 3) + " cm", {1, true, 1.4});
    c.yRange(0, 1.02);
    s.add(Figure{c.svg(), "Empirical CDF of |estimate - truth| (searched coordinates) over tags and trials. " + how + "."});
  }
  Table t{{"tag", "truth (m)", "estimate (m)", "error (cm)", "readings", "-3 dB width maj/min (cm)", "PSLR"}, {}, {},
          "Per tag (at most 40 rows). " + how + "."};
  for (size_t i = 0; i < r.tags.size() && i < 40; ++i) {
    const auto& g = r.tags[i];
    auto v3 = [&](const Eigen::Vector3d& v) {
      std::string o = "(";
      o += fmtFixed(v.x(), 3);
      o += ", ";
      o += fmtFixed(v.y(), 3);
      if (r.dims == 3) {
        o += ", ";
        o += fmtFixed(v.z(), 3);
      }
      o += ")";
      return o;
    };
    t.rows.push_back({std::to_string(i), v3(g.truth), v3(g.estimate), fmtFixed(g.error_m * 100, 2), std::to_string(g.readings),
                      fmtFixed(g.w_maj * 100, 1) + " / " + fmtFixed(g.w_min * 100, 1), fmtNum(g.pslr, 3)});
    const bool ok = g.localized && (!sc.max_error_m || g.error_m <= *sc.max_error_m);
    t.row_class.push_back(ok ? "pass" : "fail");
  }
  s.add(t);
  return s;
}

}  // namespace tagforge::report
