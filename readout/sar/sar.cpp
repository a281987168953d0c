// SAR positioning of UHF-RFID tags from a flying reader (sar.h): trajectories, the signal and
// error model, the matching function (Eq. 9), coarse-to-fine search, mainlobe metrics, trials.
#include "readout/sar/sar.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "core/log.h"
#include "core/units.h"
#include "readout/slant/slant.h"

namespace tagforge::readout {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();


Eigen::Vector3d vec3(ObjectReader& r, const std::string& key, Quantity q) {
  const auto t = r.triple(key, q);
  return {t[0], t[1], t[2]};
}

// sin and cos of x (|x| < 1e6) without libm calls, so the kernel loop vectorises: reduction to
// [-pi, pi] (Cody-Waite, 2 pi in two parts), Taylor series at x / 4, two double-angle steps.
// Absolute error ~1e-14.
inline void fastSinCos(double x, double& s, double& c) {
  constexpr double inv2pi = 0.15915494309189535;
  constexpr double magic = 6755399441055744.0;  // 1.5 * 2^52: adding and subtracting rounds to an integer
  const double n = (x * inv2pi + magic) - magic;
  const double r = (x - n * 6.28318530717958623) - n * 2.4492935982947064e-16;
  const double y = 0.25 * r, y2 = y * y;
  const double sy =
      y * (1.0 + y2 * (-1.0 / 6 + y2 * (1.0 / 120 + y2 * (-1.0 / 5040 + y2 * (1.0 / 362880 + y2 * (-1.0 / 39916800 + y2 * (1.0 / 6227020800.0)))))));
  const double cy =
      1.0 + y2 * (-0.5 + y2 * (1.0 / 24 + y2 * (-1.0 / 720 + y2 * (1.0 / 40320 + y2 * (-1.0 / 3628800 + y2 * (1.0 / 479001600.0 + y2 * (-1.0 / 87178291200.0)))))));
  const double s2 = 2.0 * sy * cy, c2 = cy * cy - sy * sy;
  s = 2.0 * s2 * c2;
  c = c2 * c2 - s2 * s2;
}

// Eq. 9 with the nominal signal s'_n = A'_n exp(-j k r'_n), A'_n = cos^4(theta'_n) / r'_n^2. The
// normalisations by s_1 and s'_1 (Eq. 6, 8) are complex scale factors and cancel in Eq. 9.
inline double matchKernel(const double* X, const double* Y, const double* Z, const double* YR, const double* YI, size_t n,
                          double px, double py, double pz, double k, double sumY2) {
  double sre = 0.0, sim = 0.0, saa = 0.0;
#pragma omp simd reduction(+ : sre, sim, saa)
  for (size_t i = 0; i < n; ++i) {
    const double dx = X[i] - px, dy = Y[i] - py, dz = Z[i] - pz;
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv = 1.0 / r;
    double c = dz * inv;
    c = c > 0.0 ? c : 0.0;
    const double c2 = c * c;
    const double a = c2 * c2 * inv * inv;
    double sn, cs;
    fastSinCos(k * r, sn, cs);
    sre += a * (cs * YR[i] - sn * YI[i]);
    sim += a * (cs * YI[i] + sn * YR[i]);
    saa += a * a;
  }
  const double den = saa * sumY2;
  return den > 0.0 ? (sre * sre + sim * sim) / den : 0.0;
}

struct Lattice {
  int m[3] = {1, 1, 1};
  int stride = 1;  // lattice cell i maps to full cell min(i * stride, n - 1)
  size_t size() const { return size_t(m[0]) * size_t(m[1]) * size_t(m[2]); }
};

int fullIndex(const Lattice& L, const SarBox& b, int li, int axis) { return std::min(li * L.stride, b.n[axis] - 1); }

size_t boxIndex(const SarBox& b, int i, int j, int k) { return size_t(i) + size_t(b.n[0]) * (size_t(j) + size_t(b.n[1]) * size_t(k)); }

void unindex(const int* m, size_t idx, int& i, int& j, int& k) {
  i = int(idx % size_t(m[0]));
  idx /= size_t(m[0]);
  j = int(idx % size_t(m[1]));
  k = int(idx / size_t(m[1]));
}

bool better(double c, size_t idx, double bc, size_t bidx) { return c > bc || (c == bc && idx < bidx); }

// The 8 (2-D) or 26 (3-D) neighbours of lattice cell idx.
template <class F>
void forNeighbours(const int* m, size_t idx, F&& f) {
  int i, j, k;
  unindex(m, idx, i, j, k);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const int x = i + dx, y = j + dy, z = k + dz;
        if (x < 0 || x >= m[0] || y < 0 || y >= m[1] || z < 0 || z >= m[2]) continue;
        f(size_t(x) + size_t(m[0]) * (size_t(y) + size_t(m[1]) * size_t(z)));
      }
}

