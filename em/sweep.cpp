#include "em/sweep.h"

#include <omp.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "core/checkpoint.h"
#include "core/error.h"
#include "core/mpi.h"
#include "core/sha256.h"
#include "core/parallel.h"
#include "core/units.h"

namespace tagforge::em {

namespace {

// Method, grids and polarizations of the map a sweep writes.
void fillGridMeta(const Solver& solver, const SweepSpec& spec, RcsMapMeta& m) {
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
}

}  // namespace

SweepResult runSweep(const Solver& solver, const SweepSpec& spec, const std::function<void(size_t, size_t)>& progress) {
  TF_CHECK(!spec.freqs_hz.empty() && !spec.theta.empty() && !spec.phi.empty() && !spec.pols.empty());
  const auto t0 = std::chrono::steady_clock::now();
  SweepResult r;
  RcsMapMeta& m = r.map.meta;
  fillGridMeta(solver, spec, m);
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

FileSweepResult sweepToFile(const Solver& solver, const SweepSpec& spec, RcsMapMeta meta, const FileSweepOptions& options,
                            const std::function<void(size_t, size_t)>& progress) {
  TF_CHECK(!spec.freqs_hz.empty() && !spec.theta.empty() && !spec.phi.empty() && !spec.pols.empty());
  const auto t0 = std::chrono::steady_clock::now();
  fillGridMeta(solver, spec, meta);
  const size_t nf = spec.freqs_hz.size(), npol = spec.pols.size(), np = spec.phi.size();
  const size_t nDir = spec.theta.size() * np;

  // The checkpoint belongs to these arguments and this grid only (bit patterns, not rounded text).
  std::string key = "rcs-sweep 1\n" + options.fingerprint + "\n" + meta.method + "\n";
  auto addAll = [&key](const std::vector<double>& v) {
    for (double x : v) appendF64(key, x);
    key += '|';
  };
  addAll(spec.freqs_hz);
  addAll(spec.theta);
  addAll(spec.phi);
  for (Pol p : spec.pols) key += polName(p);
  if (spec.observer) addAll({spec.observer->theta, spec.observer->phi});

  ChunkedRunSpec run;
  run.checkpoint_path = checkpointPath(options.csv_path);
  run.kind = "rcs-sweep";
  run.fingerprint = sha256Hex(key);
  run.total = nDir;
  run.chunk = options.chunk;
  const int threads = spec.threads > 0 ? spec.threads : omp_get_max_threads();
  const bool outer = nDir > 1;  // a single direction runs its own parallel loop instead
  // Payload per direction: nf x npol amplitudes (re, im), then the solve statistics.
  auto compute = [&](const std::vector<size_t>& dirs) {
    std::vector<std::string> out(dirs.size());
    ParallelErrors errors;
#pragma omp parallel for schedule(dynamic, 1) num_threads(outer ? threads : 1)
    for (size_t j = 0; j < dirs.size(); ++j) {
      errors.run([&] {
        const size_t d = dirs[j], ti = d / np, pi = d % np;
        SolveStats st;
        const auto amps = solver.solve({spec.theta[ti], spec.phi[pi]}, spec.observer, spec.freqs_hz, &st);
        std::string& p = out[j];
        p.reserve(nf * npol * 16 + 24);
        for (size_t fi = 0; fi < nf; ++fi)
          for (size_t k = 0; k < npol; ++k) {
            const Complex s = amps[fi][spec.pols[k]];
            appendF64(p, s.real());
            appendF64(p, s.imag());
          }
        appendU64(p, st.rays);
        appendU64(p, st.ray_bounces);
        appendU64(p, st.occlusion_rays);
      });
    }
    errors.rethrow();
    return out;
  };
  const ChunkedRunResult cr = runChunked(run, compute, progress);

  FileSweepResult r;
  r.directions = nDir;
  r.reused = cr.reused;
  r.computed = cr.computed;
  r.restarted = cr.restarted;
  if (!mpi::isRoot()) {
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }
  CheckpointReader reader(run.checkpoint_path, nDir);
  const size_t amplitudeBytes = nf * npol * 16;
  for (size_t d = 0; d < nDir; ++d) {  // statistics first: the sidecar carries them
    const std::string& p = reader.next();
    TF_CHECK_EQ(p.size(), amplitudeBytes + 24);
    size_t pos = amplitudeBytes;
    r.stats.rays += readU64(p, pos);
    r.stats.ray_bounces += readU64(p, pos);
    r.stats.occlusion_rays += readU64(p, pos);
  }
  meta.extra.update(Json{{"rays", r.stats.rays}, {"ray_bounces", r.stats.ray_bounces},
                         {"occlusion_rays", r.stats.occlusion_rays}, {"directions", nDir}});
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  meta.wall_time_s = r.seconds;
  writeRcsMapStreamed(
      meta,
      [&](size_t fi, size_t dir, Complex* out) {
        if (dir == 0) reader.rewind();  // one pass over the checkpoint per frequency
        const std::string& p = reader.next();
        size_t pos = fi * npol * 16;
        for (size_t k = 0; k < npol; ++k) {
          const double re = readF64(p, pos);
          out[k] = Complex(re, readF64(p, pos));
        }
      },
      options.csv_path);
  std::error_code ec;
  std::filesystem::remove(run.checkpoint_path, ec);
  return r;
}

}  // namespace tagforge::em
