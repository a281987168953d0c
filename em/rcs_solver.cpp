// makeRcsSolver: method resolution and solver assembly for `tagforge rcs` and tagforge.rcs (em/rcs_solver.h).
#include "em/rcs_solver.h"

#include <algorithm>

#include "core/error.h"
#include "core/units.h"
#include "em/po_solver.h"
#include "em/vaa_linear.h"
#include "em/vaa_model.h"

namespace tagforge::em {

Json RcsSolverSet::sidecarExtra() const {
  Json j = Json::object();
  if (method != "vaa") return j;
  if (modulated) {
    j["modulator_state"] = "modulated";
    j["modulated_return"] = "(s0 - s1) / 2";
  } else {
    j["modulator_state"] = state;
  }
  return j;
}

std::string resolveRcsMethod(const std::string& method, const geometry::Spec* spec, const std::string& input_name) {
  const bool vaa = spec && (std::holds_alternative<geometry::VaaTagParams>(spec->shape) ||
                            std::holds_alternative<geometry::VaaLinearTagParams>(spec->shape));
  const std::string m = method == "auto" ? (vaa ? "vaa" : "sbr") : method;
  if (m != "sbr" && m != "po" && m != "vaa")
    throw InputError("method", "", "expected auto, sbr, po or vaa, got \"" + method + "\"");
  if (m == "vaa" && !vaa)
    throw InputError(input_name, "/type",
                     "method vaa needs a vaa_tag spec or a vaa_linear_tag spec (the antenna mode comes from its pair table)");
  return m;
}

RcsSolverSet makeRcsSolver(const geometry::Mesh& surface, const geometry::Spec* spec, const RcsSolverRequest& rq,
                           const std::string& input_name, const std::string& state_name) {
  const auto* vaa = spec ? std::get_if<geometry::VaaTagParams>(&spec->shape) : nullptr;
  const auto* vaaLinear = spec ? std::get_if<geometry::VaaLinearTagParams>(&spec->shape) : nullptr;
  RcsSolverSet set;
  set.method = resolveRcsMethod(rq.method, spec, input_name);
  if (rq.modulator_state != "0" && rq.modulator_state != "1" && rq.modulator_state != "modulated")
    throw InputError(state_name, "", "expected 0, 1 or modulated, got \"" + rq.modulator_state + "\"");
  set.modulated = rq.modulator_state == "modulated";
  set.state = set.modulated ? 0 : rq.modulator_state == "1";
  if (rq.modulator_state_given && set.method != "vaa")
    throw InputError(state_name, "",
                     (set.modulated ? std::string("modulated") : "a modulator state") +
                         " needs the Van Atta model (a vaa_tag or vaa_linear_tag spec, method auto or vaa)");
  set.rays = set.method == "sbr" || (set.method == "vaa" && rq.structural && !set.modulated);

  if (set.method == "po") {
    TF_CHECK_GT(rq.max_freq_hz, 0.0);
    set.solver = std::make_unique<PoSolver>(surface, PoOptions{kSpeedOfLight / rq.max_freq_hz / 4, 0});
    return set;
  }
  if (set.method == "sbr" || set.rays) {
    SbrOptions so{rq.rays_per_lambda, rq.max_bounces, 0};
    so.bistatic = rq.bistatic;
    auto sbr = std::make_unique<SbrSolver>(surface, so);
    if (rq.max_rays > 0) sbr->setMaxRays(rq.max_rays);
    if (set.method == "sbr") {
      set.solver = std::move(sbr);
      return set;
    }
    set.structural = std::move(sbr);
  }
  // The modulated return needs no structural solver: the structural mode cancels in s0 - s1.
  const Solver* st = set.structural.get();
  auto vaaSolver = [&](int k) -> std::unique_ptr<VaaModeSolver> {
    if (vaaLinear) return std::make_unique<LinearVaaSolver>(linearVaaParams(*vaaLinear, k), st, spec->worldFromShape);
    VaaOptions vo;
    vo.modulator_state = k;
    return std::make_unique<VaaSolver>(*vaa, vo, st, spec->worldFromShape);
  };
  if (set.modulated) {
    set.states.push_back(vaaSolver(0));
    set.states.push_back(vaaSolver(1));
    set.solver = std::make_unique<ModulatedVaaSolver>(*set.states[0], *set.states[1]);
  } else {
    set.solver = vaaSolver(set.state);
  }
  return set;
}

}  // namespace tagforge::em
