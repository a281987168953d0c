// tagforge calibrate (--table TABLE.json|.csv | --captures MANIFEST.json) --fit LIST -o PROFILE.json
//   [--radar BASE.json] [--tag SPEC.json] [--snr-metric link_budget|readout] [--frames M] [--seed S]
//   [--engine slant|fsk] [--rays-per-lambda 10] [--max-iterations 50] [--json]
// Fits radar-profile parameters named by JSON pointer (--fit /losses=0dB:0dB:30dB,/noise_figure=15dB)
// to a measurement table or to captures of a known tag at known poses (readout/calibrate/calibrate.h,
// docs/calibrate.md) and writes the profile with the fitted values, readable by `readout slant
// --radar`, `design --radar` and `check --radar`. The base profile: --radar, else the input's
// "radar", else {"preset": "ti-iwr1443"} (fsk, --engine fsk or "engine": "fsk": the scenario's radar).
// --json prints {"output", "model", "parameters": [{"pointer", "unit", "initial", "value", "sigma",
// "at_bound", "json"}], "covariance", "correlation", "identifiable", "null_direction"?, "chi2", "dof",
// "reduced_chi2", "covariance_scaled", "iterations", "evaluations", "converged", "termination",
// "residuals": [{"where", "kind", "pose", "measured", "predicted", "sigma", "normalized"}]}.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "cli/json_out.h"
#include "core/atomic_file.h"
#include "core/log.h"
#include "readout/calibrate/calibrate.h"

namespace tagforge::cli {

Action registerCalibrate(CLI::App& app) {
  struct Opts {
    std::string table, captures, fitList, output, radar, tag, snrMetric, engine;
    int frames = 0, maxIterations = 50;
    double raysPerLambda = 0.0;
    uint64_t seed = 0;
    bool json = false, seedGiven = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand("calibrate", "Fit radar-profile parameters to measurements of a known tag (table or captures)");
  cmd->add_option("--table", o->table, "Measurement table: JSON or CSV (pose and measured SNR / detection rate / errors)");
  cmd->add_option("--captures", o->captures, "Capture manifest JSON: captures of the tag at known poses (TI DCA1000 + .cfg, neutral .npy)");
  cmd->add_option("--fit", o->fitList, "Parameters: POINTER[=INIT][:LO:HI[:STEP]],... e.g. /losses=0dB:0dB:30dB")->required();
  cmd->add_option("-o,--output", o->output, "Radar profile JSON to write (the base profile with the fitted values)")->required();
  cmd->add_option("--radar", o->radar, "Base radar profile JSON (default: the input's \"radar\", else {\"preset\": \"ti-iwr1443\"})");
  cmd->add_option("--engine", o->engine, "slant (default; TI / neutral captures) or fsk (tinyrad profiles, TinyRad captures; --tag is then the scenario)");
  cmd->add_option("--tag", o->tag, "The measured tag's cr_array_tag spec (a CSV table needs it; overrides the input's \"tag\")");
  cmd->add_option("--snr-metric", o->snrMetric, "link_budget (per-bit P_r G_p / (N L), default for tables) or readout (coding-peak SNR)");
  cmd->add_option("--frames", o->frames, "Monte-Carlo frames per model evaluation (default 16)")->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", o->seed, "Model noise seed (common random numbers; default 1)")->each([o](const std::string&) { o->seedGiven = true; });
  cmd->add_option("--rays-per-lambda", o->raysPerLambda, "SBR density for the CR unit (default: the input's model.rays_per_lambda, else 10)")->check(CLI::Range(1.0, 100.0));
  cmd->add_option("--max-iterations", o->maxIterations, "Levenberg-Marquardt iterations (default 50)")->check(CLI::Range(1, 10000));
  cmd->add_flag("--json", o->json, "Print the fit as one JSON object on stdout");
  return [o]() {
    namespace fs = std::filesystem;
    namespace cal = readout::calibrate;
    if (o->table.empty() == o->captures.empty()) throw InputError("--table/--captures", "", "give exactly one of --table and --captures");
    const fs::path dir = fs::path(o->output).parent_path();
    if (!dir.empty() && !fs::is_directory(dir)) throw InputError(o->output, "", "the folder for the profile does not exist");
    cal::TableOptions topt;
    topt.tag = o->tag;
    if (!o->snrMetric.empty()) topt.snr_metric = o->snrMetric;
    if (o->frames > 0) topt.frames = o->frames;
    if (o->seedGiven) topt.seed = o->seed;
    if (o->raysPerLambda > 0) topt.rays_per_lambda = o->raysPerLambda;
    if (!o->engine.empty()) {
      if (o->engine == "slant") topt.engine = cal::Engine::Slant;
      else if (o->engine == "fsk") topt.engine = cal::Engine::Fsk;
      else throw InputError("--engine", "", "expected slant or fsk, got \"" + o->engine + "\"");
      topt.engine_given = true;
    }
    // The engine of a JSON input (for checking --radar with the right parser before the data set loads).
    bool fsk = topt.engine == cal::Engine::Fsk;
    const std::string input = o->table.empty() ? o->captures : o->table;
    if (!topt.engine_given && fs::path(input).extension() == ".json" && fs::exists(input)) {
      const Json in = loadJsonFile(input);
      fsk = in.is_object() && in.contains("engine") && in["engine"] == "fsk";
    }
    std::optional<Json> cliRadar;
    if (!o->radar.empty()) cliRadar = loadJsonFile(o->radar);
    // The base profile must parse, with its own file in the messages; the maximum range per engine.
    auto maxRange = [&](const Json& prof, const std::string& file, bool isFsk) {
      ObjectReader rr(prof, file, "");
      if (isFsk) {
        const double m = readout::parseFskRadar(rr).maxRange();
        rr.finish();
        return m;
      }
      return readout::parseRadar(rr).maxUnaliasedRange();
    };
    if (cliRadar) (void)maxRange(*cliRadar, o->radar, fsk);
    const cal::Dataset d = o->table.empty() ? cal::loadManifest(o->captures, topt, cliRadar) : cal::loadTable(o->table, topt);
    const bool dfsk = d.engine == cal::Engine::Fsk;
    const Json profile = cliRadar ? *cliRadar : d.radar ? *d.radar : Json{{"preset", "ti-iwr1443"}};
    const std::string profileFile = cliRadar ? o->radar : d.radar ? d.file + ": /radar" : "the ti-iwr1443 preset";
    const double rmax = maxRange(profile, profileFile, dfsk);
    for (const auto& m : d.rows)
      if (!m.radar_for && m.pose.r_m >= rmax)
        throw InputError(m.where, "", "the pose's range " + std::to_string(m.pose.r_m) + " m lies beyond the radar's " +
                                          (dfsk ? "maximum" : "unaliased") + " range (" + std::to_string(rmax) + " m): no readout there");
    const std::vector<cal::FitParameter> params =
        cal::parseFitList(o->fitList, profile, cal::usesMonteCarlo(d) ? cal::kMonteCarloStepFraction : cal::kLinkStepFraction);
    const auto model = cal::makeModel(d, profile);
    cal::FitOptions fo;
    fo.max_iterations = o->maxIterations;
    const cal::FitResult res = cal::fit(d, *model, profile, params, fo);
    writeFileAtomic(o->output, res.profile.dump(2) + "\n");

    std::string text = "calibrate: " + std::to_string(d.observationCount()) + " observations at " + std::to_string(d.rows.size()) +
                       " poses; model: " + model->describe() + "\n";
    char buf[512];
    for (const auto& p : res.params) {
      std::snprintf(buf, sizeof buf, "  %-28s %12.6g %s +- %.3g%s (start %.6g)\n", p.pointer.c_str(), p.value, p.unit.c_str(), p.sigma,
                    p.at_bound ? " AT BOUND" : "", p.initial);
      text += buf;
    }
    std::snprintf(buf, sizeof buf, "  chi^2 = %.4g over %d degrees of freedom (reduced %.3g)%s; %d iterations, %d model evaluations; %s\n",
                  res.chi2, res.dof, res.reduced_chi2, res.covariance_scaled ? ", covariance scaled by the reduced chi^2" : "",
                  res.iterations, res.evaluations, res.converged ? "converged" : ("not converged: " + res.termination).c_str());
    text += buf;
    for (const auto& r : res.residuals) {
      std::snprintf(buf, sizeof buf, "  %-16s at (%.4g m, %.4g, %.4g deg): measured %.5g, model %.5g, sigma %.3g, (model - measured)/sigma %+.3g\n",
                    r.kind.c_str(), r.pose.r_m, radToDeg(r.pose.theta), radToDeg(r.pose.phi), r.measured, r.predicted, r.sigma, r.normalized);
      text += buf;
    }
    text += "  wrote " + o->output;
    log::info(text);
    if (!res.identifiable) {
      std::string dirText;
      for (size_t j = 0; j < params.size(); ++j) {
        std::snprintf(buf, sizeof buf, "%s%+.3f %s", j ? ", " : "", res.null_direction[j], params[j].pointer.c_str());
        dirText += buf;
      }
      log::warn("calibrate: the measurements do not determine every parameter: the combination (" + dirText +
                ") is free (rank-deficient Jacobian); uncertainties are not given. Fit fewer parameters or add measurements that separate them.");
    }
    if (o->json) {
      Json j = cal::fitResultJson(res);
      j["output"] = o->output;
      j["model"] = model->describe();
      printJson(j);
    }
    return 0;
  };
}

}  // namespace tagforge::cli