bool isLocalMax(const std::vector<double>& v, const int* m, size_t idx) {
  bool ok = true;
  forNeighbours(m, idx, [&](size_t q) {
    if (!better(v[idx], idx, v[q], q)) ok = false;
  });
  return ok;
}

// The mainlobe: cells reachable from the peak along non-increasing paths with C >= half.
std::vector<char> mainlobe(const std::vector<double>& v, const int* m, size_t peak, double half) {
  std::vector<char> in(v.size(), 0);
  std::vector<size_t> stack{peak};
  in[peak] = 1;
  while (!stack.empty()) {
    const size_t cur = stack.back();
    stack.pop_back();
    forNeighbours(m, cur, [&](size_t q) {
      if (!in[q] && v[q] >= half && v[q] <= v[cur]) {
        in[q] = 1;
        stack.push_back(q);
      }
    });
  }
  return in;
}

}  // namespace

double SarReader::wavelength() const { return kSpeedOfLight / frequency_hz; }
double SarReader::hpbw() { return 2.0 * std::acos(std::pow(0.5, 0.25)); }
double SarReader::samplingLimit() const { return wavelength() / (4.0 * std::sin(0.5 * hpbw())); }

double SarTrajectory::length() const {
  double L = 0.0;
  for (size_t i = 1; i < waypoints.size(); ++i) L += (waypoints[i] - waypoints[i - 1]).norm();
  return L;
}

Eigen::Vector3d SarBox::at(size_t idx) const {
  int i, j, k;
  unindex(n, idx, i, j, k);
  return at(i, j, k);
}

SarBox SarGridSpec::boxFor(const Eigen::Vector3d& tag) const {
  SarBox b;
  b.dims = dims;
  for (int a = 0; a < 3; ++a) {
    if (a == 2 && dims == 2) {
      b.lo[2] = tag.z();
      b.n[2] = 1;
      b.step[2] = step[2];
      continue;
    }
    b.lo[a] = lo[a] + (relative ? tag[a] : 0.0);
    b.step[a] = step[a];
    // Clamped before the cast (a 1e18-cell axis overflowed int); callers refuse > 2e8 hypotheses.
    b.n[a] = int(std::min(std::floor((hi[a] - lo[a]) / step[a] + 1e-9) + 1, 2e8 + 1));
  }
  return b;
}

// ---------------------------------------------------------------------------------------------
// Scenario parsing

