// tagforge.design (requirements -> tag, `tagforge design`'s numbers as a dict), tagforge.check
// (the design rules of `tagforge check` as a dict {"pass", "rules"}), tagforge.junit_xml.
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/sha256.h"
#include "design/design.h"
#include "design/rules.h"
#include "em/rcs_map.h"
#include "em/sbr.h"
#include "em/sweep.h"
#include "geometry/mesh_io.h"
#include "geometry/solid.h"
#include "geometry/spec.h"
#include "python/convert.h"
#include "tagforge/version.h"

namespace tagforge::py {

namespace {

design::Requirements requirementsInput(const pyb::handle& obj) {
  const JsonInput in = jsonInput(obj, "<requirements>");
  return design::parseRequirements(in.json, in.file);
}

pyb::dict runDesign(const pyb::object& reqObj, const pyb::object& outdirObj) {
  const design::Requirements req = requirementsInput(reqObj);
  std::string outdir;
  if (!outdirObj.is_none()) {
    outdir = pathString(outdirObj);
    if (std::filesystem::exists(outdir) && !std::filesystem::is_directory(outdir))
      throw InputError(outdir, "", "exists and is not a folder");
  }
  design::Design d;
  {
    pyb::gil_scoped_release release;
    d = design::designTag(req);
  }
  const Json dj = design::designJson(d);
  if (!outdir.empty()) {
    // The files `tagforge design` writes, computed the same way.
    namespace fs = std::filesystem;
    const Json spec = design::designSpecJson(d);
    const geometry::Spec tagSpec = geometry::parseSpec(spec, (fs::path(outdir) / "tag.json").string());
    const geometry::Mesh surface = geometry::buildSurface(tagSpec);
    geometry::Solid solid;
    em::SweepResult rcs;
    {
      pyb::gil_scoped_release release;
      solid = geometry::unionPieces(geometry::buildPieces(tagSpec));
      // The whole tag over the required region, on the grid `tagforge design` uses.
      em::SbrSolver sbr(surface, em::SbrOptions{10.0, 10, 0});
      em::SweepSpec sw;
      sw.freqs_hz = {req.radar.center_freq_hz};
      const double step = 5.0 * kPi / 180.0;
      for (double t = req.region.theta_min; t <= req.region.theta_max + 1e-9; t += step) sw.theta.push_back(t);
      for (double p = req.region.phi_min; p <= req.region.phi_max + 1e-9; p += step) sw.phi.push_back(p);
      sw.pols = {em::Pol::VV, em::Pol::HH};
      rcs = em::runSweep(sbr, sw);
    }
    rcs.map.meta.tool_version = kVersion;
    rcs.map.meta.input = (fs::path(outdir) / "tag.json").string();
    rcs.map.meta.input_sha256 = sha256Hex(spec.dump(2) + "\n");
    rcs.map.meta.rays_per_lambda = 10.0;
    rcs.map.meta.max_bounces = 10;
    fs::create_directories(outdir);
    const fs::path dir(outdir);
    writeFileAtomic((dir / "design.json").string(), dj.dump(2) + "\n");
    writeFileAtomic((dir / "tag.json").string(), spec.dump(2) + "\n");
    writeFileAtomic((dir / "tradeoff.json").string(), design::tradeoffJson(d).dump(2) + "\n");
    geometry::writeMesh(surface, (dir / "tag_surface.stl").string(), 1.0);
    geometry::writeMesh(solid.mesh, (dir / "tag_solid_mm.stl").string(), 1e-3);
    em::writeRcsMap(rcs.map, (dir / "tag_rcs.csv").string());
    em::RcsMap cr = d.array_size.cr_region_map;
    if (!cr.s.empty()) {
      cr.meta.tool_version = kVersion;
      cr.meta.input = req.file;
      cr.meta.input_sha256 = std::filesystem::is_regular_file(req.file) ? sha256FileHex(req.file) : "";
      em::writeRcsMap(cr, (dir / "cr_rcs.csv").string());
    }
  }
  pyb::dict out = fromJson(dj);
  out["tradeoff"] = fromJson(design::tradeoffJson(d));
  out["seconds"] = d.seconds;
  return out;
}

pyb::dict runCheck(const pyb::object& designObj, const pyb::object& reqObj, bool runEm, bool runSolid,
                   bool runReadout, int readoutFrames) {
  const JsonInput in = jsonInput(designObj, "<design>");
  design::CheckInput ci = design::parseDesignForCheck(in.json, in.file);
  if (!reqObj.is_none()) ci.requirements = requirementsInput(reqObj);
  if (readoutFrames < 1) throw InputError("readout_frames", "", "must be >= 1");
  ci.options.run_em = runEm;
  ci.options.run_solid = runSolid;
  ci.options.run_readout = runReadout;
  ci.options.readout_frames = readoutFrames;
  std::vector<design::RuleResult> rules;
  {
    pyb::gil_scoped_release release;
    rules = design::checkDesign(ci);
  }
  bool pass = true;
  pyb::list arr;
  for (const auto& r : rules) {
    pass = pass && r.pass;
    pyb::dict d;
    d["id"] = r.id;
    d["pass"] = r.pass;
    d["value"] = r.value;
    d["limit"] = r.limit;
    d["unit"] = r.unit;
    d["message"] = r.message;
    arr.append(d);
  }
  pyb::dict out;
  out["pass"] = pass;
  out["rules"] = arr;
  return out;
}

}  // namespace

void bindDesign(pyb::module_& m) {
  m.def("design", &runDesign, pyb::arg("requirements"), pyb::arg("output_dir") = pyb::none(),
        "Requirements (path, dict or JSON string) -> the design dict of design.json (a1_m ... predicted_range_m, "
        "reasons, evidence, spec, requirements) plus 'tradeoff'. output_dir: also write the files of `tagforge design -o` "
        "there (design.json, tag.json, tradeoff.json, tag_surface.stl, tag_solid_mm.stl, tag_rcs.csv, cr_rcs.csv)");
  m.def("check", &runCheck, pyb::arg("design"), pyb::arg("requirements") = pyb::none(), pyb::arg("run_em") = true,
        pyb::arg("run_solid") = true, pyb::arg("run_readout") = true, pyb::arg("readout_frames") = 8,
        "Design-rule checks of a design (design.json path, or the dict tagforge.design returns): "
        "{'pass': bool, 'rules': [{'id', 'pass', 'value', 'limit', 'unit', 'message'}]}");
}

}  // namespace tagforge::py
