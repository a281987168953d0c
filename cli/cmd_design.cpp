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

    log::info("design: a1 = a2 = " + formatQuantity(d.a1, Quantity::Length) + ", a3 = " +
              formatQuantity(d.a3, Quantity::Length) + " (s1 = " + std::to_string(d.s1) + "), d_x = " +
              formatQuantity(d.d_x, Quantity::Length) + ", n_y = " + std::to_string(d.n_y) + ", bits " + d.bits +
              ", footprint " + formatQuantity(d.footprint_x, Quantity::Length) + " x " +
              formatQuantity(d.footprint_y, Quantity::Length) + ", predicted range " +
              std::to_string(d.predicted_range_m) + " m -> " + o->outdir);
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
