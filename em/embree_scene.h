#pragma once
// The one Embree module: nothing else includes Embree headers. One device per process (created
// on first use, error callback into the logger), a robust-mode scene per Mesh, and batched ray
// queries through Embree's stream interface (rtcIntersect1M / rtcOccluded1M).
// Embree works in float: callers that need double-precision hit points recompute them from
// the returned triangle (see sbr.cpp).
#include <cstdint>
#include <memory>

#include <Eigen/Core>

#include "geometry/mesh.h"

namespace tagforge::em {

struct RayQuery {
  Eigen::Vector3f org;
  float tnear = 0.0f;
  Eigen::Vector3f dir;
  float tfar = 0.0f;
};

struct RayResult {
  uint32_t prim = 0xffffffffu;  // triangle index in the Mesh, or kNoHit
  float t = 0.0f;
};

class EmbreeScene {
 public:
  static constexpr uint32_t kNoHit = 0xffffffffu;

  explicit EmbreeScene(const geometry::Mesh& mesh);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  size_t numTriangles() const { return numTriangles_; }
  // Closest hit for each of n rays. `coherent`: the rays are parallel neighbours (primary rays).
  void intersect(const RayQuery* rays, RayResult* hits, size_t n, bool coherent) const;
  // occluded[i] = 1 when anything lies on rays[i] between tnear and tfar.
  void occluded(const RayQuery* rays, uint8_t* occluded, size_t n, bool coherent) const;

  // The Embree version string (for sidecars and benchmarks).
  static const char* version();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  size_t numTriangles_ = 0;
};

}  // namespace tagforge::em
