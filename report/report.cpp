#include "report/report.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "design/rules.h"
#include "em/rcs_map.h"
#include "geometry/spec.h"
#include "readout/slant/readability.h"
#include "tagforge/version.h"

namespace tagforge::report {

namespace fs = std::filesystem;

namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot read the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string firstLine(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot read the file");
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

bool isDesignJson(const Json& j) { return j.is_object() && j.contains("spec") && j.contains("requirements"); }

// Fast design rules (no SBR, no CGAL, no readout) and the note on what they leave out.
std::vector<RuleRow> designRules(const std::string& designPath, const std::string& junitPath, std::string* note) {
  design::CheckInput in = design::loadDesignForCheck(designPath);
  in.options.run_em = false;
  in.options.run_solid = false;
  in.options.run_readout = false;
  const auto computed = design::checkDesign(in);
  std::vector<RuleRow> junit;
  if (!junitPath.empty()) junit = parseJunitRules(readText(junitPath), junitPath);
  *note = "Geometry rules computed for this report from " + designPath + " (design::checkDesign without SBR, CGAL or readout)";
  if (!junitPath.empty())
    *note += "; the verdicts of " + junitPath + " (tagforge check --junit) for the others.";
  else
    *note += "; operating-range, link-budget, readout and solid need `tagforge check " + designPath +
             " --junit rules.xml` beside design.json to appear here.";
  return mergeRules(computed, junit);
}

std::array<double, 3> defaultDesignLook(const design::Requirements& req) {
  const auto& g = req.region;
  const double phi = (g.phi_min <= 0 && g.phi_max >= 0) ? 0.0 : (std::abs(g.phi_min) < std::abs(g.phi_max) ? g.phi_min : g.phi_max);
  return {g.max_range > 0 ? g.max_range : 10.0, 0.5 * (g.theta_min + g.theta_max), phi};
}

Section slantFor(const geometry::CrArrayParams& tag, const readout::RadarParams& radar, const std::array<double, 3>& at,
                 const std::string& crMapPath, const ReportOptions& opt, const std::string& source) {
  SlantProfileInput in;
  in.radar = radar;
  in.proc.max_range_m = radar.maxUnaliasedRange();
  readout::SceneTag t;
  t.name = "tag";
  t.cr = tag;
  bool useMap = false;
  if (!crMapPath.empty()) {
    auto map = std::make_shared<em::RcsMap>(em::readRcsMap(crMapPath));
    const auto& m = map->meta;
    // The CRs see the radar a little off the nominal look (they sit up to half the tag away from
    // its origin): keep kMarginDeg inside the map's grid, else fall back to SBR.
    constexpr double kMarginDeg = 3.0;
    const double td = at[1] * 180 / M_PI, pd = at[2] * 180 / M_PI;
    useMap = !m.theta_deg.empty() && !m.phi_deg.empty() && td >= m.theta_deg.front() + kMarginDeg &&
             td <= m.theta_deg.back() - kMarginDeg && pd >= m.phi_deg.front() + kMarginDeg && pd <= m.phi_deg.back() - kMarginDeg;
    if (useMap) {
      t.model = readout::mapCrModel(map, crMapPath);
      in.cr_model = "interpolated from the CR map " + crMapPath;
    }
  }
  if (!useMap) {
    t.model = readout::sbrCrModel(tag, 10.0);
    in.cr_model = "from SBR of the mounted CR (10 rays per wavelength) at the look direction";
  }
  in.scene.tags.push_back(t);
  in.r = at[0], in.theta = at[1], in.phi = at[2];
  in.seed = opt.seed.value_or(1);
  in.source = source;
  return slantProfileSection(in);
}

void addDesign(Document& doc, const std::string& designPath, const std::string& folder, const ReportOptions& opt) {
  const Json dj = loadJsonFile(designPath);
  if (!isDesignJson(dj)) throw InputError(designPath, "", "not a design.json (needs \"spec\" and \"requirements\")");
  doc.sections.push_back(designSummarySection(dj, designPath));
  const geometry::Spec spec = geometry::parseSpec(dj.at("spec"), designPath);
  const auto* cr = std::get_if<geometry::CrArrayParams>(&spec.shape);
  doc.sections.push_back(tagViewsSection(geometry::buildSurface(spec), cr, designPath));
  auto file = [&](const char* name) -> std::string {
    if (folder.empty()) return "";
    const fs::path p = fs::path(folder) / name;
    return fs::exists(p) ? p.string() : "";
  };
  if (const auto p = file("tag_rcs.csv"); !p.empty())
    doc.sections.push_back(rcsMapSection(em::readRcsMap(p), p, "RCS of the tag", "rcs-tag", opt.rcs));
  if (const auto p = file("cr_rcs.csv"); !p.empty())
    doc.sections.push_back(rcsMapSection(em::readRcsMap(p), p, "RCS of one mounted CR (the n_y step's map)", "rcs-cr", opt.rcs));
  if (const auto p = file("tradeoff.json"); !p.empty()) doc.sections.push_back(tradeoffSection(loadJsonFile(p), p));
  const design::CheckInput ci = design::loadDesignForCheck(designPath);
  if (const auto p = opt.folder_extras ? file("readability.csv") : ""; !p.empty())
    doc.sections.push_back(readabilitySection(parseReadabilityCsv(readText(p), p), p, 0.9,
                                              10.0 * std::log10(ci.requirements.snr_threshold)));
  std::string note;
  const auto rules = designRules(designPath, opt.folder_extras ? file("rules.xml") : "", &note);
  doc.sections.push_back(rulesSection(rules, note));
  if (opt.slant)
    doc.sections.push_back(slantFor(ci.tag, ci.requirements.radar, opt.slant_at.value_or(defaultDesignLook(ci.requirements)),
                                    file("cr_rcs.csv"), opt, designPath));
}

}  // namespace

const char* inputKindName(InputKind k) {
  switch (k) {
    case InputKind::DesignFolder: return "design folder";
    case InputKind::DesignJson: return "design.json";
    case InputKind::Spec: return "spec";
    case InputKind::RcsMap: return "RCS map";
    case InputKind::Readability: return "readability map";
    case InputKind::SlantJson: return "slant readout JSON";
    case InputKind::FskScenario: return "fsk scenario";
    case InputKind::SarScenario: return "sar scenario";
  }
  return "?";
}

InputKind classifyInput(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path, "", "no such file or folder");
  if (fs::is_directory(path)) {
    if (!fs::exists(fs::path(path) / "design.json"))
      throw InputError(path, "", "a folder input must be a `tagforge design` output folder (no design.json in it)");
    return InputKind::DesignFolder;
  }
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".csv") {
    const std::string h = firstLine(path);
    if (h == readout::kReadabilityHeader) return InputKind::Readability;
    if (h.rfind("freq_hz,theta_deg,phi_deg,", 0) == 0) return InputKind::RcsMap;
    throw InputError(path, "line 1", "expected an RCS map header (freq_hz,theta_deg,phi_deg,...) or the readability header");
  }
  const Json j = loadJsonFile(path);
  if (!j.is_object()) throw InputError(path, "", "expected a JSON object");
  if (isDesignJson(j)) return InputKind::DesignJson;
  if (j.contains("at") && j.contains("detection_rate")) return InputKind::SlantJson;
  if (j.contains("trajectory")) return InputKind::SarScenario;
  if ((j.contains("radars") || j.contains("radar")) && (j.contains("tags") || j.contains("tag_grid") || j.contains("mode")))
    return InputKind::FskScenario;
  if (j.contains("type")) return InputKind::Spec;
  throw InputError(path, "",
                   "cannot tell what this JSON is: expected a design.json, a spec (\"type\"), a `readout slant --json` result "
                   "(\"at\"), an fsk scenario (\"radars\") or a sar scenario (\"trajectory\")");
}

