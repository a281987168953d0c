// tagforge design REQUIREMENTS.json -o OUTDIR [--json]
// Writes into OUTDIR (created only after the design succeeded; every file atomically):
//   design.json      every parameter with its reason and evidence
//   tag.json         the chosen tag as a cr_array_tag spec
//   tag_surface.stl  EM surface (metres), tag_solid_mm.stl fabrication solid (millimetres)
//   tradeoff.json    the CR-size curve (MilliSign Fig. 5b) and the s1 trade-off (Fig. 5d)
//   tag_rcs.csv/json RCS map of the whole tag over the required read region (SBR)
//   cr_rcs.csv/json  RCS map of one mounted CR over the region (the n_y step's input)
//   report.html      the design report (report/report.h) unless --no-report
#include <cmath>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "cli/json_out.h"
#include "core/atomic_file.h"
#include "core/log.h"
#include "core/sha256.h"
#include "design/design.h"
#include "em/sbr.h"
#include "em/sweep.h"
#include "geometry/mesh_io.h"
#include "geometry/solid.h"
#include "report/report.h"
#include "tagforge/version.h"

namespace tagforge::cli {

Action registerDesign(CLI::App& app) {
  struct Opts {
    std::string requirements, outdir;
    bool json = false, noReport = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand("design", "Choose CR size, s1, d_x, n_y and the bits from requirements (MilliSign Sec. 5)");
  cmd->add_option("REQUIREMENTS", o->requirements, "Requirements JSON (radar, read region, SNR threshold, payload, limits)")
      ->required();
  cmd->add_option("-o,--output", o->outdir, "Output folder (created; files in it are replaced atomically)")->required();
  cmd->add_flag("--json", o->json, "Print the chosen parameters as one JSON object on stdout");
  cmd->add_flag("--no-report", o->noReport, "Do not write OUTDIR/report.html");
  return [o]() {
    namespace fs = std::filesystem;
    if (fs::exists(o->outdir) && !fs::is_directory(o->outdir))
      throw InputError(o->outdir, "", "exists and is not a folder");
    const design::Requirements req = design::loadRequirements(o->requirements);
    const design::Design d = design::designTag(req);
    const Json dj = design::designJson(d);
    const Json spec = design::designSpecJson(d);
    // The tag as built from its own spec: exactly what a user gets from `tagforge mesh tag.json`.
    const geometry::Spec tagSpec = geometry::parseSpec(spec, (fs::path(o->outdir) / "tag.json").string());
    const geometry::Mesh surface = geometry::buildSurface(tagSpec);
    const geometry::Solid solid = geometry::unionPieces(geometry::buildPieces(tagSpec));

    // RCS of the whole tag over the required region (the map the design's numbers refer to).
    em::SbrSolver sbr(surface, em::SbrOptions{10.0, 10, 0});
    em::SweepSpec sw;
    sw.freqs_hz = {req.radar.center_freq_hz};
    const double step = 5.0 * kPi / 180.0;
    for (double t = req.region.theta_min; t <= req.region.theta_max + 1e-9; t += step) sw.theta.push_back(t);
    for (double p = req.region.phi_min; p <= req.region.phi_max + 1e-9; p += step) sw.phi.push_back(p);
    sw.pols = {em::Pol::VV, em::Pol::HH};
    em::SweepResult rcs = em::runSweep(sbr, sw);
    rcs.map.meta.tool_version = kVersion;
    rcs.map.meta.input = (fs::path(o->outdir) / "tag.json").string();
    rcs.map.meta.input_sha256 = sha256Hex(spec.dump(2) + "\n");
    rcs.map.meta.rays_per_lambda = 10.0;
    rcs.map.meta.max_bounces = 10;

    fs::create_directories(o->outdir);
    const fs::path dir(o->outdir);
    writeFileAtomic((dir / "design.json").string(), dj.dump(2) + "\n");
    writeFileAtomic((dir / "tag.json").string(), spec.dump(2) + "\n");
    writeFileAtomic((dir / "tradeoff.json").string(), design::tradeoffJson(d).dump(2) + "\n");
    geometry::writeMesh(surface, (dir / "tag_surface.stl").string(), 1.0);
    geometry::writeMesh(solid.mesh, (dir / "tag_solid_mm.stl").string(), 1e-3);
    em::writeRcsMap(rcs.map, (dir / "tag_rcs.csv").string());
    // The single mounted CR over the region, the map the n_y step used.
    em::RcsMap cr = d.array_size.cr_region_map;
    if (!cr.s.empty()) {
      cr.meta.tool_version = kVersion;
      cr.meta.input = o->requirements;
      cr.meta.input_sha256 = sha256FileHex(o->requirements);
      em::writeRcsMap(cr, (dir / "cr_rcs.csv").string());
    }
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
