// tagforge design REQUIREMENTS.json -o OUTDIR [--radar PROFILE.json] [--json]
// --radar replaces the requirements' radar (e.g. a profile written by `tagforge calibrate`).
// Writes OUTDIR with design::writeDesignFolder (design/output.h lists the files), then report.html
// (report/report.h) unless --no-report.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <variant>

#include "cli/commands.h"
#include "core/output_path.h"
#include "core/progress.h"
#include "cli/json_out.h"
#include "core/atomic_file.h"
#include "core/log.h"
#include "core/sha256.h"
#include "design/design.h"
#include "design/output.h"
#include "em/sbr.h"
#include "em/sweep.h"
#include "geometry/fab_layout.h"
#include "geometry/mesh_io.h"
#include "geometry/solid.h"
#include "report/report.h"
#include "tagforge/version.h"

namespace tagforge::cli {

Action registerDesign(CLI::App& app) {
  struct Opts {
    std::string requirements, outdir, radar;
    bool json = false, noReport = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand("design", "Choose CR size, s1, d_x, n_y and the bits from requirements (MilliSign Sec. 5)");
  cmd->add_option("REQUIREMENTS", o->requirements, "Requirements JSON (radar, read region, SNR threshold, payload, limits)")
      ->required();
  cmd->add_option("-o,--output", o->outdir, "Output folder (created; files in it are replaced atomically)")->required();
  cmd->add_option("--radar", o->radar, "Radar profile JSON replacing the requirements' radar (e.g. from `tagforge calibrate`)");
  cmd->add_flag("--json", o->json, "Print the chosen parameters as one JSON object on stdout");
  cmd->add_flag("--no-report", o->noReport, "Do not write OUTDIR/report.html");
  return [o]() {
    namespace fs = std::filesystem;
    checkOutputFolder(o->outdir, "design folder", {o->requirements, o->radar});
    design::Requirements req = design::loadRequirements(o->requirements);
    if (!o->radar.empty()) {
      const Json rj = loadJsonFile(o->radar);
      ObjectReader rr(rj, o->radar, "");
      req.radar = readout::parseRadar(rr);
    }
    const Heartbeat heartbeat("design " + o->requirements);
    const design::Design d = design::designTag(req);
    const Json dj = design::designJson(d);
    design::writeDesignFolder(d, o->outdir);
    const fs::path dir(o->outdir);
    if (!o->noReport) {
      report::ReportOptions ro;
      ro.folder_extras = false;  // not an earlier run's readability.csv / rules.xml
      writeFileAtomic((dir / "report.html").string(), report::renderHtml(report::buildReport({o->outdir}, ro)));
    }

    // The digits the numbers deserve: lengths on the design's 0.1 mm grid, s1 to 3 figures,
    // the predicted range to 0.1 m.
    auto mm = [](double m) {
      char b[32];
      std::snprintf(b, sizeof b, "%.1f mm", m * 1e3);
      return std::string(b);
    };
    char s1[16], range[24];
    std::snprintf(s1, sizeof s1, "%.3g", d.s1);
    std::snprintf(range, sizeof range, "%.1f m", d.predicted_range_m);
    log::info("design: a1 = a2 = " + mm(d.a1) + ", a3 = " + mm(d.a3) + " (s1 = " + s1 + "), d_x = " + mm(d.d_x) +
              ", n_y = " + std::to_string(d.n_y) + ", bits " + d.bits + ", footprint " + mm(d.footprint_x) + " x " +
              mm(d.footprint_y) + ", predicted range " + range + " -> " + o->outdir);
    for (const auto& w : d.warnings) log::warn(w);
    if (o->json) {
      Json out;
      for (const char* k : {"a1_m", "a2_m", "a3_m", "s1", "tilt_deg", "d_x_m", "n_y", "p_y_m", "bits", "footprint_m",
                            "height_m", "predicted_range_m"})
        out[k] = dj.at(k);
      out["output"] = o->outdir;
      out["warnings"] = d.warnings;
      printJson(out);
    }
    return 0;
  };
}

}  // namespace tagforge::cli