Document buildReport(const std::vector<std::string>& inputs, const ReportOptions& opt) {
  if (inputs.empty()) throw InputError("", "", "give at least one INPUT");
  Document doc;
  doc.tool_version = kVersion;
  doc.inputs = inputs;
  std::vector<InputKind> kinds;
  for (const auto& in : inputs) kinds.push_back(classifyInput(in));  // all inputs checked before any work
  const bool design = kinds.front() == InputKind::DesignFolder || kinds.front() == InputKind::DesignJson;
  doc.title = std::string(design ? "Tag design report: " : "tagforge report: ") + inputs.front();
  for (size_t i = 0; i < inputs.size(); ++i) {
    const std::string& path = inputs[i];
    switch (kinds[i]) {
      case InputKind::DesignFolder:
        addDesign(doc, (fs::path(path) / "design.json").string(), path, opt);
        break;
      case InputKind::DesignJson:
        addDesign(doc, path, "", opt);
        break;
      case InputKind::Spec: {
        const geometry::Spec spec = geometry::loadSpec(path);
        const auto* cr = std::get_if<geometry::CrArrayParams>(&spec.shape);
        doc.sections.push_back(tagViewsSection(geometry::buildSurface(spec), cr, path));
        if (cr && opt.slant) {
          const readout::RadarParams radar = readout::radarPreset("ti-iwr1443");
          const std::array<double, 3> at = opt.slant_at.value_or(std::array<double, 3>{0.5 * radar.maxUnaliasedRange(), M_PI / 4, 0.0});
          doc.sections.push_back(slantFor(*cr, radar, at, "", opt, path));
        }
        break;
      }
      case InputKind::RcsMap:
        doc.sections.push_back(rcsMapSection(em::readRcsMap(path), path, "RCS map " + fs::path(path).filename().string(), "rcs", opt.rcs));
        break;
      case InputKind::Readability:
        doc.sections.push_back(readabilitySection(parseReadabilityCsv(readText(path), path), path));
        break;
      case InputKind::SlantJson:
        doc.sections.push_back(slantJsonSection(loadJsonFile(path), path));
        break;
      case InputKind::FskScenario: {
        const readout::FskScenario sc = readout::loadFskScenario(path);
        const uint64_t seed = opt.seed.value_or(1);
        doc.sections.push_back(fskSection(sc, readout::runFskScenario(sc, opt.trials.value_or(1), seed), seed, path));
        break;
      }
      case InputKind::SarScenario: {
        const readout::SarScenario sc = readout::loadSarScenario(path);
        const uint64_t seed = opt.seed.value_or(sc.seed);
        const int trials = opt.trials.value_or(sc.trials);
        doc.sections.push_back(sarSection(sc, readout::runSarScenario(sc, trials, seed, true), seed, path));
        break;
      }
    }
  }
  // Unique section ids when an input kind repeats.
  std::map<std::string, int> seen;
  for (auto& s : doc.sections) {
    const int n = ++seen[s.id];
    if (n > 1) {
      s.id += '-';
      s.id += std::to_string(n);
    }
  }
  return doc;
}

}  // namespace tagforge::report
