// tagforge readout slant DESIGN_OR_SPEC (--at R,THETA,PHI | --range LIST --theta GRID --phi GRID -o MAP.csv)
//   [--frames 32] [--seed 1] [--engine rootmusic|fft] [--scene SCENE.json] [--radar RADAR.json]
//   [--processing PROC.json] [--cr-map MAP.csv] [--rays-per-lambda 10] [--json]
//   [--capture FILE [--radar-config FILE] [--capture-format ti|neutral] [--ti-layout xwr16xx|xwr14xx]]
// tagforge readout fsk SCENARIO [--trials N] [--seed S] [--capture FILE [--capture-format tinyrad|neutral]]
// --capture: recorded IF (docs/readout-capture.md) instead of the synthesis, same processing.
// The slant-range readout (readout/slant/slant.h) of a cr_array_tag spec or a design.json written by
// `tagforge design` (its tag and radar). The CR amplitudes come from --cr-map (an RCS map of the
// mounted CR unit, e.g. `tagforge rcs` of examples/cr_millisign.json) or, by default, from SBR of
// the mounted CR unit per look direction.
// --at: one position; --json prints {"decoded", "expected", "detection_rate", "snr_db", "ber",
//   "range_error_m", "azimuth_error_deg", "elevation_error_deg", "frames", "tags": [...]};
//   exit 1 when the first tag's most frequent decoding is not its bits.
// --range/--theta/--phi: the readability map CSV (readout/slant/readability.h) written atomically to -o.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/output_path.h"
#include "core/progress.h"
#include "cli/json_out.h"
#include "core/atomic_file.h"
#include "core/checkpoint.h"
#include "core/error.h"
#include "core/log.h"
#include "core/mpi.h"
#include "core/sha256.h"
#include "core/units.h"
#include "design/rules.h"
#include "em/rcs_map.h"
#include "geometry/spec.h"
#include "readout/fsk/fsk_scenario.h"
#include "readout/slant/readability.h"
#include "readout/slant/slant.h"
#include "readout/capture/capture.h"
#include "cli/slant_setup.h"
#include "tagforge/version.h"

