// RCS map files (CONVENTIONS.md, Files) and interpolation.
//
// File format decisions (the reader enforces all of them):
//  * CSV, '\n' line ends, header exactly as in rcs_map.h, one row per sample in the order
//    freq, theta, phi, pol (pol fastest), i.e. row k is RcsMap::s[k].
//  * Numbers are written with 17 significant digits (std::to_chars general, the locale-free
//    equivalent of %.17g), so a read-back is bit-for-bit exact. The grid columns carry the
//    sidecar's grid values (degrees, Hz) exactly as stored in the meta.
//  * rcs_m2 = |s|^2 = s_re^2 + s_im^2; rcs_dbsm = 10 log10(rcs_m2) floored at -300 dBsm
//    (kDbFloor; rcs_m2 below 1e-30 m^2, including 0, is written as -300), so every cell is a
//    finite number that any CSV reader accepts (no "-inf").
//  * Reading tolerates a trailing '\r' on each line (files saved on Windows), blank lines at the
//    very end and spaces around numbers; nothing else.
//  * Sidecar NAME.json (see sidecarPath), keys in this order:
//      tool ("tagforge"), tool_version, input, input_sha256 ("" or 64 lowercase hex), method,
//      rays_per_lambda, max_bounces, frequencies_hz, theta_deg, phi_deg,
//      theta_s_deg + phi_s_deg (bistatic only, one number each), polarizations (["VV", ...]),
//      wall_time_s, samples (= row count = nf*nt*np*npol), columns (the CSV header as an array),
//      csv_sha256 (SHA-256 of the CSV file's bytes), extra (object, method-specific).
//    Unknown keys are errors; csv_sha256 and extra are optional on read (so hand-made fixtures
//    work), everything else is required. Grid axes must be non-empty and strictly monotonic
//    (increasing or decreasing); frequencies > 0; polarizations unique.
//  * Write order: both temporary files are written completely first (CSV, whose hash goes into
//    the sidecar, then JSON); then the sidecar is renamed into place, then the CSV. The CSV's
//    rename is the commit point. If it fails, the earlier sidecar is put back (or the new one
//    removed when there was none), so the earlier map stays intact. If the process dies between
//    the two renames, the new sidecar's csv_sha256 does not match the old CSV and the reader
//    refuses the pair instead of mixing the new metadata with old samples.
//  * Write failures (folder missing or not writable, disk full, rename refused) are InputErrors
//    naming the CSV path (the output path is user input); a map that is not self-consistent
//    (grid/sample count mismatch, non-finite amplitude) is an InternalError.
#include "em/rcs_map.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/sha256.h"
#include "core/units.h"
#include "tagforge/version.h"

namespace tagforge::em {
namespace {

namespace fs = std::filesystem;

constexpr double kDbFloor = -300.0;        // dBsm, for rcs_m2 == 0 (and anything below 1e-30 m^2)
constexpr double kGridRelTol = 1e-9;       // grid value matching (rows vs sidecar, queries vs grid)
constexpr double kAngleAbsTolRad = 1e-12;  // absolute tolerance for angles (theta = 0, phi = 0)
constexpr double kRcsRelTol = 1e-9;        // rcs_m2 vs |s|^2
constexpr double kRcsAbsTol = 1e-300;
constexpr double kDbTol = 1e-6;            // rcs_dbsm vs 10 log10(rcs_m2), dB

const std::vector<std::string> kMonoColumns = {"freq_hz", "theta_deg", "phi_deg", "pol",
                                               "rcs_m2",  "rcs_dbsm",  "s_re",    "s_im"};
const std::vector<std::string> kBiColumns = {"freq_hz", "theta_deg", "phi_deg", "theta_s_deg", "phi_s_deg",
                                             "pol",     "rcs_m2",    "rcs_dbsm", "s_re",       "s_im"};

const std::vector<std::string>& columnsFor(bool bistatic) { return bistatic ? kBiColumns : kMonoColumns; }

std::string joinColumns(const std::vector<std::string>& cols) {
  std::string s;
  for (size_t i = 0; i < cols.size(); ++i) s += (i ? "," : "") + cols[i];
  return s;
}

double dbsmOf(double m2) { return m2 > 0 ? std::max(10.0 * std::log10(m2), kDbFloor) : kDbFloor; }

void appendNumber(std::string& out, double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  out.append(buf, r.ptr);
}

std::string show(double v, int digits = 10) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

bool nearlyEqual(double a, double b, double absTol) {
  return a == b || std::abs(a - b) <= std::max(kGridRelTol * std::max(std::abs(a), std::abs(b)), absTol);
}

// Empty when the axis is usable: non-empty, finite, strictly monotonic (and > 0 if positive).
std::string axisProblem(const std::vector<double>& v, bool positive) {
  if (v.empty()) return "is empty; at least one value is needed";
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) return "element " + std::to_string(i) + " is not finite";
    if (positive && !(v[i] > 0)) return "element " + std::to_string(i) + " = " + show(v[i]) + " must be > 0";
  }
  if (v.size() >= 2) {
    const bool asc = v[1] > v[0];
    for (size_t i = 1; i < v.size(); ++i)
      if (asc ? !(v[i] > v[i - 1]) : !(v[i] < v[i - 1]))
        return "must be strictly increasing or strictly decreasing; element " + std::to_string(i) + " = " +
               show(v[i], 17) + " after " + show(v[i - 1], 17);
  }
  return {};
}

