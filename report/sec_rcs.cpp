// RCS map section: per polarization a heat map over (theta, phi) in dBsm with the operating-range
// contour (window below the map's maximum), and the theta and phi cuts.
#include <algorithm>
#include <cmath>
#include <limits>

#include "report/sections.h"
#include "report/svg_plot.h"

namespace tagforge::report {

namespace {

double dbsm(const em::Complex& s) { return 10.0 * std::log10(std::max(std::norm(s), 1e-30)); }

size_t nearest(const std::vector<double>& v, double x) {
  size_t best = 0;
  for (size_t i = 1; i < v.size(); ++i)
    if (std::abs(v[i] - x) < std::abs(v[best] - x)) best = i;
  return best;
}

}  // namespace

Section rcsMapSection(const em::RcsMap& map, const std::string& source, const std::string& heading, const std::string& id,
                      const RcsSectionOptions& opt) {
  Section s{id, heading, {}};
  const auto& m = map.meta;
  const size_t nf = m.frequencies_hz.size(), nt = m.theta_deg.size(), np = m.phi_deg.size(), npol = m.pols.size();
  if (nf == 0 || nt == 0 || np == 0 || npol == 0) {
    s.add(Paragraph{"The map " + source + " is empty."});
    return s;
  }
  const size_t fi = nf / 2;  // the middle frequency
  const double f = m.frequencies_hz[fi];
  std::string params = "method " + (m.method.empty() ? std::string("unknown") : m.method);
  if (m.rays_per_lambda > 0) params += ", " + fmtNum(m.rays_per_lambda, 4) + " rays per wavelength";
  if (m.max_bounces > 0) params += ", up to " + std::to_string(m.max_bounces) + " bounces";
  params += ", " + fmtNum(f / 1e9, 6) + " GHz";
  if (nf > 1) params += " (frequency " + std::to_string(fi + 1) + " of " + std::to_string(nf) + ")";
  params += "; input " + (m.input.empty() ? std::string("?") : m.input);
  if (!m.input_sha256.empty()) params += " (SHA-256 " + shortHash(m.input_sha256) + "...)";
  // No wall time: the same inputs must give the same report bytes (docs/hardening.md).
  params += ", tagforge " + m.tool_version + "; map " + source;
  if (map.bistatic())
    params += "; bistatic, observer at theta_s " + fmtNum(*m.theta_s_deg, 4) + " deg, phi_s " + fmtNum(*m.phi_s_deg, 4) + " deg";

  s.add(Paragraph{"Monostatic RCS map " + source + ": " + std::to_string(nt) + " theta x " + std::to_string(np) + " phi x " +
                  std::to_string(nf) + " frequencies x " + std::to_string(npol) + " polarizations (" + params + ")."});
  Table summary{{"polarization", "max (dBsm)", "at theta (deg)", "at phi (deg)", "min (dBsm)",
                 "fraction within " + fmtNum(opt.window_db, 3) + " dB of max"},
                {}, {}, "Per polarization at " + fmtNum(f / 1e9, 6) + " GHz."};
  for (size_t pi = 0; pi < npol; ++pi) {
    const std::string pol = em::polName(m.pols[pi]);
    std::vector<double> z(nt * np);  // rows: phi, columns: theta
    double zmax = -std::numeric_limits<double>::infinity(), zmin = -zmax;
    size_t tmax = 0, pmax = 0;
    for (size_t ti = 0; ti < nt; ++ti)
      for (size_t pj = 0; pj < np; ++pj) {
        const double v = dbsm(map.at(fi, ti, pj, pi));
        z[pj * nt + ti] = v;
        if (v > zmax) zmax = v, tmax = ti, pmax = pj;
        zmin = std::min(zmin, v);
      }
    size_t inside = 0;
    for (double v : z) inside += v >= zmax - opt.window_db ? 1 : 0;
    summary.rows.push_back({pol, fmtFixed(zmax, 2), fmtNum(m.theta_deg[tmax], 4), fmtNum(m.phi_deg[pmax], 4), fmtFixed(zmin, 2),
                            fmtFixed(double(inside) / double(z.size()), 3)});
    if (nt >= 2 && np >= 2) {
      Plot p("theta (deg)", "phi (deg)", 760, 420);
      p.title("RCS " + pol + " at " + fmtNum(f / 1e9, 6) + " GHz");
      p.heatMap({m.theta_deg, m.phi_deg, z, "RCS " + pol + " (dBsm)", 0, 0});
      p.contour(m.theta_deg, m.phi_deg, z, zmax - opt.window_db, "max - " + fmtNum(opt.window_db, 3) + " dB", {0, false, 2.4});
      p.scatter({m.theta_deg[tmax]}, {m.phi_deg[pmax]}, "maximum " + fmtFixed(zmax, 1) + " dBsm",
                {1, MarkerShape::Cross, 6, true});
      s.add(Figure{p.svg(), "Heat map of sigma_" + pol + " (dBsm) over the look direction (theta, phi); the line is the operating-range contour " +
                                fmtNum(opt.window_db, 3) + " dB below the map's maximum (" + fmtFixed(zmax, 2) + " dBsm at theta " +
                                fmtNum(m.theta_deg[tmax], 4) + " deg, phi " + fmtNum(m.phi_deg[pmax], 4) + " deg). " + params + "."});
    }
  }
  s.add(summary);

  // Cuts: theta cut at the chosen phi, phi cut at the chosen theta, one line per polarization.
  size_t peakT = 0, peakP = 0;
  {
    double best = -std::numeric_limits<double>::infinity();
    for (size_t ti = 0; ti < nt; ++ti)
      for (size_t pj = 0; pj < np; ++pj) {
        const double v = dbsm(map.at(fi, ti, pj, 0));
        if (v > best) best = v, peakT = ti, peakP = pj;
      }
  }
  (void)peakP;
  const size_t cutP = nearest(m.phi_deg, opt.cut_phi_deg.value_or(0.0));
  const size_t cutT = opt.cut_theta_deg ? nearest(m.theta_deg, *opt.cut_theta_deg) : peakT;
  if (nt >= 2) {
    Plot p("theta (deg)", "RCS (dBsm)");
    p.title("Theta cut at phi = " + fmtNum(m.phi_deg[cutP], 4) + " deg");
    for (size_t pi = 0; pi < npol; ++pi) {
      std::vector<double> y;
      for (size_t ti = 0; ti < nt; ++ti) y.push_back(dbsm(map.at(fi, ti, cutP, pi)));
      p.line(m.theta_deg, y, std::string("sigma_") + em::polName(m.pols[pi]), {-1, pi % 2 == 1, 1.8});
    }
    s.add(Figure{p.svg(), "RCS against theta at phi = " + fmtNum(m.phi_deg[cutP], 4) + " deg (" +
                              (opt.cut_phi_deg ? "chosen" : "nearest to 0") + "). " + params + "."});
  }
  if (np >= 2) {
    Plot p("phi (deg)", "RCS (dBsm)");
    p.title("Phi cut at theta = " + fmtNum(m.theta_deg[cutT], 4) + " deg");
    for (size_t pi = 0; pi < npol; ++pi) {
      std::vector<double> y;
      for (size_t pj = 0; pj < np; ++pj) y.push_back(dbsm(map.at(fi, cutT, pj, pi)));
      p.line(m.phi_deg, y, std::string("sigma_") + em::polName(m.pols[pi]), {-1, pi % 2 == 1, 1.8});
    }
    s.add(Figure{p.svg(), "RCS against phi at theta = " + fmtNum(m.theta_deg[cutT], 4) + " deg (" +
                              (opt.cut_theta_deg ? "chosen" : "the theta of the " + std::string(em::polName(m.pols[0])) + " maximum") +
                              "). " + params + "."});
  }
  if (nf > 1) {
    Plot p("frequency (GHz)", "RCS (dBsm)");
    p.title("Frequency response at theta = " + fmtNum(m.theta_deg[cutT], 4) + " deg, phi = " + fmtNum(m.phi_deg[cutP], 4) + " deg");
    std::vector<double> fx;
    for (double v : m.frequencies_hz) fx.push_back(v / 1e9);
    for (size_t pi = 0; pi < npol; ++pi) {
      std::vector<double> y;
      for (size_t k = 0; k < nf; ++k) y.push_back(dbsm(map.at(k, cutT, cutP, pi)));
      p.line(fx, y, std::string("sigma_") + em::polName(m.pols[pi]));
    }
    s.add(Figure{p.svg(), "RCS against frequency at one look direction. " + params + "."});
  }
  return s;
}

}  // namespace tagforge::report
