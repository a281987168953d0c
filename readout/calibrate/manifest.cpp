// Captures of a known tag at known poses, measured through the engine (docs/calibrate.md).
//
// | key (manifest JSON)      | unit | default        | valid range / meaning |
// |--------------------------|------|----------------|-----------------------|
// | engine                   | -    | "slant"        | "slant" (TI DCA1000 + .cfg, neutral .npy) or "fsk" (EVAL-TINYRAD MAT-files; "scenario" instead of "tag", poses [r]) |
// | tag                      | -    | required       | the cr_array_tag spec captured (object or file) |
// | radar                    | -    | ti-iwr1443     | the profile the captures are read with (--radar wins) |
// | metrics                  | -    | ["snr_db"]     | any of snr_db, detection_rate, range_error, azimuth_error, elevation_error |
// | model                    | -    | table.cpp      | frames, seed, scene, processing, cr_map, engine, rays_per_lambda |
// | captures[i].file         | -    | required       | capture (relative to the manifest) |
// | captures[i].config       | -    | NAME.cfg / NAME.json | TI mmWave CLI .cfg or the neutral sidecar |
// | captures[i].format       | -    | by extension   | "ti" (.bin) or "neutral" (.npy) |
// | captures[i].ti_layout    | -    | the cfg's, else xwr16xx | "xwr16xx" or "xwr14xx" |
// | captures[i].pose         | m, deg, deg | required | [r, theta, phi]: the true pose |
// | captures[i].boresight_offset | deg | [0, 0]      | [e, h] |
// Each capture is read once with the base profile's link-budget keys and the capture's own chirp
// configuration (tiRadar for TI; the sidecar's chirp keys for neutral), processed by readSlant over
// its frames: the measured metrics. Their uncertainties (n frames, M model frames, b '1' bits):
//   snr_db: delta method on (mu1 - mu0)^2 / sigma^2 over n b coding peaks,
//     sigma_dB^2 = (10 / ln 10)^2 (2 / (n b - 1) + 4 / (n b SNR)) for the capture and again for the model's M b peaks;
//   detection_rate, errors: table.cpp's formulas with n the capture's frames (range error: the decoded
//   frames; angle errors, means over the decoded roots: decoded frames x b, and M b for the model).
#include <cmath>
#include <filesystem>

#include "readout/calibrate/calibrate.h"
#include "readout/calibrate/table_detail.h"
#include "readout/capture/capture.h"

