// Readability map over a look-angle grid (readability.h).
#include "readout/slant/readability.h"

#include <atomic>
#include <cstdio>

#include <omp.h>

#include "core/parallel.h"

namespace tagforge::readout {

SlantReadout readabilityPoint(const RadarParams& radar, const Scene& scene, const SlantProcessing& proc,
                              const ReadabilityGrid& grid, const SlantRun& run, size_t u) {
  const size_t nt = grid.thetas.size(), np = grid.phis.size();
  const size_t i = u / (nt * np), j = (u / np) % nt, l = u % np;
  SlantRun r = run;
  r.seed = mixSeed(run.seed, i, j, l);
  SlantReadout out = readSlant(radar, scene, proc, grid.ranges_m[i], grid.thetas[j], grid.phis[l], r);
  out.last = FrameResult{};  // the map keeps only the metrics
  return out;
}

std::vector<SlantReadout> readabilityMap(const RadarParams& radar, const Scene& scene, const SlantProcessing& proc,
                                         const ReadabilityGrid& grid, const SlantRun& run,
                                         const std::function<void(size_t, size_t)>& progress) {
  const size_t nr = grid.ranges_m.size(), nt = grid.thetas.size(), np = grid.phis.size();
  const size_t total = nr * nt * np;
  std::vector<SlantReadout> out(total);
  std::atomic<size_t> done{0};
  ParallelErrors errors;
#pragma omp parallel for schedule(dynamic, 1)
  for (long long idx = 0; idx < static_cast<long long>(total); ++idx) {
    errors.run([&] {
      const size_t u = static_cast<size_t>(idx);
      out[u] = readabilityPoint(radar, scene, proc, grid, run, u);
      const size_t d = ++done;
      if (progress && omp_get_thread_num() == 0) progress(d, total);
    });
  }
  errors.rethrow();
  if (progress) progress(total, total);
  return out;
}

std::vector<SlantReadout> readabilityPoints(const RadarParams& radar, const Scene& scene, const SlantProcessing& proc,
                                            const ReadabilityGrid& grid, const SlantRun& run,
                                            const std::vector<size_t>& points) {
  std::vector<SlantReadout> out(points.size());
  ParallelErrors errors;
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t k = 0; k < points.size(); ++k)
    errors.run([&] { out[k] = readabilityPoint(radar, scene, proc, grid, run, points[k]); });
  errors.rethrow();
  return out;
}

std::string readabilityRows(const SlantReadout& row) {
  std::string s;
  char buf[512];
  for (const auto& t : row.tags) {
    std::snprintf(buf, sizeof buf, "%.6g,%.6g,%.6g,%s,%s,%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%d\n", row.r,
                  row.theta * 180.0 / M_PI, row.phi * 180.0 / M_PI, t.name.c_str(), t.expected.c_str(),
                  t.decoded.empty() ? "-" : t.decoded.c_str(), t.detection_rate, t.snr_db, t.ber, t.range_error_m,
                  t.azimuth_error_deg, t.elevation_error_deg, row.frames);
    s += buf;
  }
  return s;
}

std::string readabilityCsv(const std::vector<SlantReadout>& rows) {
  std::string s = std::string(kReadabilityHeader) + "\n";
  for (const auto& row : rows) s += readabilityRows(row);
  return s;
}

}  // namespace tagforge::readout
