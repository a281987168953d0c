#pragma once
// Direction x frequency x polarization sweeps into an RcsMap. Directions run in parallel
// (OpenMP, dynamic schedule); each direction's result is computed by one solve() call whose
// internal sums have a fixed order, so maps are identical for any thread count.
#include <functional>
#include <optional>
#include <vector>

#include "em/rcs_map.h"
#include "em/solver.h"

namespace tagforge::em {

struct SweepSpec {
  std::vector<double> freqs_hz;
  std::vector<double> theta;  // rad (radar / incidence directions)
  std::vector<double> phi;    // rad
  std::vector<Pol> pols = {Pol::VV, Pol::HH, Pol::VH, Pol::HV};
  std::optional<Direction> observer;  // bistatic receiver; nullopt = monostatic
  int threads = 0;                    // 0 = all OpenMP threads
};

struct SweepResult {
  RcsMap map;
  SolveStats stats;
  size_t directions = 0;
  double seconds = 0.0;
};

// progress(done, total) is called from the calling thread's parallel region; keep it cheap.
SweepResult runSweep(const Solver& solver, const SweepSpec& spec,
                     const std::function<void(size_t, size_t)>& progress = {});

}  // namespace tagforge::em
