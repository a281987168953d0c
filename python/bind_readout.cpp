// The three readouts as dicts with the fields of the CLI's --json objects:
//   tagforge.readout_slant (`tagforge readout slant --at`), tagforge.readout_fsk
//   (`readout fsk`), tagforge.readout_sar (`readout sar`).
//
// | argument (slant) | unit      | default              | valid range                    |
// |------------------|-----------|----------------------|--------------------------------|
// | at               | m, deg, deg | required           | (R in (0, 10 km], theta in [0, 180], phi) |
// | frames           | -         | 32                   | >= 1                           |
// | seed             | -         | 1                    | any uint64                     |
// | engine           | -         | None (processing's)  | "rootmusic" or "fft"           |
// | radar            | -         | design's / ti-iwr1443| radar JSON (path or dict)      |
// | processing, scene| -         | None                 | JSON (path or dict)            |
// | cr_map           | -         | None (SBR per look)  | RCS map CSV path or tagforge.RcsMap |
// | rays_per_lambda  | -         | 10                   | [1, 100]                       |
#include <cmath>
#include <memory>

#include "core/error.h"
#include "design/rules.h"
#include "em/rcs_map.h"
#include "geometry/spec.h"
#include "python/convert.h"
#include "readout/fsk/fsk_scenario.h"
#include "readout/sar/sar.h"
#include "readout/slant/slant.h"

