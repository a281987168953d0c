// Root-MUSIC stages on one frame: 12 channels x 256 samples, 10 tones + noise, M = 100.
#include <benchmark/benchmark.h>

#include <complex>
#include <numbers>
#include <random>

#include <Eigen/Eigenvalues>

#include "readout/slant/range_fft.h"
#include "readout/slant/rootmusic.h"

namespace {

namespace tr = tagforge::readout;
using cd = std::complex<double>;

constexpr int kOrder = 100;
constexpr int kTones = 10;

const tr::IfCube& frame() {
  static const tr::IfCube cube = [] {
    tr::IfCube c(256, 12, 1);
    std::mt19937_64 rng(2024);
    std::normal_distribution<double> g(0.0, std::sqrt(1e-3 / 2.0));
    for (int l = 0; l < 12; ++l) {
      cd* x = c.seq(l, 0);
      for (int n = 0; n < 256; ++n) {
        cd v(0.0, 0.0);
        for (int m = 0; m < kTones; ++m)
          v += std::polar(0.3 + 0.07 * m, 0.4 * m * l + 2.0 * std::numbers::pi * (0.03 + 0.0461 * m) * n);
        x[n] = v + cd(g(rng), g(rng));
      }
    }
    return c;
  }();
  return cube;
}

struct Stages {
  Eigen::MatrixXcd R;
  Eigen::MatrixXcd V;  // eigenvectors, ascending
  std::vector<cd> poly;
  std::vector<cd> roots;
  int snapshots = 0;
};

const Stages& stages() {
  static const Stages s = [] {
    Stages st;
    st.R = tr::autocorrelation(frame(), kOrder, true);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(st.R);
    st.V = es.eigenvectors();
    st.poly = tr::noisePolynomial(st.V, kTones);
    st.roots = tr::nearCircleRoots(st.poly, 0.9);
    st.roots.resize(kTones);  // the p closest to the circle, as rootMusic() keeps
    st.snapshots = 12 * (256 - kOrder + 1);
    return st;
  }();
  return s;
}

void BM_RootMusic_Autocorrelation(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(tr::autocorrelation(frame(), kOrder, true));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RootMusic_Autocorrelation)->Unit(benchmark::kMillisecond);

void BM_RootMusic_AutocorrelationHankelRankUpdate(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(tr::autocorrelationDirect(frame(), kOrder, true));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RootMusic_AutocorrelationHankelRankUpdate)->Unit(benchmark::kMillisecond);

void BM_RootMusic_EigenDecomposition(benchmark::State& state) {
  const auto& st = stages();
  for (auto _ : state) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(st.R);
    benchmark::DoNotOptimize(es.eigenvectors().data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RootMusic_EigenDecomposition)->Unit(benchmark::kMillisecond);

void BM_RootMusic_EigenvaluesOnly(benchmark::State& state) {
  const auto& st = stages();
  for (auto _ : state) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd> es(st.R, Eigen::EigenvaluesOnly);
    benchmark::DoNotOptimize(es.eigenvalues().data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RootMusic_EigenvaluesOnly)->Unit(benchmark::kMillisecond);

// rootMusic(R): tridiagonalisation + tridiagonal QR eigenvalues + MDL + inverse-iteration signal
// subspace + polynomial + NearCircle rooting (the eigen stage as used = this - PolynomialNearCircle).
void BM_RootMusic_RootMusicFromR(benchmark::State& state) {
  const auto& st = stages();
  tr::RootMusicParams p;
  for (auto _ : state) benchmark::DoNotOptimize(tr::rootMusic(st.R, st.snapshots, p));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RootMusic_RootMusicFromR)->Unit(benchmark::kMillisecond);

void BM_RootMusic_TridiagonalEigenvalues(benchmark::State& state) {
  const auto& st = stages();
  for (auto _ : state) {
    const Eigen::Tridiagonalization<Eigen::MatrixXcd> tri(st.R);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es;
    es.computeFromTridiagonal(tri.diagonal(), tri.subDiagonal(), Eigen::EigenvaluesOnly);
    benchmark::DoNotOptimize(es.eigenvalues().data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RootMusic_TridiagonalEigenvalues)->Unit(benchmark::kMillisecond);

void BM_RootMusic_PolynomialNearCircle(benchmark::State& state) {
  const auto& st = stages();
  for (auto _ : state) {
    const auto a = tr::noisePolynomial(st.V, kTones);
    benchmark::DoNotOptimize(tr::nearCircleRoots(a, 0.9));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RootMusic_PolynomialNearCircle)->Unit(benchmark::kMillisecond);

void BM_RootMusic_PolynomialCompanion(benchmark::State& state) {
  const auto& st = stages();
  for (auto _ : state) {
    const auto a = tr::noisePolynomial(st.V, kTones);
    benchmark::DoNotOptimize(tr::companionRoots(a, 0.9));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RootMusic_PolynomialCompanion)->Unit(benchmark::kMillisecond);

void BM_RootMusic_AmplitudeLs(benchmark::State& state) {
  const auto& st = stages();
  for (auto _ : state) benchmark::DoNotOptimize(tr::fitAmplitudes(frame(), st.roots, 1));
  state.counters["roots"] = double(st.roots.size());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RootMusic_AmplitudeLs)->Unit(benchmark::kMillisecond);

void BM_RootMusic_Whole(benchmark::State& state) {
  tr::RootMusicParams p;
  p.rooting = state.range(0) ? tr::Rooting::Companion : tr::Rooting::NearCircle;
  tr::RootMusicResult det;
  for (auto _ : state) benchmark::DoNotOptimize(tr::rootMusicPoints(frame(), p, &det));
  state.counters["p"] = det.signal_size;
  state.counters["roots"] = double(det.roots.size());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RootMusic_Whole)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_RootMusic_RangeFftBaseline(benchmark::State& state) {
  tr::RangeFftParams p;
  for (auto _ : state) benchmark::DoNotOptimize(tr::fftPoints(frame(), p));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RootMusic_RangeFftBaseline)->Unit(benchmark::kMillisecond);

}  // namespace
