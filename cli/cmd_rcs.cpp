// tagforge rcs INPUT --freq 79GHz[,...] --theta 0:90:1 --phi 0 [--pol VV,HH,VH,HV] [--method sbr|po]
//   [--rays-per-lambda 10] [--max-bounces 10] [--bistatic-theta T --bistatic-phi P]
//   [--bistatic-mode reciprocal|one-way] [--method vaa --modulator-state 0|1|modulated] [--units mm]
//   -o map.csv [--checkpoint-chunk N] [--json]
// Streams through a checkpoint map.csv.ckpt (em/sweep.h sweepToFile): killed and rerun with the
// same arguments it resumes; under `mpirun -np N` (or `srun`) the directions are split across
// the ranks and rank 0 writes the same files a single process writes (docs/scale.md).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <variant>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/output_path.h"
#include "core/progress.h"
#include "cli/input.h"
#include "cli/json_out.h"
#include "core/checkpoint.h"
#include "cli/limits.h"
#include "core/log.h"
#include "core/mpi.h"
#include "core/sha256.h"
#include "em/rcs_solver.h"
#include "em/sweep.h"
#include "tagforge/version.h"

namespace tagforge::cli {

using namespace tagforge::em;

namespace {
std::vector<double> listFlag(const std::string& flag, const std::string& value, Quantity q) {
  try {
    return parseValueList(value, q);
  } catch (const std::invalid_argument& e) {
    throw InputError(flag, "", e.what());
  }
}

// A map axis (--freq, --theta, --phi) in any order (em::orderAxis): the map is computed and
// written in ascending order when the list given is not monotonic, and a note says so.
std::vector<double> axisFlag(const std::string& flag, const std::string& value, Quantity q) {
  std::vector<double> v = listFlag(flag, value, q);
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) throw InputError(flag, "", "element " + std::to_string(i) + " is not finite");
  OrderedAxis a = orderAxis(std::move(v));
  if (a.reordered)
    log::info(flag + ": the values given are not in order; the map is computed and written in ascending order" +
              (a.dropped ? " (" + std::to_string(a.dropped) + " repeated value(s) dropped)" : ""));
  return std::move(a.values);
}
}  // namespace

