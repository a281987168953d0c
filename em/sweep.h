#pragma once
// Direction x frequency x polarization sweeps into an RcsMap. Directions run in parallel
// (OpenMP, dynamic schedule); each direction's result is computed by one solve() call whose
// internal sums have a fixed order, so maps are identical for any thread count.
#include <functional>
#include <optional>
#include <string>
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

// The same sweep streamed into CSV_PATH + its sidecar (writeRcsMapStreamed) through a checkpoint
// beside it (CSV_PATH.ckpt, core/checkpoint.h), for sweeps that outgrow memory, a machine or a
// job's time limit:
//  * directions run in chunks in direction order; each chunk is split across the MPI ranks
//    (interleaved), its directions run in parallel (OpenMP) on each rank, rank 0 gathers them and
//    appends them to the checkpoint (flushed per chunk). Memory holds one chunk, never the map.
//  * rerun after a kill with the same arguments (same fingerprint, input and grid) it reuses the
//    finished directions; a checkpoint of other arguments is replaced (with a warning).
//  * at the end rank 0 writes the map from the checkpoint (temporary files renamed into place:
//    the output stays atomic) and removes the checkpoint. The files are byte-for-byte those of
//    runSweep + writeRcsMap for any rank count, thread count and interruption history, except
//    the sidecar's wall_time_s.
// meta carries the provenance (tool version, input, rays per lambda, ...); method, grids, the
// solve statistics (extra: rays, ray_bounces, occlusion_rays, directions) and wall time are filled
// here. Collective under MPI: every rank calls it; only rank 0 writes.
struct FileSweepOptions {
  std::string csv_path;
  std::string fingerprint;  // the caller's hash of its arguments and input files
  size_t chunk = 0;         // directions per chunk (0: automatic, core/checkpoint.h)
};

struct FileSweepResult {
  SolveStats stats;
  size_t directions = 0, reused = 0, computed = 0;
  bool restarted = false;  // a checkpoint of other arguments was replaced
  double seconds = 0.0;
};

FileSweepResult sweepToFile(const Solver& solver, const SweepSpec& spec, RcsMapMeta meta, const FileSweepOptions& options,
                            const std::function<void(size_t, size_t)>& progress = {});

}  // namespace tagforge::em