SarScenario parseSarScenario(const Json& j, const std::string& file) {
  ObjectReader r(j, file, "");
  SarScenario s;
  s.file = file;
  s.reader.frequency_hz = r.quantity("frequency", Quantity::Frequency, 867.5e6, Bounds::closed(100e6, 10e9));
  if (auto rd = r.objectOptional("reader")) {
    if (rd->has("apc_offset")) {
      s.reader.apc_offset = vec3(*rd, "apc_offset", Quantity::Length);
      if (s.reader.apc_offset.norm() > 5.0) rd->fail("apc_offset", "|offset| must be <= 5 m");
    }
    s.reader.max_range_m = rd->quantity("max_range", Quantity::Length, kInf, Bounds::positive());
    s.reader.max_theta_rad = rd->quantity("max_theta", Quantity::Angle, kPi / 2, Bounds{0.0, kPi / 2, true, false});
    rd->finish();
  }
  {
    ObjectReader t = r.object("trajectory");
    SarTrajectory& tr = s.trajectory;
    if (t.has("waypoints") == t.has("lawnmower")) t.failHere("give either \"waypoints\" or \"lawnmower\"");
    if (const Json* w = t.rawOptional("waypoints")) {
      if (!w->is_array() || w->size() < 2 || w->size() > 100000) t.fail("waypoints", "expected an array of >= 2 points [x, y, z]");
      for (size_t i = 0; i < w->size(); ++i) {
        const Json& p = (*w)[i];
        const std::string ptr = jsonPointerChild(t.pointer("waypoints"), i);
        if (!p.is_array() || p.size() != 3) throw InputError(file, ptr, "expected [x, y, z]");
        Eigen::Vector3d v;
        for (size_t a = 0; a < 3; ++a) v[Eigen::Index(a)] = ObjectReader::quantityValue(p[a], Quantity::Length, file, jsonPointerChild(ptr, a));
        tr.waypoints.push_back(v);
      }
    } else {
      ObjectReader lm = t.object("lawnmower");
      const auto [x0, x1] = lm.interval("x", Quantity::Length);
      const auto [y0, y1] = lm.interval("y", Quantity::Length);
      const double z = lm.quantity("z", Quantity::Length);
      const int lanes = int(lm.integer("lanes", Bounds::closed(2, 10000)));
      lm.finish();
      for (int i = 0; i < lanes; ++i) {
        const double y = y0 + (y1 - y0) * i / (lanes - 1);
        const bool fwd = i % 2 == 0;
        tr.waypoints.emplace_back(fwd ? x0 : x1, y, z);
        tr.waypoints.emplace_back(fwd ? x1 : x0, y, z);
      }
    }
    if (!(tr.length() > 0.0)) t.fail(t.has("waypoints") ? "waypoints" : "lawnmower", "the path has zero length");
    if (const Json* st = t.rawOptional("steps")) {
      const Bounds sb{0.0, 10.0, true, false};
      if (st->is_array()) {
        const auto [lo, hi] = t.interval("steps", Quantity::Length);
        if (!sb.contains(lo) || !sb.contains(hi)) t.fail("steps", "steps must lie in (0, 10 m]");
        tr.step_lo = lo;
        tr.step_hi = hi;
      } else {
        tr.step_lo = tr.step_hi = t.quantity("steps", Quantity::Length, sb);
      }
    }
    tr.readings = int(t.integer("readings", 0, Bounds::closed(0, 10000000)));
    if (tr.readings == 1) t.fail("readings", "expected 0 (step to the end) or >= 2");
    if (const Json* sp = t.rawOptional("speed")) {
      if (t.has("steps")) t.fail("speed", "give either \"steps\" or \"speed\" with \"read_rate\"");
      if (!sp->is_array() || sp->size() != tr.waypoints.size())
        t.fail("speed", "expected one speed per waypoint (" + std::to_string(tr.waypoints.size()) + ")");
      for (size_t i = 0; i < sp->size(); ++i)
        tr.speed.push_back(ObjectReader::quantityValue((*sp)[i], Quantity::Dimensionless, file, jsonPointerChild(t.pointer("speed"), i),
                                                       Bounds{0.0, 50.0, true, false}));
      tr.read_rate_hz = t.quantity("read_rate", Quantity::Frequency, Bounds{0.0, 1e4, true, false});
    } else if (t.has("read_rate")) {
      t.fail("read_rate", "\"read_rate\" goes with \"speed\"");
    }
    if (auto f = t.objectOptional("fluctuation")) {
      tr.fluctuation.dx = f->quantity("dx", Quantity::Length, 0.0, Bounds::closed(0, 5));
      tr.fluctuation.dy = f->quantity("dy", Quantity::Length, 0.0, Bounds::closed(0, 5));
      tr.fluctuation.dz = f->quantity("dz", Quantity::Length, 0.0, Bounds::closed(0, 5));
      if (f->has("wavelength")) {
        const auto [lo, hi] = f->interval("wavelength", Quantity::Length);
        if (!(lo > 0.0)) f->fail("wavelength", "must be > 0");
        tr.fluctuation.wavelength_lo = lo;
        tr.fluctuation.wavelength_hi = hi;
      }
      f->finish();
    }
    t.finish();
  }
  if (auto e = r.objectOptional("errors")) {
    s.errors.gnss_m = e->quantity("gnss", Quantity::Length, 0.0, Bounds::closed(0, 1));
    s.errors.rssi_db = e->quantity("rssi_sigma", Quantity::Dimensionless, 0.0, Bounds::closed(0, 20));
    s.errors.phase_rad = e->quantity("phase_sigma", Quantity::Angle, 0.0, Bounds::closed(0, kPi));
    e->finish();
  }
  if (const Json* tags = r.rawOptional("tags")) {
    if (!tags->is_array()) r.fail("tags", "expected an array of {\"position\"}");
    for (size_t i = 0; i < tags->size(); ++i) {
      ObjectReader t((*tags)[i], file, jsonPointerChild(r.pointer("tags"), i));
      s.tags.push_back(vec3(t, "position", Quantity::Length));
      t.finish();
    }
  }
  if (auto g = r.objectOptional("tag_grid")) {
    const int nx = int(g->integer("nx", Bounds::closed(1, 100)));
    const int ny = int(g->integer("ny", Bounds::closed(1, 100)));
    const auto [x0, x1] = g->interval("x", Quantity::Length);
    const auto [y0, y1] = g->interval("y", Quantity::Length);
    const double z = g->quantity("z", Quantity::Length, 0.0);
    g->finish();
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix)
        s.tags.emplace_back(nx > 1 ? x0 + (x1 - x0) * ix / (nx - 1) : x0, ny > 1 ? y0 + (y1 - y0) * iy / (ny - 1) : y0, z);
  }
  if (s.tags.empty()) r.fail("tags", "the scenario has no tags (\"tags\" or \"tag_grid\")");
  if (auto g = r.objectOptional("grid")) {
    SarGridSpec& gs = s.grid;
    gs.relative = g->boolean("relative", true);
    if (!gs.relative && !g->has("x")) g->fail("relative", "an absolute grid needs \"x\" and \"y\"");
    if (g->has("x")) std::tie(gs.lo[0], gs.hi[0]) = g->interval("x", Quantity::Length);
    if (g->has("y")) std::tie(gs.lo[1], gs.hi[1]) = g->interval("y", Quantity::Length);
    if (g->has("z")) {
      std::tie(gs.lo[2], gs.hi[2]) = g->interval("z", Quantity::Length);
      gs.dims = 3;
    }
    if (const Json* st = g->rawOptional("step")) {
      const Bounds sb = Bounds::closed(1e-4, 1.0);
      if (st->is_array()) {
        if (st->size() != size_t(gs.dims)) g->fail("step", "expected " + std::to_string(gs.dims) + " steps [dx, dy(, dz)]");
        for (size_t a = 0; a < st->size(); ++a)
          gs.step[a] = ObjectReader::quantityValue((*st)[a], Quantity::Length, file, jsonPointerChild(g->pointer("step"), a), sb);
      } else {
        gs.step[0] = gs.step[1] = gs.step[2] = g->quantity("step", Quantity::Length, sb);
      }
    }
    g->finish();
  }
  {
    const SarBox b = s.grid.boxFor(s.tags[0]);
    if (double(b.n[0]) * b.n[1] * b.n[2] > 2e8) r.fail("grid", "more than 2e8 hypotheses");
  }
  const std::string search = r.string("search", "coarse_to_fine");
  if (search == "coarse_to_fine") s.coarse_to_fine = true;
  else if (search == "full") s.coarse_to_fine = false;
  else r.fail("search", "expected \"coarse_to_fine\" or \"full\", got \"" + search + "\"");
  s.coarse_factor = int(r.integer("coarse_factor", 0, Bounds::closed(1, 64)));
  s.trials = int(r.integer("trials", 1, Bounds::closed(1, 100000)));
  s.seed = uint64_t(r.integer("seed", 1, Bounds::closed(0, 9.0e15)));
  s.max_error_m = r.quantityOptional("max_error", Quantity::Length, Bounds::positive());
  r.finish();
  return s;
}

