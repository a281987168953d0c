#include "em/sweep.h"

#include <omp.h>

#include <atomic>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "core/parallel.h"
#include "core/units.h"

namespace tagforge::em {

SweepResult runSweep(const Solver& solver, const SweepSpec& spec, const std::function<void(size_t, size_t)>& progress) {
  TF_CHECK(!spec.freqs_hz.empty() && !spec.theta.empty() && !spec.phi.empty() && !spec.pols.empty());
  const auto t0 = std::chrono::steady_clock::now();
  SweepResult r;
  RcsMapMeta& m = r.map.meta;
  m.method = solver.method();
  m.frequencies_hz = spec.freqs_hz;
  // Degrees as the user wrote them: undo the deg -> rad -> deg round-off (15 not 14.999999999999998).
  auto deg = [](double rad) { return std::round(radToDeg(rad) * 1e9) / 1e9; };
  for (double t : spec.theta) m.theta_deg.push_back(deg(t));
  for (double p : spec.phi) m.phi_deg.push_back(deg(p));
  m.pols = spec.pols;
  if (spec.observer) {
    m.theta_s_deg = deg(spec.observer->theta);
    m.phi_s_deg = deg(spec.observer->phi);
  }
  r.map.allocate();
  const size_t nt = spec.theta.size(), np = spec.phi.size(), nDir = nt * np;
  std::vector<SolveStats> stats(nDir);
  std::atomic<size_t> done{0};
  const int threads = spec.threads > 0 ? spec.threads : omp_get_max_threads();
  // One direction per task; a single direction runs its own parallel loop instead.
  const bool outer = nDir > 1;
  ParallelErrors errors;
#pragma omp parallel for schedule(dynamic, 1) num_threads(outer ? threads : 1)
  for (size_t d = 0; d < nDir; ++d) {
    errors.run([&] {
      const size_t ti = d / np, pi = d % np;
      const auto amps = solver.solve({spec.theta[ti], spec.phi[pi]}, spec.observer, spec.freqs_hz, &stats[d]);
      for (size_t fi = 0; fi < spec.freqs_hz.size(); ++fi)
        for (size_t k = 0; k < spec.pols.size(); ++k) r.map.at(fi, ti, pi, k) = amps[fi][spec.pols[k]];
      const size_t n = ++done;
      if (progress && omp_get_thread_num() == 0) progress(n, nDir);
    });
  }
  errors.rethrow();
  for (const auto& s : stats) r.stats += s;
  r.directions = nDir;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.wall_time_s = r.seconds;
  if (progress) progress(nDir, nDir);
  return r;
}

}  // namespace tagforge::em