namespace tagforge::readout::calibrate {

namespace fs = std::filesystem;

namespace {

double snrSigmaDb(double snr_db, double peaks) {
  const double s = fromDb(snr_db);
  if (!(peaks > 1.0) || !std::isfinite(s) || s <= 0) return 3.0;
  const double c = 10.0 / std::log(10.0);
  return c * std::sqrt(2.0 / (peaks - 1.0) + 4.0 / (peaks * s));
}

// The sidecar's chirp configuration over the profile's link-budget keys.
RadarParams neutralTiming(const RadarParams& profile, const RadarParams& cap) {
  RadarParams p = profile;
  p.center_freq_hz = cap.center_freq_hz;
  p.bandwidth_hz = cap.bandwidth_hz;
  p.chirp_duration_s = cap.chirp_duration_s;
  p.sample_rate_hz = cap.sample_rate_hz;
  p.samples = cap.samples;
  p.chirps = cap.chirps;
  p.chirps_integrated = cap.chirps_integrated;
  p.noise_bandwidth_hz = cap.noise_bandwidth_hz;
  p.chirp_interval_s = cap.chirp_interval_s;
  p.mimo = cap.mimo;
  return p;
}

const Json& capturesArray(ObjectReader& r) {
  const Json& caps = r.raw("captures");
  if (!caps.is_array() || caps.empty()) r.fail("captures", "expected a non-empty array of captures");
  return caps;
}

// captures[i].file, relative to the manifest's folder; it must exist.
fs::path captureFile(ObjectReader& c, const fs::path& dir) {
  fs::path file(c.string("file"));
  if (file.is_relative()) file = dir / file;
  if (!fs::exists(file)) c.fail("file", "the capture \"" + file.string() + "\" does not exist");
  return file;
}

// fsk: EVAL-TINYRAD MAT-files of the scenario's tag at known ranges (docs/readout-capture.md).
void loadFskCaptures(ObjectReader& r, Dataset& d, const std::vector<Observable>& metrics, const Json& base) {
  const std::string& path = d.file;
  for (Observable k : metrics)
    if (k == Observable::AzimuthError || k == Observable::ElevationError)
      r.fail("metrics", "the fsk calibration fits range measurements (snr_db, detection_rate, range_error)");
  const Json& caps = capturesArray(r);
  const fs::path dir = fs::path(path).parent_path();
  for (size_t i = 0; i < caps.size(); ++i) {
    const std::string ptr = jsonPointerChild("/captures", i);
    ObjectReader c(caps[i], path, ptr);
    const fs::path file = captureFile(c, dir);
    const std::string fmt = c.string("format", "tinyrad");
    if (fmt != "tinyrad") c.fail("format", "the fsk calibration reads EVAL-TINYRAD MAT-files (\"tinyrad\")");
    Measurement row;
    row.where = path + ": " + ptr;
    detail::readPose(c, row.pose, true);
    c.finish();
    const FskScenario sc = parseFskScenario(fskScenarioAt(d, base, row.pose), d.tag_file);
    if (row.pose.r_m >= sc.radars[0].maxRange())
      throw InputError(path, jsonPointerChild(c.pointer("pose"), size_t(0)),
                       "the pose lies beyond the radar's maximum range (" + std::to_string(sc.radars[0].maxRange()) + " m)");
    const auto cube = std::make_shared<CaptureCube>(readTinyradCapture(file.string(), sc.radars[0]));
    const FskMeasured m = measureFsk(sc, cube->frames, d.model.seed, [cube](int t) { return fskInterrogation(*cube, t); });
    const int n = cube->frames, M = d.model.frames;
    const double bin = kSpeedOfLight / (2.0 * sc.radars[0].bandwidth_hz);
    for (Observable k : metrics) {
      Observation o;
      o.kind = k;
      o.where = path + ": " + ptr + " (" + observableName(k) + " measured from " + file.filename().string() + ")";
      o.value = fskObservables(m, {o}, bin)[0];
      if (k == Observable::Snr) {
        double mean = o.value, var = 0;
        for (double s : m.snr_db) var += (s - mean) * (s - mean) / std::max(double(m.snr_db.size()) - 1.0, 1.0);
        if (n < 2) throw InputError(path, ptr, "an SNR uncertainty needs >= 2 interrogations in the capture");
        o.sigma = std::sqrt(var * (1.0 / n + 1.0 / M));
        if (!(o.sigma > 0)) o.sigma = 0.01;
      } else if (k == Observable::DetectionRate) {
        o.sigma = detail::detectionSigma(o.value, n, M);
      } else {
        if (m.detected < 2) throw InputError(path, ptr, "the tag is detected in fewer than 2 interrogations of the capture: no error to fit");
        o.sigma = detail::meanAbsErrorSigma(o.value, m.detected, M);
      }
      row.obs.push_back(o);
    }
    d.rows.push_back(std::move(row));
  }
}

}  // namespace

Dataset loadManifest(const std::string& path, const TableOptions& opt, const std::optional<Json>& cli_radar) {
  if (!fs::exists(path)) throw InputError(path, "", "the manifest does not exist");
  const Json j = loadJsonFile(path);
  ObjectReader r(j, path, "");
  Dataset d;
  d.file = path;
  detail::readCommon(r, d, opt);
  if (r.has("snr_metric") && d.snr_metric != SnrMetric::Readout)
    r.fail("snr_metric", "a capture's SNR is the readout's coding-peak SNR: \"readout\"");
  d.snr_metric = SnrMetric::Readout;
  std::vector<Observable> metrics = {Observable::Snr};
  if (r.has("metrics")) {
    metrics.clear();
    const Json& m = r.raw("metrics");
    if (!m.is_array() || m.empty()) r.fail("metrics", "expected a non-empty array of metric names");
    for (size_t i = 0; i < m.size(); ++i) {
      const std::string ptr = jsonPointerChild(r.pointer("metrics"), i);
      if (!m[i].is_string()) throw InputError(path, ptr, "expected a metric name");
      const std::string s = m[i].get<std::string>();
      if (s == "snr_db") metrics.push_back(Observable::Snr);
      else if (s == "detection_rate") metrics.push_back(Observable::DetectionRate);
      else if (s == "range_error") metrics.push_back(Observable::RangeError);
      else if (s == "azimuth_error") metrics.push_back(Observable::AzimuthError);
      else if (s == "elevation_error") metrics.push_back(Observable::ElevationError);
      else throw InputError(path, ptr, "unknown metric \"" + s + "\"; known: snr_db, detection_rate, range_error, azimuth_error, elevation_error");
    }
  }
  if (d.engine == Engine::Fsk) {
    loadFskCaptures(r, d, metrics, cli_radar ? *cli_radar : *d.radar);
    r.finish();
    return d;
  }
  const Json base = cli_radar ? *cli_radar : d.radar ? *d.radar : Json{{"preset", "ti-iwr1443"}};
  const RadarParams baseRadar = parseSlantProfile(base);
  const SlantTagContext ctx = makeSlantContext(d, baseRadar);
  int ones = 0;
  for (char c : ctx.tag.bits) ones += c == '1';
  const Json& caps = capturesArray(r);
  const fs::path dir = fs::path(path).parent_path();
  for (size_t i = 0; i < caps.size(); ++i) {
    const std::string ptr = jsonPointerChild("/captures", i);
    ObjectReader c(caps[i], path, ptr);
    const fs::path file = captureFile(c, dir);
    const std::string ext = file.extension().string();
    const std::string fmt = c.string("format", ext == ".npy" ? "neutral" : "ti");
    fs::path config = c.has("config") ? fs::path(c.string("config"))
                                      : fmt == "ti" ? fs::path(file).replace_extension(".cfg") : fs::path(sidecarPathFor(file.string()));
    if (config.is_relative() && c.has("config")) config = dir / config;
    if (!fs::exists(config)) throw InputError(path, c.pointer("config"), "the configuration \"" + config.string() + "\" does not exist");
    Measurement row;
    row.where = path + ": " + ptr;
    detail::readPose(c, row.pose);
    std::shared_ptr<CaptureCube> cube;
    if (fmt == "ti") {
      const TiConfig cfg = loadTiConfig(config.string());
      const TiLayout layout = c.has("ti_layout") ? parseTiLayout(c.string("ti_layout"), path + ": " + c.pointer("ti_layout"))
                                                 : cfg.layout.value_or(TiLayout::Xwr16xx);
      cube = std::make_shared<CaptureCube>(readTiCapture(file.string(), cfg, layout));
      const std::string cfgPath = config.string();
      row.radar_for = [cfg, cfgPath](const RadarParams& p) { return tiRadar(cfg, p, cfgPath); };
    } else if (fmt == "neutral") {
      NeutralCapture nc = readNeutralCapture(file.string(), config.string());
      if (nc.sidecar.engine != "slant") throw InputError(config.string(), "/engine", "the capture is for the \"" + nc.sidecar.engine + "\" engine, not slant");
      cube = std::make_shared<CaptureCube>(std::move(nc.cube));
      const RadarParams cap = *nc.sidecar.radar;
      row.radar_for = [cap](const RadarParams& p) { return neutralTiming(p, cap); };
    } else {
      c.fail("format", "expected \"ti\" or \"neutral\", got \"" + fmt + "\"");
    }
    c.finish();
    const RadarParams radar = row.radar_for(baseRadar);
    if (row.pose.r_m >= radar.maxUnaliasedRange())
      throw InputError(path, jsonPointerChild(c.pointer("pose"), size_t(0)),
                       "the pose lies beyond the capture's unaliased range (" + std::to_string(radar.maxUnaliasedRange()) + " m)");
    row.capture_frames = cube->frames;
    row.frames = [cube](int f) { return slantFrame(*cube, f); };
    const TagReadout t = runSlantAt(radar, ctx, row.pose, cube->frames, d.model.seed, row.frames);
    const int n = cube->frames, M = d.model.frames;
    for (Observable k : metrics) {
      Observation o;
      o.kind = k;
      o.where = path + ": " + ptr + " (" + observableName(k) + " measured from " + file.filename().string() + ")";
      const std::vector<Observation> one = {o};
      o.value = slantObservables(t, one, radar.rangeResolution())[0];
      switch (k) {
        case Observable::Snr:
          if (!std::isfinite(t.snr_db)) throw InputError(path, ptr, "no coding peak found in the capture: no SNR to fit");
          o.sigma = std::hypot(snrSigmaDb(t.snr_db, double(n) * ones), snrSigmaDb(t.snr_db, double(M) * ones));
          break;
        case Observable::DetectionRate: o.sigma = detail::detectionSigma(t.detection_rate, n, M); break;
        case Observable::RangeError:
          if (t.frames_decoded < 2) throw InputError(path, ptr, "the tag decodes in fewer than 2 frames of the capture: no error to fit");
          o.sigma = detail::meanAbsErrorSigma(o.value, t.frames_decoded, M);  // bit 0, once per decoded frame
          break;
        default:  // the angle errors are means over the decoded roots: the '1' bits of every decoded frame
          if (t.frames_decoded < 2) throw InputError(path, ptr, "the tag decodes in fewer than 2 frames of the capture: no error to fit");
          o.sigma = detail::meanAbsErrorSigma(o.value, t.frames_decoded * ones, M * ones);
          break;
      }
      row.obs.push_back(o);
    }
    d.rows.push_back(std::move(row));
  }
  d.radar = base;
  r.finish();
  return d;
}

}  // namespace tagforge::readout::calibrate