namespace tagforge::cli {

namespace {

struct TagInput {
  geometry::CrArrayParams tag;
  std::optional<readout::RadarParams> radar;  // from a design
};

TagInput loadTagInput(const std::string& path) {
  const Json j = loadJsonFile(path);
  TagInput in;
  if (j.is_object() && j.contains("spec") && j.contains("requirements")) {
    design::CheckInput d = design::loadDesignForCheck(path);
    in.tag = d.tag;
    in.radar = d.requirements.radar;
    return in;
  }
  geometry::Spec spec = geometry::parseSpec(j, path);
  const auto* cr = std::get_if<geometry::CrArrayParams>(&spec.shape);
  if (!cr) throw InputError(path, "/type", "the slant-range readout needs a cr_array_tag spec or a design.json, got \"" + spec.type + "\"");
  in.tag = *cr;
  return in;
}

Json numberOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// An fsk capture of the scenario's one radar (TinyRad MAT-file or neutral .npy + sidecar).
readout::CaptureCube loadFskCapture(const std::string& path, const std::string& format, const std::string& sidecar,
                                    const readout::FskScenario& sc) {
  if (sc.radars.size() != 1)
    throw InputError(sc.file, "/radars", "a capture holds one radar's IF; the scenario has " + std::to_string(sc.radars.size()) + " radars");
  const readout::FskRadar& radar = sc.radars[0];
  const std::string fmt = !format.empty() ? format : std::filesystem::path(path).extension() == ".npy" ? "neutral" : "tinyrad";
  if (fmt == "tinyrad") {
    if (!sidecar.empty()) throw InputError("--radar-config", "", "a TinyRad capture is read with the scenario's radar; --radar-config does not apply");
    return readout::readTinyradCapture(path, radar);
  }
  if (fmt != "neutral") throw InputError("--capture-format", "", "expected tinyrad or neutral for readout fsk, got \"" + fmt + "\"");
  const std::string side = sidecar.empty() ? readout::sidecarPathFor(path) : sidecar;
  readout::NeutralCapture nc = readout::readNeutralCapture(path, side);
  if (nc.sidecar.engine != "fsk") throw InputError(side, "/engine", "the capture is for the \"" + nc.sidecar.engine + "\" engine, not fsk");
  const readout::FskRadar& cr = *nc.sidecar.fsk_radar;
  auto same = [&](const char* key, double a, double b) {
    if (std::abs(a - b) > 1e-9 * std::max(std::abs(b), 1e-30))
      throw InputError(side, std::string("/radar/") + key,
                       "the capture's radar has " + std::to_string(a) + ", the scenario's " + std::to_string(b));
  };
  same("start_frequency", cr.f_start_hz, radar.f_start_hz);
  same("bandwidth", cr.bandwidth_hz, radar.bandwidth_hz);
  same("chirp_period", cr.period_s, radar.period_s);
  same("sample_rate", cr.sample_rate_hz, radar.sample_rate_hz);
  same("chirps", cr.chirps, radar.chirps);
  same("rx_count", cr.rx_count, radar.rx_count);
  return std::move(nc.cube);
}

Json tagJson(const readout::TagReadout& t, int frames) {
  return {{"name", t.name},
          {"decoded", t.decoded},
          {"expected", t.expected},
          {"detection_rate", t.detection_rate},
          {"snr_db", numberOrNull(t.snr_db)},
          {"ber", t.ber},
          {"range_error_m", numberOrNull(t.range_error_m)},
          {"azimuth_error_deg", numberOrNull(t.azimuth_error_deg)},
          {"elevation_error_deg", numberOrNull(t.elevation_error_deg)},
          {"frames", frames},
          {"frames_decoded", t.frames_decoded}};
}

}  // namespace

void parseAt(const std::string& at, SlantSetup& out) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : at + ",") {
    if (c == ',') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (parts.size() != 3) throw InputError("--at", "", "expected R,THETA,PHI (three values), got \"" + at + "\"");
  double r, th, ph;
  try {
    r = parseQuantity(parts[0], Quantity::Length);
    th = parseQuantity(parts[1], Quantity::Angle);
    ph = parseQuantity(parts[2], Quantity::Angle);
  } catch (const std::exception& e) {
    throw InputError("--at", "", e.what());
  }
  if (!(r > 0) || r > 1e4) throw InputError("--at", "", "R must be in (0, 10 km]");
  if (th < 0 || th > M_PI) throw InputError("--at", "", "THETA must be in [0, 180] deg");
  out.r = r;
  out.theta = th;
  out.phi = ph;
}

SlantSetup setupSlant(const SlantArgs& a, const std::function<readout::RadarParams(const readout::RadarParams&)>& radarOverride) {
  SlantSetup out;
  TagInput in = loadTagInput(a.input);
  readout::RadarParams radar = in.radar ? *in.radar : readout::radarPreset("ti-iwr1443");
  if (!a.radar.empty()) {
    const Json rj = loadJsonFile(a.radar);
    ObjectReader rr(rj, a.radar, "");
    radar = readout::parseRadar(rr);
  }
  if (radarOverride) radar = radarOverride(radar);
  readout::SlantProcessing proc;
  proc.max_range_m = radar.maxUnaliasedRange();
  if (!a.processing.empty()) {
    const Json pj = loadJsonFile(a.processing);
    ObjectReader pr(pj, a.processing, "");
    proc = readout::parseProcessing(pr, radar);
  }
  if (!a.engine.empty()) {
    if (a.engine == "rootmusic") proc.engine = readout::Engine::RootMusic;
    else if (a.engine == "fft") proc.engine = readout::Engine::Fft;
    else throw InputError("--engine", "", "expected rootmusic or fft, got \"" + a.engine + "\"");
  }
  if (proc.music.order >= radar.samples)
    throw InputError(a.processing.empty() ? "--radar" : a.processing, "/rootmusic/order",
                     "Root-MUSIC order must be below the radar's samples per chirp");
  readout::Scene scene;
  if (!a.scene.empty()) scene = readout::loadScene(a.scene);
  readout::SceneTag first;
  first.name = "tag";
  first.cr = in.tag;
  scene.tags.insert(scene.tags.begin(), first);
  std::shared_ptr<readout::CrAmplitudeModel> mapModel;
  if (!a.crMap.empty()) {
    auto map = std::make_shared<em::RcsMap>(em::readRcsMap(a.crMap));
    mapModel = readout::mapCrModel(map, a.crMap);
  }
  for (auto& t : scene.tags) t.model = mapModel ? mapModel : readout::sbrCrModel(t.cr, a.raysPerLambda);
  out.run.frames = a.frames;
  out.run.seed = a.seed;
  out.run.direct_sbr = a.directSbr;
  out.run.direct.frequencies = a.directFrequencies;
  out.run.direct.rays_per_lambda = a.raysPerLambda;
  if (!a.at.empty()) parseAt(a.at, out);
  out.radar = radar;
  out.proc = proc;
  out.scene = std::move(scene);
  return out;
}

