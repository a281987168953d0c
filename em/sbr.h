#pragma once
// Shooting and bouncing rays (docs/em.md): a grid of parallel rays over the target's projected
// extent, traced with Embree through up to max_bounces PEC reflections, each hit's ray-tube
// footprint radiating its PO contribution toward the observer (visibility tested for every
// bounce after the first, and for the first too when bistatic).
//
// | option          | unit | default | valid range |
// |-----------------|------|---------|-------------|
// | rays_per_lambda | -    | 10      | [1, 100] at the highest frequency of the call |
// | max_bounces     | -    | 10      | 1 .. 50 |
// | bistatic        | -    | Reciprocal | Reciprocal (mean of both traces) or OneWay |
// | max rays        | -    | 5e8     | setMaxRays: launch grid of one direction; larger grids are refused (InputError naming --max-rays), at most 4e9 |
#include <memory>
#include <vector>

#include "em/embree_scene.h"
#include "em/solver.h"

namespace tagforge::em {

// Bistatic requests (observer != radar): Reciprocal (default) returns the mean of the trace
// launched from the radar and the reciprocal trace launched from the receiver (2 traces);
// OneWay returns the trace launched from the radar alone. Monostatic requests trace once either way.
enum class BistaticMode { Reciprocal, OneWay };

struct SbrOptions {
  double rays_per_lambda = 10.0;
  int max_bounces = 10;
  // Threads used inside one solve() (0: all OpenMP threads). Sweeps parallelise over directions
  // instead and set this to 1. Results do not depend on it (fixed chunking, ordered sums).
  int threads = 0;
  BistaticMode bistatic = BistaticMode::Reciprocal;
};

class SbrSolver : public Solver {
 public:
  SbrSolver(const geometry::Mesh& mesh, SbrOptions options);
  std::vector<Amplitudes> solve(const Direction& radar, const std::optional<Direction>& observer,
                                const std::vector<double>& freqs_hz, SolveStats* stats = nullptr) const override;
  std::string method() const override { return "sbr"; }
  const SbrOptions& options() const { return options_; }
  // Rays of one direction's launch grid (its bounding rectangle) above which solve() refuses
  // before allocating; the CLI's --max-rays.
  void setMaxRays(double n) { maxRays_ = n; }
  const EmbreeScene& scene() const { return scene_; }

  // The launch grid of a direction (exposed for the raw-Embree baseline benchmark).
  struct Grid {
    Vec3 origin0, du, dv, dir;  // ray (i, j) starts at origin0 + i du + j dv, propagates along dir;
                                // du, dv are the tube edges (cells tile the projected extent)
    int nu = 0, nv = 0;
    double spacing = 0.0;
    // Cells whose tube can meet the mesh (conservative rasterization of the projected
    // triangles, one cell of margin), in increasing id = i + nu * j. Only these are launched.
    std::vector<uint32_t> cells;
  };
  Grid launchGrid(const Direction& radar, double maxFreq_hz) const;

 private:
  // One trace launched from radar, radiated toward observer (or back to the radar).
  std::vector<Amplitudes> solveOneWay(const Direction& radar, const std::optional<Direction>& observer,
                                      const std::vector<double>& freqs_hz, SolveStats* stats) const;
  geometry::Mesh mesh_;  // own copy: callers may pass temporaries
  SbrOptions options_;
  EmbreeScene scene_;
  std::vector<Vec3> normals_;        // unit, per triangle (double precision)
  std::vector<double> planeOffset_;  // n . v0 per triangle: the facet plane is n . x = offset
  Vec3 center_;
  double radius_ = 0.0;
  double maxRays_ = 5e8;
};

}  // namespace tagforge::em
