// tagforge.design (requirements -> tag, `tagforge design`'s numbers as a dict), tagforge.check
// (the design rules of `tagforge check` as a dict {"pass", "rules"}), tagforge.junit_xml.
#include <filesystem>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/output_path.h"
#include "design/design.h"
#include "design/output.h"
#include "design/rules.h"
#include "python/convert.h"
#include "report/report.h"

namespace tagforge::py {

namespace {

design::Requirements requirementsInput(const pyb::handle& obj) {
  const JsonInput in = jsonInput(obj, "<requirements>");
  return design::parseRequirements(in.json, in.file);
}

pyb::dict runDesign(const pyb::object& reqObj, const pyb::object& outdirObj, bool withReport) {
  const design::Requirements req = requirementsInput(reqObj);
  std::string outdir;
  if (!outdirObj.is_none()) {
    outdir = pathString(outdirObj);
    checkOutputFolder(outdir, "design folder");
  }
  design::Design d;
  {
    pyb::gil_scoped_release release;
    d = design::designTag(req);
  }
  const Json dj = design::designJson(d);
  if (!outdir.empty()) {
    // The files `tagforge design -o` writes, by the same function, and its report.
    pyb::gil_scoped_release release;
    design::writeDesignFolder(d, outdir);
    if (withReport) {
      report::ReportOptions ro;
      ro.folder_extras = false;
      writeFileAtomic((std::filesystem::path(outdir) / "report.html").string(),
                      report::renderHtml(report::buildReport({outdir}, ro)));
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
  m.def("design", &runDesign, pyb::arg("requirements"), pyb::arg("output_dir") = pyb::none(), pyb::arg("report") = true,
        "Requirements (path, dict or JSON string) -> the design dict of design.json (a1_m ... predicted_range_m, "
        "reasons, evidence, spec, requirements) plus 'tradeoff'. output_dir: also write the files of `tagforge design -o` "
        "there (design/output.h: design.json, tag.json, tradeoff.json, meshes, maps, s1_sweep/, layout, bom.json; report.html unless report=False)");
  m.def("check", &runCheck, pyb::arg("design"), pyb::arg("requirements") = pyb::none(), pyb::arg("run_em") = true,
        pyb::arg("run_solid") = true, pyb::arg("run_readout") = true,
        pyb::arg("readout_frames") = design::CheckOptions{}.readout_frames,
        "Design-rule checks of a design (design.json path, or the dict tagforge.design returns): "
        "{'pass': bool, 'rules': [{'id', 'pass', 'value', 'limit', 'unit', 'message'}]}");
}

}  // namespace tagforge::py
