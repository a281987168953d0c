// tagforge mesh INPUT -o OUT.{stl,obj,ply,glb,3mf} [--solid] [--units mm] [--json]
#include <memory>

#include "cli/commands.h"
#include "cli/input.h"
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
  CLI::Option* unitsOpt =
      cmd->add_option("--units", o->units, "Length unit of the written file: mm, cm, m, in (default m; 3MF: mm)");
  CLI::Option* inUnitsOpt = cmd->add_option("--input-units", o->inputUnits,
                                            "Length unit of an input mesh file: mm, cm, m, in (default m; 3MF: mm)");
  cmd->add_flag("--json", o->json, "Print the summary as one JSON object on stdout");
  return [o, unitsOpt, inUnitsOpt]() {
    const MeshFormat format = meshFormatFromPath(o->output);  // reject an unknown format before any work
    // 3MF declares millimetres in the file itself: write mm, and refuse any other unit.
    if (format == MeshFormat::ThreeMf) {
      if (unitsOpt->count() > 0 && o->units != "mm")
        throw InputError("--units", "", "3MF files declare millimetres; use --units mm or leave --units out");
      o->units = "mm";
    }
    const double outScale = unitsFlag("--units", o->units);
    const double inScale = unitsFlag("--input-units", defaultUnitsFor(o->input, o->inputUnits, inUnitsOpt->count() > 0));
    Input in = loadInput(o->input, inScale);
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
    if (in.spec) summary["tag"] = specFactsJson(*in.spec);
    log::info("wrote " + o->output + " (" + std::string(o->solid ? "fabrication solid" : "EM surface") + ", " +
              o->units + ")");
    log::info(meshSummaryText(summary) + (in.spec ? specFactsText(summary["tag"]) : std::string()));
    if (o->json) printJson(summary);
    return 0;
  };
}

}  // namespace tagforge::cli