SarScenario loadSarScenario(const std::string& path) { return parseSarScenario(loadJsonFile(path), path); }

SarGridSpec parseSarGridOption(const std::string& text) {
  SarGridSpec g;
  g.relative = false;
  std::vector<std::string> axes;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ',');) axes.push_back(part);
  if (axes.size() != 2 && axes.size() != 3)
    throw InputError("--grid", "", "expected X0:X1:DX,Y0:Y1:DY[,Z0:Z1:DZ], got \"" + text + "\"");
  g.dims = int(axes.size());
  for (size_t a = 0; a < axes.size(); ++a) {
    std::vector<std::string> f;
    std::stringstream as(axes[a]);
    for (std::string x; std::getline(as, x, ':');) f.push_back(x);
    if (f.size() != 3) throw InputError("--grid", "", "axis " + std::to_string(a + 1) + ": expected LO:HI:STEP, got \"" + axes[a] + "\"");
    double v[3];
    for (size_t i = 0; i < 3; ++i) {
      try {
        v[i] = parseQuantity(f[i], Quantity::Length);
      } catch (const std::exception& e) {
        throw InputError("--grid", "", "axis " + std::to_string(a + 1) + ": " + e.what());
      }
    }
    if (!(v[1] >= v[0])) throw InputError("--grid", "", "axis " + std::to_string(a + 1) + ": HI must be >= LO");
    if (!(v[2] >= 1e-4 && v[2] <= 1.0)) throw InputError("--grid", "", "axis " + std::to_string(a + 1) + ": STEP must lie in [0.1 mm, 1 m]");
    g.lo[a] = v[0];
    g.hi[a] = v[1];
    g.step[a] = v[2];
  }
  const SarBox b = g.boxFor(Eigen::Vector3d::Zero());
  if (double(b.n[0]) * b.n[1] * b.n[2] > 2e8) throw InputError("--grid", "", "more than 2e8 hypotheses");
  return g;
}

// ---------------------------------------------------------------------------------------------
// Trajectory and signal

