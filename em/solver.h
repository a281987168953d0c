#pragma once
// The em layer's one solver interface: complex scattering amplitudes (all four polarization
// pairs) of a mesh for one incidence direction, one observer direction and a list of
// frequencies. Implementations: PoSolver (po_solver.cpp, single bounce with shadowing) and
// SbrSolver (sbr.cpp, shooting and bouncing rays). Both are immutable after construction and
// safe to call from many threads at once.
#include <optional>
#include <string>
#include <vector>

#include "em/types.h"
#include "geometry/mesh.h"

namespace tagforge::em {

struct SolveStats {
  size_t rays = 0;          // rays launched (SBR) or facets integrated (PO)
  size_t ray_bounces = 0;   // surface hits over all rays
  size_t occlusion_rays = 0;
  SolveStats& operator+=(const SolveStats& o) {
    rays += o.rays;
    ray_bounces += o.ray_bounces;
    occlusion_rays += o.occlusion_rays;
    return *this;
  }
};

// Per-chunk partial results of one solve(), summed in chunk order: the fixed order is what makes
// results bit-identical for any thread count.
struct ChunkResults {
  std::vector<std::vector<Amplitudes>> amplitudes;  // [chunk][frequency]
  std::vector<SolveStats> stats;                    // [chunk]
  size_t freqs;  // zero chunks (nothing launched, e.g. edge-on at grazing) still give one zero per frequency
  ChunkResults(size_t chunks, size_t freqs_) : amplitudes(chunks, std::vector<Amplitudes>(freqs_)), stats(chunks), freqs(freqs_) {}
  std::vector<Amplitudes> reduce(SolveStats* total) const {
    std::vector<Amplitudes> out(freqs);
    SolveStats sum;
    for (size_t c = 0; c < amplitudes.size(); ++c) {
      for (size_t f = 0; f < out.size(); ++f) out[f] += amplitudes[c][f];
      sum += stats[c];
    }
    if (total) *total += sum;
    return out;
  }
};

class Solver {
 public:
  virtual ~Solver() = default;
  // radar: where the transmitter sits (the incident wave propagates along -r_hat(radar)).
  // observer: where the receiver sits; nullopt = monostatic (observer = radar).
  // Returns one Amplitudes per frequency; receive basis at the observer, transmit basis at the radar.
  virtual std::vector<Amplitudes> solve(const Direction& radar, const std::optional<Direction>& observer,
                                        const std::vector<double>& freqs_hz, SolveStats* stats = nullptr) const = 0;
  virtual std::string method() const = 0;
};

}  // namespace tagforge::em
