// tagforge fab SPEC.json -o OUTDIR [--name STEM] [--no-x2] [--json]
// Fabrication files of a tag spec (docs/fabrication.md), in the tag frame, millimetres:
//   vaa_tag:       STEM-F_Cu.gtl, STEM-B_Cu.gbl, STEM-Edge_Cuts.gm1 (Gerber X2), fab.json
//                  (stack-up, layers, copper areas; no drill file: the model has no holes)
//   cr_array_tag:  layout.svg, layout.dxf (dimensioned top view), bom.json, STEM_solid_mm.stl
// Everything is computed before OUTDIR is created; each file is written atomically.
#include <filesystem>
#include <memory>
#include <variant>

#include "cli/commands.h"
#include "core/output_path.h"
#include "cli/json_out.h"
#include "core/atomic_file.h"
#include "core/log.h"
#include "geometry/fab_gerber.h"
#include "geometry/fab_layout.h"
#include "geometry/mesh_io.h"
#include "geometry/solid.h"
#include "geometry/spec.h"

namespace tagforge::cli {

using namespace tagforge::geometry;

Action registerFab(CLI::App& app) {
  struct Opts {
    std::string spec, outdir, name;
    bool json = false, noX2 = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand(
      "fab", "Write fabrication files: Gerber for a vaa_tag, layout SVG/DXF and BOM for a cr_array_tag");
  cmd->add_option("SPEC", o->spec, "Tag spec (.json) of type vaa_tag or cr_array_tag")->required();
  cmd->add_option("-o,--output", o->outdir, "Output folder (created; files in it are replaced atomically)")
      ->required();
  cmd->add_option("--name", o->name, "File name stem (default: the spec's file name without .json)");
  cmd->add_flag("--no-x2", o->noX2,
                "Gerber attributes as G04 #@! comments instead of X2 commands (for readers without X2, e.g. gerbv 2.9)");
  cmd->add_flag("--json", o->json, "Print the summary as one JSON object on stdout");
  return [o]() {
    namespace fs = std::filesystem;
    checkOutputFolder(o->outdir, "fabrication folder", {o->spec});
    const Spec spec = loadSpec(o->spec);
    const std::string stem = o->name.empty() ? fs::path(o->spec).stem().string() : o->name;
    if (stem.empty() || stem.find('/') != std::string::npos)
      throw InputError("--name", "", "'" + stem + "' is not a file name stem");
    if (!spec.worldFromShape.isApprox(Eigen::Affine3d::Identity()))
      log::warn("fab: the spec's transform is ignored; fabrication files are in the tag frame");
    std::vector<FabFile> files;
    Json summary{{"input", o->spec}, {"type", spec.type}, {"output", o->outdir}, {"units", "mm"}};
    std::string text;
    if (const auto* vaa = std::get_if<VaaTagParams>(&spec.shape)) {
      const VaaFabrication fab = vaaFabrication(*vaa);
      files = vaaFabFiles(fab, stem, !o->noX2);
      const Json manifest = vaaFabJson(fab, files);
      files.push_back({"fab.json", manifest.dump(2) + "\n"});
      summary["board_mm"] = manifest["board_mm"];
      summary["top_copper_area_mm2"] = fab.top_copper_area_m2 * 1e6;
      summary["drill_hits"] = fab.drills.size();
      text = "Gerber: board " + formatQuantity(fab.board_hi.x() - fab.board_lo.x(), Quantity::Length) + " x " +
             formatQuantity(fab.board_hi.y() - fab.board_lo.y(), Quantity::Length) + ", " +
             std::to_string(fab.top.size()) + " top copper regions, " +
             (fab.drills.empty() ? std::string("no vias (no drill file)")
                                 : std::to_string(fab.drills.size()) + " vias (Excellon drill file)");
    } else if (const auto* cr = std::get_if<CrArrayParams>(&spec.shape)) {
      const CrArrayDrawing drawing = crArrayDrawing(*cr);
      // Pieces in the tag frame (no transform), so the stock block is the tag's own size.
      const Solid solid = unionPieces(crArrayPieces(*cr, spec.fabrication));
      const CrArrayBom bom = crArrayBom(*cr, spec.fabrication, solid);
      const Json bj = crBomJson(bom);
      files.push_back({"layout.svg", crLayoutSvg(drawing, spec.fabrication)});
      files.push_back({"layout.dxf", crLayoutDxf(drawing, spec.fabrication)});
      files.push_back({"bom.json", bj.dump(2) + "\n"});
      summary["cr_count"] = bom.cr_count;
      summary["part_count"] = bom.part_count;
      summary["mass_kg"] = bom.mass_kg;
      summary["stock_block_mm"] = bj["stock_block_mm"];
      fs::create_directories(o->outdir);
      writeMesh(solid.mesh, (fs::path(o->outdir) / (stem + "_solid_mm.stl")).string(), 1e-3);
      summary["solid"] = stem + "_solid_mm.stl";
      text = "layout: " + std::to_string(bom.cr_count) + " CRs, " + std::to_string(bom.part_count) +
             " parts, mass " + std::to_string(bom.mass_kg) + " kg";
    } else {
      throw InputError(o->spec, "/type",
                       "fab writes files for vaa_tag (Gerber) and cr_array_tag (layout, BOM) specs, not '" +
                           spec.type + "'");
    }
    fs::create_directories(o->outdir);
    Json names = Json::array();
    for (const FabFile& f : files) {
      writeFileAtomic((fs::path(o->outdir) / f.name).string(), f.contents);
      names.push_back(f.name);
    }
    summary["files"] = names;
    log::info("fab: " + text + " -> " + o->outdir);
    if (o->json) printJson(summary);
    return 0;
  };
}

}  // namespace tagforge::cli