SarPath generateSarPath(const SarTrajectory& t, const SarReader& reader, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double L = t.length();
  std::vector<double> cum{0.0};
  for (size_t i = 1; i < t.waypoints.size(); ++i) cum.push_back(cum.back() + (t.waypoints[i] - t.waypoints[i - 1]).norm());
  auto pointAt = [&](double s, double* speed) {
    s = std::clamp(s, 0.0, L);
    size_t seg = size_t(std::upper_bound(cum.begin(), cum.end(), s) - cum.begin());
    seg = std::clamp<size_t>(seg, 1, cum.size() - 1);
    const double len = cum[seg] - cum[seg - 1];
    const double w = len > 0.0 ? (s - cum[seg - 1]) / len : 0.0;
    if (speed && !t.speed.empty()) *speed = (1 - w) * t.speed[seg - 1] + w * t.speed[seg];
    return Eigen::Vector3d((1 - w) * t.waypoints[seg - 1] + w * t.waypoints[seg]);
  };
  // Arc-length positions of the readings.
  std::vector<double> s{0.0};
  auto drawStep = [&](double at) {
    if (!t.speed.empty()) {
      double v = 0.0;
      pointAt(at, &v);
      return v * (0.2 + 1.6 * u01(rng)) / t.read_rate_hz;
    }
    return t.step_lo + (t.step_hi - t.step_lo) * u01(rng);
  };
  if (t.readings >= 2) {
    std::vector<double> steps;
    double total = 0.0, at = 0.0;
    for (int i = 1; i < t.readings; ++i) {
      const double d = drawStep(at);
      steps.push_back(d);
      total += d;
      at = std::min(L, at + d);
    }
    double acc = 0.0;
    for (double d : steps) {
      acc += d;
      s.push_back(L * acc / total);
    }
  } else {
    for (;;) {
      const double next = s.back() + drawStep(s.back());
      if (next > L || s.size() > 10000000) break;
      s.push_back(next);
    }
  }
  SarPath out;
  out.gnss.reserve(s.size());
  for (double a : s) out.gnss.push_back(pointAt(a, nullptr));
  // Fluctuations: per axis a sum of 4 random sinusoids along the arc length, scaled to a maximum
  // excursion of exactly dx (dy, dz) over the readings.
  const SarFluctuation& f = t.fluctuation;
  const double amp[3] = {f.dx, f.dy, f.dz};
  for (int ax = 0; ax < 3; ++ax) {
    if (!(amp[ax] > 0.0)) continue;
    double wl[4], ph[4], a[4];
    for (int m = 0; m < 4; ++m) {
      wl[m] = f.wavelength_lo + (f.wavelength_hi - f.wavelength_lo) * u01(rng);
      ph[m] = 2.0 * kPi * u01(rng);
      a[m] = 0.5 + 0.5 * u01(rng);
    }
    std::vector<double> g(s.size());
    double gmax = 0.0;
    for (size_t i = 0; i < s.size(); ++i) {
      double v = 0.0;
      for (int m = 0; m < 4; ++m) v += a[m] * std::sin(2.0 * kPi * s[i] / wl[m] + ph[m]);
      g[i] = v;
      gmax = std::max(gmax, std::abs(v));
    }
    if (gmax > 0.0)
      for (size_t i = 0; i < s.size(); ++i) out.gnss[i][ax] += amp[ax] * g[i] / gmax;
  }
  const double limit = reader.samplingLimit();
  for (size_t i = 1; i < out.gnss.size(); ++i) {
    const double d = (out.gnss[i] - out.gnss[i - 1]).norm();
    out.max_step_m = std::max(out.max_step_m, d);
    if (d > limit * (1 + 1e-12)) ++out.violations;
  }
  return out;
}

SarReadings simulateSarReadings(const SarReader& reader, const SarErrors& err, const SarPath& path, const Eigen::Vector3d& tag,
                                uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  const double k = 4.0 * kPi / reader.wavelength();
  const double phi0 = 2.0 * kPi * (0.5 + 0.5 * u(rng));
  const double cosMax = std::cos(reader.max_theta_rad);
  SarReadings out;
  for (const Eigen::Vector3d& gnss : path.gnss) {
    // Draw every error for every reading, read or not, so the streams do not depend on the beam.
    const Eigen::Vector3d ge(u(rng), u(rng), u(rng));
    const double nr = g(rng), np = g(rng);
    const Eigen::Vector3d ant = gnss + reader.apc_offset;
    const Eigen::Vector3d d = tag - ant;
    const double r = d.norm();
    const double c = (ant.z() - tag.z()) / r;
    if (!(c > 0.0) || c < cosMax - 1e-12 || r > reader.max_range_m) continue;
    const double a = c * c * c * c / (r * r);
    // RSSI (dBm) = 10 log10(A^2) + noise; A = sqrt(10^(RSSI / 10)).
    const double rssi = 20.0 * std::log10(a) + err.rssi_db * nr;
    const double am = std::sqrt(std::pow(10.0, rssi / 10.0));
    const double phase = std::fmod(phi0 + k * r + err.phase_rad * np, 2.0 * kPi);
    const Eigen::Vector3d meas = gnss + err.gnss_m * ge + reader.apc_offset;
    out.x.push_back(meas.x());
    out.y.push_back(meas.y());
    out.z.push_back(meas.z());
    out.re.push_back(am * std::cos(phase));
    out.im.push_back(-am * std::sin(phase));
    out.sum_y2 += am * am;
  }
  return out;
}

std::vector<std::complex<double>> sarNormalisedHistory(const SarReadings& r) {
  std::vector<std::complex<double>> h;
  if (r.size() == 0) return h;
  const std::complex<double> s1(r.re[0], r.im[0]);
  for (size_t i = 0; i < r.size(); ++i) h.push_back(std::complex<double>(r.re[i], r.im[i]) / s1);
  return h;
}

