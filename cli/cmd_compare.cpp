// tagforge compare [--freq 79GHz] [--area 1853.8mm2] [--cr-a1 23mm --cr-a3 69.1mm]
//   [--theta-step 1] [--phi-step 1] [--theta-min 10] [--range-db 5] [--pol VV]
//   [--rays-per-lambda 10] [--max-bounces 10] [-o DIR] [--json]
// MilliSign Fig. 3: a linear Van Atta array, a conventional trihedral and the elongated trihedral
// of the same geometric surface area (em/compare.h, docs/em-vaa.md): peak RCS and the operating
// angle ranges within 5 dB of the maximum, in theta (at the peak's phi) and phi (at the peak's theta).
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "core/output_path.h"
#include "core/progress.h"
#include "cli/json_out.h"
#include "core/error.h"
#include "core/log.h"
#include "core/units.h"
#include "em/compare.h"
#include "tagforge/version.h"

namespace tagforge::cli {

using namespace tagforge::em;

namespace {
double quantityFlag(const std::string& flag, const std::string& value, Quantity q) {
  try {
    return parseQuantity(value, q);
  } catch (const std::invalid_argument& e) {
    throw InputError(flag, "", e.what());
  }
}

// An area: a bare number in m^2, or a number followed by m2, cm2, mm2 (or m^2, cm^2, mm^2).
double areaFlag(const std::string& value) {
  size_t pos = 0;
  double v = 0;
  try {
    v = std::stod(value, &pos);
  } catch (const std::exception&) {
    throw InputError("--area", "", "expected an area such as 1853.8mm2 or 0.0018538 (m^2), got '" + value + "'");
  }
  std::string unit = value.substr(pos);
  while (!unit.empty() && unit.front() == ' ') unit.erase(0, 1);
  double scale = 0;
  if (unit.empty() || unit == "m2" || unit == "m^2") scale = 1;
  else if (unit == "cm2" || unit == "cm^2") scale = 1e-4;
  else if (unit == "mm2" || unit == "mm^2") scale = 1e-6;
  else throw InputError("--area", "", "unknown area unit '" + unit + "' (allowed: m2, cm2, mm2, or a bare number in m^2)");
  if (!(v > 0)) throw InputError("--area", "", "the area must be > 0");
  return v * scale;
}
}  // namespace

Action registerCompare(CLI::App& app) {
  struct Opts {
    std::string freq = "79GHz", area, a1 = "23mm", a3 = "69.1mm", pol = "VV", outDir;
    double thetaStep = 1.0, phiStep = 1.0, thetaMin = 10.0, rangeDb = 5.0, raysPerLambda = 10.0;
    int maxBounces = 10;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "MilliSign Fig. 3: linear Van Atta array vs conventional vs elongated trihedral of the same surface area");
  cmd->add_option("--freq", o->freq, "Frequency (default 79GHz)");
  cmd->add_option("--area", o->area,
                  "Geometric surface area shared by the three targets: 1853.8mm2, 18.5cm2 or m^2 (default: the "
                  "elongated CR's face area)");
  cmd->add_option("--cr-a1", o->a1, "Elongated CR edges a1 = a2 (default 23mm)");
  cmd->add_option("--cr-a3", o->a3, "Elongated CR long edge a3 (default 69.1mm)");
  cmd->add_option("--theta-step", o->thetaStep, "Theta step in degrees over 0..90 (default 1)")->check(CLI::Range(0.01, 90.0));
  cmd->add_option("--phi-step", o->phiStep, "Phi step in degrees over -45..45 (default 1)")->check(CLI::Range(0.01, 90.0));
  cmd->add_option("--theta-min", o->thetaMin, "Peaks and theta ranges from this theta on, degrees (default 10)")
      ->check(CLI::Range(0.0, 90.0));
  cmd->add_option("--range-db", o->rangeDb, "Operating range: within this many dB of the peak (default 5)")
      ->check(CLI::Range(0.01, 100.0));
  cmd->add_option("--pol", o->pol, "Polarization of the maps (default VV: co-pol of the CRs and the x-polarised VAA)");
  cmd->add_option("--rays-per-lambda", o->raysPerLambda, "SBR ray density for the CRs (default 10)")
      ->check(CLI::Range(1.0, 100.0));
  cmd->add_option("--max-bounces", o->maxBounces, "SBR bounce limit (default 10)")->check(CLI::Range(1, 50));
  cmd->add_option("-o,--output", o->outDir, "Write the three maps (NAME.csv + NAME.json) into this folder");
  cmd->add_flag("--json", o->json, "Print the results as one JSON object on stdout");
  return [o]() {
    CompareOptions co;
    co.freq_hz = quantityFlag("--freq", o->freq, Quantity::Frequency);
    if (!(co.freq_hz > 0)) throw InputError("--freq", "", "the frequency must be > 0");
    if (!o->area.empty()) co.area_m2 = areaFlag(o->area);
    co.cr_a1 = quantityFlag("--cr-a1", o->a1, Quantity::Length);
    co.cr_a3 = quantityFlag("--cr-a3", o->a3, Quantity::Length);
    if (!(co.cr_a1 > 0)) throw InputError("--cr-a1", "", "the edge must be > 0");
    if (!(co.cr_a3 > 0)) throw InputError("--cr-a3", "", "the edge must be > 0");
    try {
      co.pol = parsePol(o->pol);
    } catch (const std::invalid_argument& e) {
      throw InputError("--pol", "", e.what());
    }
    co.theta_step_deg = o->thetaStep;
    co.phi_step_deg = o->phiStep;
    co.theta_min_deg = o->thetaMin;
    co.range_db = o->rangeDb;
    co.rays_per_lambda = o->raysPerLambda;
    co.max_bounces = o->maxBounces;
    if (!o->outDir.empty()) checkOutputFolder(o->outDir, "output folder");
    const Heartbeat heartbeat("compare");
    CompareResult r = runCompare(co);
    if (!o->outDir.empty()) {
      namespace fs = std::filesystem;
      std::error_code ec;
      fs::create_directories(o->outDir, ec);
      if (ec) throw InputError(o->outDir, "", "cannot create the output folder: " + ec.message());
      for (auto& t : r.targets) {
        t.map.meta.tool_version = kVersion;
        const std::string path = (fs::path(o->outDir) / (t.name + ".csv")).string();
        writeRcsMap(t.map, path);
        log::info("compare: " + t.name + " -> " + path);
      }
    }
    std::string table = compareTable(r);
    if (!table.empty() && table.back() == '\n') table.pop_back();
    log::info(table);  // human summary on stderr (silenced by -q)
    if (o->json) {
      Json targets = Json::array();
      for (const auto& t : r.targets)
        targets.push_back({{"name", t.name},
                           {"peak_dbsm", t.peak_dbsm},
                           {"peak_theta_deg", t.peak_theta_deg},
                           {"peak_phi_deg", t.peak_phi_deg},
                           {"theta_range_deg", {t.theta_range_deg[0], t.theta_range_deg[1]}},
                           {"phi_range_deg", {t.phi_range_deg[0], t.phi_range_deg[1]}}});
      printJson({{"freq_hz", r.freq_hz}, {"area_m2", r.area_m2}, {"targets", targets}});
    }
    return 0;
  };
}

}  // namespace tagforge::cli
