// tagforge info MESH_OR_SPEC [--solid] [--units mm] [--density KG_M3] [--json]
#include <memory>

#include "cli/commands.h"
#include "cli/input.h"
#include "cli/limits.h"
#include "cli/json_out.h"
#include "core/log.h"

namespace tagforge::cli {

using namespace tagforge::geometry;

Action registerInfo(CLI::App& app) {
  struct Opts {
    std::string input, units = "m";
    double density = 2700.0;
    bool solid = false, json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand("info", "Summarise a tag spec or a mesh file: triangles, area, bbox, volume, mass, parts");
  cmd->add_option("INPUT", o->input, "Tag spec (.json) or any mesh file assimp reads")->required();
  CLI::Option* unitsOpt =
      cmd->add_option("--in-units,--units", o->units, "Length unit of an input mesh file: mm, cm, m, in (default m; 3MF: mm)");
  cmd->add_option("--density", o->density, "Density in kg/m^3 for the mass of a closed mesh file (default 2700, aluminium)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--solid", o->solid, "Summarise the fabrication solid instead of the EM surface");
  cmd->add_flag("--json", o->json, "Print the summary as one JSON object on stdout");
  return [o, unitsOpt]() {
    const std::string inUnits = defaultUnitsFor(o->input, o->units, unitsOpt->count() > 0);
    const double scale = unitsFlag("--in-units", inUnits);
    Input in = loadInput(o->input, scale);
    if (!in.spec) warnIfImplausibleTagSize(o->input, in.surface, inUnits, "--in-units");
    if (!in.spec) in.density = o->density;
    Json summary;
    if (o->solid) {
      Solid s = buildSolid(in);
      summary = meshSummaryJson(s.mesh, in.density, &s.report);
    } else {
      summary = meshSummaryJson(in.surface, in.density, nullptr);
    }
    if (in.spec) summary["tag"] = specFactsJson(*in.spec);
    else summary["input_units"] = inUnits;
    log::info(o->input + ":\n" + meshSummaryText(summary) + (in.spec ? specFactsText(summary["tag"]) : std::string()));
    if (o->json) printJson(summary);
    return 0;
  };
}

}  // namespace tagforge::cli
