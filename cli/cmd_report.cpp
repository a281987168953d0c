// tagforge report INPUT... -o report.html [--seed S] [--trials N] [--slant-at R,THETA,PHI] [--no-slant]
//   [--window-db 5] [--cut-phi DEG] [--cut-theta DEG] [--json]
// One self-contained HTML page (inline SVG and CSS, no scripts, nothing external) from design
// folders, specs, RCS maps, readability maps, slant results and fsk / sar scenarios
// (report/report.h). Bad input: exit 2 and no output file; the file is written atomically.
#include <cmath>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/output_path.h"
#include "core/progress.h"
#include "cli/json_out.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/log.h"
#include "core/units.h"
#include "report/report.h"

namespace tagforge::cli {

Action registerReport(CLI::App& app) {
  struct Opts {
    std::vector<std::string> inputs;
    std::string output, slantAt;
    uint64_t seed = 1;
    int trials = 1;
    double windowDb = 5.0, cutPhi = 0, cutTheta = 0;
    bool json = false, noSlant = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand("report", "Self-contained HTML report (inline SVG plots) of designs, maps and readouts");
  cmd->add_option("INPUT", o->inputs,
                  "Design folder, design.json, spec, RCS map CSV, readability CSV, `readout slant --json` result, fsk or sar scenario")
      ->required();
  cmd->add_option("-o,--output", o->output, "HTML file to write")->required();
  CLI::Option* seed = cmd->add_option("--seed", o->seed, "Seed of the in-process runs (slant frame, fsk, sar; default 1, sar: the scenario's)");
  CLI::Option* trials = cmd->add_option("--trials", o->trials, "Trials of fsk / sar scenarios (default 1, sar: the scenario's)")
                            ->check(CLI::Range(1, 1000));
  cmd->add_option("--slant-at", o->slantAt, "Radar position R,THETA,PHI of the slant frame (default: design max range, mid theta, phi 0)");
  cmd->add_flag("--no-slant", o->noSlant, "Leave out the slant-range frame of designs and specs");
  cmd->add_option("--window-db", o->windowDb, "Operating-range contour: dB below the map maximum (default 5)")->check(CLI::Range(0.1, 60.0));
  CLI::Option* cutPhi = cmd->add_option("--cut-phi", o->cutPhi, "phi (deg) of the theta cut (default: nearest 0)");
  CLI::Option* cutTheta = cmd->add_option("--cut-theta", o->cutTheta, "theta (deg) of the phi cut (default: the maximum's)");
  cmd->add_flag("--json", o->json, "Print {output, sections, figures, bytes} as one JSON object on stdout");
  return [o, seed, trials, cutPhi, cutTheta]() {
    namespace fs = std::filesystem;
    checkOutputFile(o->output, "report", o->inputs);
    report::ReportOptions opt;
    if (seed->count()) opt.seed = o->seed;
    if (trials->count()) opt.trials = o->trials;
    opt.slant = !o->noSlant;
    opt.rcs.window_db = o->windowDb;
    if (cutPhi->count()) opt.rcs.cut_phi_deg = o->cutPhi;
    if (cutTheta->count()) opt.rcs.cut_theta_deg = o->cutTheta;
    if (!o->slantAt.empty()) {
      std::vector<std::string> parts;
      std::string cur;
      for (char c : o->slantAt + ",") {
        if (c == ',') {
          parts.push_back(cur);
          cur.clear();
        } else {
          cur += c;
        }
      }
      if (parts.size() != 3) throw InputError("--slant-at", "", "expected R,THETA,PHI (three values), got \"" + o->slantAt + "\"");
      std::array<double, 3> at{};
      try {
        at = {parseQuantity(parts[0], Quantity::Length), parseQuantity(parts[1], Quantity::Angle),
              parseQuantity(parts[2], Quantity::Angle)};
      } catch (const std::exception& e) {
        throw InputError("--slant-at", "", e.what());
      }
      if (!(at[0] > 0) || at[0] > 1e4) throw InputError("--slant-at", "", "R must be in (0, 10 km]");
      if (at[1] < 0 || at[1] > M_PI) throw InputError("--slant-at", "", "THETA must be in [0, 180] deg");
      opt.slant_at = at;
    }
    const Heartbeat heartbeat("report");
    const report::Document doc = report::buildReport(o->inputs, opt);
    const std::string html = report::renderHtml(doc);
    writeFileAtomic(o->output, html);
    log::info("report: " + std::to_string(doc.sections.size()) + " sections, " + std::to_string(report::figureCount(doc)) +
              " figures, " + std::to_string(html.size()) + " bytes -> " + o->output);
    if (o->json) {
      Json secs = Json::array();
      for (const auto& s : doc.sections) secs.push_back({{"id", s.id}, {"heading", s.heading}});
      printJson({{"output", o->output}, {"sections", secs}, {"figures", report::figureCount(doc)}, {"bytes", html.size()}});
    }
    return 0;
  };
}

}  // namespace tagforge::cli