double sarMatch(const SarReadings& r, const Eigen::Vector3d& p, double k) {
  return matchKernel(r.x.data(), r.y.data(), r.z.data(), r.re.data(), r.im.data(), r.size(), p.x(), p.y(), p.z(), k, r.sum_y2);
}

namespace {

// Evaluates the lattice (parallel over cells).
std::vector<double> evalLattice(const SarReadings& r, const SarBox& b, const Lattice& L, double k) {
  std::vector<double> v(L.size());
  const long long n = static_cast<long long>(v.size());
#pragma omp parallel for schedule(static)
  for (long long idx = 0; idx < n; ++idx) {
    int i, j, kk;
    unindex(L.m, size_t(idx), i, j, kk);
    const Eigen::Vector3d p = b.at(fullIndex(L, b, i, 0), fullIndex(L, b, j, 1), fullIndex(L, b, kk, 2));
    v[size_t(idx)] = sarMatch(r, p, k);
  }
  return v;
}

Lattice coarseLattice(const SarBox& b, int f) {
  Lattice L;
  L.stride = f;
  for (int a = 0; a < 3; ++a) L.m[a] = b.n[a] > 1 ? (b.n[a] - 1 + f - 1) / f + 1 : 1;
  return L;
}

// Full-resolution hill climbing: a (2h+1)^d window around the cell, re-centred while the window's
// best lies on its edge.
SarPeak climb(const SarReadings& r, const SarBox& b, double k, int ci, int cj, int ck, int h, size_t& evals) {
  SarPeak best;
  int c[3] = {ci, cj, ck};
  for (int iter = 0; iter < 64; ++iter) {
    int lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(0, c[a] - h);
      hi[a] = std::min(b.n[a] - 1, c[a] + h);
    }
    SarPeak w;
    int wi[3] = {0, 0, 0};
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) {
          const size_t idx = boxIndex(b, x, y, z);
          const double v = sarMatch(r, b.at(x, y, z), k);
          ++evals;
          if (better(v, idx, w.c, w.index)) {
            w = {idx, v};
            wi[0] = x, wi[1] = y, wi[2] = z;
          }
        }
    const bool moved = !(wi[0] == c[0] && wi[1] == c[1] && wi[2] == c[2]);
    bool onEdge = false;
    for (int a = 0; a < 3; ++a)
      if ((wi[a] == lo[a] && lo[a] > 0) || (wi[a] == hi[a] && hi[a] < b.n[a] - 1)) onEdge = true;
    best = w;
    if (!moved || !onEdge) break;
    for (int a = 0; a < 3; ++a) c[a] = wi[a];
  }
  return best;
}

// Distance from p along u to where C drops below half: march in steps h, then bisect (to h / 4096).
double chordHalf(const SarReadings& r, const Eigen::Vector3d& p, const Eigen::Vector3d& u, double k, double half, double h,
                 size_t& evals) {
  const double tmax = 3.0;
  double t0 = 0.0, t1 = h;
  while (t1 < tmax && sarMatch(r, p + t1 * u, k) >= half) {
    ++evals;
    t0 = t1;
    t1 += h;
  }
  ++evals;
  if (t1 >= tmax) return tmax;
  for (int it = 0; it < 12; ++it) {
    const double tm = 0.5 * (t0 + t1);
    if (sarMatch(r, p + tm * u, k) >= half) t0 = tm;
    else t1 = tm;
  }
  evals += 12;
  return 0.5 * (t0 + t1);
}

}  // namespace

std::vector<double> sarImage(const SarReadings& r, const SarBox& box, double k) {
  Lattice L;
  for (int a = 0; a < 3; ++a) L.m[a] = box.n[a];
  return evalLattice(r, box, L, k);
}

SarPeak sarArgmax(const std::vector<double>& image) {
  SarPeak p;
  for (size_t i = 0; i < image.size(); ++i)
    if (better(image[i], i, p.c, p.index)) p = {i, image[i]};
  return p;
}

int sarAutoCoarseFactor(const SarBox& box, double wavelength) {
  double step = box.step[0];
  for (int a = 1; a < box.dims; ++a) step = std::max(step, box.step[a]);
  return std::clamp(int(std::floor(wavelength / 8.0 / step)), 1, 64);
}

namespace {

struct CoarseResult {
  SarPeak peak;
  Lattice L;
  std::vector<double> coarse;
  size_t coarsePeak = 0;
};

CoarseResult coarseToFine(const SarReadings& r, const SarBox& b, double k, int f, size_t& evals) {
  CoarseResult out;
  out.L = coarseLattice(b, f);
  out.coarse = evalLattice(r, b, out.L, k);
  evals += out.coarse.size();
  out.coarsePeak = sarArgmax(out.coarse).index;
  std::vector<size_t> cand;
  for (size_t i = 0; i < out.coarse.size(); ++i)
    if (isLocalMax(out.coarse, out.L.m, i)) cand.push_back(i);
  std::sort(cand.begin(), cand.end(), [&](size_t a, size_t c) { return better(out.coarse[a], a, out.coarse[c], c); });
  if (cand.size() > 4) cand.resize(4);
  for (size_t ci : cand) {
    int i, j, kk;
    unindex(out.L.m, ci, i, j, kk);
    const SarPeak p =
        climb(r, b, k, fullIndex(out.L, b, i, 0), fullIndex(out.L, b, j, 1), fullIndex(out.L, b, kk, 2), f, evals);
    if (better(p.c, p.index, out.peak.c, out.peak.index)) out.peak = p;
  }
  return out;
}

}  // namespace

