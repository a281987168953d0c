// MilliSign Fig. 3 comparison (em/compare.h; docs/em-vaa.md).
#include "em/compare.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "em/sbr.h"
#include "em/sweep.h"
#include "geometry/spec.h"
#include "geometry/vaa_tag.h"

namespace tagforge::em {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kC0 = 299792458.0;

std::vector<double> gridDeg(double lo, double hi, double step) {
  std::vector<double> v;
  const int n = static_cast<int>(std::floor((hi - lo) / step + 1e-9));
  for (int i = 0; i <= n; ++i) v.push_back(lo + i * step);
  return v;
}

double db(Complex s) {
  const double p = std::norm(s);
  return p > 0 ? 10 * std::log10(p) : -300.0;
}

SweepSpec sweepSpec(const CompareOptions& o) {
  SweepSpec sw;
  sw.freqs_hz = {o.freq_hz};
  for (double t : gridDeg(0, 90, o.theta_step_deg)) sw.theta.push_back(t * kPi / 180);
  for (double p : gridDeg(-45, 45, o.phi_step_deg)) sw.phi.push_back(p * kPi / 180);
  sw.pols = {o.pol};
  sw.threads = o.threads;
  return sw;
}

CompareTarget solveTarget(const std::string& name, const std::string& description, const Solver& solver,
                          const CompareOptions& o) {
  CompareTarget t;
  t.name = name;
  t.description = description;
  SweepResult r = runSweep(solver, sweepSpec(o));
  t.map = std::move(r.map);
  t.seconds = r.seconds;
  t.map.meta.input = "compare:" + name;
  t.map.meta.wall_time_s = r.seconds;
  t.map.meta.extra["description"] = description;
  analyseMap(t.map, 0, o.theta_min_deg, o.range_db, t);
  return t;
}

CompareTarget trihedralTarget(const std::string& name, double a1, double a2, double a3, const CompareOptions& o) {
  const Json spec = {{"type", "trihedral"},
                     {"a1", a1},
                     {"a2", a2},
                     {"a3", a3},
                     {"faces", "triangular"},
                     {"transform", {{"rotate_deg", {90, -45, 90}}}}};
  const geometry::Mesh mesh = geometry::buildSurface(geometry::parseSpec(spec, "compare:" + name));
  SbrSolver solver(mesh, SbrOptions{o.rays_per_lambda, o.max_bounces, 0});
  char buf[160];
  std::snprintf(buf, sizeof buf, "trihedral a1 = %.2f, a2 = %.2f, a3 = %.2f mm, mounted [90, -45, 90], SBR", a1 * 1e3,
                a2 * 1e3, a3 * 1e3);
  CompareTarget t = solveTarget(name, buf, solver, o);
  t.map.meta.rays_per_lambda = o.rays_per_lambda;
  t.map.meta.max_bounces = o.max_bounces;
  return t;
}
}  // namespace

void analyseMap(const RcsMap& map, size_t poli, double thetaMinDeg, double rangeDb, CompareTarget& out) {
  const auto& th = map.meta.theta_deg;
  const auto& ph = map.meta.phi_deg;
  if (th.empty() || ph.empty()) throw std::invalid_argument("analyseMap: empty grid");
  size_t t0 = 0;
  while (t0 + 1 < th.size() && th[t0] < thetaMinDeg - 1e-9) ++t0;
  size_t bt = t0, bp = 0;
  double best = -1e300;
  for (size_t ti = t0; ti < th.size(); ++ti)
    for (size_t pi = 0; pi < ph.size(); ++pi) {
      const double v = db(map.at(0, ti, pi, poli));
      // Ties (within 1e-9 dB) go to the smallest |phi|, then the smallest theta.
      if (v > best + 1e-9 || (std::abs(v - best) <= 1e-9 && std::abs(ph[pi]) < std::abs(ph[bp]) - 1e-12)) {
        best = v;
        bt = ti;
        bp = pi;
      }
    }
  out.peak_dbsm = best;
  out.peak_theta_deg = th[bt];
  out.peak_phi_deg = ph[bp];
  const double floor = best - rangeDb;
  size_t lo = bt, hi = bt;
  while (lo > t0 && db(map.at(0, lo - 1, bp, poli)) >= floor) --lo;
  while (hi + 1 < th.size() && db(map.at(0, hi + 1, bp, poli)) >= floor) ++hi;
  out.theta_range_deg = {th[lo], th[hi]};
  lo = bp;
  hi = bp;
  while (lo > 0 && db(map.at(0, bt, lo - 1, poli)) >= floor) --lo;
  while (hi + 1 < ph.size() && db(map.at(0, bt, hi + 1, poli)) >= floor) ++hi;
  out.phi_range_deg = {ph[lo], ph[hi]};
}