Action registerReadout(CLI::App& app) {
  struct Opts {
    std::string cloud;
    std::string input, at, ranges, thetas, phis, output, scene, radar, processing, crMap, engine;
    int frames = 32;
    uint64_t seed = 1;
    double raysPerLambda = 10.0;
    bool json = false, directSbr = false;
    int directFrequencies = 129;
    std::string capture, radarConfig, captureFormat, tiLayout;
    size_t checkpointChunk = 0;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand("readout", "Simulate a radar reading a tag");
  cmd->require_subcommand(1);
  CLI::App* slant = cmd->add_subcommand("slant", "MilliSign slant-range readout: FMCW IF, Root-MUSIC + DBSCAN, decode");
  slant->add_option("INPUT", o->input, "cr_array_tag spec or design.json")->required();
  slant->add_option("--at", o->at, "Radar position R,THETA,PHI (m, deg, deg; units allowed: 12.6m,45deg,0deg)");
  slant->add_option("--range", o->ranges, "Map: ranges (m), e.g. 5,10,15");
  slant->add_option("--theta", o->thetas, "Map: theta grid (deg), e.g. 30:65:5");
  slant->add_option("--phi", o->phis, "Map: phi grid (deg), e.g. -15:15:5");
  slant->add_option("-o,--output", o->output, "Map: CSV file to write");
  slant->add_option("--frames", o->frames, "Frames per position (detection rate over them)")->check(CLI::Range(1, 100000));
  slant->add_option("--seed", o->seed, "Noise seed");
  slant->add_option("--engine", o->engine, "rootmusic (default) or fft (the range-FFT baseline)");
  slant->add_option("--scene", o->scene, "Scene JSON: clutter, ground, weather, velocity, more tags (readout/slant/scene.h)");
  slant->add_option("--radar", o->radar, "Radar JSON ({\"preset\": \"ti-iwr1443\", ...overrides}); default: the design's radar or ti-iwr1443");
  slant->add_option("--processing", o->processing, "Processing JSON (readout/slant/slant.h table)");
  slant->add_option("--cr-map", o->crMap, "RCS map (CSV + sidecar) of the mounted CR unit; default: SBR per look direction");
  slant->add_option("--rays-per-lambda", o->raysPerLambda, "SBR density for the CR unit (default 10)")->check(CLI::Range(1.0, 100.0));
  slant->add_option("--cloud", o->cloud, "With --at: write the last frame's point cloud (CSV) to this file");
  slant->add_flag("--direct-sbr", o->directSbr, "Tags from a direct SBR run of the whole tag mesh (stepped-frequency response) instead of one point per CR");
  slant->add_option("--direct-frequencies", o->directFrequencies, "With --direct-sbr: SBR frequencies across the sweep (default 129)")->check(CLI::Range(2, 4096));
  slant->add_option("--capture", o->capture, "Read a recorded IF capture (TI DCA1000 .bin or neutral .npy) instead of simulating; with --at");
  slant->add_option("--radar-config", o->radarConfig, "The capture's configuration: TI mmWave CLI .cfg, or the neutral sidecar (default NAME.json)");
  slant->add_option("--capture-format", o->captureFormat, "ti or neutral (default: neutral for .npy, else ti)");
  slant->add_option("--ti-layout", o->tiLayout, "TI raw layout: xwr16xx (also xWR18xx/68xx) or xwr14xx (default: the cfg's tagforge comment, else xwr16xx)");
  slant->add_flag("--json", o->json, "Print the results as one JSON object on stdout");
  slant->add_option("--checkpoint-chunk", o->checkpointChunk,
                    "Map: grid points per checkpoint chunk (default 0: automatic, about 2 s of work)");
  struct FskOpts {
    std::string scenario, estimator;
    int trials = 1;
    uint64_t seed = 1;
    bool noFmElimination = false, json = false;
    std::string capture, captureFormat, radarConfig;
  };
  auto fo = std::make_shared<FskOpts>();
  CLI::App* fsk = cmd->add_subcommand("fsk", "Hawkeye HD-FMCW ranging and localization of FSK-modulated (Van Atta) tags");
  fsk->add_option("SCENARIO", fo->scenario, "Scenario JSON (readout/fsk/fsk_scenario.h): radars, tags, clutter, mode")->required();
  fsk->add_option("--trials", fo->trials, "Independent noisy interrogations (errors pooled)")->check(CLI::Range(1, 100000));
  fsk->add_option("--seed", fo->seed, "Noise seed");
  fsk->add_option("--estimator", fo->estimator, "paper (zero-pad 128 T, peak) or refined (default: Newton-refined DTFT peak)");
  fsk->add_flag("--no-fm-elimination", fo->noFmElimination, "Trust the nominal f_m instead of detecting it (Hawkeye Fig. 20's baseline)");
  fsk->add_option("--capture", fo->capture, "Read a recorded IF capture (EVAL-TINYRAD .mat or neutral .npy) of the scenario's one radar instead of simulating");
  fsk->add_option("--capture-format", fo->captureFormat, "tinyrad or neutral (default: neutral for .npy, else tinyrad)");
  fsk->add_option("--radar-config", fo->radarConfig, "Neutral capture: its sidecar (default NAME.json)");
  fsk->add_flag("--json", fo->json, "Print the results as one JSON object on stdout");
  const SubAction sar = addSarSubcommand(cmd);
  return [o, slant, fsk, fo, sar]() {
    if (sar.app->parsed()) return sar.run();
    if (fsk->parsed()) {
      readout::FskScenario sc = readout::loadFskScenario(fo->scenario);
      if (!fo->estimator.empty()) {
        if (fo->estimator == "paper") sc.processing.estimator = readout::FrEstimator::Paper;
        else if (fo->estimator == "refined") sc.processing.estimator = readout::FrEstimator::Refined;
        else throw InputError("--estimator", "", "expected paper or refined, got \"" + fo->estimator + "\"");
      }
      if (fo->noFmElimination) sc.processing.fm_elimination = false;
      readout::FskRunIo io;
      int trials = fo->trials;
      if (!fo->capture.empty()) {
        auto cube = std::make_shared<readout::CaptureCube>(loadFskCapture(fo->capture, fo->captureFormat, fo->radarConfig, sc));
        trials = cube->frames;
        // A real-sampled capture holds +f_r and -f_r in every tag line: fit both.
        sc.processing.real_if = cube->real_sampled;
        io.source = [cube](int trial, size_t) { return readout::fskInterrogation(*cube, trial); };
      }
      const readout::FskRunResult res = readout::runFskScenario(sc, trials, fo->seed, io);
      auto vecJson = [](const Eigen::VectorXd& v) -> Json {
        if (v.size() == 0) return nullptr;
        if (v.size() == 1) return v[0];
        Json a = Json::array();
        for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
        return a;
      };
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "readout fsk %s: %s mode, %d of %d tags localized in every one of %d trials; median error %.3g mm, "
                    "p90 %.3g mm; processing %.3g s (%d samples per interrogation and channel)",
                    fo->scenario.c_str(), res.mode.c_str(), res.detected, res.total, res.trials, res.median_error_m * 1e3,
                    res.p90_error_m * 1e3, res.seconds, res.interrogation_samples);
      log::info(buf);
      if (fo->json) {
        Json tags = Json::array();
        for (const auto& t : res.tags) {
          Json j = {{"id", t.id},
                    {"fm_hz", t.fm_hz},
                    {"fm_nominal_hz", t.fm_nominal_hz},
                    {"detected", t.detected},
                    {"estimate_m", vecJson(t.estimate)},
                    {"truth_m", vecJson(t.truth)},
                    {"error_m", numberOrNull(t.error_m)},
                    {"crb_range_m", t.crb_m},
                    {"range_fft_error_m", t.range_fft_error_m},
                    {"mobile", t.mobile}};
          if (!t.track.empty()) {
            Json tr = Json::array();
            for (const auto& p : t.track) tr.push_back({{"t_s", p.t_s}, {"range_m", p.range_m}});
            j["track"] = tr;
            j["track_rms_error_m"] = t.track_rms_error_m;
          }
          tags.push_back(j);
        }
        Json out = {{"tags", tags},
                   {"detected", res.detected},
                   {"total", res.total},
                   {"median_error_m", numberOrNull(res.median_error_m)},
                   {"p90_error_m", numberOrNull(res.p90_error_m)},
                   {"seconds", res.seconds},
                   {"synthesis_seconds", res.synth_seconds},
                   {"trials", res.trials},
                   {"mode", res.mode},
                   {"interrogation_samples", res.interrogation_samples}};
        if (!fo->capture.empty()) out["capture"] = fo->capture;
        printJson(out);
      }
      return res.detected == res.total ? 0 : 1;
    }
    if (!slant->parsed()) return 2;
    const bool mapMode = !o->ranges.empty() || !o->thetas.empty() || !o->phis.empty();
    if (mapMode == !o->at.empty())
      throw InputError("", "", "give either --at R,THETA,PHI or the map grid --range, --theta, --phi with -o");
    if (mapMode && (o->ranges.empty() || o->thetas.empty() || o->phis.empty() || o->output.empty()))
      throw InputError("", "", "the readability map needs --range, --theta, --phi and -o FILE.csv");
    if (mapMode) checkOutputFile(o->output, "map", {o->input, o->scene, o->radar, o->processing, o->crMap});
    if (!o->cloud.empty()) checkOutputFile(o->cloud, "point cloud", {o->input, o->scene, o->radar, o->processing, o->crMap});
    SlantArgs sa;
    sa.input = o->input;
    sa.at = o->at;
    sa.scene = o->scene;
    sa.radar = o->radar;
    sa.processing = o->processing;
    sa.crMap = o->crMap;
    sa.engine = o->engine;
    sa.frames = o->frames;
    sa.seed = o->seed;
    sa.raysPerLambda = o->raysPerLambda;
    sa.directSbr = o->directSbr;
    sa.directFrequencies = o->directFrequencies;
    // A recorded capture (readout/capture/capture.h): its configuration gives the radar, its frames replace
    // the synthesis; --at is the nominal geometry (the truth for the metrics).
    std::shared_ptr<readout::CaptureCube> capture;
    std::function<readout::RadarParams(const readout::RadarParams&)> fromCapture;
    if (!o->capture.empty()) {
      if (mapMode) throw InputError("--capture", "", "a capture is read at one position: give --at R,THETA,PHI, not a map grid");
      if (o->directSbr) throw InputError("--capture", "", "--direct-sbr synthesizes the tag; it does not apply to a capture");
      const std::string fmt = !o->captureFormat.empty() ? o->captureFormat
                              : std::filesystem::path(o->capture).extension() == ".npy" ? "neutral"
                                                                                       : "ti";
      if (fmt == "ti") {
        if (o->radarConfig.empty()) throw InputError("--radar-config", "", "a TI capture needs its mmWave CLI .cfg (--radar-config FILE)");
        const readout::TiConfig cfg = readout::loadTiConfig(o->radarConfig);
        const readout::TiLayout layout = !o->tiLayout.empty() ? readout::parseTiLayout(o->tiLayout, "--ti-layout")
                                                              : cfg.layout.value_or(readout::TiLayout::Xwr16xx);
        capture = std::make_shared<readout::CaptureCube>(readout::readTiCapture(o->capture, cfg, layout));
        const std::string cfgPath = o->radarConfig;
        fromCapture = [cfg, cfgPath](const readout::RadarParams& base) { return readout::tiRadar(cfg, base, cfgPath); };
      } else if (fmt == "neutral") {
        if (!o->radar.empty()) throw InputError("--radar", "", "a neutral capture's sidecar holds the radar; --radar does not apply");
        const std::string side = o->radarConfig.empty() ? readout::sidecarPathFor(o->capture) : o->radarConfig;
        readout::NeutralCapture nc = readout::readNeutralCapture(o->capture, side);
        if (nc.sidecar.engine != "slant")
          throw InputError(side, "/engine", "the capture is for the \"" + nc.sidecar.engine + "\" engine, not slant");
        capture = std::make_shared<readout::CaptureCube>(std::move(nc.cube));
        const readout::RadarParams r = *nc.sidecar.radar;
        fromCapture = [r](const readout::RadarParams&) { return r; };
      } else {
        throw InputError("--capture-format", "", "expected ti or neutral for readout slant, got \"" + fmt + "\"");
      }
      sa.frames = capture->frames;
    }
    SlantSetup setup = setupSlant(sa, fromCapture);
    readout::RadarParams& radar = setup.radar;
    readout::SlantProcessing& proc = setup.proc;
    readout::Scene& scene = setup.scene;
    readout::SlantRun& run = setup.run;
    if (capture) run.frame_source = [capture](int f) { return readout::slantFrame(*capture, f); };
    if (!mapMode) {
      const double r = setup.r, th = setup.theta, ph = setup.phi;
      const readout::SlantReadout res = readout::readSlant(radar, scene, proc, r, th, ph, run);
      for (const auto& t : res.tags) {
        char buf[320];
        std::snprintf(buf, sizeof buf,
                      "readout slant %s at (%.3g m, %.3g deg, %.3g deg): %s decoded \"%s\" (expected \"%s\"), detection "
                      "rate %.3g over %d frames, SNR %.3g dB, BER %.3g, range error %.3g mm, az/el error %.3g/%.3g deg",
                      o->input.c_str(), r, th * 180 / M_PI, ph * 180 / M_PI, t.name.c_str(), t.decoded.c_str(),
                      t.expected.c_str(), t.detection_rate, res.frames, t.snr_db, t.ber, t.range_error_m * 1e3,
                      t.azimuth_error_deg, t.elevation_error_deg);
        log::info(buf);
      }
      if (!o->cloud.empty()) {
        std::string csv = "range_m,azimuth_deg,elevation_deg,power_dbm,x_m,y_m,z_m,label,freq\n";
        char buf[256];
        for (const auto& c : res.last.cloud) {
          std::snprintf(buf, sizeof buf, "%.6f,%.4f,%.4f,%.3f,%.4f,%.4f,%.4f,%d,%.8f\n", c.range_m, c.azimuth * 180 / M_PI,
                        c.elevation * 180 / M_PI, 10 * std::log10(std::max(c.power_w, 1e-300)) + 30, c.position.x(),
                        c.position.y(), c.position.z(), c.label, c.freq);
          csv += buf;
        }
        writeFileAtomic(o->cloud, csv);
      }
      const readout::TagReadout& t0 = res.tags.front();
      if (o->json) {
        Json j = tagJson(t0, res.frames);
        j.erase("name");
        j["at"] = {{"range_m", r}, {"theta_deg", th * 180 / M_PI}, {"phi_deg", ph * 180 / M_PI}};
        j["engine"] = proc.engine == readout::Engine::RootMusic ? "rootmusic" : "fft";
        j["seed"] = o->seed;
        if (capture) j["capture"] = o->capture;
        Json tags = Json::array();
        for (const auto& t : res.tags) tags.push_back(tagJson(t, res.frames));
        j["tags"] = tags;
        printJson(j);
      }
      return t0.decoded == t0.expected ? 0 : 1;
    }
    readout::ReadabilityGrid grid;
    try {
      grid.ranges_m = parseValueList(o->ranges, Quantity::Length);
      grid.thetas = parseValueList(o->thetas, Quantity::Angle);
      grid.phis = parseValueList(o->phis, Quantity::Angle);
    } catch (const std::exception& e) {
      throw InputError("--range/--theta/--phi", "", e.what());
    }
    // The readability map runs in chunks of grid points through a checkpoint beside the output
    // (OUT.ckpt, core/checkpoint.h), split across MPI ranks under mpirun/srun; rank 0 writes the
    // file, which equals the single-process, uninterrupted one byte for byte (docs/scale.md).
    const mpi::Session mpiSession;
    ProgressReporter reporter("readout slant map", "look positions");
    auto progress = [&reporter](size_t done, size_t total) { reporter(done, total); };
    const size_t total = grid.ranges_m.size() * grid.thetas.size() * grid.phis.size();
    // What the map depends on: every option and the bytes of every input file.
    auto fileHash = [](const std::string& path) { return path.empty() ? std::string() : sha256FileHex(path); };
    const Json key = {{"tool_version", kVersion}, {"input", fileHash(o->input)}, {"scene", fileHash(o->scene)},
                      {"radar", fileHash(o->radar)}, {"processing", fileHash(o->processing)},
                      {"cr_map", fileHash(o->crMap)},
                      {"cr_map_sidecar", o->crMap.empty() ? std::string() : fileHash(em::sidecarPath(o->crMap))},
                      {"engine", o->engine}, {"frames", o->frames}, {"seed", o->seed},
                      {"rays_per_lambda", o->raysPerLambda}, {"direct_sbr", o->directSbr},
                      {"direct_frequencies", o->directFrequencies}, {"ranges_m", grid.ranges_m},
                      {"thetas", grid.thetas}, {"phis", grid.phis}};
    ChunkedRunSpec spec;
    spec.checkpoint_path = checkpointPath(o->output);
    spec.kind = "readability-map";
    spec.fingerprint = sha256Hex(key.dump());
    spec.total = total;
    spec.chunk = o->checkpointChunk;
    // Payload per grid point: u64 length, its CSV rows, then its --json row.
    auto compute = [&](const std::vector<size_t>& points) {
      const auto results = readout::readabilityPoints(radar, scene, proc, grid, run, points);
      std::vector<std::string> out(points.size());
      for (size_t k = 0; k < points.size(); ++k) {
        const readout::SlantReadout& r = results[k];
        const std::string rows = readout::readabilityRows(r);
        Json j = tagJson(r.tags.front(), r.frames);
        j["range_m"] = r.r;
        j["theta_deg"] = r.theta * 180 / M_PI;
        j["phi_deg"] = r.phi * 180 / M_PI;
        appendU64(out[k], rows.size());
        out[k] += rows;
        out[k] += j.dump();
      }
      return out;
    };
    const ChunkedRunResult cr = runChunked(spec, compute, progress);
    if (!mpi::isRoot()) return 0;
    if (cr.reused > 0)
      log::info("readout slant map: resumed from " + spec.checkpoint_path + ": " + std::to_string(cr.reused) + " of " +
                std::to_string(total) + " positions reused, " + std::to_string(cr.computed) + " computed");
    size_t readable = 0;
    Json arr = Json::array();
    {
      AtomicFile file(o->output);
      std::unique_ptr<std::FILE, int (*)(std::FILE*)> fp(std::fopen(file.tempPath().c_str(), "wb"), &std::fclose);
      std::FILE* f = fp.get();
      if (!f) throw InputError(o->output, "", "cannot write the map: cannot create " + file.tempPath());
      bool okWrite = std::fputs((std::string(readout::kReadabilityHeader) + "\n").c_str(), f) >= 0;
      CheckpointReader reader(spec.checkpoint_path, total);
      for (size_t u = 0; u < total; ++u) {
        const std::string& p = reader.next();
        size_t pos = 0;
        const size_t len = static_cast<size_t>(readU64(p, pos));
        okWrite = okWrite && std::fwrite(p.data() + pos, 1, len, f) == len;
        const Json j = Json::parse(p.substr(pos + len));
        readable += j["detection_rate"].get<double>() >= 0.9 ? 1 : 0;
        if (o->json) arr.push_back(j);
      }
      okWrite = std::fclose(fp.release()) == 0 && okWrite;
      if (!okWrite) throw InputError(o->output, "", "cannot write the map to " + file.tempPath());
      try {
        file.commit();
      } catch (const std::runtime_error& e) {
        throw InputError(o->output, "", e.what());
      }
    }
    std::error_code ec;
    std::filesystem::remove(spec.checkpoint_path, ec);
    log::info("readout slant map: " + std::to_string(total) + " positions, " + std::to_string(readable) +
              " with detection rate >= 0.9; wrote " + o->output);
    if (o->json)
      printJson({{"map", o->output}, {"positions", total}, {"readable_positions", readable},
                 {"positions_computed", cr.computed}, {"positions_reused", cr.reused}, {"mpi_ranks", mpi::size()},
                 {"rows", arr}});
    return 0;
  };
}

}  // namespace tagforge::cli