SarPeak sarCoarseToFine(const SarReadings& r, const SarBox& box, double k, int factor, size_t* evaluations) {
  size_t e = 0;
  const CoarseResult c = coarseToFine(r, box, k, factor, e);
  if (evaluations) *evaluations = e;
  return c.peak;
}

SarLocalization sarLocalize(const SarReadings& r, const SarBox& b, double k, const SarLocalizeOptions& o) {
  SarLocalization out;
  SarMetrics& m = out.metrics;
  size_t evals = 0;
  SarPeak peak;
  // The image the sidelobe is read from, on its lattice.
  Lattice L;
  std::vector<double> img;
  size_t imgPeak = 0;
  if (!o.coarse_to_fine || o.keep_image) {
    for (int a = 0; a < 3; ++a) L.m[a] = b.n[a];
    img = evalLattice(r, b, L, k);
    evals += img.size();
    peak = sarArgmax(img);
    imgPeak = peak.index;
  } else {
    const int f = o.coarse_factor > 0 ? o.coarse_factor : 1;
    CoarseResult c = coarseToFine(r, b, k, f, evals);
    peak = c.peak;
    L = c.L;
    img = std::move(c.coarse);
    imgPeak = c.coarsePeak;
  }
  m.estimate = b.at(peak.index);
  m.peak = peak.c;
  const double half = 0.5 * m.peak;
  // -3 dB chords through the peak in the xy plane: along x, y, and the widest and narrowest
  // of 36 directions (5 deg apart) -> W_maj, W_min. The march step is lambda / 8 (the mainlobe is
  // smooth on that scale), the bisection resolves 0.01 mm.
  const double h = 0.125 * (4.0 * kPi / k);
  auto chord = [&](const Eigen::Vector3d& u) {
    return chordHalf(r, m.estimate, u, k, half, h, evals) + chordHalf(r, m.estimate, -u, k, half, h, evals);
  };
  m.w_x = chord(Eigen::Vector3d::UnitX());
  m.w_y = chord(Eigen::Vector3d::UnitY());
  m.w_maj = std::max(m.w_x, m.w_y);
  m.w_min = std::min(m.w_x, m.w_y);
  for (int d = 1; d < 36; ++d) {
    if (d == 18) continue;  // 90 deg: W_y
    const double a = kPi * d / 36.0;
    const double w = chord(Eigen::Vector3d(std::cos(a), std::sin(a), 0.0));
    m.w_maj = std::max(m.w_maj, w);
    m.w_min = std::min(m.w_min, w);
  }
  // Sidelobe: the highest local maximum outside the mainlobe.
  const std::vector<char> in = mainlobe(img, L.m, imgPeak, 0.5 * img[imgPeak]);
  size_t sl = img.size();
  for (size_t i = 0; i < img.size(); ++i)
    if (!in[i] && isLocalMax(img, L.m, i) && (sl == img.size() || better(img[i], i, img[sl], sl))) sl = i;
  if (sl < img.size()) {
    m.sidelobe = img[sl];
    if (L.stride > 1) {
      int i, j, kk;
      unindex(L.m, sl, i, j, kk);
      const SarPeak p = climb(r, b, k, fullIndex(L, b, i, 0), fullIndex(L, b, j, 1), fullIndex(L, b, kk, 2), L.stride, evals);
      if (p.index != peak.index && p.c < m.peak) m.sidelobe = std::max(m.sidelobe, p.c);
    }
  }
  m.pslr = m.sidelobe > 0.0 ? m.peak / m.sidelobe : kInf;
  out.evaluations = evals * r.size();
  if (o.keep_image) out.image = std::move(img);
  return out;
}

