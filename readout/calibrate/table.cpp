// The measurement table: JSON or CSV (docs/calibrate.md has both with examples).
//
// | key (JSON measurement / CSV column) | unit | default | valid range | meaning |
// |---|---|---|---|---|
// | pose [r, theta, phi] / range, theta, phi | m, deg, deg | required | r in (0, 10 km], theta [0, 180] | radar position in the tag frame (fsk: [r], the tag on the boresight) |
// | engine, tag / scenario, radar, snr_metric, model | - | "slant" | see docs/calibrate.md | the data set (readCommon) |
// | boresight_offset [e, h] / offset_e, offset_h | deg | [0, 0] | |.| <= 90 | radar boresight turned off the tag |
// | snr_db, snr_sigma_db | dB | - | finite; sigma > 0 | measured SNR (snr_metric says which) |
// | detection_rate, frames | -, count | - | [0, 1]; frames 1..1e6 | frames decoded / frames |
// | range_error, range_error_sigma | m | - | >= 0; > 0 | mean |range error| of bit 0 |
// | azimuth_error, azimuth_error_sigma | deg | - | >= 0; > 0 | mean |azimuth error| |
// | elevation_error, elevation_error_sigma | deg | - | >= 0; > 0 | mean |elevation error| |
// Uncertainties when not given (docs/calibrate.md, "Uncertainty of a measurement"):
//   detection rate k/n: Agresti-Coull p~ = (k + 2) / (n + 4), sigma^2 = p~(1 - p~) (1/(n + 4) + 1/(M + 4))
//     (M the model's Monte-Carlo frames: its own binomial spread);
//   mean |error| e over n frames: half-normal spread, sigma^2 = (pi/2 - 1) e^2 (1/n + 1/M);
//   SNR without snr_sigma_db: unknown (unit weight 1 dB; the covariance is scaled by chi^2 / dof).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "readout/calibrate/calibrate.h"
#include "readout/calibrate/table_detail.h"

