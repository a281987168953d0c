#pragma once
// Readability map (MilliSign Fig. 11): the slant-range readout at every (r, theta, phi) of a grid,
// K frames each, in parallel over grid points (OpenMP). Grid point (i, j, l) draws its noise from
// mixSeed(seed, i, j, l) and frame f from mixSeed(that, f), so the map does not depend on the
// thread count.
//
// CSV (one row per grid point and scene tag), header exactly:
//   range_m,theta_deg,phi_deg,tag,expected,decoded,detection_rate,snr_db,ber,range_error_m,azimuth_error_deg,elevation_error_deg,frames
// (snr_db is -inf when no coding peak was found; errors are nan when the tag never decoded).
#include <functional>
#include <string>
#include <vector>

#include "readout/slant/slant.h"

namespace tagforge::readout {

struct ReadabilityGrid {
  std::vector<double> ranges_m, thetas, phis;  // rad for angles
};

// Results in grid order (range slowest, phi fastest). progress(done, total) is called from one thread.
std::vector<SlantReadout> readabilityMap(const RadarParams& radar, const Scene& scene, const SlantProcessing& proc,
                                         const ReadabilityGrid& grid, const SlantRun& run,
                                         const std::function<void(size_t, size_t)>& progress = {});

// Grid point u (grid order) alone, exactly as readabilityMap computes it: for maps that run in
// chunks (checkpointed, split across MPI ranks; cli/cmd_readout.cpp) and must equal the whole map.
SlantReadout readabilityPoint(const RadarParams& radar, const Scene& scene, const SlantProcessing& proc,
                              const ReadabilityGrid& grid, const SlantRun& run, size_t u);

// The grid points listed (indices in grid order), in parallel (OpenMP), results in list order.
std::vector<SlantReadout> readabilityPoints(const RadarParams& radar, const Scene& scene, const SlantProcessing& proc,
                                            const ReadabilityGrid& grid, const SlantRun& run,
                                            const std::vector<size_t>& points);

std::string readabilityCsv(const std::vector<SlantReadout>& rows);
// The CSV rows of one grid point (one per scene tag, no header): readabilityCsv is the header
// followed by these for every point in grid order.
std::string readabilityRows(const SlantReadout& row);
inline constexpr const char* kReadabilityHeader =
    "range_m,theta_deg,phi_deg,tag,expected,decoded,detection_rate,snr_db,ber,range_error_m,azimuth_error_deg,"
    "elevation_error_deg,frames";

}  // namespace tagforge::readout
