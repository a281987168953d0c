#pragma once
// The solver behind `tagforge rcs` and `tagforge.rcs` (Python): one place that turns a method
// name, a spec and the switches into a Solver, so the CLI and the module cannot drift apart.
//
// | field (RcsSolverRequest) | unit | default      | valid range |
// |--------------------------|------|--------------|-------------|
// | method                   | -    | "auto"       | auto (vaa for a vaa_tag / vaa_linear_tag spec, else sbr), sbr, po, vaa |
// | max_freq_hz              | Hz   | required     | > 0: the sweep's highest frequency (PO facets of lambda / 4 there) |
// | rays_per_lambda          | -    | 10           | [1, 100] (SBR, and the structural mode of vaa) |
// | max_bounces              | -    | 10           | [1, 50] |
// | bistatic                 | -    | Reciprocal   | Reciprocal, OneWay (SBR bistatic estimator, docs/em.md) |
// | max_rays                 | -    | 0            | 0: the SbrSolver default; else its setMaxRays |
// | modulator_state          | -    | "0"          | "0", "1", "modulated" (vaa only: (s0 - s1)/2, docs/em-vaa.md) |
// | structural               | -    | true         | vaa: add the metal's SBR solution (ports shorted) + the short-to-matched term |
// Checking the ranges of the numbers is the caller's (it names its own flags); what depends on
// the input (a vaa method without a Van Atta spec, a modulator state without the vaa method)
// is checked here and thrown as InputError naming `input_name` or `state_name`.
#include <memory>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "em/sbr.h"
#include "em/solver.h"
#include "em/vaa_line.h"
#include "geometry/mesh.h"
#include "geometry/spec.h"

namespace tagforge::em {

struct RcsSolverRequest {
  std::string method = "auto";
  double max_freq_hz = 0.0;
  double rays_per_lambda = 10.0;
  int max_bounces = 10;
  BistaticMode bistatic = BistaticMode::Reciprocal;
  double max_rays = 0.0;
  std::string modulator_state = "0";
  bool modulator_state_given = false;  // an explicit state on a non-vaa method is an error
  bool structural = true;
};

// The solvers of one request; `solver` is the one to sweep (it may refer to the others).
struct RcsSolverSet {
  std::string method;  // resolved: sbr, po or vaa
  bool rays = false;   // rays are traced (SBR, or the vaa structural mode)
  bool modulated = false;
  int state = 0;       // modulator state when not modulated
  std::unique_ptr<Solver> structural;
  std::vector<std::unique_ptr<VaaModeSolver>> states;
  std::unique_ptr<Solver> solver;
  // What the sidecar's `extra` records about the Van Atta switches (empty for sbr / po).
  Json sidecarExtra() const;
};

// The method a request runs: "auto" becomes vaa for a Van Atta spec, else sbr; throws InputError
// for an unknown name (naming "method") or vaa without a Van Atta spec (naming input_name, /type).
std::string resolveRcsMethod(const std::string& method, const geometry::Spec* spec, const std::string& input_name);

// spec: the input's spec, or nullptr for a mesh file. input_name / state_name: what the errors
// name (the input file; the flag or argument of the modulator state). The surface and the spec
// must outlive the returned set.
RcsSolverSet makeRcsSolver(const geometry::Mesh& surface, const geometry::Spec* spec, const RcsSolverRequest& request,
                           const std::string& input_name, const std::string& state_name);

}  // namespace tagforge::em