std::string polList(const std::vector<Pol>& pols) {
  std::string s;
  for (size_t i = 0; i < pols.size(); ++i) s += (i ? ", " : "") + std::string(polName(pols[i]));
  return s;
}

// ---------------------------------------------------------------------------------------------
// Writing

[[noreturn]] void badMap(const std::string& csvPath, const std::string& what) {
  throw InternalError("writeRcsMap " + csvPath + ": " + what);
}

void validateMetaForWrite(const RcsMapMeta& m, const std::string& csvPath) {
  if (auto p = axisProblem(m.frequencies_hz, true); !p.empty()) badMap(csvPath, "frequencies_hz " + p);
  if (auto p = axisProblem(m.theta_deg, false); !p.empty()) badMap(csvPath, "theta_deg " + p);
  if (auto p = axisProblem(m.phi_deg, false); !p.empty()) badMap(csvPath, "phi_deg " + p);
  if (m.theta_s_deg.has_value() != m.phi_s_deg.has_value())
    badMap(csvPath, "theta_s_deg and phi_s_deg must both be set (bistatic) or both unset");
  if (m.theta_s_deg && !(std::isfinite(*m.theta_s_deg) && std::isfinite(*m.phi_s_deg)))
    badMap(csvPath, "bistatic observer direction is not finite");
  if (m.pols.empty()) badMap(csvPath, "no polarizations");
  for (size_t i = 0; i < m.pols.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (m.pols[i] == m.pols[j]) badMap(csvPath, std::string("polarization ") + polName(m.pols[i]) + " twice");
  if (!(std::isfinite(m.rays_per_lambda) && m.rays_per_lambda >= 0))
    badMap(csvPath, "rays_per_lambda " + show(m.rays_per_lambda) + " must be finite and >= 0");
  if (m.max_bounces < 0) badMap(csvPath, "max_bounces must be >= 0");
  if (!(std::isfinite(m.wall_time_s) && m.wall_time_s >= 0))
    badMap(csvPath, "wall_time_s " + show(m.wall_time_s) + " must be finite and >= 0");
  if (!m.extra.is_object()) badMap(csvPath, "extra must be a JSON object");
}

void validateForWrite(const RcsMap& map, const std::string& csvPath) {
  const RcsMapMeta& m = map.meta;
  validateMetaForWrite(m, csvPath);
  const size_t n = m.frequencies_hz.size() * m.theta_deg.size() * m.phi_deg.size() * m.pols.size();
  if (map.s.size() != n)
    badMap(csvPath, "s has " + std::to_string(map.s.size()) + " samples, the grid needs " + std::to_string(n));
  for (size_t i = 0; i < n; ++i)
    if (!(std::isfinite(map.s[i].real()) && std::isfinite(map.s[i].imag())))
      badMap(csvPath, "sample " + std::to_string(i) + " is not finite");
}

nlohmann::ordered_json sidecarJson(const RcsMapMeta& m, size_t samples, const std::string& csvSha256) {
  const bool bistatic = m.theta_s_deg.has_value();
  nlohmann::ordered_json j;
  j["tool"] = "tagforge";
  j["tool_version"] = m.tool_version.empty() ? std::string(kVersion) : m.tool_version;
  j["input"] = m.input;
  j["input_sha256"] = m.input_sha256;
  if (!m.input_units.empty()) j["input_units"] = m.input_units;
  j["method"] = m.method;
  j["rays_per_lambda"] = m.rays_per_lambda;
  j["max_bounces"] = m.max_bounces;
  j["frequencies_hz"] = m.frequencies_hz;
  j["theta_deg"] = m.theta_deg;
  j["phi_deg"] = m.phi_deg;
  if (bistatic) {
    j["theta_s_deg"] = *m.theta_s_deg;
    j["phi_s_deg"] = *m.phi_s_deg;
  }
  auto pols = nlohmann::ordered_json::array();
  for (Pol p : m.pols) pols.push_back(polName(p));
  j["polarizations"] = pols;
  j["wall_time_s"] = m.wall_time_s;
  j["samples"] = samples;
  j["columns"] = columnsFor(bistatic);
  j["csv_sha256"] = csvSha256;
  j["extra"] = nlohmann::ordered_json::parse(m.extra.dump());
  return j;
}

[[noreturn]] void writeFailed(const std::string& csvPath, const std::string& what) {
  throw InputError(csvPath, "", "cannot write the RCS map: " + what);
}

std::optional<std::string> readWholeFileIfRegular(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ---------------------------------------------------------------------------------------------
// Reading

double jsonNumber(const Json& v, const std::string& file, const std::string& pointer) {
  if (!v.is_number()) throw InputError(file, pointer, "expected a number, got " + jsonTypeName(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw InputError(file, pointer, "expected a finite number");
  return d;
}

double numberField(ObjectReader& r, const std::string& key, bool nonNegative) {
  const double d = jsonNumber(r.raw(key), r.file(), r.pointer(key));
  if (nonNegative && d < 0) r.fail(key, "must be >= 0, got " + show(d));
  return d;
}

std::vector<double> axisField(ObjectReader& r, const std::string& key, bool positive) {
  const Json& v = r.raw(key);
  if (!v.is_array()) r.fail(key, "expected an array of numbers, got " + jsonTypeName(v));
  std::vector<double> out;
  out.reserve(v.size());
  for (size_t i = 0; i < v.size(); ++i) out.push_back(jsonNumber(v[i], r.file(), jsonPointerChild(r.pointer(key), i)));
  if (auto p = axisProblem(out, positive); !p.empty()) r.fail(key, p);
  return out;
}

void parseSidecar(const Json& j, const std::string& jsonPath, RcsMapMeta& m, std::vector<std::string>& columns,
                  size_t& samples, std::optional<std::string>& csvSha) {
  ObjectReader r(j, jsonPath, "");
  (void)r.string("tool");
  m.tool_version = r.string("tool_version");
  m.input = r.string("input");
  m.input_sha256 = r.string("input_sha256");
  if (!m.input_sha256.empty() && !isSha256Hex(m.input_sha256))
    r.fail("input_sha256", "expected 64 lowercase hex digits (or \"\"), got '" + m.input_sha256 + "'");
  m.input_units = r.string("input_units", "");
  m.method = r.string("method");
  m.rays_per_lambda = numberField(r, "rays_per_lambda", true);
  m.max_bounces = static_cast<int>(r.integer("max_bounces", Bounds::closed(0, std::numeric_limits<int>::max())));
  m.frequencies_hz = axisField(r, "frequencies_hz", true);
  m.theta_deg = axisField(r, "theta_deg", false);
  m.phi_deg = axisField(r, "phi_deg", false);
  const Json* ts = r.rawOptional("theta_s_deg");
  const Json* ps = r.rawOptional("phi_s_deg");
  if ((ts == nullptr) != (ps == nullptr))
    r.fail(ts ? "phi_s_deg" : "theta_s_deg",
           "missing: a bistatic map needs both theta_s_deg and phi_s_deg (a monostatic map neither)");
  if (ts) {
    m.theta_s_deg = jsonNumber(*ts, jsonPath, r.pointer("theta_s_deg"));
    m.phi_s_deg = jsonNumber(*ps, jsonPath, r.pointer("phi_s_deg"));
  }
  const Json& pols = r.raw("polarizations");
  if (!pols.is_array() || pols.empty())
    r.fail("polarizations", "expected a non-empty array of \"VV\", \"HH\", \"VH\", \"HV\"");
  for (size_t i = 0; i < pols.size(); ++i) {
    const std::string ptr = jsonPointerChild(r.pointer("polarizations"), i);
    if (!pols[i].is_string()) throw InputError(jsonPath, ptr, "expected a string, got " + jsonTypeName(pols[i]));
    Pol p{};
    try {
      p = parsePol(pols[i].get<std::string>());
    } catch (const std::invalid_argument& e) {
      throw InputError(jsonPath, ptr, e.what());
    }
    if (std::find(m.pols.begin(), m.pols.end(), p) != m.pols.end())
      throw InputError(jsonPath, ptr, std::string("polarization ") + polName(p) + " appears twice");
    m.pols.push_back(p);
  }
  m.wall_time_s = numberField(r, "wall_time_s", true);
  samples = static_cast<size_t>(r.integer("samples", Bounds::nonNegative()));
  const Json& cols = r.raw("columns");
  if (!cols.is_array()) r.fail("columns", "expected an array of strings, got " + jsonTypeName(cols));
  for (size_t i = 0; i < cols.size(); ++i) {
    if (!cols[i].is_string())
      throw InputError(jsonPath, jsonPointerChild(r.pointer("columns"), i),
                       "expected a string, got " + jsonTypeName(cols[i]));
    columns.push_back(cols[i].get<std::string>());
  }
  if (const Json* h = r.rawOptional("csv_sha256")) {
    if (!h->is_string() || !isSha256Hex(h->get<std::string>()))
      r.fail("csv_sha256", "expected 64 lowercase hex digits");
    csvSha = h->get<std::string>();
  }
  if (const Json* e = r.rawOptional("extra")) {
    if (!e->is_object()) r.fail("extra", "expected an object, got " + jsonTypeName(*e));
    m.extra = *e;
  }
  r.finish();
}

std::string_view trimSpaces(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

struct CsvContext {
  const std::string& path;
  size_t line = 0;
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path, "", "line " + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void failCell(const std::string& column, const std::string& what) const {
    throw InputError(path, "", "line " + std::to_string(line) + ", column " + column + ": " + what);
  }
  double number(std::string_view cell, const std::string& column) const {
    const std::string_view t = trimSpaces(cell);
    double v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size() || !std::isfinite(v))
      failCell(column, "'" + std::string(cell) + "' is not a finite number");
    return v;
  }
};

// ---------------------------------------------------------------------------------------------
// Interpolation

struct AxisWeights {
  size_t i0 = 0, i1 = 0;
  double w0 = 1.0, w1 = 0.0;
};

enum class AxisKind { Frequency, Theta, Phi };

const char* axisName(AxisKind k) {
  switch (k) {
    case AxisKind::Frequency: return "frequency";
    case AxisKind::Theta: return "theta";
    case AxisKind::Phi: return "phi";
  }
  return "?";
}

// Human-readable value of an axis coordinate (SI: Hz or rad).
std::string showAxis(AxisKind k, double si) {
  if (k == AxisKind::Frequency) return show(si * 1e-9) + " GHz";
  return show(radToDeg(si)) + " deg";
}

AxisWeights locate(AxisKind kind, const std::vector<double>& stored, double x) {
  const bool angle = kind != AxisKind::Frequency;
  const double absTol = angle ? kAngleAbsTolRad : 0.0;
  auto node = [&](size_t i) { return angle ? degToRad(stored[i]) : stored[i]; };
  const size_t n = stored.size();
  if (n == 0) throw InternalError(std::string("RcsMap: empty ") + axisName(kind) + " axis");
  if (!std::isfinite(x))
    throw InputError("", "", std::string(axisName(kind)) + " " + show(x) + " is not a finite number");
  auto tol = [&](double v) { return std::max(kGridRelTol * std::abs(v), absTol); };
  if (n == 1) {
    const double v = node(0);
    if (std::abs(x - v) <= tol(v)) return {};
    throw InputError("", "", std::string(axisName(kind)) + " " + showAxis(kind, x) + " does not match the map's only " +
                                 axisName(kind) + " value " + showAxis(kind, v) +
                                 " (a single-value axis must be matched to 1e-9 relative" +
                                 (angle ? " or 1e-12 rad" : "") + ")");
  }
  const bool asc = node(n - 1) > node(0);
  const double lo = asc ? node(0) : node(n - 1);
  const double hi = asc ? node(n - 1) : node(0);
  if (x < lo - tol(lo) || x > hi + tol(hi))
    throw InputError("", "", std::string(axisName(kind)) + " " + showAxis(kind, x) + " is outside the map's " +
                                 axisName(kind) + " range [" + showAxis(kind, lo) + ", " + showAxis(kind, hi) + "]");
  x = std::clamp(x, lo, hi);
  size_t a = 0, b = n - 1;
  while (b - a > 1) {
    const size_t mid = a + (b - a) / 2;
    if (asc ? x >= node(mid) : x <= node(mid)) a = mid;
    else b = mid;
  }
  const double xa = node(a), xb = node(b);
  const double t = std::clamp((x - xa) / (xb - xa), 0.0, 1.0);
  return {a, b, 1.0 - t, t};
}

size_t polIndex(const RcsMapMeta& m, Pol pol) {
  const auto it = std::find(m.pols.begin(), m.pols.end(), pol);
  if (it == m.pols.end())
    throw InputError("", "", std::string("polarization ") + polName(pol) + " is not in this RCS map (it has " +
                                 polList(m.pols) + ")");
  return static_cast<size_t>(it - m.pols.begin());
}

struct Corner {
  size_t fi, ti, pi;
  double w;
};

// The (up to 8) corners with non-zero weight (no allocation: called per query).
struct Corners {
  std::array<Corner, 8> c{};
  size_t n = 0;
  const Corner* begin() const { return c.data(); }
  const Corner* end() const { return c.data() + n; }
};

Corners corners(const RcsMap& map, double freq_hz, double theta, double phi) {
  const size_t n = map.meta.frequencies_hz.size() * map.meta.theta_deg.size() * map.meta.phi_deg.size() *
                   map.meta.pols.size();
  TF_CHECK_EQ(map.s.size(), n);
  const AxisWeights f = locate(AxisKind::Frequency, map.meta.frequencies_hz, freq_hz);
  const AxisWeights t = locate(AxisKind::Theta, map.meta.theta_deg, theta);
  const AxisWeights p = locate(AxisKind::Phi, map.meta.phi_deg, phi);
  Corners out;
  for (int a = 0; a < 2; ++a) {
    const double wf = a ? f.w1 : f.w0;
    if (wf == 0) continue;
    for (int b = 0; b < 2; ++b) {
      const double wt = b ? t.w1 : t.w0;
      if (wt == 0) continue;
      for (int c = 0; c < 2; ++c) {
        const double wp = c ? p.w1 : p.w0;
        if (wp == 0) continue;
        out.c[out.n++] = {a ? f.i1 : f.i0, b ? t.i1 : t.i0, c ? p.i1 : p.i0, wf * wt * wp};
      }
    }
  }
  return out;
}

}  // namespace

// -----------------------------------------------------------------------------------------------

size_t RcsMap::index(size_t fi, size_t ti, size_t pi, size_t poli) const {
  const size_t nt = meta.theta_deg.size(), np = meta.phi_deg.size(), npol = meta.pols.size();
  TF_CHECK_LT(fi, meta.frequencies_hz.size());
  TF_CHECK_LT(ti, nt);
  TF_CHECK_LT(pi, np);
  TF_CHECK_LT(poli, npol);
  return ((fi * nt + ti) * np + pi) * npol + poli;
}

void RcsMap::allocate() {
  s.assign(meta.frequencies_hz.size() * meta.theta_deg.size() * meta.phi_deg.size() * meta.pols.size(),
           Complex(0.0, 0.0));
}

Complex RcsMap::interpolateAmplitude(double freq_hz, double theta, double phi, Pol pol) const {
  const size_t poli = polIndex(meta, pol);
  Complex sum(0.0, 0.0);
  for (const Corner& c : corners(*this, freq_hz, theta, phi)) sum += c.w * at(c.fi, c.ti, c.pi, poli);
  return sum;
}

double RcsMap::interpolateRcs(double freq_hz, double theta, double phi, Pol pol) const {
  const size_t poli = polIndex(meta, pol);
  const Corners cs = corners(*this, freq_hz, theta, phi);
  if (cs.n == 1) return std::norm(at(cs.c[0].fi, cs.c[0].ti, cs.c[0].pi, poli));  // on a node: exact
  double db = 0.0;
  bool anyNonZero = false;
  for (const Corner& c : cs) {
    const double sigma = std::norm(at(c.fi, c.ti, c.pi, poli));
    anyNonZero = anyNonZero || sigma > 0;
    db += c.w * dbsmOf(sigma);
  }
  if (!anyNonZero) return 0.0;
  return std::pow(10.0, db / 10.0);
}

std::string sidecarPath(const std::string& csvPath) {
  fs::path p(csvPath);
  if (p.extension() == ".csv") return p.replace_extension(".json").string();
  return csvPath + ".json";
}

void writeRcsMap(const RcsMap& map, const std::string& csvPath) {
  validateForWrite(map, csvPath);
  const size_t npol = map.meta.pols.size();
  writeRcsMapStreamed(
      map.meta,
      [&](size_t fi, size_t dir, Complex* out) {
        const size_t base = (fi * map.meta.theta_deg.size() * map.meta.phi_deg.size() + dir) * npol;
        std::copy(map.s.begin() + static_cast<std::ptrdiff_t>(base),
                  map.s.begin() + static_cast<std::ptrdiff_t>(base + npol), out);
      },
      csvPath);
}

void writeRcsMapStreamed(const RcsMapMeta& m, const RcsSampleSource& source, const std::string& csvPath) {
  validateMetaForWrite(m, csvPath);
  const bool bi = m.theta_s_deg.has_value();
  const std::string jsonPath = sidecarPath(csvPath);
  const size_t npol = m.pols.size();
  std::vector<Complex> samples(npol);
  size_t total = 0;

  AtomicFile csv(csvPath);
  Sha256 hasher;
  {
    std::ofstream out(csv.tempPath(), std::ios::binary | std::ios::trunc);
    if (!out) writeFailed(csvPath, "cannot create " + csv.tempPath() + ": " + std::strerror(errno));
    std::string chunk = joinColumns(columnsFor(bi)) + "\n";
    std::string ths, phs;
    if (bi) {
      appendNumber(ths, *m.theta_s_deg);
      appendNumber(phs, *m.phi_s_deg);
    }
    for (size_t fi = 0; fi < m.frequencies_hz.size(); ++fi)
      for (size_t ti = 0; ti < m.theta_deg.size(); ++ti)
        for (size_t pi = 0; pi < m.phi_deg.size(); ++pi) {
          source(fi, ti * m.phi_deg.size() + pi, samples.data());
          const double f = m.frequencies_hz[fi], th = m.theta_deg[ti], ph = m.phi_deg[pi];
          for (size_t k = 0; k < npol; ++k) {
            const Pol pol = m.pols[k];
            const Complex s = samples[k];
            if (!(std::isfinite(s.real()) && std::isfinite(s.imag())))
              badMap(csvPath, "sample " + std::to_string(total) + " is not finite");
            ++total;
            const double sigma = std::norm(s);
            appendNumber(chunk, f);
            chunk += ',';
            appendNumber(chunk, th);
            chunk += ',';
            appendNumber(chunk, ph);
            chunk += ',';
            if (bi) chunk += ths + ',' + phs + ',';
            chunk += polName(pol);
            chunk += ',';
            appendNumber(chunk, sigma);
            chunk += ',';
            appendNumber(chunk, dbsmOf(sigma));
            chunk += ',';
            appendNumber(chunk, s.real());
            chunk += ',';
            appendNumber(chunk, s.imag());
            chunk += '\n';
            if (chunk.size() >= (1u << 16)) {
              hasher.update(chunk);
              out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
              chunk.clear();
            }
          }
        }
    hasher.update(chunk);
    out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    out.close();
    if (!out) writeFailed(csvPath, "write to " + csv.tempPath() + " failed: " + std::strerror(errno));
  }

  AtomicFile json(jsonPath);
  {
    const std::string text = sidecarJson(m, total, hasher.hexDigest()).dump(2) + "\n";
    std::ofstream out(json.tempPath(), std::ios::binary | std::ios::trunc);
    if (!out) writeFailed(csvPath, "cannot create " + json.tempPath() + ": " + std::strerror(errno));
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) writeFailed(csvPath, "write to " + json.tempPath() + " failed: " + std::strerror(errno));
  }

  // Commit: sidecar first, then the CSV (the commit point); undo the sidecar if the CSV fails.
  const std::optional<std::string> oldSidecar = readWholeFileIfRegular(jsonPath);
  try {
    json.commit();
  } catch (const std::runtime_error& e) {
    writeFailed(csvPath, e.what());
  }
  try {
    csv.commit();
  } catch (const std::runtime_error& e) {
    std::string undo;
    try {
      if (oldSidecar) {
        writeFileAtomic(jsonPath, *oldSidecar);
      } else {
        fs::remove(jsonPath);
      }
    } catch (const std::exception& e2) {
      undo = "; restoring the earlier sidecar " + jsonPath + " failed too: " + e2.what();
    }
    writeFailed(csvPath, e.what() + undo);
  }
}

RcsMap readRcsMap(const std::string& csvPath) {
  std::string text;
  {
    std::ifstream in(csvPath, std::ios::binary);
    if (!in) throw InputError(csvPath, "", std::string("cannot open file for reading: ") + std::strerror(errno));
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) throw InputError(csvPath, "", "read error");
    text = ss.str();
  }
  CsvContext ctx{csvPath, 1};

  // Header.
  size_t pos = text.find('\n');
  std::string_view header = std::string_view(text).substr(0, pos);
  pos = pos == std::string::npos ? text.size() : pos + 1;
  if (!header.empty() && header.back() == '\r') header.remove_suffix(1);
  const std::string mono = joinColumns(kMonoColumns), bi = joinColumns(kBiColumns);
  if (header.empty() && text.find_first_not_of(" \t\r\n") == std::string::npos)
    ctx.fail("file is empty; expected the header '" + mono + "'");
  bool headerBi = false;
  if (header == bi) headerBi = true;
  else if (header != mono)
    ctx.fail("header '" + std::string(header) + "' does not match; expected '" + mono + "' (bistatic maps: '" + bi +
             "')");

  // Sidecar.
  const std::string jsonPath = sidecarPath(csvPath);
  {
    std::error_code ec;
    if (!fs::exists(jsonPath, ec))
      throw InputError(jsonPath, "", "missing: the RCS map " + csvPath +
                                         " needs its JSON sidecar (grids, polarizations, provenance) beside it");
  }
  RcsMap map;
  std::vector<std::string> columns;
  size_t samples = 0;
  std::optional<std::string> csvSha;
  parseSidecar(loadJsonFile(jsonPath), jsonPath, map.meta, columns, samples, csvSha);
  const RcsMapMeta& m = map.meta;
  const bool bistatic = map.bistatic();
  const std::vector<std::string>& cols = columnsFor(bistatic);
  if (headerBi != bistatic)
    ctx.fail(std::string("the header is the ") + (headerBi ? "bistatic" : "monostatic") + " one but the sidecar " +
             jsonPath + (bistatic ? " has" : " has no") + " theta_s_deg/phi_s_deg; expected '" + joinColumns(cols) +
             "'");
  if (columns != cols)
    throw InputError(jsonPath, "/columns", "does not match the CSV header; expected [" + joinColumns(cols) + "]");
  const size_t nf = m.frequencies_hz.size(), nt = m.theta_deg.size(), np = m.phi_deg.size(), npol = m.pols.size();
  const size_t expected = nf * nt * np * npol;
  const std::string gridText = std::to_string(nf) + " frequencies x " + std::to_string(nt) + " theta x " +
                               std::to_string(np) + " phi x " + std::to_string(npol) + " polarizations";
  if (samples != expected)
    throw InputError(jsonPath, "/samples",
                     "is " + std::to_string(samples) + " but the grid has " + gridText + " = " +
                         std::to_string(expected) + " samples");
  map.allocate();

  // Rows.
  const size_t ncol = cols.size();
  const size_t off = bistatic ? 2 : 0;  // columns after phi_deg shift by two in bistatic maps
  const double angleTolDeg = radToDeg(kAngleAbsTolRad);
  std::vector<std::string_view> cells(ncol);
  size_t row = 0;
  auto gridMismatch = [&](const std::string& key, const std::string& column, double got, double want,
                          const std::string& where) {
    ctx.fail("sidecar /" + key + " does not match the rows: " + column + " is " + show(got, 17) + " where " + where +
             " = " + show(want, 17) + " is expected (rows in the order freq_hz, theta_deg, phi_deg, pol; " + gridText +
             ")");
  };
  while (pos < text.size()) {
    const size_t nl = text.find('\n', pos);
    std::string_view line = std::string_view(text).substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    pos = nl == std::string::npos ? text.size() : nl + 1;
    ++ctx.line;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty()) {
      if (text.find_first_not_of("\r\n", pos) == std::string::npos) break;  // blank lines at the end
      ctx.fail("empty line; every line after the header is one sample");
    }
    if (row >= expected)
      ctx.fail("more rows than the sidecar's grid has samples (" + gridText + " = " + std::to_string(expected) + ")");
    size_t count = 0, start = 0;
    while (true) {
      const size_t comma = line.find(',', start);
      if (count < ncol) cells[count] = line.substr(start, comma == std::string_view::npos ? comma : comma - start);
      ++count;
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (count != ncol)
      ctx.fail("expected " + std::to_string(ncol) + " comma-separated columns (" + joinColumns(cols) + "), got " +
               std::to_string(count));

    const size_t poli = row % npol, pi = (row / npol) % np, ti = (row / (npol * np)) % nt, fi = row / (npol * np * nt);
    const double f = ctx.number(cells[0], cols[0]);
    const double th = ctx.number(cells[1], cols[1]);
    const double ph = ctx.number(cells[2], cols[2]);
    double ths = 0, phs = 0;
    if (bistatic) {
      ths = ctx.number(cells[3], cols[3]);
      phs = ctx.number(cells[4], cols[4]);
    }
    const std::string_view polCell = trimSpaces(cells[3 + off]);
    const double rcs = ctx.number(cells[4 + off], cols[4 + off]);
    const double db = ctx.number(cells[5 + off], cols[5 + off]);
    const double sre = ctx.number(cells[6 + off], cols[6 + off]);
    const double sim = ctx.number(cells[7 + off], cols[7 + off]);
    Pol pol{};
    try {
      pol = parsePol(std::string(polCell));
    } catch (const std::invalid_argument& e) {
      ctx.failCell("pol", e.what());
    }

    if (!nearlyEqual(f, m.frequencies_hz[fi], 0.0))
      gridMismatch("frequencies_hz", "freq_hz", f, m.frequencies_hz[fi], "/frequencies_hz/" + std::to_string(fi));
    if (!nearlyEqual(th, m.theta_deg[ti], angleTolDeg))
      gridMismatch("theta_deg", "theta_deg", th, m.theta_deg[ti], "/theta_deg/" + std::to_string(ti));
    if (!nearlyEqual(ph, m.phi_deg[pi], angleTolDeg))
      gridMismatch("phi_deg", "phi_deg", ph, m.phi_deg[pi], "/phi_deg/" + std::to_string(pi));
    if (bistatic) {
      if (!nearlyEqual(ths, *m.theta_s_deg, angleTolDeg))
        gridMismatch("theta_s_deg", "theta_s_deg", ths, *m.theta_s_deg, "/theta_s_deg");
      if (!nearlyEqual(phs, *m.phi_s_deg, angleTolDeg))
        gridMismatch("phi_s_deg", "phi_s_deg", phs, *m.phi_s_deg, "/phi_s_deg");
    }
    if (pol != m.pols[poli])
      ctx.fail("sidecar /polarizations does not match the rows: pol is " + std::string(polCell) + " where /polarizations/" +
               std::to_string(poli) + " = " + polName(m.pols[poli]) + " is expected (" + gridText + ")");

    const double sigma = std::norm(Complex(sre, sim));
    if (rcs < 0 || !(std::abs(rcs - sigma) <= std::max(kRcsRelTol * sigma, kRcsAbsTol)))
      ctx.failCell("rcs_m2", show(rcs, 17) + " is not |s|^2 = " + show(sigma, 17) + " of s_re, s_im on this line");
    if (!(std::abs(db - dbsmOf(rcs)) <= kDbTol))
      ctx.failCell("rcs_dbsm", show(db, 17) + " is not 10 log10(rcs_m2) = " + show(dbsmOf(rcs), 17) +
                                   " (floored at " + show(kDbFloor) + " dBsm)");
    map.s[row++] = Complex(sre, sim);
  }
  if (row < expected)
    throw InputError(csvPath, "",
                     "line " + std::to_string(ctx.line + 1) + ": the file ends after " + std::to_string(row) +
                         " data rows; the sidecar's grid (" + gridText + ") needs " + std::to_string(expected) +
                         " (truncated file?)");

  // Last: the pair must have been written together (catches an old CSV beside a new sidecar).
  if (csvSha) {
    const std::string actual = sha256Hex(text);
    if (actual != *csvSha)
      throw InputError(csvPath, "",
                       "the file's SHA-256 " + actual + " does not match sidecar /csv_sha256 " + *csvSha +
                           ": the CSV and " + jsonPath +
                           " were not written together (edited by hand, or an interrupted write; a deliberately edited CSV "
                           "is accepted once /csv_sha256 is removed from the sidecar)");
  }
  return map;
}

OrderedAxis orderAxis(std::vector<double> v) {
  OrderedAxis out;
  bool asc = true, desc = true;
  for (size_t i = 1; i < v.size(); ++i) {
    asc = asc && v[i] > v[i - 1];
    desc = desc && v[i] < v[i - 1];
  }
  if (!asc && !desc) {
    const size_t given = v.size();
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
    out.reordered = true;
    out.dropped = given - v.size();
  }
  out.values = std::move(v);
  return out;
}

}  // namespace tagforge::em
