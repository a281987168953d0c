// Memory of the streamed sweep (em/sweep.h sweepToFile): one direction of the MilliSign 8-bit tag
// at 79 GHz with the ray density raised to about 10 million rays, written through the checkpoint
// path the CLI uses. Counters: rays, peak_rss_MiB (getrusage ru_maxrss of the whole process:
// run this benchmark alone, --benchmark_filter=BM_TenMillionRayDirection, for a clean number;
// target: within 2 GiB).
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "bench/fixtures.h"
#include "em/sbr.h"
#include "em/sweep.h"
#include "geometry/generators.h"

using namespace tagforge;
using namespace tagforge::em;

namespace {

double peakRssMiB() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

void BM_TenMillionRayDirection(benchmark::State& state) {
  const geometry::Mesh mesh = geometry::makeCrArrayTag(bench::millisignParams());
  const Direction look{0.0, 0.0};  // broadside: the largest projected area
  const std::vector<double> freqs = {79e9};
  // Rays grow with the square of the density: probe at 4 rays per wavelength, scale to 1e7.
  SolveStats probe;
  SbrSolver(mesh, SbrOptions{4.0, 10, 0}).solve(look, std::nullopt, freqs, &probe);
  const double rpl = 4.0 * std::sqrt(1e7 / static_cast<double>(probe.rays));
  SbrSolver solver(mesh, SbrOptions{rpl, 10, 0});
  SweepSpec spec;
  spec.freqs_hz = freqs;
  spec.theta = {look.theta};
  spec.phi = {look.phi};
  const std::filesystem::path dir = std::filesystem::temp_directory_path();
  const std::string out = (dir / ("tagforge_bench_10mrays_" + std::to_string(::getpid()) + ".csv")).string();
  size_t rays = 0;
  for (auto _ : state) {
    const FileSweepResult r = sweepToFile(solver, spec, RcsMapMeta{}, {out, "bench", 0});
    rays += r.stats.rays;
  }
  std::filesystem::remove(out);
  std::filesystem::remove(sidecarPath(out));
  state.counters["rays_per_lambda"] = rpl;
  state.counters["rays"] = benchmark::Counter(static_cast<double>(rays) / static_cast<double>(state.iterations()));
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["peak_rss_MiB"] = peakRssMiB();
}
BENCHMARK(BM_TenMillionRayDirection)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace
