#pragma once
// Physical optics, single bounce (docs/em.md): the exact PO radiation integral over every lit
// facet (em/po.h), facets subdivided to at most `facet_size` so that shadowing, tested with an
// Embree occlusion ray from each sub-facet's centroid toward the radar (and the observer), has
// sub-facet resolution.
//
// | option     | unit | default        | valid range |
// |------------|------|----------------|-------------|
// | facet_size | m    | lambda_min / 4 | > 0 (set by the caller from the highest frequency) |
#include "em/embree_scene.h"
#include "em/solver.h"

namespace tagforge::em {

struct PoOptions {
  double facet_size = 0.0;  // m; 0 = no subdivision
  int threads = 0;          // inside one solve(); 0 = all OpenMP threads
};

class PoSolver : public Solver {
 public:
  PoSolver(const geometry::Mesh& mesh, PoOptions options);
  std::vector<Amplitudes> solve(const Direction& radar, const std::optional<Direction>& observer,
                                const std::vector<double>& freqs_hz, SolveStats* stats = nullptr) const override;
  std::string method() const override { return "po"; }
  size_t numFacets() const { return facets_.numTriangles(); }

 private:
  geometry::Mesh facets_;  // subdivided
  PoOptions options_;
  EmbreeScene scene_;      // the original mesh, for occlusion
  std::vector<Vec3> normals_;
  double eps_ = 0.0;
};

}  // namespace tagforge::em