std::string sarImageCsv(const SarBox& box, const std::vector<double>& image) {
  std::string s = box.dims == 3 ? "x_m,y_m,z_m,c\n" : "x_m,y_m,c\n";
  char buf[128];
  for (size_t i = 0; i < image.size(); ++i) {
    const Eigen::Vector3d p = box.at(i);
    if (box.dims == 3) std::snprintf(buf, sizeof buf, "%.6g,%.6g,%.6g,%.6g\n", p.x(), p.y(), p.z(), image[i]);
    else std::snprintf(buf, sizeof buf, "%.6g,%.6g,%.6g\n", p.x(), p.y(), image[i]);
    s += buf;
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Trials

SarRunResult runSarScenario(const SarScenario& s, int trials, uint64_t seed, bool keep_image) {
  using clock = std::chrono::steady_clock;
  SarRunResult out;
  out.trials = trials;
  out.dims = s.grid.dims;
  out.sampling_limit_m = s.reader.samplingLimit();
  const double k = 4.0 * kPi / s.reader.wavelength();
  const size_t nt = s.tags.size();
  std::vector<SarPath> paths;
  for (int t = 0; t < trials; ++t) {
    paths.push_back(generateSarPath(s.trajectory, s.reader, mixSeed(seed, 1, uint64_t(t))));
    out.sampling_violations += paths.back().violations;
    out.max_step_m = std::max(out.max_step_m, paths.back().max_step_m);
  }
  if (out.sampling_violations > 0) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "readout sar: %d reading steps exceed the sampling limit lambda / (4 sin(HPBW/2)) = %.1f cm "
                  "(largest step %.1f cm); the matching function may show grating lobes",
                  out.sampling_violations, out.sampling_limit_m * 100, out.max_step_m * 100);
    log::warn(buf);
  }
  struct Cell {
    SarLocalization loc;
    int readings = 0;
  };
  std::vector<Cell> cells(nt * size_t(trials));
  SarLocalizeOptions opt;
  opt.coarse_to_fine = s.coarse_to_fine;
  const auto t0 = clock::now();
  const long long total = static_cast<long long>(cells.size());
  // Parallel over (trial, tag) when there are several; a single one runs its grid in parallel.
#pragma omp parallel for schedule(dynamic) if (total > 1)
  for (long long c = 0; c < total; ++c) {
    const size_t t = size_t(c) / nt, g = size_t(c) % nt;
    const SarReadings r = simulateSarReadings(s.reader, s.errors, paths[t], s.tags[g], mixSeed(seed, 2, t, g));
    cells[size_t(c)].readings = int(r.size());
    if (r.size() < 3) continue;
    const SarBox b = s.grid.boxFor(s.tags[g]);
    SarLocalizeOptions o = opt;
    o.coarse_factor = s.coarse_factor > 0 ? s.coarse_factor : sarAutoCoarseFactor(b, s.reader.wavelength());
    o.keep_image = keep_image && c == 0;
    cells[size_t(c)].loc = sarLocalize(r, b, k, o);
  }
  out.seconds = std::chrono::duration<double>(clock::now() - t0).count();
  std::vector<double> all;
  for (size_t g = 0; g < nt; ++g) {
    SarTagResult tr;
    tr.truth = s.tags[g];
    tr.readings = cells[g].readings;
    int n = 0;
    for (int t = 0; t < trials; ++t) {
      const Cell& c = cells[size_t(t) * nt + g];
      if (c.readings < 3) {
        tr.localized = false;
        continue;
      }
      const SarMetrics& m = c.loc.metrics;
      out.evaluations += c.loc.evaluations;
      Eigen::Vector3d d = m.estimate - tr.truth;
      if (s.grid.dims == 2) d.z() = 0.0;
      const double e = d.norm();
      tr.errors.push_back(e);
      all.push_back(e);
      tr.estimate += m.estimate;
      tr.peak += m.peak;
      tr.w_maj += m.w_maj;
      tr.w_min += m.w_min;
      tr.w_x += m.w_x;
      tr.w_y += m.w_y;
      tr.sidelobe += m.sidelobe;
      tr.pslr += m.pslr;
      ++n;
    }
    if (n > 0) {
      const double inv = 1.0 / n;
      tr.estimate *= inv;
      tr.peak *= inv, tr.w_maj *= inv, tr.w_min *= inv, tr.w_x *= inv, tr.w_y *= inv, tr.sidelobe *= inv, tr.pslr *= inv;
      for (double e : tr.errors) tr.error_m += e * inv;
    } else {
      tr.estimate.setConstant(std::numeric_limits<double>::quiet_NaN());
      tr.error_m = std::numeric_limits<double>::quiet_NaN();
    }
    out.tags.push_back(tr);
  }
  if (!all.empty()) {
    double sum = 0.0, mx = 0.0;
    for (double e : all) sum += e, mx = std::max(mx, e);
    out.mean_error_m = sum / double(all.size());
    double v = 0.0;
    for (double e : all) v += (e - out.mean_error_m) * (e - out.mean_error_m);
    out.std_error_m = all.size() > 1 ? std::sqrt(v / double(all.size() - 1)) : 0.0;
    out.max_error_m = mx;
  } else {
    out.mean_error_m = out.std_error_m = out.max_error_m = std::numeric_limits<double>::quiet_NaN();
  }
  if (keep_image && !cells.empty()) {
    out.image_box = s.grid.boxFor(s.tags[0]);
    out.image = std::move(cells[0].loc.image);
  }
  return out;
}

}  // namespace tagforge::readout
