// SAR readout (readout/sar/sar.h), drone-SAR paper scenarios:
//   BM_SarMatchFullGrid: the matching function (Eq. 9) over the full 2 m x 2 m, 1 cm hypothesis grid
//     (201 x 201 = 40401 hypotheses) of the Fig. 2a L-shape (81 readings; Arg 405: the Table II
//     fluctuating path). Counter evals/s = hypotheses x readings per second.
//   BM_SarField25Tags: localize all 25 tags of the 8 m x 8 m field (examples/sar_field_5x5.json:
//     square-wave path, GNSS/RSSI/phase errors) at 1 cm with coarse-to-fine search, metrics included.
//     Counter seconds = localization wall time (target < 1 s on 2 cores).
#include <benchmark/benchmark.h>

#include <string>

#include "core/units.h"
#include "readout/sar/sar.h"

namespace {

namespace tr = tagforge::readout;

// Copies of examples/sar_fig2a.json and examples/sar_field_5x5.json (the bench has no source path).
const char* kFig2a = R"({
  "frequency": "867.5 MHz",
  "trajectory": {
    "waypoints": [[-1, 1, 3], [-1, -1, 3], [1, -1, 3]],
    "steps": ["1 cm", "9 cm"],
    "readings": 81
  },
  "tags": [{"position": [-1, -1, 0]}],
  "grid": {"x": ["-1 m", "1 m"], "y": ["-1 m", "1 m"], "step": "1 cm", "relative": true},
  "seed": 1,
  "max_error": "1 cm"
}
)";
const char* kField = R"({
  "frequency": "867.5 MHz",
  "reader": {"apc_offset": ["0 cm", "0 cm", "-15 cm"], "max_range": "4 m", "max_theta": 60},
  "trajectory": {
    "lawnmower": {"x": ["-5 m", "5 m"], "y": ["-5 m", "5 m"], "z": "3.15 m", "lanes": 11},
    "steps": ["1 cm", "9 cm"]
  },
  "errors": {"gnss": "2 cm", "rssi_sigma": 1, "phase_sigma": "0.1 rad"},
  "tag_grid": {"nx": 5, "ny": 5, "x": ["-4 m", "4 m"], "y": ["-4 m", "4 m"], "z": 0},
  "grid": {"x": ["-1 m", "1 m"], "y": ["-1 m", "1 m"], "step": "1 cm"},
  "search": "coarse_to_fine",
  "trials": 1,
  "seed": 1,
  "max_error": "10 cm"
}
)";

tr::SarScenario scenario(const char* text) { return tr::parseSarScenario(tagforge::Json::parse(text), "bench"); }

void BM_SarMatchFullGrid(benchmark::State& state) {
  tr::SarScenario s = scenario(kFig2a);
  s.trajectory.readings = int(state.range(0));
  const tr::SarPath path = tr::generateSarPath(s.trajectory, s.reader, 1);
  const tr::SarReadings r = tr::simulateSarReadings(s.reader, s.errors, path, s.tags[0], 1);
  const tr::SarBox b = s.grid.boxFor(s.tags[0]);
  const double k = 4.0 * tagforge::kPi / s.reader.wavelength();
  for (auto _ : state) {
    std::vector<double> img = tr::sarImage(r, b, k);
    benchmark::DoNotOptimize(img.data());
  }
  const double evals = double(b.size()) * double(r.size());
  state.counters["evals/s"] = benchmark::Counter(evals * double(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(std::to_string(b.size()) + " hypotheses x " + std::to_string(r.size()) + " readings");
}
BENCHMARK(BM_SarMatchFullGrid)->Arg(81)->Arg(405)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SarField25Tags(benchmark::State& state) {
  const tr::SarScenario s = scenario(kField);
  double seconds = 0.0, evals = 0.0, meanErr = 0.0;
  for (auto _ : state) {
    const tr::SarRunResult r = tr::runSarScenario(s, 1, 1);
    seconds += r.seconds;
    evals += double(r.evaluations);
    meanErr = r.mean_error_m;
  }
  const double n = double(state.iterations());
  state.counters["seconds"] = seconds / n;
  state.counters["evals/s"] = evals / seconds;
  state.counters["mean_error_cm"] = meanErr * 100;
  state.SetLabel("25 tags, 1 cm grid, coarse-to-fine");
}
BENCHMARK(BM_SarField25Tags)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace
