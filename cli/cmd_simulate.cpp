// tagforge simulate INPUT --write-capture FILE [--format ti|tinyrad|neutral] [--radar-config-out FILE]
//   slant (INPUT: cr_array_tag spec or design.json): --at R,THETA,PHI [--radar R.json] [--scene S.json]
//     [--cr-map MAP.csv] [--rays-per-lambda 10] [--direct-sbr] [--frames 32] [--seed 1]
//     [--ti-layout xwr16xx|xwr14xx] [--real]; formats ti (DCA1000 .bin + mmWave CLI .cfg) and neutral
//   fsk (INPUT: fsk scenario JSON with one radar): [--frames 1] (interrogations) [--seed 1] [--complex];
//     formats tinyrad (EVAL-TINYRAD MAT-file: real IF as the board's ADC gives it, unless --complex) and neutral
// Writes the simulated IF exactly as `tagforge readout slant|fsk` synthesizes it for the same
// options and seed (frame f uses the same noise seed), so `readout ... --capture FILE` decodes it
// like the direct run; the direct run's result is printed as well. Formats: docs/readout-capture.md.
// --format defaults from the extension (.bin ti, .mat tinyrad, .npy neutral). --radar-config-out:
// the TI .cfg (default FILE with .cfg) or the neutral sidecar (default FILE with .json).
// --json prints {"engine", "format", "capture", "radar_config", "frames", "scale", "if_sign",
// "real_sampled", and the direct run's "decoded"/"expected"/"detection_rate" (slant) or
// "detected"/"total" (fsk)}.
#include <cmath>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/output_path.h"
#include "cli/json_out.h"
#include "cli/slant_setup.h"
#include "core/error.h"
#include "core/log.h"
#include "readout/capture/capture.h"
#include "readout/fsk/fsk_scenario.h"

