// Geometry generators: triangles produced per second (items/s), and the CGAL union behind the
// fabrication solid (pieces/s). Ratios, not absolute times, are what to compare across runs.
#include <benchmark/benchmark.h>

#include "bench/fixtures.h"
#include "geometry/generators.h"
#include "geometry/solid.h"
#include "geometry/spec.h"

using namespace tagforge::geometry;

static void BM_CrArrayTagSurface(benchmark::State& state) {
  const CrArrayParams p = tagforge::bench::millisignParams();
  size_t tris = 0;
  for (auto _ : state) {
    Mesh m = makeCrArrayTag(p);
    tris += m.numTriangles();
    benchmark::DoNotOptimize(m.vertices.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(tris));
}
BENCHMARK(BM_CrArrayTagSurface)->Unit(benchmark::kMicrosecond);

static void BM_Icosphere(benchmark::State& state) {
  const SphereParams p{0.1, static_cast<int>(state.range(0))};
  size_t tris = 0;
  for (auto _ : state) {
    Mesh m = makeIcosphere(p);
    tris += m.numTriangles();
    benchmark::DoNotOptimize(m.vertices.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(tris));
}
BENCHMARK(BM_Icosphere)->Arg(3)->Arg(5)->Unit(benchmark::kMillisecond);

static void BM_SubdivideTagSurface(benchmark::State& state) {
  const Mesh m = makeCrArrayTag(tagforge::bench::millisignParams());
  const double maxEdge = 3.8e-3 / 2;  // lambda/2 at 79 GHz
  size_t tris = 0;
  for (auto _ : state) {
    Mesh fine = m.subdivided(maxEdge);
    tris += fine.numTriangles();
    benchmark::DoNotOptimize(fine.vertices.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(tris));
}
BENCHMARK(BM_SubdivideTagSurface)->Unit(benchmark::kMillisecond);

static void BM_TrihedralSolidUnion(benchmark::State& state) {
  const auto pieces = trihedralPieces({23e-3, 23e-3, 69.1e-3, TrihedralFaces::Triangular}, FabricationParams{});
  size_t n = 0;
  for (auto _ : state) {
    Solid s = unionPieces(pieces);
    n += pieces.size();
    benchmark::DoNotOptimize(s.report.volume_m3);
  }
  state.SetItemsProcessed(static_cast<int64_t>(n));
}
BENCHMARK(BM_TrihedralSolidUnion)->Unit(benchmark::kMillisecond);

static void BM_MilliSignSolid(benchmark::State& state) {
  const auto pieces = crArrayPieces(tagforge::bench::millisignParams(), FabricationParams{});
  size_t n = 0;
  for (auto _ : state) {
    Solid s = unionPieces(pieces);
    n += pieces.size();
    benchmark::DoNotOptimize(s.report.volume_m3);
  }
  state.SetItemsProcessed(static_cast<int64_t>(n));
}
BENCHMARK(BM_MilliSignSolid)->Unit(benchmark::kMillisecond)->Iterations(1);
