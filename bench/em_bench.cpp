// EM benchmarks. Compare SBR with raw Embree tracing of the same rays in the same run (the
// ratio is the figure of merit: the target is SBR >= 50 % of the raw throughput), and
// the PO facet integral throughput.
#include <benchmark/benchmark.h>

#include "em/embree_scene.h"
#include "em/po.h"
#include "em/sbr.h"
#include "em/sweep.h"
#include "bench/fixtures.h"
#include "geometry/generators.h"

using namespace tagforge;
using namespace tagforge::em;
using namespace tagforge::geometry;

namespace {
const Mesh& millisignMesh() {
  static const Mesh m = makeCrArrayTag(tagforge::bench::millisignParams());
  return m;
}
const Direction kLook{45.0 * 3.14159265358979323846 / 180.0, 0.0};
constexpr double kFreq = 79e9;
}  // namespace

// SBR of the 8-bit MilliSign tag, 79 GHz, 10 rays per wavelength, theta 45, phi 0.
static void BM_SbrMilliSign(benchmark::State& state) {
  SbrSolver solver(millisignMesh(), SbrOptions{10.0, 10, static_cast<int>(state.range(0))});
  SolveStats st;
  for (auto _ : state) {
    auto r = solver.solve(kLook, std::nullopt, {kFreq}, &st);
    benchmark::DoNotOptimize(r);
  }
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(st.rays), benchmark::Counter::kIsRate);
  state.counters["ray-bounces/s"] = benchmark::Counter(static_cast<double>(st.ray_bounces), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SbrMilliSign)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same rays through Embree alone, no EM work: the launch grid, the closest-hit bounces
// with mirror reflection, and the same visibility rays toward the receiver that SBR casts
// (after every bounce past the first whose facet faces the receiver, unless the reflected ray
// itself leaves along the receiver direction). This is the limit for the SBR design.
static void BM_RawEmbreeSameRays(benchmark::State& state) {
  SbrSolver solver(millisignMesh(), SbrOptions{10.0, 10, 1});
  const EmbreeScene& scene = solver.scene();
  const auto g = solver.launchGrid(kLook, kFreq);
  const Mesh& mesh = millisignMesh();
  std::vector<Vec3> normals(mesh.numTriangles());
  for (size_t t = 0; t < mesh.numTriangles(); ++t) normals[t] = mesh.triangleNormal(t);
  const Eigen::Vector3f sHat = directionVector(kLook).cast<float>();
  const size_t n = g.cells.size();
  const int threads = static_cast<int>(state.range(0));
  size_t rays = 0, bounces = 0, visibility = 0;
  for (auto _ : state) {
    size_t b = 0, vis = 0;
    const size_t chunk = 2048, nChunks = (n + chunk - 1) / chunk;
#pragma omp parallel num_threads(threads) reduction(+ : b, vis)
    {
      std::vector<RayQuery> q, occ;
      std::vector<RayResult> h;
      std::vector<uint8_t> blocked;
#pragma omp for schedule(dynamic, 1)
      for (size_t c = 0; c < nChunks; ++c) {
        q.clear();
        for (size_t ci = c * chunk; ci < std::min(n, (c + 1) * chunk); ++ci) {
          const uint32_t id = g.cells[ci];
          RayQuery r;
          r.org = (g.origin0 + static_cast<double>(id % static_cast<uint32_t>(g.nu)) * g.du +
                   static_cast<double>(id / static_cast<uint32_t>(g.nu)) * g.dv)
                      .cast<float>();
          r.dir = g.dir.cast<float>();
          r.tnear = 0;
          r.tfar = std::numeric_limits<float>::infinity();
          q.push_back(r);
        }
        for (int bounce = 1; bounce <= 10 && !q.empty(); ++bounce) {
          h.resize(q.size());
          scene.intersect(q.data(), h.data(), q.size(), bounce == 1);
          size_t k = 0;
          occ.clear();
          for (size_t i = 0; i < q.size(); ++i) {
            if (h[i].prim == EmbreeScene::kNoHit) continue;
            ++b;
            Eigen::Vector3f nf = normals[h[i].prim].cast<float>();
            if (nf.dot(q[i].dir) > 0) nf = -nf;
            RayQuery r = q[i];
            r.org = r.org + h[i].t * r.dir;
            r.dir = r.dir - 2.0f * nf.dot(r.dir) * nf;
            r.tnear = 1e-6f;
            if (bounce > 1 && nf.dot(sHat) > 0 && !(bounce < 10 && r.dir.dot(sHat) > 1.0f - 1e-6f)) {
              RayQuery o = r;
              o.dir = sHat;
              occ.push_back(o);
            }
            q[k++] = r;
          }
          q.resize(k);
          if (!occ.empty()) {
            blocked.resize(occ.size());
            scene.occluded(occ.data(), blocked.data(), occ.size(), false);
            vis += occ.size();
          }
        }
      }
    }
    rays += n;
    bounces += b;
    visibility += vis;
  }
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["ray-bounces/s"] = benchmark::Counter(static_cast<double>(bounces), benchmark::Counter::kIsRate);
  state.counters["visibility_rays"] = benchmark::Counter(static_cast<double>(visibility) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_RawEmbreeSameRays)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// PO: exact facet integrals per second (one frequency, one polarization pair).
static void BM_PoFacetIntegral(benchmark::State& state) {
  const Mesh plate = makePlate({0.1, 0.1}).subdivided(1e-3);
  const double k = wavenumber(kFreq);
  const Vec3 r(std::sin(0.5), 0.0, std::cos(0.5));
  const Vec3 e(std::cos(0.5), 0.0, -std::sin(0.5));
  size_t facets = 0;
  for (auto _ : state) {
    Complex s = 0;
    for (size_t t = 0; t < plate.numTriangles(); ++t)
      s += poFacetAmplitude(plate.corner(t, 0), plate.corner(t, 1), plate.corner(t, 2), Vec3::UnitZ(), k, -r, e, r, e);
    benchmark::DoNotOptimize(s);
    facets += plate.numTriangles();
  }
  state.SetItemsProcessed(static_cast<int64_t>(facets));
}
BENCHMARK(BM_PoFacetIntegral)->Unit(benchmark::kMillisecond);

// The sweep: the 8-bit tag over theta 0..90 x phi -30..30 at 2-degree steps (1,426
// directions), 79 GHz, 10 rays per wavelength, all threads. Target: <= 120 s on 2 cores.
static void BM_MilliSignSweep1426(benchmark::State& state) {
  SbrSolver solver(millisignMesh(), SbrOptions{10.0, 10, 0});
  SweepSpec sw;
  sw.freqs_hz = {kFreq};
  for (int t = 0; t <= 90; t += 2) sw.theta.push_back(t * 3.14159265358979323846 / 180.0);
  for (int p = -30; p <= 30; p += 2) sw.phi.push_back(p * 3.14159265358979323846 / 180.0);
  size_t rays = 0, dirs = 0;
  for (auto _ : state) {
    const SweepResult r = runSweep(solver, sw);
    rays += r.stats.rays;
    dirs += r.directions;
  }
  state.counters["directions"] = benchmark::Counter(static_cast<double>(dirs) / static_cast<double>(state.iterations()));
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MilliSignSweep1426)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