Action registerRcs(CLI::App& app) {
  struct Opts {
    std::string input, output, freq, theta, phi = "0", pol = "VV,HH,VH,HV", method = "auto", units = "m";
    std::string bistaticTheta, bistaticPhi, bistaticMode = "reciprocal";
    double raysPerLambda = 10.0;
    double maxRays = kDefaultMaxRays, maxFacets = kDefaultMaxFacets, maxDirections = kDefaultMaxDirections;  // [hardening] cli/limits.h
    int maxBounces = 10;
    std::string modulatorState = "0";
    size_t checkpointChunk = 0;
    bool noStructural = false;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand("rcs", "Monostatic or bistatic RCS map of a spec or mesh (SBR or PO) into CSV + JSON sidecar");
  cmd->add_option("INPUT", o->input, "Tag spec (.json) or any mesh file assimp reads")->required();
  cmd->add_option("-o,--output", o->output, "Output map NAME.csv (sidecar NAME.json beside it)")->required();
  cmd->add_option("--freq", o->freq, "Frequencies: 79GHz, 77GHz,79GHz or 76GHz:81GHz:0.5GHz")->required();
  cmd->add_option("--theta", o->theta, "Theta grid in degrees: 45 or 0:90:1 (start:stop:step)")->required();
  cmd->add_option("--phi", o->phi, "Phi grid in degrees (default 0)");
  cmd->add_option("--pol", o->pol, "Polarizations (receive, transmit): VV,HH,VH,HV");
  cmd->add_option("--method", o->method,
                  "auto (default: vaa for a vaa_tag or vaa_linear_tag spec, else sbr), sbr (multi-bounce), po (single bounce), "
                  "vaa (Van Atta antenna mode + matched structural mode: SBR of the metal, ports shorted, "
                  "plus the elements' self term; docs/em-vaa.md)")
      ->check(CLI::IsMember({"auto", "sbr", "po", "vaa"}));
  CLI::Option* stateOpt = cmd->add_option("--modulator-state", o->modulatorState,
                  "Van Atta modulator: 0 or 1 (the FSK switch's state; default 0), or modulated: the modulated return "
                  "(s0 - s1) / 2 that an FSK reader demodulates (the structural mode cancels; docs/em-vaa.md)")
      ->check(CLI::IsMember({"0", "1", "modulated"}));
  cmd->add_flag("--no-structural", o->noStructural, "Van Atta: antenna mode only, without the structural mode (the metal's SBR solution and "
                "the short-to-matched self term)");
  cmd->add_option("--rays-per-lambda", o->raysPerLambda, "SBR ray density at the highest frequency (default 10)")
      ->check(CLI::Range(1.0, 100.0));
  cmd->add_option("--max-bounces", o->maxBounces, "SBR bounce limit (default 10)")->check(CLI::Range(1, 50));
  cmd->add_option("--bistatic-theta", o->bistaticTheta, "Receiver theta in degrees (bistatic)");
  cmd->add_option("--bistatic-phi", o->bistaticPhi, "Receiver phi in degrees (bistatic)");
  cmd->add_option("--bistatic-mode", o->bistaticMode,
                  "SBR bistatic estimator: reciprocal (default: mean of the traces launched from the radar and "
                  "from the receiver, 2x rays) or one-way (the radar's trace alone)")
      ->check(CLI::IsMember({"reciprocal", "one-way"}));
  cmd->add_option("--max-rays", o->maxRays, "SBR: refuse a direction whose ray grid exceeds this (default 5e8)")
      ->check(CLI::Range(1.0, 4e9));
  cmd->add_option("--max-facets", o->maxFacets, "PO: refuse meshes that split into more facets (default 5e7)")
      ->check(CLI::Range(1.0, 1e10));
  cmd->add_option("--max-directions", o->maxDirections, "Refuse sweeps with more theta x phi directions (default 1e6)")
      ->check(CLI::Range(1.0, 1e12));
  CLI::Option* unitsOpt = cmd->add_option("--in-units,--units", o->units, "Length unit of an input mesh file: mm, cm, m, in (default m)");
  cmd->add_option("--checkpoint-chunk", o->checkpointChunk,
                  "Directions per checkpoint chunk (default 0: automatic, about 2 s of work)");
  cmd->add_flag("--json", o->json, "Print the samples and a summary as one JSON object on stdout");
  return [o, unitsOpt, stateOpt]() {
    const mpi::Session mpiSession;  // `mpirun -np N tagforge rcs ...` splits the directions
    const auto freqs = axisFlag("--freq", o->freq, Quantity::Frequency);
    for (double f : freqs) {
      if (!(f > 0)) throw InputError("--freq", "", "frequencies must be > 0");
      // A bare number is Hz (CONVENTIONS.md): `--freq 79` meant 79 GHz, not 79 Hz.
      if (f < 1e6)
        throw InputError("--freq", "", formatQuantity(f, Quantity::Frequency) +
                                           " is below 1 MHz: a bare number is Hz; give the unit, e.g. --freq 79GHz");
    }
    SweepSpec spec;
    spec.freqs_hz = freqs;
    spec.theta = axisFlag("--theta", o->theta, Quantity::Angle);
    spec.phi = axisFlag("--phi", o->phi, Quantity::Angle);
    for (double t : spec.theta)
      if (t < 0 || t > kPi + 1e-12) throw InputError("--theta", "", "theta must lie in [0, 180] deg");
    checkDirectionCount(spec.theta.size(), spec.phi.size(), o->maxDirections);
    spec.pols.clear();
    size_t start = 0;
    for (size_t i = 0; i <= o->pol.size(); ++i)
      if (i == o->pol.size() || o->pol[i] == ',') {
        try {
          spec.pols.push_back(parsePol(o->pol.substr(start, i - start)));
        } catch (const std::invalid_argument& e) {
          throw InputError("--pol", "", e.what());
        }
        start = i + 1;
      }
    if (o->bistaticTheta.empty() != o->bistaticPhi.empty())
      throw InputError("--bistatic-theta", "", "give both --bistatic-theta and --bistatic-phi, or neither");
    if (!o->bistaticTheta.empty()) {
      const auto t = listFlag("--bistatic-theta", o->bistaticTheta, Quantity::Angle);
      const auto p = listFlag("--bistatic-phi", o->bistaticPhi, Quantity::Angle);
      if (t.size() != 1 || p.size() != 1) throw InputError("--bistatic-theta", "", "one receiver direction");
      spec.observer = Direction{t[0], p[0]};
    }
    if (o->output.size() < 5 || o->output.substr(o->output.size() - 4) != ".csv")
      throw InputError(o->output, "", "the map must be written to a .csv file");
    checkOutputFile(o->output, "map", {o->input});
    checkOutputFile(sidecarPath(o->output), "map sidecar", {o->input});
    const std::string inUnits = defaultUnitsFor(o->input, o->units, unitsOpt->count() > 0);
    const double scale = unitsFlag("--units", inUnits);
    Input in = loadInput(o->input, scale);
    const double fmax = *std::max_element(freqs.begin(), freqs.end());
    warnIfImplausiblyLarge(o->input, in.surface, fmax, o->raysPerLambda);
    RcsSolverRequest rq;
    rq.method = o->method;
    rq.max_freq_hz = fmax;
    rq.rays_per_lambda = o->raysPerLambda;
    rq.max_bounces = o->maxBounces;
    rq.bistatic = o->bistaticMode == "one-way" ? BistaticMode::OneWay : BistaticMode::Reciprocal;
    rq.max_rays = o->maxRays;
    rq.modulator_state = o->modulatorState;
    rq.modulator_state_given = stateOpt->count() > 0;
    rq.structural = !o->noStructural;
    // The PO facet limit is checked before the PO solver subdivides the mesh.
    if (resolveRcsMethod(o->method, in.spec ? &*in.spec : nullptr, o->input) == "po")
      checkPoFacetCount(in.surface, 299792458.0 / fmax / 4, o->maxFacets);
    const RcsSolverSet solvers = makeRcsSolver(in.surface, in.spec ? &*in.spec : nullptr, rq, o->input, "--modulator-state");
    const std::string& method = solvers.method;
    if (solvers.modulated && o->noStructural)
      log::info("rcs: --no-structural has no effect with --modulator-state modulated (the structural mode cancels in s0 - s1)");
    const Solver& solver = *solvers.solver;
    if (method == "po" && in.spec &&
        (std::holds_alternative<geometry::DihedralParams>(in.spec->shape) ||
         std::holds_alternative<geometry::TrihedralParams>(in.spec->shape) ||
         std::holds_alternative<geometry::CrArrayParams>(in.spec->shape)))
      log::warn("rcs: --method po is single bounce: a corner reflector's double / triple-bounce return is missing "
                "(expect tens of dB below SBR at its peak); use --method sbr (the default for this spec)");
    ProgressReporter reporter("rcs", "directions");
    auto progress = [&reporter](size_t done, size_t total) { reporter(done, total); };
    RcsMapMeta m;
    m.tool_version = kVersion;
    m.input = o->input;
    m.input_sha256 = sha256FileHex(o->input);
    if (!in.spec) m.input_units = inUnits;  // a mesh file's unit (a spec carries its own units)
    const bool rays = solvers.rays;
    m.rays_per_lambda = rays ? o->raysPerLambda : 0.0;
    m.max_bounces = rays ? o->maxBounces : 1;
    m.extra.update(solvers.sidecarExtra());
    if (rays && spec.observer) m.extra["bistatic_mode"] = o->bistaticMode;
    m.extra["triangles"] = in.surface.numTriangles();
    // What the results depend on (the grid is added by sweepToFile): a checkpoint of other
    // arguments or another input is not reused.
    Json key = {{"tool_version", kVersion}, {"input_sha256", m.input_sha256}, {"scale", scale},
                {"method", method}, {"rays_per_lambda", o->raysPerLambda}, {"max_bounces", o->maxBounces},
                {"modulator_state", solvers.modulated ? Json("modulated") : Json(solvers.state)}, {"no_structural", o->noStructural},
                {"sidecar_extra", m.extra}};
    // The Van Atta structural mode became the matched one (SBR + short-to-matched self term):
    // checkpoints of the older plain sum are not reused.
    if (method == "vaa") key["vaa_structural"] = o->noStructural ? "off" : "matched";
    // The linear solver adopted the planar physics (exact pair network, phase reference): its
    // earlier checkpoints are not reused either.
    if (method == "vaa" && std::holds_alternative<geometry::VaaLinearTagParams>(in.spec->shape))
      key["vaa_linear_model"] = "pair-network";
    FileSweepOptions fo;
    fo.csv_path = o->output;
    fo.fingerprint = sha256Hex(key.dump());
    fo.chunk = o->checkpointChunk;
    const FileSweepResult r = sweepToFile(solver, spec, m, fo, progress);
    if (!mpi::isRoot()) return 0;
    if (r.restarted) log::warn("rcs: the checkpoint did not match these arguments; all directions recomputed");
    if (r.reused > 0)
      log::info("rcs: resumed from " + checkpointPath(o->output) + ": " + std::to_string(r.reused) + " of " +
                std::to_string(r.directions) + " directions reused, " + std::to_string(r.computed) + " computed");
    log::info("rcs: " + std::to_string(r.directions) + (r.directions == 1 ? " direction" : " directions") +
              (mpi::size() > 1 ? " on " + std::to_string(mpi::size()) + " MPI ranks" : std::string()) + ", " +
              std::to_string(r.stats.rays) + (method == "po" ? " facets integrated" : " rays traced") + ", " +
              std::to_string(r.seconds) + " s -> " + o->output);
    if (o->json) {
      // The samples come back from the file just written (the sweep itself never holds the map).
      const RcsMap map = readRcsMap(o->output);
      const RcsMapMeta& mm = map.meta;
      Json samples = Json::array();
      for (size_t fi = 0; fi < mm.frequencies_hz.size(); ++fi)
        for (size_t ti = 0; ti < mm.theta_deg.size(); ++ti)
          for (size_t pi = 0; pi < mm.phi_deg.size(); ++pi)
            for (size_t k = 0; k < mm.pols.size(); ++k) {
              const Complex s = map.at(fi, ti, pi, k);
              const double sig = std::norm(s);
              samples.push_back({{"freq_hz", mm.frequencies_hz[fi]}, {"theta_deg", mm.theta_deg[ti]},
                                 {"phi_deg", mm.phi_deg[pi]}, {"pol", polName(mm.pols[k])}, {"rcs_m2", sig},
                                 {"rcs_dbsm", sig > 0 ? std::max(10 * std::log10(sig), -300.0) : -300.0}, {"s_re", s.real()},
                                 {"s_im", s.imag()}});
            }
      printJson({{"samples", samples}, {"directions", r.directions}, {"directions_computed", r.computed},
                 {"directions_reused", r.reused}, {"mpi_ranks", mpi::size()}, {"rays", r.stats.rays},
                 {"seconds", r.seconds}, {"method", mm.method}, {"output", o->output}});
    }
    return 0;
  };
}

}  // namespace tagforge::cli
