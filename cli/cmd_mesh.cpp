// tagforge mesh INPUT -o OUT.{stl,obj,ply,glb,3mf} [--solid] [--units mm] [--json]
#include <memory>

#include "cli/commands.h"
#include "core/output_path.h"
#include "cli/input.h"
#include "cli/limits.h"
#include "cli/json_out.h"
#include "core/log.h"
#include "geometry/mesh_io.h"

namespace tagforge::cli {

using namespace tagforge::geometry;

Action registerMesh(CLI::App& app) {
  struct Opts {
    std::string input, output, units = "m", inputUnits = "m";
    bool solid = false, json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand("mesh", "Build a spec's EM surface (or its fabrication solid) and write a mesh file");
  cmd->add_option("INPUT", o->input, "Tag spec (.json) or any mesh file assimp reads")->required();
  cmd->add_option("-o,--output", o->output, "Output mesh: .stl (binary), .obj, .ply, .glb or .3mf")->required();
  cmd->add_flag("--solid", o->solid, "Write the fabrication solid (CGAL union, verified closed) instead of the EM surface");
  // --out-units / --in-units: one vocabulary for every command (files written / files read).
  // --units is kept for the file written (deprecated here: in `info` and `rcs` it names the unit
  // of the file read, so `mesh cube_mm.stl --units mm` used to write a 1000x larger cube silently).
  CLI::Option* outUnitsOpt =
      cmd->add_option("--out-units", o->units, "Length unit of the written file: mm, cm, m, in (default m; 3MF: mm)");
  CLI::Option* legacyUnitsOpt =
      cmd->add_option("--units", o->units, "Deprecated: the same as --out-units (the unit of the written file)");
  CLI::Option* inUnitsOpt = cmd->add_option("--in-units,--input-units", o->inputUnits,
                                            "Length unit of an input mesh file: mm, cm, m, in (default m; 3MF: mm)");
  outUnitsOpt->excludes(legacyUnitsOpt);
  cmd->add_flag("--json", o->json, "Print the summary as one JSON object on stdout");
  return [o, outUnitsOpt, legacyUnitsOpt, inUnitsOpt]() {
    const bool unitsGiven = outUnitsOpt->count() > 0 || legacyUnitsOpt->count() > 0;
    const std::string outFlag = legacyUnitsOpt->count() > 0 ? "--units" : "--out-units";
    if (legacyUnitsOpt->count() > 0)
      log::warn("--units is deprecated in `mesh`: it sets the unit of the file WRITTEN (use --out-units); "
                "the unit of an input mesh file is --in-units" +
                std::string(!isSpecPath(o->input) && inUnitsOpt->count() == 0
                                ? " (not given: " + o->input + " is read in " + defaultUnitsFor(o->input, o->inputUnits, false) + ")"
                                : ""));
    const MeshFormat format = meshFormatFromPath(o->output);  // reject an unknown format before any work
    checkOutputFile(o->output, "mesh", {o->input});
    // 3MF declares millimetres in the file itself: write mm, and refuse any other unit.
    if (format == MeshFormat::ThreeMf) {
      if (unitsGiven && o->units != "mm")
        throw InputError(outFlag, "", "3MF files declare millimetres; use --out-units mm or leave it out");
      o->units = "mm";
    }
    const double outScale = unitsFlag(outFlag, o->units);
    const std::string inUnits = defaultUnitsFor(o->input, o->inputUnits, inUnitsOpt->count() > 0);
    const double inScale = unitsFlag("--in-units", inUnits);
    Input in = loadInput(o->input, inScale);
    if (!in.spec) warnIfImplausibleTagSize(o->input, in.surface, inUnits, "--in-units");
    Json summary;
    Mesh out;
    if (o->solid) {
      Solid s = buildSolid(in);
      summary = meshSummaryJson(s.mesh, in.density, &s.report);
      out = std::move(s.mesh);
    } else {
      summary = meshSummaryJson(in.surface, in.density, nullptr);
      out = std::move(in.surface);
    }
    writeMesh(out, o->output, outScale);
    summary["output"] = o->output;
    summary["output_units"] = o->units;
    if (!in.spec) summary["input_units"] = inUnits;
    if (in.spec) summary["tag"] = specFactsJson(*in.spec);
    log::info("wrote " + o->output + " (" + std::string(o->solid ? "fabrication solid" : "EM surface") + ", " +
              o->units + ")");
    log::info(meshSummaryText(summary) + (in.spec ? specFactsText(summary["tag"]) : std::string()));
    if (o->json) printJson(summary);
    return 0;
  };
}

}  // namespace tagforge::cli