CompareResult runCompare(const CompareOptions& o) {
  if (!(o.freq_hz > 0)) throw std::invalid_argument("compare: frequency must be > 0");
  if (!(o.area_m2 >= 0)) throw std::invalid_argument("compare: area must be >= 0 (0: the elongated CR's)");
  if (!(o.cr_a1 > 0 && o.cr_a3 > 0)) throw std::invalid_argument("compare: CR edges must be > 0");
  if (!(o.theta_step_deg > 0 && o.theta_step_deg <= 90 && o.phi_step_deg > 0 && o.phi_step_deg <= 90))
    throw std::invalid_argument("compare: angle steps must be in (0, 90] deg");
  if (!(o.range_db > 0)) throw std::invalid_argument("compare: range_db must be > 0");
  CompareResult r;
  r.freq_hz = o.freq_hz;
  // Elongated CR: a1 = a2, a3; triangular faces, area (a1 a2 + a2 a3 + a3 a1) / 2.
  double a1 = o.cr_a1, a3 = o.cr_a3;
  const double crArea = 0.5 * (a1 * a1 + 2 * a1 * a3);
  if (o.area_m2 > 0) {
    const double s = std::sqrt(o.area_m2 / crArea);
    a1 *= s;
    a3 *= s;
  }
  r.area_m2 = o.area_m2 > 0 ? o.area_m2 : crArea;
  r.cr_millisign_a = {a1, a1, a3};
  r.cr_conventional_a = std::sqrt(2 * r.area_m2 / 3);

  // Linear VAA sized to the area.
  const double lambda0 = kC0 / o.freq_hz;
  LinearVaaParams v;
  v.frequency = o.freq_hz;
  v.pitch_x = lambda0 / 2;
  const double w50 = geometry::microstripWidth(50.0, o.permittivity, o.substrate_thickness);
  v.pitch_y = geometry::guidedWavelength(o.freq_hz, w50, o.permittivity, o.substrate_thickness);
  v.polarization = LinearVaaPolarization::X;
  v.cos_q = 1.0;
  const double side = std::sqrt(r.area_m2);
  v.n = std::max(2, 2 * static_cast<int>(std::floor(side / v.pitch_x / 2)));
  v.k = std::max(1, static_cast<int>(std::floor(r.area_m2 / (v.n * v.pitch_x) / v.pitch_y)));
  const LinearVaaSolver vaa(v);
  r.vaa = vaa.params();
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "linear VAA %d columns x %d patches, pitch %.3f x %.3f mm (board %.1f x %.1f mm), antenna mode", v.n, v.k,
                v.pitch_x * 1e3, v.pitch_y * 1e3, vaa.boardWidth() * 1e3, vaa.boardHeight() * 1e3);
  CompareTarget tv = solveTarget("vaa-linear", buf, vaa, o);
  tv.map.meta.extra["columns"] = v.n;
  tv.map.meta.extra["patches_per_column"] = v.k;
  tv.map.meta.extra["pitch_x_m"] = v.pitch_x;
  tv.map.meta.extra["pitch_y_m"] = v.pitch_y;
  tv.map.meta.max_bounces = 0;
  r.targets.push_back(std::move(tv));
  const double ac = r.cr_conventional_a;
  r.targets.push_back(trihedralTarget("cr-conventional", ac, ac, ac, o));
  r.targets.push_back(trihedralTarget("cr-millisign", a1, a1, a3, o));
  return r;
}

std::string compareTable(const CompareResult& r) {
  std::string s;
  char buf[320];
  std::snprintf(buf, sizeof buf, "compare at %.3f GHz, surface area %.1f mm^2\n", r.freq_hz * 1e-9, r.area_m2 * 1e6);
  s += buf;
  std::snprintf(buf, sizeof buf, "%-16s %10s %8s %8s %15s %15s\n", "target", "peak dBsm", "theta", "phi",
                "theta range", "phi range");
  s += buf;
  for (const auto& t : r.targets) {
    std::snprintf(buf, sizeof buf, "%-16s %10.2f %8.1f %8.1f %6.1f..%-6.1f  %6.1f..%-6.1f\n", t.name.c_str(), t.peak_dbsm,
                  t.peak_theta_deg, t.peak_phi_deg, t.theta_range_deg[0], t.theta_range_deg[1], t.phi_range_deg[0],
                  t.phi_range_deg[1]);
    s += buf;
  }
  for (const auto& t : r.targets) s += "  " + t.name + ": " + t.description + "\n";
  return s;
}

}  // namespace tagforge::em