namespace tagforge::cli {

namespace fs = std::filesystem;

Action registerSimulate(CLI::App& app) {
  struct Opts {
    SlantArgs slant;
    std::string output, format, configOut, tiLayout;
    int frames = 0;
    bool real = false, complex = false, json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand("simulate", "Write simulated radar IF as a capture file (TI DCA1000, EVAL-TINYRAD MAT, neutral .npy)");
  cmd->add_option("INPUT", o->slant.input, "cr_array_tag spec or design.json (slant), or an fsk scenario JSON")->required();
  cmd->add_option("--write-capture", o->output, "Capture file to write")->required();
  cmd->add_option("--format", o->format, "ti, tinyrad or neutral (default from the extension: .bin, .mat, .npy)");
  cmd->add_option("--radar-config-out", o->configOut, "TI: the .cfg to write (default FILE.cfg); neutral: the sidecar (default FILE.json)");
  cmd->add_option("--at", o->slant.at, "Slant: radar position R,THETA,PHI (m, deg, deg)");
  cmd->add_option("--frames", o->frames, "Frames (slant, default 32) or interrogations (fsk, default 1)")->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", o->slant.seed, "Noise seed (the same as readout's --seed)");
  cmd->add_option("--radar", o->slant.radar, "Slant: radar JSON (default: the design's radar or ti-iwr1443)");
  cmd->add_option("--scene", o->slant.scene, "Slant: scene JSON (readout/slant/scene.h)");
  cmd->add_option("--processing", o->slant.processing, "Slant: processing JSON for the direct run's decode (readout/slant/slant.h)");
  cmd->add_option("--cr-map", o->slant.crMap, "Slant: RCS map of the mounted CR unit (default: SBR per look direction)");
  cmd->add_option("--rays-per-lambda", o->slant.raysPerLambda, "Slant: SBR density for the CR unit (default 10)")->check(CLI::Range(1.0, 100.0));
  cmd->add_flag("--direct-sbr", o->slant.directSbr, "Slant: tags from a direct SBR run of the whole tag mesh");
  cmd->add_option("--ti-layout", o->tiLayout, "TI: xwr16xx (default; also xWR18xx/68xx) or xwr14xx");
  cmd->add_flag("--real", o->real, "TI: write the real IF (real sampling) instead of complex I/Q (tinyrad: the default)");
  cmd->add_flag("--complex", o->complex, "tinyrad: write complex I/Q instead of the board's real IF");
  cmd->add_flag("--json", o->json, "Print a summary as one JSON object on stdout");
  return [o]() -> int {
    std::string fmt = o->format;
    const std::string ext = fs::path(o->output).extension().string();
    if (fmt.empty()) {
      if (ext == ".bin") fmt = "ti";
      else if (ext == ".mat") fmt = "tinyrad";
      else if (ext == ".npy") fmt = "neutral";
      else throw InputError("--format", "", "give --format ti|tinyrad|neutral (the extension \"" + ext + "\" does not say)");
    }
    if (fmt != "ti" && fmt != "tinyrad" && fmt != "neutral")
      throw InputError("--format", "", "expected ti, tinyrad or neutral, got \"" + fmt + "\"");
    if (o->real && fmt == "neutral") throw InputError("--real", "", "applies to the ti and tinyrad formats (the neutral cube is complex)");
    if (!o->tiLayout.empty() && fmt != "ti") throw InputError("--ti-layout", "", "applies to --format ti");
    if (o->complex && fmt != "tinyrad") throw InputError("--complex", "", "applies to --format tinyrad (ti is complex unless --real)");
    if (o->complex && o->real) throw InputError("--complex", "", "give either --real or --complex");
    if (fmt == "tinyrad" && !o->configOut.empty())
      throw InputError("--radar-config-out", "", "a TinyRad capture has no separate configuration (the scenario is its radar)");
    const std::string configOut = !o->configOut.empty() ? o->configOut
                                  : fmt == "ti"          ? fs::path(o->output).replace_extension(".cfg").string()
                                  : fmt == "neutral"     ? readout::sidecarPathFor(o->output)
                                                         : std::string();
    if (!configOut.empty() && fs::absolute(configOut) == fs::absolute(o->output))
      throw InputError("--radar-config-out", "", "must differ from the capture file");
    checkOutputFile(o->output, "capture", {o->slant.input, o->slant.scene, o->slant.radar, o->slant.processing, o->slant.crMap});
    if (!configOut.empty()) checkOutputFile(configOut, "configuration", {o->slant.input, o->slant.scene, o->slant.radar});

    const Json in = loadJsonFile(o->slant.input);
    const bool slant = in.is_object() && (in.contains("type") || (in.contains("spec") && in.contains("requirements")));
    Json summary = {{"format", fmt}, {"capture", o->output}};
    if (!configOut.empty()) summary["radar_config"] = configOut;
    readout::CaptureCube cube;
    if (slant) {
      if (fmt == "tinyrad")
        throw InputError("--format", "", "the tinyrad format holds fsk interrogations (EVAL-TINYRAD is the fsk engine's radar); use ti or neutral for slant");
      if (o->slant.at.empty()) throw InputError("--at", "", "the slant simulation needs the radar position --at R,THETA,PHI");
      SlantArgs a = o->slant;
      a.frames = o->frames > 0 ? o->frames : 32;
      SlantSetup s = setupSlant(a);
      const readout::TiLayout layout = o->tiLayout.empty() ? readout::TiLayout::Xwr16xx : readout::parseTiLayout(o->tiLayout, "--ti-layout");
      // The frame period a TI cfg needs: the frame's chirps, rounded up to whole ms (the readout
      // repeats frames at one pose, so it does not enter the processing).
      const double active = double(s.radar.chirps) * s.radar.txCount() * s.radar.chirp_interval_s;
      const double period = std::ceil(active * 1e3) * 1e-3;
      std::optional<readout::TiConfig> cfg;
      if (fmt == "ti") {
        cfg = readout::tiConfigFor(s.radar, a.frames, period);
        if (layout == readout::TiLayout::Xwr16xx && s.radar.samples % 2 != 0)
          throw InputError("--ti-layout", "", "the xwr16xx layout stores complex samples in pairs: the radar's samples must be even");
      }
      cube.if_sign = fmt == "ti" ? +1 : -1;
      s.run.frame_sink = [&cube](int, const readout::IfCube& c) { readout::appendSlantFrame(cube, c); };
      const readout::SlantReadout res = readout::readSlant(s.radar, s.scene, s.proc, s.r, s.theta, s.phi, s.run);
      const readout::TagReadout& t0 = res.tags.front();
      if (fmt == "ti") {
        const readout::CaptureCube counts = readout::quantizeTi(cube, o->real);
        readout::writeTiCapture(o->output, configOut, counts, *cfg, layout);
        summary["scale"] = counts.scale;
        summary["if_sign"] = counts.if_sign;
        summary["ti_layout"] = readout::tiLayoutName(layout);
      } else {
        readout::NeutralSidecar side;
        side.engine = "slant";
        side.radar = s.radar;
        side.frame_period_s = period;
        readout::writeNeutralCapture(o->output, configOut, cube, side);
        summary["scale"] = cube.scale;
        summary["if_sign"] = cube.if_sign;
      }
      summary["engine"] = "slant";
      summary["frames"] = cube.frames;
      summary["real_sampled"] = o->real;
      summary["decoded"] = t0.decoded;
      summary["expected"] = t0.expected;
      summary["detection_rate"] = t0.detection_rate;
      log::info("simulate: wrote " + std::to_string(cube.frames) + " frames of " + std::to_string(cube.chirps) + " chirp loops x " +
                std::to_string(cube.channels) + " channels x " + std::to_string(cube.samples) + " samples to " + o->output +
                (configOut.empty() ? "" : " and " + configOut) + "; the direct readout decodes \"" + t0.decoded + "\" (expected \"" +
                t0.expected + "\")");
    } else {
      if (fmt == "ti") throw InputError("--format", "", "the ti format holds slant (TDM-MIMO FMCW) frames; use tinyrad or neutral for an fsk scenario");
      if (!o->slant.at.empty()) throw InputError("--at", "", "an fsk scenario places its radar and tags itself; --at is for slant");
      if (!o->slant.radar.empty() || !o->slant.scene.empty() || !o->slant.crMap.empty() || o->slant.directSbr || !o->slant.processing.empty())
        throw InputError(o->slant.input, "", "--radar, --scene, --processing, --cr-map and --direct-sbr are slant options; the fsk scenario holds them");
      const readout::FskScenario sc = readout::loadFskScenario(o->slant.input);
      if (sc.radars.size() != 1)
        throw InputError(o->slant.input, "/radars", "a capture holds one radar's IF; the scenario has " + std::to_string(sc.radars.size()) + " radars");
      const readout::FskRadar& radar = sc.radars[0];
      if (fmt == "tinyrad" && radar.rx_count > readout::kTinyradChannels)
        throw InputError(o->slant.input, "/radar/rx_count", "an EVAL-TINYRAD capture holds 4 receive channels, the radar has " + std::to_string(radar.rx_count));
      cube.if_sign = +1;
      readout::FskRunIo io;
      io.sink = [&cube, &radar](int, size_t, const std::vector<std::vector<readout::cd>>& iq) {
        readout::appendFskInterrogation(cube, iq, radar.chirps);
      };
      const int trials = o->frames > 0 ? o->frames : 1;
      const readout::FskRunResult res = readout::runFskScenario(sc, trials, o->slant.seed, io);
      if (fmt == "tinyrad") {
        readout::writeTinyradCapture(o->output, cube, radar, !o->complex);
      } else {
        readout::NeutralSidecar side;
        side.engine = "fsk";
        side.fsk_radar = radar;
        side.frame_period_s = radar.interrogationS();
        readout::writeNeutralCapture(o->output, configOut, cube, side);
      }
      summary["engine"] = "fsk";
      summary["frames"] = cube.frames;
      summary["if_sign"] = cube.if_sign;
      summary["real_sampled"] = fmt == "tinyrad" && !o->complex;
      summary["detected"] = res.detected;
      summary["total"] = res.total;
      log::info("simulate: wrote " + std::to_string(cube.frames) + " interrogations of " + std::to_string(cube.chirps) + " chirps x " +
                std::to_string(cube.channels) + " channels x " + std::to_string(cube.samples) + " samples to " + o->output +
                (configOut.empty() ? "" : " and " + configOut) + "; the direct readout localizes " + std::to_string(res.detected) +
                " of " + std::to_string(res.total) + " tags");
    }
    if (o->json) printJson(summary);
    return 0;
  };
}

}  // namespace tagforge::cli
