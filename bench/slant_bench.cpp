// Slant-range readout per frame and per stage: the MilliSign 11000101 tag (8 CR rows per '1'
// bit, point scatterers with a constant CR amplitude, the '0' slots as flat PO cells) seen from
// (12.6 m, 45 deg, 0 deg), thermal noise on. The IF cube is synthesised once, outside the timed
// loops; every stage input is precomputed from it.
//
// Two configurations:
//   12ch_256: the frame, ti-iwr1443 with 256 samples (256 / 110 us) and one chirp loop
//             (12 virtual channels), M = 100. Target: BM_SlantFrame_12ch_256 <= 5 ms.
//   default:  the ti-iwr1443 preset as is (512 samples, 32 loops = 384 sequences), M = 100.
// Stage benchmarks are named BM_SlantStage_<stage>/<config>; the range FFT (fftPoints) is the
// baseline each ratio is taken against, and synthesize() is reported on its own (it is not part
// of the readout pipeline). Counters: items_per_second = frames/s, time/frame (seconds per
// frame; the console prints it in ms, e.g. "2.30ms").
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "readout/radar.h"
#include "readout/slant/range_fft.h"
#include "readout/slant/rootmusic.h"
#include "readout/slant/scene.h"
#include "readout/slant/slant.h"
#include "readout/slant/synth.h"

namespace {

namespace tr = tagforge::readout;
namespace em = tagforge::em;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kBits = 8;

// Every polarization pair of one CR unit a constant amplitude (sigma = 0.01 m^2 co-polar, no
// cross-polar term): no EM solver in the fixture.
class ConstantCrModel final : public tr::CrAmplitudeModel {
 public:
  explicit ConstantCrModel(double s) : s_(s) {}
  em::Amplitudes amplitude(const em::Direction& /*look*/, double /*freq_hz*/) const override {
    em::Amplitudes a;
    a[em::Pol::VV] = s_;
    a[em::Pol::HH] = s_;
    return a;
  }
  std::string describe() const override { return "constant"; }

 private:
  double s_;
};

tr::RadarParams radarFor(int config) {
  // The frame benchmarks run the ideal chain's cube (processing cost does not depend on it).
  tr::RadarParams r = tr::idealRadar(tr::radarPreset("ti-iwr1443"));
  if (config == 0) {
    r.name = "custom";
    r.samples = 256;
    r.sample_rate_hz = 256.0 / r.chirp_duration_s;
    r.noise_bandwidth_hz = r.sample_rate_hz;
    r.chirps = 1;
  }
  return r;
}

struct Fixture {
  tr::RadarParams radar;
  tr::Scene scene;
  tr::RadarPose pose;
  std::vector<tr::Scatterer> scat;
  tr::SynthOptions synth;
  tr::SlantProcessing proc;
  tr::IfCube cube;
  // Stage inputs.
  Eigen::MatrixXcd R;
  int snapshots = 0;
  tr::RootMusicResult music;
  std::vector<tr::SpectralPoint> points;
  std::vector<tr::CloudPoint> cloud;
  int tags_decoded = 0;

