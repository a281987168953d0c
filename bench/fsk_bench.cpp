// HD-FMCW FSK processing of one interrogation (Hawkeye Sec. 4.3: 100 tags in 30 ms on an i7-8700).
// The interrogation is the "tinyrad" preset: 1025 chirps x 32 samples = 32800 complex samples, one
// RX channel. The IF (tags 1-15 m, 0 dBsm, 3 harmonics, two clutter points, thermal noise) is
// synthesised once, outside the timed loop.
//   BM_FskProcess/100:  chooseModulationFrequencies(100, 100-250 kHz, 3 harmonics, guard 2)
//   BM_FskProcess/1024: 1024 IDs filling the offsets of the whole 1/T span (f_m = 100 kHz + i / (N T),
//                       i = 1..1024, no guard): the processing load of Hawkeye's full ID space
//   BM_FskSynthesize/100/0, /100/1: the synthesis of the 100-tag interrogation, ideal and impaired
//                       (hawkeye, a 4-plane room), in the same run (the ratio is the comparison).
// Counters: time_per_interrogation (seconds; the console prints e.g. "2.8ms"), tags/s
// (items_per_second), samples (N N_s per channel); the label states the interrogation size.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "readout/fsk/fsk.h"

namespace {

namespace tr = tagforge::readout;

struct Fixture {
  tr::FskRadar radar;
  std::vector<tr::FskTag> tags;
  std::vector<double> fm;
  std::vector<std::vector<tr::cd>> x;
};

Fixture makeFixture(int n) {
  Fixture f;
  f.radar = tr::fskRadarPreset("tinyrad");
  if (n <= 100) {
    f.fm = tr::chooseModulationFrequencies(f.radar, n, 100e3, 250e3, 3, 2);
  } else {
    for (int i = 1; i <= n; ++i) f.fm.push_back(100e3 + i * f.radar.idSpacingHz());
  }
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ur(1.0, 15.0);
  for (size_t i = 0; i < f.fm.size(); ++i) {
    tr::FskTag t;
    t.id = int(i);
    t.fm_hz = f.fm[i];
    t.s0 = 0.0;
    t.s1 = 1.0;
    t.harmonics = n <= 100 ? 3 : 1;
    t.position = Eigen::Vector3d(0.0, 0.0, ur(rng));
    f.tags.push_back(t);
  }
  f.x = tr::synthesizeInterrogation(f.radar, f.tags, {{Eigen::Vector3d(0, 0.5, 2.0), 10.0}, {Eigen::Vector3d(1, 0, 9), 30.0}},
                                    {});
  return f;
}

void BM_FskProcess(benchmark::State& state) {
  const Fixture f = makeFixture(int(state.range(0)));
  const tr::FskProcessParams p;
  for (auto _ : state) {
    auto e = tr::processInterrogation(f.radar, f.x, f.fm, p);
    benchmark::DoNotOptimize(e.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(f.fm.size()));
  state.counters["time_per_interrogation"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["samples"] = double(f.x[0].size());
  state.SetLabel("tinyrad 1025 chirps x 32 samples, " + std::to_string(f.fm.size()) + " tags");
}
BENCHMARK(BM_FskProcess)->Arg(100)->Arg(1024)->Unit(benchmark::kMillisecond);

// Arg 0: ideal chain ("none"); arg 1: "hawkeye" impairments with a 4-plane room (13 tones per
// tag instead of 1): the impaired / ideal ratio is the cost of the image sources.
void BM_FskSynthesize(benchmark::State& state) {
  Fixture f = makeFixture(1);
  if (state.range(1) == 1) {
    f.radar.impairments = tr::fskImpairmentsPreset("hawkeye");
    for (const auto& [pt, n] : {std::pair{Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0, 1, 0)},
                                std::pair{Eigen::Vector3d(0, 1.8, 0), Eigen::Vector3d(0, -1, 0)},
                                std::pair{Eigen::Vector3d(1.5, 0, 0), Eigen::Vector3d(-1, 0, 0)},
                                std::pair{Eigen::Vector3d(-1.5, 0, 0), Eigen::Vector3d(1, 0, 0)}}) {
      tr::FskReflector r;
      r.point = pt;
      r.normal = n;
      f.radar.impairments.reflectors.push_back(r);
    }
  }
  const auto fm = tr::chooseModulationFrequencies(f.radar, int(state.range(0)), 100e3, 250e3, 3, 2);
  f.tags.resize(fm.size(), f.tags[0]);
  for (size_t i = 0; i < fm.size(); ++i) {
    f.tags[i].fm_hz = fm[i];
    f.tags[i].position.z() = 1.0 + 0.1 * double(i);
  }
  for (auto _ : state) {
    auto x = tr::synthesizeInterrogation(f.radar, f.tags, {}, {});
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["time_per_interrogation"] =
      benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel("tinyrad, " + std::to_string(fm.size()) + " tags, 3 harmonics, noise, " +
                 (state.range(1) == 1 ? "impairments hawkeye + 4-plane room" : "ideal"));
}
BENCHMARK(BM_FskSynthesize)->Args({100, 0})->Args({100, 1})->Unit(benchmark::kMillisecond);

}  // namespace