namespace tagforge::py {

namespace {

constexpr double kDeg = kPi / 180.0;

pyb::object numOrNone(double v) { return std::isfinite(v) ? pyb::object(pyb::float_(v)) : pyb::object(pyb::none()); }

pyb::dict tagDict(const readout::TagReadout& t, int frames) {
  pyb::dict d;
  d["name"] = t.name;
  d["decoded"] = t.decoded;
  d["expected"] = t.expected;
  d["detection_rate"] = t.detection_rate;
  d["snr_db"] = numOrNone(t.snr_db);
  d["ber"] = t.ber;
  d["range_error_m"] = numOrNone(t.range_error_m);
  d["azimuth_error_deg"] = numOrNone(t.azimuth_error_deg);
  d["elevation_error_deg"] = numOrNone(t.elevation_error_deg);
  d["frames"] = frames;
  d["frames_decoded"] = t.frames_decoded;
  return d;
}

pyb::dict runSlant(const pyb::object& tagObj, const pyb::object& at, int frames, uint64_t seed,
                   const pyb::object& engine, const pyb::object& sceneObj, const pyb::object& radarObj,
                   const pyb::object& procObj, const pyb::object& crMapObj, double raysPerLambda) {
  if (frames < 1) throw InputError("frames", "", "must be >= 1");
  if (!(raysPerLambda >= 1 && raysPerLambda <= 100)) throw InputError("rays_per_lambda", "", "must lie in [1, 100]");
  const std::vector<double> pos = valueList(at, Quantity::Dimensionless, 1.0, "at");
  if (pos.size() != 3) throw InputError("at", "", "expected (R_m, theta_deg, phi_deg)");
  const double r = pos[0], th = pos[1] * kDeg, ph = pos[2] * kDeg;
  if (!(r > 0) || r > 1e4) throw InputError("at", "", "R must be in (0, 10 km]");
  if (th < 0 || th > kPi) throw InputError("at", "", "THETA must be in [0, 180] deg");

  // The tag: a cr_array_tag spec or a design.json (its tag and radar), like the CLI.
  const JsonInput tin = jsonInput(tagObj, "<tag>");
  geometry::CrArrayParams tag;
  std::optional<readout::RadarParams> designRadar;
  if (tin.json.is_object() && tin.json.contains("spec") && tin.json.contains("requirements")) {
    const design::CheckInput d = design::parseDesignForCheck(tin.json, tin.file);
    tag = d.tag;
    designRadar = d.requirements.radar;
  } else {
    const geometry::Spec spec = geometry::parseSpec(tin.json, tin.file);
    const auto* cr = std::get_if<geometry::CrArrayParams>(&spec.shape);
    if (!cr)
      throw InputError(tin.file, "/type",
                       "the slant-range readout needs a cr_array_tag spec or a design.json, got \"" + spec.type + "\"");
    tag = *cr;
  }
  readout::RadarParams radar = designRadar ? *designRadar : readout::radarPreset("ti-iwr1443");
  std::string radarFile = "radar";
  if (!radarObj.is_none()) {
    const JsonInput rin = jsonInput(radarObj, "<radar>");
    radarFile = rin.file;
    ObjectReader rr(rin.json, rin.file, "");
    radar = readout::parseRadar(rr);
  }
  readout::SlantProcessing proc;
  proc.max_range_m = radar.maxUnaliasedRange();
  std::string procFile;
  if (!procObj.is_none()) {
    const JsonInput pin = jsonInput(procObj, "<processing>");
    procFile = pin.file;
    ObjectReader pr(pin.json, pin.file, "");
    proc = readout::parseProcessing(pr, radar);
  }
  if (!engine.is_none()) {
    const std::string e = engine.cast<std::string>();
    if (e == "rootmusic") proc.engine = readout::Engine::RootMusic;
    else if (e == "fft") proc.engine = readout::Engine::Fft;
    else throw InputError("engine", "", "expected rootmusic or fft, got \"" + e + "\"");
  }
  if (proc.music.order >= radar.samples)
    throw InputError(procFile.empty() ? radarFile : procFile, "/rootmusic/order",
                     "Root-MUSIC order must be below the radar's samples per chirp");
  readout::Scene scene;
  if (!sceneObj.is_none()) {
    const JsonInput sin = jsonInput(sceneObj, "<scene>");
    scene = readout::parseScene(sin.json, sin.file);
  }
  readout::SceneTag first;
  first.name = "tag";
  first.cr = tag;
  scene.tags.insert(scene.tags.begin(), first);
  std::shared_ptr<readout::CrAmplitudeModel> mapModel;
  if (!crMapObj.is_none()) {
    if (pyb::isinstance<em::RcsMap>(crMapObj)) {
      mapModel = readout::mapCrModel(std::make_shared<em::RcsMap>(crMapObj.cast<em::RcsMap>()), "<RcsMap>");
    } else {
      const std::string p = pathString(crMapObj);
      mapModel = readout::mapCrModel(std::make_shared<em::RcsMap>(em::readRcsMap(p)), p);
    }
  }
  for (auto& t : scene.tags) t.model = mapModel ? mapModel : readout::sbrCrModel(t.cr, raysPerLambda);
  readout::SlantRun run;
  run.frames = frames;
  run.seed = seed;
  readout::SlantReadout res;
  {
    pyb::gil_scoped_release release;
    res = readout::readSlant(radar, scene, proc, r, th, ph, run);
  }
  pyb::dict out = tagDict(res.tags.front(), res.frames);
  out.attr("pop")("name");
  pyb::dict atd;
  atd["range_m"] = r;
  atd["theta_deg"] = th / kDeg;
  atd["phi_deg"] = ph / kDeg;
  out["at"] = atd;
  out["engine"] = proc.engine == readout::Engine::RootMusic ? "rootmusic" : "fft";
  out["seed"] = seed;
  pyb::list tags;
  for (const auto& t : res.tags) tags.append(tagDict(t, res.frames));
  out["tags"] = tags;
  // The last frame's point cloud: one row per point.
  pyb::array_t<double> cloud({pyb::ssize_t(res.last.cloud.size()), pyb::ssize_t(8)});
  auto w = cloud.mutable_unchecked<2>();
  for (size_t i = 0; i < res.last.cloud.size(); ++i) {
    const auto& c = res.last.cloud[i];
    const double row[8] = {c.range_m, c.azimuth / kDeg, c.elevation / kDeg, 10 * std::log10(std::max(c.power_w, 1e-300)) + 30,
                           c.position.x(), c.position.y(), c.position.z(), double(c.label)};
    for (int k = 0; k < 8; ++k) w(pyb::ssize_t(i), k) = row[k];
  }
  out["cloud"] = cloud;
  out["cloud_columns"] = std::vector<std::string>{"range_m", "azimuth_deg", "elevation_deg", "power_dbm",
                                                  "x_m",     "y_m",         "z_m",           "label"};
  return out;
}

pyb::object vecOrNone(const Eigen::VectorXd& v) {
  if (v.size() == 0) return pyb::none();
  if (v.size() == 1) return pyb::float_(v[0]);
  return pyb::cast(std::vector<double>(v.data(), v.data() + v.size()));
}

pyb::dict runFsk(const pyb::object& scenarioObj, int trials, uint64_t seed, const pyb::object& estimator,
                 bool fmElimination) {
  if (trials < 1) throw InputError("trials", "", "must be >= 1");
  const JsonInput in = jsonInput(scenarioObj, "<scenario>");
  readout::FskScenario sc = readout::parseFskScenario(in.json, in.file);
  if (!estimator.is_none()) {
    const std::string e = estimator.cast<std::string>();
    if (e == "paper") sc.processing.estimator = readout::FrEstimator::Paper;
    else if (e == "refined") sc.processing.estimator = readout::FrEstimator::Refined;
    else throw InputError("estimator", "", "expected paper or refined, got \"" + e + "\"");
  }
  if (!fmElimination) sc.processing.fm_elimination = false;
  readout::FskRunResult res;
  {
    pyb::gil_scoped_release release;
    res = readout::runFskScenario(sc, trials, seed);
  }
  pyb::list tags;
  for (const auto& t : res.tags) {
    pyb::dict j;
    j["id"] = t.id;
    j["fm_hz"] = t.fm_hz;
    j["fm_nominal_hz"] = t.fm_nominal_hz;
    j["detected"] = t.detected;
    j["estimate_m"] = vecOrNone(t.estimate);
    j["truth_m"] = vecOrNone(t.truth);
    j["error_m"] = numOrNone(t.error_m);
    j["crb_range_m"] = t.crb_m;
    j["range_fft_error_m"] = t.range_fft_error_m;
    j["mobile"] = t.mobile;
    j["errors_m"] = t.errors;
    if (!t.track.empty()) {
      pyb::array_t<double> tr({pyb::ssize_t(t.track.size()), pyb::ssize_t(2)});
      auto w = tr.mutable_unchecked<2>();
      for (size_t i = 0; i < t.track.size(); ++i) {
        w(pyb::ssize_t(i), 0) = t.track[i].t_s;
        w(pyb::ssize_t(i), 1) = t.track[i].range_m;
      }
      j["track"] = tr;  // columns t_s, range_m
      j["track_rms_error_m"] = t.track_rms_error_m;
    }
    tags.append(j);
  }
  pyb::dict out;
  out["tags"] = tags;
  out["detected"] = res.detected;
  out["total"] = res.total;
  out["median_error_m"] = numOrNone(res.median_error_m);
  out["p90_error_m"] = numOrNone(res.p90_error_m);
  out["seconds"] = res.seconds;
  out["synthesis_seconds"] = res.synth_seconds;
  out["trials"] = res.trials;
  out["mode"] = res.mode;
  out["interrogation_samples"] = res.interrogation_samples;
  return out;
}

pyb::dict runSar(const pyb::object& scenarioObj, const pyb::object& trialsObj, const pyb::object& seedObj,
                 const pyb::object& grid, bool image) {
  const JsonInput in = jsonInput(scenarioObj, "<scenario>");
  readout::SarScenario s = readout::parseSarScenario(in.json, in.file);
  if (!grid.is_none()) s.grid = readout::parseSarGridOption(grid.cast<std::string>());
  const int trials = trialsObj.is_none() ? s.trials : trialsObj.cast<int>();
  if (trials < 1) throw InputError("trials", "", "must be >= 1");
  const uint64_t seed = seedObj.is_none() ? s.seed : seedObj.cast<uint64_t>();
  readout::SarRunResult r;
  {
    pyb::gil_scoped_release release;
    r = readout::runSarScenario(s, trials, seed, image);
  }
  auto vec = [](const Eigen::Vector3d& v, int dims) {
    pyb::list l;
    for (int i = 0; i < dims; ++i) l.append(numOrNone(v[i]));
    return l;
  };
  bool fail = false;
  pyb::list tags;
  for (const auto& t : r.tags) {
    if (!t.localized || (s.max_error_m && !(t.error_m <= *s.max_error_m))) fail = true;
    pyb::dict d;
    d["estimate_m"] = vec(t.estimate, r.dims);
    d["truth_m"] = vec(t.truth, 3);
    d["error_m"] = numOrNone(t.error_m);
    d["errors_m"] = t.errors;
    d["localized"] = t.localized;
    d["peak"] = t.peak;
    d["w_maj_m"] = t.w_maj;
    d["w_min_m"] = t.w_min;
    d["w_x_m"] = t.w_x;
    d["w_y_m"] = t.w_y;
    d["sidelobe"] = t.sidelobe;
    d["pslr"] = numOrNone(t.pslr);
    d["readings"] = t.readings;
    tags.append(d);
  }
  pyb::dict out;
  out["tags"] = tags;
  out["mean_error_m"] = numOrNone(r.mean_error_m);
  out["std_error_m"] = numOrNone(r.std_error_m);
  out["max_error_m"] = numOrNone(r.max_error_m);
  out["seconds"] = r.seconds;
  out["trials"] = r.trials;
  out["evaluations"] = r.evaluations;
  out["sampling_limit_m"] = r.sampling_limit_m;
  out["sampling_violations"] = r.sampling_violations;
  out["max_step_m"] = r.max_step_m;
  out["dims"] = r.dims;
  // Like `readout sar`'s exit code 1: a tag not localized or beyond the scenario's max_error.
  out["pass"] = !fail;
  if (image) {
    // Rows (x_m, y_m[, z_m], c) in the order of the --image CSV.
    const int cols = r.image_box.dims == 3 ? 4 : 3;
    pyb::array_t<double> img({pyb::ssize_t(r.image.size()), pyb::ssize_t(cols)});
    auto w = img.mutable_unchecked<2>();
    for (size_t i = 0; i < r.image.size(); ++i) {
      const Eigen::Vector3d p = r.image_box.at(i);
      for (int k = 0; k < cols - 1; ++k) w(pyb::ssize_t(i), k) = p[k];
      w(pyb::ssize_t(i), cols - 1) = r.image[i];
    }
    out["image"] = img;
  }
  return out;
}

}  // namespace

void bindReadout(pyb::module_& m) {
  m.def("readout_slant", &runSlant, pyb::arg("tag"), pyb::arg("at"), pyb::arg("frames") = 32, pyb::arg("seed") = 1,
        pyb::arg("engine") = pyb::none(), pyb::arg("scene") = pyb::none(), pyb::arg("radar") = pyb::none(),
        pyb::arg("processing") = pyb::none(), pyb::arg("cr_map") = pyb::none(), pyb::arg("rays_per_lambda") = 10.0,
        "MilliSign slant-range readout of a cr_array_tag spec or design at at=(R_m, theta_deg, phi_deg), like "
        "`tagforge readout slant --at`: decoded, expected, detection_rate, snr_db, ber, errors, tags, and the last "
        "frame's point cloud");
  m.def("readout_fsk", &runFsk, pyb::arg("scenario"), pyb::arg("trials") = 1, pyb::arg("seed") = 1,
        pyb::arg("estimator") = pyb::none(), pyb::arg("fm_elimination") = true,
        "Hawkeye HD-FMCW ranging/localization of an FSK scenario, like `tagforge readout fsk`");
  m.def("readout_sar", &runSar, pyb::arg("scenario"), pyb::arg("trials") = pyb::none(), pyb::arg("seed") = pyb::none(),
        pyb::arg("grid") = pyb::none(), pyb::arg("image") = false,
        "UHF-RFID SAR positioning of a scenario, like `tagforge readout sar`; image=True adds tag 0's matching "
        "function as rows (x_m, y_m[, z_m], c)");
}

}  // namespace tagforge::py
