// HD-FMCW (Hawkeye) scenario run in-process: localization error CDF against the plain FMCW FFT,
// estimates against the truth (top view), per-tag table.
#include <algorithm>
#include <cmath>

#include "report/sections.h"
#include "report/svg_plot.h"

namespace tagforge::report {

Section fskSection(const readout::FskScenario& sc, const readout::FskRunResult& r, uint64_t seed, const std::string& source) {
  Section s{"fsk", "HD-FMCW localization (fsk scenario " + source + ")", {}};
  const std::string est = sc.processing.estimator == readout::FrEstimator::Paper ? "paper (zero-pad, peak)" : "refined (Newton DTFT peak)";
  const std::string how = "tagforge readout fsk of " + source + ": " + r.mode + " mode, " + std::to_string(sc.radars.size()) +
                          " radar(s) (" + (sc.radars.empty() ? std::string("?") : sc.radars.front().name) + ", " +
                          (sc.radars.empty() ? std::string("?") : fmtNum(sc.radars.front().f_start_hz / 1e9, 4) + " GHz start, B " +
                                                                      fmtNum(sc.radars.front().bandwidth_hz / 1e6, 4) + " MHz") +
                          "), " + std::to_string(r.total) + " tags, " + std::to_string(r.trials) + " trial(s), seed " +
                          std::to_string(seed) + ", f_r estimator " + est + ", f_m elimination " +
                          (sc.processing.fm_elimination ? "on" : "off");
  s.add(Paragraph{how + ": " + std::to_string(r.detected) + " of " + std::to_string(r.total) +
                  " tags localized in every trial; median error " + fmtFixed(r.median_error_m * 1e3, 3) + " mm, p90 " +
                  fmtFixed(r.p90_error_m * 1e3, 3) + " mm."});
  std::vector<double> errs, fftErrs;
  for (const auto& t : r.tags) {
    for (double e : t.errors) errs.push_back(e * 1e3);
    if (std::isfinite(t.range_fft_error_m) && t.range_fft_error_m > 0) fftErrs.push_back(t.range_fft_error_m * 1e3);
  }
  std::vector<double> x, p;
  Plot cdf("localization error (mm)", "CDF (-)");
  cdf.title("Localization error CDF");
  empiricalCdf(errs, &x, &p);
  cdf.line(x, p, "HD-FMCW (" + std::to_string(errs.size()) + " tag-trials)", {0, false, 2});
  if (!fftErrs.empty()) {
    empiricalCdf(fftErrs, &x, &p);
    cdf.line(x, p, "FMCW FFT peak, range (" + std::to_string(fftErrs.size()) + " tags)", {1, true, 1.6});
  }
  cdf.yRange(0, 1.02);
  s.add(Figure{cdf.svg(), "Empirical CDF of |estimate - truth| per tag and trial (HD-FMCW) and of the RMS range error of the plain FMCW "
                          "FFT peak (radar 0). " + how + "."});
  // Estimates against the truth.
  std::vector<double> tx, ty, ex, ey;
  bool planar = false;
  for (const auto& t : r.tags) {
    if (t.truth.size() >= 2 && t.estimate.size() >= 2) {
      planar = true;
      tx.push_back(t.truth[0]), ty.push_back(t.truth[1]);
      ex.push_back(t.estimate[0]), ey.push_back(t.estimate[1]);
    } else if (t.truth.size() == 1 && t.estimate.size() == 1) {
      tx.push_back(t.truth[0]), ty.push_back((t.estimate[0] - t.truth[0]) * 1e3);
    }
  }
  if (planar) {
    Plot q("x (m)", "y (m)", 640, 520);
    q.title("Estimated and true positions (x, y)").equalAspect();
    q.scatter(tx, ty, "truth", {2, MarkerShape::Circle, 5, false});
    q.scatter(ex, ey, "estimate", {1, MarkerShape::Cross, 3.5, true});
    s.add(Figure{q.svg(), "True and estimated tag positions projected on the x-y plane (world frame, m; mean over trials). " + how + "."});
  } else if (!tx.empty()) {
    Plot q("true range (m)", "range error (mm)");
    q.title("Range error against range");
    q.scatter(tx, ty, "estimate - truth", {0, MarkerShape::Circle, 3.5, true});
    s.add(Figure{q.svg(), "Signed range error (mean estimate over trials minus truth) against the true range. " + how + "."});
  }
  Table t{{"tag", "f_m nominal (Hz)", "f_m found (Hz)", "detected", "error (mm)", "range CRB (mm)", "FFT range error (mm)"}, {}, {},
          "Per tag (at most 40 rows). " + how + "."};
  for (size_t i = 0; i < r.tags.size() && i < 40; ++i) {
    const auto& g = r.tags[i];
    t.rows.push_back({std::to_string(g.id), fmtNum(g.fm_nominal_hz, 7), fmtNum(g.fm_hz, 7), g.detected ? "yes" : "no",
                      fmtFixed(g.error_m * 1e3, 3), fmtFixed(g.crb_m * 1e3, 4), fmtFixed(g.range_fft_error_m * 1e3, 3)});
    t.row_class.push_back(g.detected ? "pass" : "fail");
  }
  s.add(t);
  return s;
}

}  // namespace tagforge::report
