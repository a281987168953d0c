// tagforge readout sar SCENARIO.json [--grid ...] [--trials N] [--seed S] [--image FILE.csv] [--json]
// SAR positioning of UHF-RFID tags from a flying reader; see readout/sar/sar.h and docs/readout-sar.md.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/output_path.h"
#include "cli/json_out.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/log.h"
#include "readout/sar/sar.h"

namespace tagforge::cli {

namespace {

Json numOrNull(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json vecJson(const Eigen::Vector3d& v, int dims) {
  Json a = Json::array();
  for (int i = 0; i < dims; ++i) a.push_back(numOrNull(v[i]));
  return a;
}

}  // namespace

SubAction addSarSubcommand(CLI::App* readout) {
  struct Opts {
    std::string scenario, grid, image;
    int trials = 1;
    uint64_t seed = 1;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sar = readout->add_subcommand("sar", "SAR positioning of passive UHF-RFID tags from a flying reader (drone + GNSS)");
  sar->add_option("SCENARIO", o->scenario, "Scenario JSON (readout/sar/sar.h): trajectory, tags, errors, grid")->required();
  sar->add_option("--grid", o->grid, "Hypothesis box X0:X1:DX,Y0:Y1:DY[,Z0:Z1:DZ] (m; absolute; replaces the scenario's grid)");
  CLI::Option* trials = sar->add_option("--trials", o->trials, "Monte Carlo trials (default: the scenario's, else 1)")->check(CLI::Range(1, 100000));
  CLI::Option* seed = sar->add_option("--seed", o->seed, "Seed of the trajectory draws and errors (default: the scenario's, else 1)");
  sar->add_option("--image", o->image, "Write the matching function of tag 0 (trial 0) as CSV x_m,y_m[,z_m],c");
  sar->add_flag("--json", o->json, "Print the results as one JSON object on stdout");
  return {sar, [o, trials, seed]() {
            readout::SarScenario s = readout::loadSarScenario(o->scenario);
            if (!o->grid.empty()) s.grid = readout::parseSarGridOption(o->grid);
            if (!o->image.empty()) checkOutputFile(o->image, "image", {o->scenario});
            const int nTrials = trials->count() ? o->trials : s.trials;
            const uint64_t sd = seed->count() ? o->seed : s.seed;
            const readout::SarRunResult r = readout::runSarScenario(s, nTrials, sd, !o->image.empty());
            bool fail = false;
            for (const auto& t : r.tags)
              if (!t.localized || (s.max_error_m && !(t.error_m <= *s.max_error_m))) fail = true;
            char buf[320];
            std::snprintf(buf, sizeof buf,
                          "readout sar %s: %zu tags x %d trials, %d-D search; error mean %.2f cm, std %.2f cm, max %.2f cm; "
                          "%.3g s (%.3g matching evaluations)%s",
                          o->scenario.c_str(), r.tags.size(), r.trials, r.dims, r.mean_error_m * 100, r.std_error_m * 100,
                          r.max_error_m * 100, r.seconds, double(r.evaluations),
                          fail ? (s.max_error_m ? "; a tag exceeds max_error" : "; a tag was not localized") : "");
            log::info(buf);
            if (!o->image.empty()) writeFileAtomic(o->image, readout::sarImageCsv(r.image_box, r.image));
            if (o->json) {
              Json tags = Json::array();
              for (const auto& t : r.tags)
                tags.push_back({{"estimate_m", vecJson(t.estimate, r.dims)},
                                {"truth_m", vecJson(t.truth, 3)},
                                {"error_m", numOrNull(t.error_m)},
                                {"peak", t.peak},
                                {"w_maj_m", t.w_maj},
                                {"w_min_m", t.w_min},
                                {"w_x_m", t.w_x},
                                {"w_y_m", t.w_y},
                                {"sidelobe", t.sidelobe},
                                {"pslr", numOrNull(t.pslr)},
                                {"readings", t.readings}});
              printJson({{"tags", tags},
                         {"mean_error_m", numOrNull(r.mean_error_m)},
                         {"std_error_m", numOrNull(r.std_error_m)},
                         {"max_error_m", numOrNull(r.max_error_m)},
                         {"seconds", r.seconds},
                         {"trials", r.trials},
                         {"evaluations", r.evaluations},
                         {"sampling_limit_m", r.sampling_limit_m},
                         {"sampling_violations", r.sampling_violations},
                         {"max_step_m", r.max_step_m}});
            }
            return fail ? 1 : 0;
          }};
}

}  // namespace tagforge::cli