namespace tagforge::readout::calibrate {

namespace fs = std::filesystem;

const char* observableName(Observable o) {
  switch (o) {
    case Observable::Snr: return "snr_db";
    case Observable::DetectionRate: return "detection_rate";
    case Observable::RangeError: return "range_error_m";
    case Observable::AzimuthError: return "azimuth_error_deg";
    case Observable::ElevationError: return "elevation_error_deg";
  }
  return "?";
}

bool usesMonteCarlo(const Dataset& d) {
  for (const auto& m : d.rows)
    for (const auto& o : m.obs)
      if (o.kind != Observable::Snr || d.snr_metric == SnrMetric::Readout) return true;
  return false;
}

size_t Dataset::observationCount() const {
  size_t n = 0;
  for (const auto& m : rows) n += m.obs.size();
  return n;
}

namespace detail {

double detectionSigma(double p, int n, int model_frames) {
  const double k = p * n;
  const double pt = (k + 2.0) / (n + 4.0);
  return std::sqrt(pt * (1.0 - pt) * (1.0 / (n + 4.0) + 1.0 / (model_frames + 4.0)));
}

double meanAbsErrorSigma(double e, int n, int model_frames) {
  return std::sqrt((kPi / 2.0 - 1.0) * e * e * (1.0 / n + 1.0 / model_frames));
}

void checkPose(const Pose& p, const std::string& file, const std::string& where) {
  if (!(p.r_m > 0.0) || p.r_m > 1e4) throw InputError(file, where, "the range must be in (0, 10 km]");
  if (p.theta < 0.0 || p.theta > kPi) throw InputError(file, where, "theta must be in [0, 180] deg");
  if (std::abs(p.offset_e) > kPi / 2 || std::abs(p.offset_h) > kPi / 2)
    throw InputError(file, where, "the boresight offsets must be within +-90 deg");
}

Json loadObjectOrFile(const Json& v, const std::string& file, const std::string& pointer, std::string* from) {
  if (v.is_object()) {
    *from = file;
    return v;
  }
  if (!v.is_string()) throw InputError(file, pointer, "expected an object or a file name, got " + jsonTypeName(v));
  fs::path p(v.get<std::string>());
  if (p.is_relative()) p = fs::path(file).parent_path() / p;
  *from = p.string();
  if (!fs::exists(p)) throw InputError(file, pointer, "the file \"" + p.string() + "\" does not exist");
  return loadJsonFile(p.string());
}

void checkFskScenario(Dataset& d) {
  const Json& s = d.tag_spec;
  const FskScenario sc = parseFskScenario(s, d.tag_file);  // the engine's own checks first
  if (sc.radars.size() != 1) throw InputError(d.tag_file, "/radars", "calibration measures one radar: the scenario has " + std::to_string(sc.radars.size()));
  if (sc.tags.size() != 1) throw InputError(d.tag_file, "/tags", "calibration measures one known tag: the scenario has " + std::to_string(sc.tags.size()));
  if (!s.contains("tags")) throw InputError(d.tag_file, "/tags", "give the one tag as \"tags\": [{...}] (not a tag_grid)");
  if (!d.radar) {
    if (s.contains("radar")) d.radar = s["radar"];
    else if (s.contains("radars")) d.radar = s["radars"][0];
    else d.radar = Json{{"preset", "tinyrad"}};
  }
}

void readPose(ObjectReader& m, Pose& pose, bool range_only) {
  const Json& p = m.raw("pose");
  if (range_only) {
    if (!p.is_array() || p.size() != 1) m.fail("pose", "expected [range] (m; the tag on the radar's boresight)");
    pose.r_m = ObjectReader::quantityValue(p[0], Quantity::Length, m.file(), jsonPointerChild(m.pointer("pose"), size_t(0)));
    checkPose(pose, m.file(), m.pointer("pose"));
    return;
  }
  if (!p.is_array() || p.size() != 3) m.fail("pose", "expected [range, theta, phi] (m, deg, deg; units allowed)");
  const Quantity q[3] = {Quantity::Length, Quantity::Angle, Quantity::Angle};
  double v[3];
  for (size_t i = 0; i < 3; ++i) v[i] = ObjectReader::quantityValue(p[i], q[i], m.file(), jsonPointerChild(m.pointer("pose"), i));
  pose.r_m = v[0];
  pose.theta = v[1];
  pose.phi = v[2];
  if (m.has("boresight_offset")) {
    const Json& b = m.raw("boresight_offset");
    if (!b.is_array() || b.size() != 2) m.fail("boresight_offset", "expected [e, h] (deg)");
    pose.offset_e = ObjectReader::quantityValue(b[0], Quantity::Angle, m.file(), jsonPointerChild(m.pointer("boresight_offset"), size_t(0)));
    pose.offset_h = ObjectReader::quantityValue(b[1], Quantity::Angle, m.file(), jsonPointerChild(m.pointer("boresight_offset"), size_t(1)));
  }
  checkPose(pose, m.file(), m.pointer("pose"));
}

void readCommon(ObjectReader& r, Dataset& d, const TableOptions& opt) {
  const std::string engine = r.string("engine", opt.engine == Engine::Fsk ? "fsk" : "slant");
  if (engine == "slant") d.engine = Engine::Slant;
  else if (engine == "fsk") d.engine = Engine::Fsk;
  else r.fail("engine", "expected \"slant\" or \"fsk\", got \"" + engine + "\"");
  if (opt.engine_given && d.engine != opt.engine) r.fail("engine", "the file says \"" + engine + "\", the command line the other engine");
  const char* tagKey = d.engine == Engine::Fsk ? "scenario" : "tag";
  if (!opt.tag.empty()) {
    r.consume(tagKey);
    d.tag_spec = loadJsonFile(opt.tag);
    d.tag_file = opt.tag;
  } else if (r.has(tagKey)) {
    d.tag_spec = loadObjectOrFile(r.raw(tagKey), d.file, r.pointer(tagKey), &d.tag_file);
  } else {
    r.fail(tagKey, d.engine == Engine::Fsk ? "required: the fsk scenario (object or file) with the one radar and tag measured (or --tag)"
                                           : "required: the cr_array_tag spec (object or file) measured (or --tag)");
  }
  if (r.has("radar")) {
    std::string from;
    d.radar = loadObjectOrFile(r.raw("radar"), d.file, r.pointer("radar"), &from);
  }
  if (d.engine == Engine::Fsk) checkFskScenario(d);
  std::string metric = r.string("snr_metric", "");
  if (opt.snr_metric) metric = *opt.snr_metric;
  if (metric.empty()) metric = d.engine == Engine::Fsk ? "readout" : "link_budget";
  if (metric == "link_budget") d.snr_metric = SnrMetric::LinkBudget;
  else if (metric == "readout") d.snr_metric = SnrMetric::Readout;
  else throw InputError(opt.snr_metric ? "--snr-metric" : d.file, opt.snr_metric ? "" : r.pointer("snr_metric"),
                        "expected \"link_budget\" or \"readout\", got \"" + metric + "\"");
  if (d.engine == Engine::Fsk && d.snr_metric == SnrMetric::LinkBudget)
    r.fail("snr_metric", "the fsk engine's SNR is its comb SNR: use \"readout\"");
  if (auto m = r.objectOptional("model")) {
    d.model.frames = static_cast<int>(m->integer("frames", d.model.frames, Bounds::closed(1, 100000)));
    d.model.seed = static_cast<uint64_t>(m->integer("seed", 1, Bounds::closed(0, 9.0e15)));
    d.model.rays_per_lambda = m->quantity("rays_per_lambda", Quantity::Dimensionless, d.model.rays_per_lambda, Bounds::closed(1, 100));
    auto path = [&](const char* key, std::string* out) {
      if (!m->has(key)) return;
      fs::path p(m->string(key));
      if (p.is_relative()) p = fs::path(d.file).parent_path() / p;
      if (!fs::exists(p)) m->fail(key, "the file \"" + p.string() + "\" does not exist");
      *out = p.string();
    };
    path("scene", &d.model.scene);
    path("processing", &d.model.processing);
    path("cr_map", &d.model.cr_map);
    if (m->has("engine")) {
      const std::string e = m->string("engine");
      if (e == "rootmusic") d.model.slant_engine = readout::Engine::RootMusic;
      else if (e == "fft") d.model.slant_engine = readout::Engine::Fft;
      else m->fail("engine", "expected \"rootmusic\" or \"fft\"");
      d.model.has_engine = true;
    }
    m->finish();
  }
  if (opt.frames) d.model.frames = *opt.frames;
  if (opt.seed) d.model.seed = *opt.seed;
  if (opt.rays_per_lambda) d.model.rays_per_lambda = *opt.rays_per_lambda;
}

}  // namespace detail

namespace {

using namespace detail;

// The measured values and their uncertainties (JSON keys = CSV columns).
struct Key {
  const char* name;
  const char* sigma;
  Observable kind;
  Quantity q;
};
const Key kKeys[] = {{"snr_db", "snr_sigma_db", Observable::Snr, Quantity::Dimensionless},
                     {"detection_rate", nullptr, Observable::DetectionRate, Quantity::Dimensionless},
                     {"range_error", "range_error_sigma", Observable::RangeError, Quantity::Length},
                     {"azimuth_error", "azimuth_error_sigma", Observable::AzimuthError, Quantity::Angle},
                     {"elevation_error", "elevation_error_sigma", Observable::ElevationError, Quantity::Angle}};

void addObservation(Measurement& m, Observable kind, double value, std::optional<double> sigma, std::optional<int> frames,
                    const Dataset& d, const std::string& file, const std::string& where, const std::string& sigmaWhere) {
  Observation o;
  o.kind = kind;
  o.value = value;
  o.where = file + ": " + where;
  if (sigma) {
    if (!(*sigma > 0.0) || !std::isfinite(*sigma)) throw InputError(file, sigmaWhere, "an uncertainty must be a finite number > 0");
    o.sigma = *sigma;
  } else if (kind == Observable::Snr) {
    o.sigma = 1.0;
    o.sigma_known = false;
  } else if (kind == Observable::DetectionRate) {
    if (!frames) throw InputError(file, where, "a detection rate needs the frames it was counted over (\"frames\")");
    o.sigma = detectionSigma(value, *frames, d.model.frames);
  } else {
    if (!frames) throw InputError(file, where, "an error needs its uncertainty (\"..._sigma\") or the frames it was averaged over (\"frames\")");
    o.sigma = meanAbsErrorSigma(value, *frames, d.model.frames);
    if (!(o.sigma > 0.0)) throw InputError(file, where, "a zero error has no uncertainty from \"frames\": give \"..._sigma\"");
  }
  m.obs.push_back(o);
}

void checkValue(Observable kind, double v, const std::string& file, const std::string& where) {
  if (!std::isfinite(v)) throw InputError(file, where, "must be finite");
  if (kind == Observable::DetectionRate && (v < 0.0 || v > 1.0)) throw InputError(file, where, "a detection rate lies in [0, 1]");
  if ((kind == Observable::RangeError || kind == Observable::AzimuthError || kind == Observable::ElevationError) && v < 0.0)
    throw InputError(file, where, "a mean absolute error is >= 0");
  if (kind == Observable::Snr && std::abs(v) > 300.0) throw InputError(file, where, "an SNR in dB lies within +-300 dB");
}

Dataset loadJsonTable(const std::string& path, const TableOptions& opt) {
  const Json j = loadJsonFile(path);
  ObjectReader r(j, path, "");
  Dataset d;
  d.file = path;
  readCommon(r, d, opt);
  const Json& arr = r.raw("measurements");
  if (!arr.is_array() || arr.empty()) r.fail("measurements", "expected a non-empty array of measurements");
  for (size_t i = 0; i < arr.size(); ++i) {
    const std::string ptr = jsonPointerChild("/measurements", i);
    ObjectReader m(arr[i], path, ptr);
    Measurement row;
    row.where = path + ": " + ptr;
    readPose(m, row.pose, d.engine == Engine::Fsk);
    checkPose(row.pose, path, m.pointer("pose"));
    std::optional<int> frames;
    if (m.has("frames")) frames = static_cast<int>(m.integer("frames", Bounds::closed(1, 1e6)));
    for (const Key& k : kKeys) {
      if (!m.has(k.name)) {
        if (k.sigma && m.has(k.sigma)) m.fail(k.sigma, std::string("an uncertainty without its value \"") + k.name + "\"");
        continue;
      }
      const bool angle = k.q == Quantity::Angle;
      if (angle && d.engine == Engine::Fsk) m.fail(k.name, "the fsk calibration fits range measurements (snr_db, detection_rate, range_error)");
      double v = m.quantity(k.name, k.q);
      if (angle) v = radToDeg(v);
      checkValue(k.kind, v, path, m.pointer(k.name));
      std::optional<double> s;
      if (k.sigma && m.has(k.sigma)) {
        s = m.quantity(k.sigma, k.q);
        if (angle) *s = radToDeg(*s);
      }
      addObservation(row, k.kind, v, s, frames, d, path, m.pointer(k.name), k.sigma ? m.pointer(k.sigma) : "");
    }
    m.finish();
    if (row.obs.empty()) throw InputError(path, ptr, "a measurement needs at least one of snr_db, detection_rate, range_error, azimuth_error, elevation_error");
    d.rows.push_back(std::move(row));
  }
  r.finish();
  return d;
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  out.push_back(cur);
  for (auto& s : out) {
    size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
    s = a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  }
  return out;
}

std::string lineCol(size_t line, size_t col) { return "line " + std::to_string(line) + ", column " + std::to_string(col); }

Dataset loadCsvTable(const std::string& path, const TableOptions& opt) {
  Dataset d;
  d.file = path;
  d.engine = opt.engine;
  if (opt.tag.empty())
    throw InputError("--tag", "", d.engine == Engine::Fsk ? "a CSV table needs the measured scenario: --tag SCENARIO.json"
                                                          : "a CSV table needs the measured tag: --tag SPEC.json");
  d.tag_spec = loadJsonFile(opt.tag);
  d.tag_file = opt.tag;
  if (d.engine == Engine::Fsk) checkFskScenario(d);
  const std::string metric = opt.snr_metric.value_or(d.engine == Engine::Fsk ? "readout" : "link_budget");
  if (metric == "link_budget" && d.engine == Engine::Slant) d.snr_metric = SnrMetric::LinkBudget;
  else if (metric == "readout") d.snr_metric = SnrMetric::Readout;
  else throw InputError("--snr-metric", "", "expected link_budget (slant) or readout, got \"" + metric + "\"");
  if (opt.frames) d.model.frames = *opt.frames;
  if (opt.seed) d.model.seed = *opt.seed;
  if (opt.rays_per_lambda) d.model.rays_per_lambda = *opt.rays_per_lambda;
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the table");
  std::string line;
  size_t lineNo = 0;
  std::vector<std::string> header;
  std::map<std::string, size_t> col;
  static const std::vector<std::string> known = {"range", "theta", "phi", "offset_e", "offset_h", "snr_db", "snr_sigma_db",
                                                 "detection_rate", "frames", "range_error", "range_error_sigma",
                                                 "azimuth_error", "azimuth_error_sigma", "elevation_error", "elevation_error_sigma"};
  while (std::getline(in, line)) {
    ++lineNo;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    const auto cells = splitCsv(line);
    if (header.empty()) {
      header = cells;
      for (size_t c = 0; c < header.size(); ++c) {
        if (std::find(known.begin(), known.end(), header[c]) == known.end())
          throw InputError(path, lineCol(lineNo, c + 1), "unknown column \"" + header[c] + "\"; known: range, theta, phi, offset_e, offset_h, snr_db, "
                                                          "snr_sigma_db, detection_rate, frames, range_error(_sigma), azimuth_error(_sigma), elevation_error(_sigma)");
        if (col.count(header[c])) throw InputError(path, lineCol(lineNo, c + 1), "column \"" + header[c] + "\" appears twice");
        col[header[c]] = c;
      }
      const bool fsk = d.engine == Engine::Fsk;
      for (const char* need : {"range", "theta", "phi"})
        if (!col.count(need) && !(fsk && std::string(need) != "range"))
          throw InputError(path, lineCol(lineNo, 1), std::string("the header needs the column \"") + need + "\"");
      continue;
    }
    if (cells.size() != header.size())
      throw InputError(path, lineCol(lineNo, std::min(cells.size(), header.size()) + 1),
                       "expected " + std::to_string(header.size()) + " cells (as the header), got " + std::to_string(cells.size()));
    auto cell = [&](const std::string& name) -> std::optional<std::string> {
      auto it = col.find(name);
      if (it == col.end() || cells[it->second].empty()) return std::nullopt;
      return cells[it->second];
    };
    auto num = [&](const std::string& name, Quantity q) -> std::optional<double> {
      auto c = cell(name);
      if (!c) return std::nullopt;
      try {
        return parseQuantity(*c, q);
      } catch (const std::exception& e) {
        throw InputError(path, lineCol(lineNo, col[name] + 1), std::string(e.what()));
      }
    };
    auto where = [&](const std::string& name) { return lineCol(lineNo, col.count(name) ? col[name] + 1 : 1); };
    Measurement row;
    row.where = path + ": " + lineCol(lineNo, 1);
    const auto r = num("range", Quantity::Length);
    if (!r) throw InputError(path, where("range"), "the range is required");
    row.pose.r_m = *r;
    row.pose.theta = num("theta", Quantity::Angle).value_or(0.0);
    row.pose.phi = num("phi", Quantity::Angle).value_or(0.0);
    if (d.engine == Engine::Slant && (!cell("theta") || !cell("phi")))
      throw InputError(path, where(cell("theta") ? "phi" : "theta"), "theta and phi are required");
    row.pose.offset_e = num("offset_e", Quantity::Angle).value_or(0.0);
    row.pose.offset_h = num("offset_h", Quantity::Angle).value_or(0.0);
    checkPose(row.pose, path, where("range"));
    std::optional<int> frames;
    if (auto f = num("frames", Quantity::Dimensionless)) {
      if (*f < 1 || *f > 1e6 || *f != std::floor(*f)) throw InputError(path, where("frames"), "frames is an integer in 1 .. 1e6");
      frames = static_cast<int>(*f);
    }
    for (const Key& k : kKeys) {
      auto v = num(k.name, k.q);
      auto s = k.sigma ? num(k.sigma, k.q) : std::nullopt;
      if (!v) {
        if (s) throw InputError(path, where(k.sigma), std::string("an uncertainty without its value \"") + k.name + "\"");
        continue;
      }
      if (k.q == Quantity::Angle) {
        if (d.engine == Engine::Fsk) throw InputError(path, where(k.name), "the fsk calibration fits range measurements (snr_db, detection_rate, range_error)");
        *v = radToDeg(*v);
        if (s) *s = radToDeg(*s);
      }
      checkValue(k.kind, *v, path, where(k.name));
      addObservation(row, k.kind, *v, s, frames, d, path, where(k.name), k.sigma ? where(k.sigma) : "");
    }
    if (row.obs.empty()) throw InputError(path, lineCol(lineNo, 1), "a row needs at least one measured value");
    d.rows.push_back(std::move(row));
  }
  if (d.rows.empty()) throw InputError(path, "", "the table has no measurements");
  return d;
}

}  // namespace

Dataset loadTable(const std::string& path, const TableOptions& opt) {
  if (!fs::exists(path)) throw InputError(path, "", "the table does not exist");
  return fs::path(path).extension() == ".json" ? loadJsonTable(path, opt) : loadCsvTable(path, opt);
}

}  // namespace tagforge::readout::calibrate
