// Readability map (MilliSign Fig. 11): detection rate over the look angle per range with the
// threshold contour, and SNR against theta per phi, from the CSV of readout/slant/readability.h.
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/error.h"
#include "readout/slant/readability.h"
#include "report/sections.h"
#include "report/svg_plot.h"

namespace tagforge::report {

std::vector<ReadabilityRow> parseReadabilityCsv(const std::string& text, const std::string& file) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line != readout::kReadabilityHeader)
    throw InputError(file, "line 1", std::string("expected the readability header \"") + readout::kReadabilityHeader + "\"");
  std::vector<ReadabilityRow> rows;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::string cur;
    for (char c : line + ",") {
      if (c == ',') {
        f.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    if (f.size() != 13) throw InputError(file, "line " + std::to_string(n), "expected 13 fields, got " + std::to_string(f.size()));
    auto d = [&](size_t i) {
      try {
        size_t used = 0;
        const double v = std::stod(f[i], &used);
        if (used != f[i].size()) throw std::invalid_argument("trailing");
        return v;
      } catch (const std::exception&) {
        throw InputError(file, "line " + std::to_string(n), "field " + std::to_string(i + 1) + " is not a number: \"" + f[i] + "\"");
      }
    };
    ReadabilityRow r;
    r.range_m = d(0), r.theta_deg = d(1), r.phi_deg = d(2);
    r.tag = f[3], r.expected = f[4], r.decoded = f[5];
    r.detection_rate = d(6), r.snr_db = d(7), r.ber = d(8);
    r.frames = static_cast<int>(d(12));
    if (!(r.detection_rate >= 0 && r.detection_rate <= 1))
      throw InputError(file, "line " + std::to_string(n), "detection_rate must be in [0, 1]");
    rows.push_back(r);
  }
  if (rows.empty()) throw InputError(file, "line 2", "the readability map has no rows");
  return rows;
}