  explicit Fixture(int config) : radar(radarFor(config)) {
    tr::SceneTag t;
    t.name = "tag";
    t.cr.bits = "11000101";
    t.cr.d_x = 0.075;
    t.cr.n_y = 8;
    t.cr.p_y = 0.036;
    t.cr.a1 = t.cr.a2 = 0.023;
    t.cr.a3 = 0.0691;
    t.model = std::make_shared<ConstantCrModel>(0.1);
    scene.tags.push_back(t);
    pose = tr::radarPoseAt(12.6, 45.0 * kDeg, 0.0, tr::sceneLookAt(scene));
    scat = tr::sceneScatterers(scene, pose, radar.center_freq_hz);
    synth.noise = true;
    synth.seed = 20240;
    cube = tr::synthesize(radar, scat, pose, synth);
    proc.max_range_m = radar.maxUnaliasedRange();
    R = tr::autocorrelation(cube, proc.music.order, proc.music.forward_backward);
    snapshots = cube.sequences() * (cube.samples - proc.music.order + 1);
    music = tr::rootMusic(R, snapshots, proc.music);
    points = tr::fitAmplitudes(cube, music.roots, proc.music.chirps_used);
    cloud = tr::pointCloud(points, radar, pose, proc);
    tr::clusterCloud(cloud, proc);
    tags_decoded = static_cast<int>(tr::decodeClusters(cloud, kBits, proc).size());
  }
};

const Fixture& fixture(int config) {
  static const Fixture f0(0), f1(1);
  return config == 0 ? f0 : f1;
}

void perFrame(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations());
  // Inverted rate: seconds per frame, which the console shows with its SI prefix ("2.30ms").
  state.counters["time/frame"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                    benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void frame(benchmark::State& state, int config) {
  const Fixture& f = fixture(config);
  int p = 0;
  std::size_t tags = 0, cloud = 0;
  for (auto _ : state) {
    tr::FrameResult r = tr::processFrame(f.cube, f.radar, f.pose, f.proc, kBits);
    p = r.signal_size;
    tags = r.tags.size();
    cloud = r.cloud.size();
    benchmark::DoNotOptimize(r);
  }
  perFrame(state);
  state.counters["p"] = p;
  state.counters["cloud"] = static_cast<double>(cloud);
  state.counters["tags"] = static_cast<double>(tags);
}

void BM_SlantFrame_12ch_256(benchmark::State& state) { frame(state, 0); }
BENCHMARK(BM_SlantFrame_12ch_256)->Unit(benchmark::kMillisecond);

void BM_SlantFrame_Default(benchmark::State& state) { frame(state, 1); }
BENCHMARK(BM_SlantFrame_Default)->Unit(benchmark::kMillisecond);

void BM_SlantStage_Synthesize(benchmark::State& state, int config) {
  const Fixture& f = fixture(config);
  for (auto _ : state) benchmark::DoNotOptimize(tr::synthesize(f.radar, f.scat, f.pose, f.synth));
  perFrame(state);
  state.counters["scatterers"] = static_cast<double>(f.scat.size());
}
BENCHMARK_CAPTURE(BM_SlantStage_Synthesize, 12ch_256, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlantStage_Synthesize, default, 1)->Unit(benchmark::kMillisecond);

// The same scatterers and pose through the calibrated ti-iwr1443 impairments (all blocks on):
// compare with BM_SlantStage_Synthesize in the same run.
void BM_SlantStage_SynthesizeImpaired(benchmark::State& state, int config) {
  const Fixture& f = fixture(config);
  tr::RadarParams radar = f.radar;
  radar.impairments = tr::iwr1443Impairments();
  for (auto _ : state) benchmark::DoNotOptimize(tr::synthesize(radar, f.scat, f.pose, f.synth));
  perFrame(state);
  state.counters["scatterers"] = static_cast<double>(f.scat.size());
}
BENCHMARK_CAPTURE(BM_SlantStage_SynthesizeImpaired, 12ch_256, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlantStage_SynthesizeImpaired, default, 1)->Unit(benchmark::kMillisecond);

void BM_SlantStage_FftBaseline(benchmark::State& state, int config) {
  const Fixture& f = fixture(config);
  for (auto _ : state) benchmark::DoNotOptimize(tr::fftPoints(f.cube, f.proc.fft));
  perFrame(state);
}
BENCHMARK_CAPTURE(BM_SlantStage_FftBaseline, 12ch_256, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlantStage_FftBaseline, default, 1)->Unit(benchmark::kMillisecond);

void BM_SlantStage_Autocorrelation(benchmark::State& state, int config) {
  const Fixture& f = fixture(config);
  for (auto _ : state)
    benchmark::DoNotOptimize(tr::autocorrelation(f.cube, f.proc.music.order, f.proc.music.forward_backward));
  perFrame(state);
  state.counters["sequences"] = f.cube.sequences();
}
BENCHMARK_CAPTURE(BM_SlantStage_Autocorrelation, 12ch_256, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlantStage_Autocorrelation, default, 1)->Unit(benchmark::kMillisecond);

// Eigen (tridiagonalisation, eigenvalues, MDL, signal subspace) + polynomial + rooting.
void BM_SlantStage_RootMusic(benchmark::State& state, int config) {
  const Fixture& f = fixture(config);
  for (auto _ : state) benchmark::DoNotOptimize(tr::rootMusic(f.R, f.snapshots, f.proc.music));
  perFrame(state);
  state.counters["p"] = f.music.signal_size;
  state.counters["roots"] = static_cast<double>(f.music.roots.size());
}
BENCHMARK_CAPTURE(BM_SlantStage_RootMusic, 12ch_256, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlantStage_RootMusic, default, 1)->Unit(benchmark::kMillisecond);

void BM_SlantStage_FitAmplitudes(benchmark::State& state, int config) {
  const Fixture& f = fixture(config);
  for (auto _ : state) benchmark::DoNotOptimize(tr::fitAmplitudes(f.cube, f.music.roots, f.proc.music.chirps_used));
  perFrame(state);
}
BENCHMARK_CAPTURE(BM_SlantStage_FitAmplitudes, 12ch_256, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlantStage_FitAmplitudes, default, 1)->Unit(benchmark::kMillisecond);

void BM_SlantStage_PointCloud(benchmark::State& state, int config) {
  const Fixture& f = fixture(config);
  for (auto _ : state) benchmark::DoNotOptimize(tr::pointCloud(f.points, f.radar, f.pose, f.proc));
  perFrame(state);
  state.counters["cloud"] = static_cast<double>(f.cloud.size());
}
BENCHMARK_CAPTURE(BM_SlantStage_PointCloud, 12ch_256, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlantStage_PointCloud, default, 1)->Unit(benchmark::kMillisecond);

// clusterCloud + decodeClusters (the cloud is copied each iteration: clusterCloud labels it in
// place; the copy of a few dozen points is negligible).
void BM_SlantStage_ClusterDecode(benchmark::State& state, int config) {
  const Fixture& f = fixture(config);
  for (auto _ : state) {
    std::vector<tr::CloudPoint> c = f.cloud;
    tr::clusterCloud(c, f.proc);
    benchmark::DoNotOptimize(tr::decodeClusters(c, kBits, f.proc));
  }
  perFrame(state);
  state.counters["tags"] = f.tags_decoded;
}
BENCHMARK_CAPTURE(BM_SlantStage_ClusterDecode, 12ch_256, 0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_SlantStage_ClusterDecode, default, 1)->Unit(benchmark::kMillisecond);

}  // namespace