Section readabilitySection(const std::vector<ReadabilityRow>& all, const std::string& source, double rate_threshold,
                           std::optional<double> snr_threshold_db) {
  Section s{"readability", "Readability map (slant-range readout)", {}};
  // The first tag of the scene (the designed tag).
  std::vector<ReadabilityRow> rows;
  for (const auto& r : all)
    if (r.tag == all.front().tag) rows.push_back(r);
  std::vector<double> rs, ts, ps;
  for (const auto& r : rows) rs.push_back(r.range_m), ts.push_back(r.theta_deg), ps.push_back(r.phi_deg);
  rs = uniqueSorted(rs), ts = uniqueSorted(ts), ps = uniqueSorted(ps);
  auto idx = [](const std::vector<double>& v, double x) {
    return size_t(std::lower_bound(v.begin(), v.end(), x - 1e-9 * std::max(1.0, std::abs(x))) - v.begin());
  };
  const int frames = rows.front().frames;
  size_t readable = 0;
  for (const auto& r : rows) readable += r.detection_rate >= rate_threshold ? 1 : 0;
  s.add(Paragraph{"Tag \"" + rows.front().tag + "\" (bits " + rows.front().expected + ") over " + std::to_string(rs.size()) +
                  " ranges x " + std::to_string(ts.size()) + " theta x " + std::to_string(ps.size()) + " phi, " +
                  std::to_string(frames) + " frames per position: " + std::to_string(readable) + " of " +
                  std::to_string(rows.size()) + " positions read with detection rate >= " + fmtNum(rate_threshold, 3) + "."});
  const std::string how = "Slant-range readout (Root-MUSIC + DBSCAN unless the map was made with --engine fft), " +
                          std::to_string(frames) + " frames per position, per-position seeds derived from the run's seed (readout/slant/readability.h); map " +
                          source + ".";
  for (double r : rs) {
    std::vector<double> rate(ts.size() * ps.size(), std::nan("")), snr(ts.size() * ps.size(), std::nan(""));
    for (const auto& row : rows)
      if (std::abs(row.range_m - r) <= 1e-9 * std::max(1.0, r)) {
        const size_t i = idx(ts, row.theta_deg), j = idx(ps, row.phi_deg);
        rate[j * ts.size() + i] = row.detection_rate;
        snr[j * ts.size() + i] = row.snr_db;
      }
    if (ts.size() >= 2 || ps.size() >= 2) {
      Plot p("theta (deg)", "phi (deg)", 760, 400);
      p.title("Detection rate at " + fmtNum(r, 4) + " m");
      p.heatMap({ts, ps, rate, "detection rate (-)", 0.0, 1.0});
      if (ts.size() >= 2 && ps.size() >= 2)
        p.contour(ts, ps, rate, rate_threshold, "rate = " + fmtNum(rate_threshold, 3), {1, false, 2.6});
      std::vector<double> okx, oky, badx, bady;
      for (size_t j = 0; j < ps.size(); ++j)
        for (size_t i = 0; i < ts.size(); ++i) {
          const double v = rate[j * ts.size() + i];
          if (std::isnan(v)) continue;
          (v >= rate_threshold ? okx : badx).push_back(ts[i]);
          (v >= rate_threshold ? oky : bady).push_back(ps[j]);
        }
      p.scatter(okx, oky, "read (>= " + fmtNum(rate_threshold, 3) + ")", {2, MarkerShape::Circle, 3.5, true});
      p.scatter(badx, bady, "not read", {1, MarkerShape::Cross, 4, true});
      s.add(Figure{p.svg(), "Detection rate (frames decoded with the right bits / frames) over the look direction at range " +
                                fmtNum(r, 4) + " m, with the threshold contour at " + fmtNum(rate_threshold, 3) +
                                " (MilliSign Fig. 11d). " + how});
    }
    Plot d("theta (deg)", "detection rate (-)");
    d.title("Detection rate at " + fmtNum(r, 4) + " m");
    for (size_t j = 0; j < ps.size(); ++j) {
      std::vector<double> y;
      for (size_t i = 0; i < ts.size(); ++i) y.push_back(rate[j * ts.size() + i]);
      d.line(ts, y, "phi = " + fmtNum(ps[j], 4) + " deg");
      d.scatter(ts, y, "", {int(j), MarkerShape::Circle, 3, true});
    }
    d.hline(rate_threshold, "threshold " + fmtNum(rate_threshold, 3), {7, true, 1.4});
    d.yRange(-0.02, 1.05);
    s.add(Figure{d.svg(), "Detection rate against theta, one line per phi, at " + fmtNum(r, 4) + " m, with the threshold " +
                              fmtNum(rate_threshold, 3) + " (MilliSign Fig. 11d). " + how});
    Plot q("theta (deg)", "SNR (dB)");
    q.title("SNR of the coding peaks at " + fmtNum(r, 4) + " m");
    for (size_t j = 0; j < ps.size(); ++j) {
      std::vector<double> y;
      for (size_t i = 0; i < ts.size(); ++i) {
        const double v = snr[j * ts.size() + i];
        y.push_back(std::isfinite(v) ? v : std::nan(""));
      }
      q.line(ts, y, "phi = " + fmtNum(ps[j], 4) + " deg");
      q.scatter(ts, y, "", {int(j), MarkerShape::Circle, 3, true});
    }
    if (snr_threshold_db) q.hline(*snr_threshold_db, "required SNR " + fmtNum(*snr_threshold_db, 4) + " dB", {7, true, 1.4});
    s.add(Figure{q.svg(), "SNR = (mu1 - mu0)^2 / sigma^2 of the coding peaks against the noise roots (MilliSign Sec. 7.3.1, Fig. 11a-c) "
                          "against theta, one line per phi, at " + fmtNum(r, 4) + " m (gaps: no coding peak found). " + how});
  }
  return s;
}

}  // namespace tagforge::report
