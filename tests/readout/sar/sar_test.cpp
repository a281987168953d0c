// SAR positioning of UHF-RFID tags (readout/sar/sar.h) against the drone-SAR paper (Fig. 2a, Table II,
// Sec. III-B error model) on the examples/sar_*.json scenarios; fixed seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/json_reader.h"
#include "readout/sar/sar.h"

namespace tagforge::readout {
namespace {

std::string example(const std::string& name) { return std::string(TAGFORGE_SOURCE_DIR) + "/examples/" + name; }

TEST(Sar, Fig2aLShapeNoiselessMatchesPaperWidths) {
  const SarScenario s = loadSarScenario(example("sar_fig2a.json"));
  // The spread over step draws (seeds 1..5), for the docs.
  for (uint64_t seed = 2; seed <= 5; ++seed) {
    const SarTagResult t = runSarScenario(s, 1, seed).tags[0];
    std::printf("  seed %d: error %.2f cm, W_maj x W_min %.1f x %.1f cm, W_x %.1f, W_y %.1f cm, SL %.3f, PSLR %.2f\n", int(seed),
                t.error_m * 100, t.w_maj * 100, t.w_min * 100, t.w_x * 100, t.w_y * 100, t.sidelobe, t.pslr);
  }
  const SarRunResult r = runSarScenario(s, 1, s.seed);
  ASSERT_EQ(r.tags.size(), 1u);
  const SarTagResult& t = r.tags[0];
  std::printf("  seed %d (scenario): %d readings, error %.3f cm, peak %.3f, W_maj x W_min %.1f x %.1f cm (paper 45 x 26), "
              "W_x %.1f, W_y %.1f cm (paper 31, 31), SL %.3f, PSLR %.2f (paper 0.59, 1.71)\n",
              int(s.seed), t.readings, t.error_m * 100, t.peak, t.w_maj * 100, t.w_min * 100, t.w_x * 100, t.w_y * 100, t.sidelobe,
              t.pslr);
  EXPECT_EQ(t.readings, 81);
  EXPECT_EQ(r.sampling_violations, 0);
  EXPECT_LT(t.error_m, 0.01) << "estimate " << t.estimate.transpose() << " truth " << t.truth.transpose();
  EXPECT_NEAR(t.w_maj, 0.45, 0.03) << "W_maj " << t.w_maj << " vs paper 0.45 m";
  EXPECT_NEAR(t.w_min, 0.26, 0.03) << "W_min " << t.w_min << " vs paper 0.26 m";
  EXPECT_NEAR(t.w_x, 0.31, 0.03) << "W_x " << t.w_x << " vs paper 0.31 m";
  EXPECT_NEAR(t.w_y, 0.31, 0.03) << "W_y " << t.w_y << " vs paper 0.31 m";
  EXPECT_NEAR(t.peak, 1.0, 1e-9);
}

TEST(Sar, ErrorModelGivesCentimetreErrors) {
  // Paper Sec. III-B: GNSS +-2 cm uniform, RSSI sigma 1 dB, phase sigma 0.1 rad, L-shape.
  const SarScenario s = loadSarScenario(example("sar_fig2a_errors.json"));
  const SarRunResult r = runSarScenario(s, 60, 7);
  std::printf("  Fig. 2a path, 60 trials: error mean %.2f cm, std %.2f cm, max %.2f cm (paper per axis: mean ~1 cm, std 0.9 cm, max 6 cm)\n",
              r.mean_error_m * 100, r.std_error_m * 100, r.max_error_m * 100);
  EXPECT_GT(r.mean_error_m, 0.001);
  EXPECT_LT(r.mean_error_m, 0.03);
  EXPECT_LT(r.max_error_m, 0.08);
  // The paper's field: 5 x 5 tags 2 m apart over 8 m x 8 m under a square-wave path.
  const SarScenario f = loadSarScenario(example("sar_field_5x5.json"));
  ASSERT_EQ(f.tags.size(), 25u);
  const SarRunResult rf = runSarScenario(f, 2, 11);
  std::printf("  5 x 5 field, 2 trials (50 estimates): error mean %.2f cm, std %.2f cm, max %.2f cm; %.2f s\n",
              rf.mean_error_m * 100, rf.std_error_m * 100, rf.max_error_m * 100, rf.seconds);
  for (const auto& t : rf.tags) EXPECT_TRUE(t.localized) << "tag at " << t.truth.transpose();
  EXPECT_LT(rf.mean_error_m, 0.03);
  EXPECT_LT(rf.max_error_m, 0.08);
}

TEST(Sar, LargerFluctuationsRaisePslr) {
  // Paper Table II: the PSLR grows with the fluctuation dynamics (1.77 at 10 cm, 4.24 at 40 cm).
  const SarRunResult a = runSarScenario(loadSarScenario(example("sar_fluctuation_10cm.json")), 12, 5);
  const SarRunResult b = runSarScenario(loadSarScenario(example("sar_fluctuation_40cm.json")), 12, 5);
  const SarTagResult& ta = a.tags[0];
  const SarTagResult& tb = b.tags[0];
  std::printf("  Delta 10 cm: PSLR %.2f, W_maj x W_min %.1f x %.1f, W_x %.1f, W_y %.1f cm; Delta 40 cm: PSLR %.2f, %.1f x %.1f, %.1f, %.1f cm\n",
              ta.pslr, ta.w_maj * 100, ta.w_min * 100, ta.w_x * 100, ta.w_y * 100, tb.pslr, tb.w_maj * 100, tb.w_min * 100,
              tb.w_x * 100, tb.w_y * 100);
  EXPECT_GT(tb.pslr, ta.pslr * 1.05) << "PSLR(40 cm) " << tb.pslr << " vs PSLR(10 cm) " << ta.pslr;
  EXPECT_LT(ta.error_m, 0.01);
  EXPECT_LT(tb.error_m, 0.01);
}

TEST(Sar, CoarseToFineFindsTheFullGridPeak) {
  const SarScenario s = loadSarScenario(example("sar_field_5x5.json"));
  const SarPath path = generateSarPath(s.trajectory, s.reader, 3);
  const double k = 4.0 * kPi / s.reader.wavelength();
  for (size_t g : {size_t(0), size_t(6), size_t(12), size_t(18), size_t(24)}) {
    const SarReadings r = simulateSarReadings(s.reader, s.errors, path, s.tags[g], 100 + g);
    const SarBox b = s.grid.boxFor(s.tags[g]);
    const SarPeak full = sarArgmax(sarImage(r, b, k));
    size_t evals = 0;
    const SarPeak c2f = sarCoarseToFine(r, b, k, sarAutoCoarseFactor(b, s.reader.wavelength()), &evals);
    std::printf("  tag %zu (%zu readings): full cell %zu (C %.4f), coarse-to-fine cell %zu (C %.4f), %zu of %zu hypotheses\n", g,
                r.size(), full.index, full.c, c2f.index, c2f.c, evals, b.size());
    EXPECT_EQ(c2f.index, full.index) << "tag " << g;
    EXPECT_EQ(c2f.c, full.c);
    EXPECT_LT(evals * 5, b.size());
  }
}

TEST(Sar, SamplingCriterionWarnsForASparsePath) {
  const SarScenario s = loadSarScenario(example("sar_sparse_path.json"));
  testing::internal::CaptureStderr();
  const SarRunResult r = runSarScenario(s, 1, 1);
  const std::string err = testing::internal::GetCapturedStderr();
  std::printf("  limit %.2f cm, largest step %.2f cm, %d violations; stderr: %s", r.sampling_limit_m * 100, r.max_step_m * 100,
              r.sampling_violations, err.c_str());
  EXPECT_NEAR(r.sampling_limit_m, 0.3456 / (4 * std::sin(SarReader::hpbw() / 2)), 1e-3);
  EXPECT_NEAR(SarReader::hpbw() * 180 / kPi, 65.5, 0.1);
  EXPECT_GT(r.sampling_violations, 0);
  EXPECT_NE(err.find("sampling limit"), std::string::npos);
  const SarRunResult ok = runSarScenario(loadSarScenario(example("sar_fig2a.json")), 1, 1);
  EXPECT_EQ(ok.sampling_violations, 0);
}

TEST(Sar, InvalidScenarioKeysAndGridOption) {
  Json j = loadJsonFile(example("sar_fig2a.json"));
  j["trajectory"]["bogus"] = 1;
  try {
    parseSarScenario(j, "x.json");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    std::printf("  %s %s: %s\n", e.file().c_str(), e.pointer().c_str(), e.message().c_str());
    EXPECT_EQ(e.pointer(), "/trajectory/bogus");
  }
  Json j2 = loadJsonFile(example("sar_fig2a.json"));
  j2["grid"]["step"] = "-1 cm";
  EXPECT_THROW(parseSarScenario(j2, "x.json"), InputError);
  try {
    parseSarGridOption("-1:1,0:1:0.01");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "--grid");
  }
  EXPECT_THROW(parseSarGridOption("-1:1:0.01"), InputError);
  EXPECT_THROW(parseSarGridOption("a:1:0.01,0:1:0.01"), InputError);
  const SarGridSpec g = parseSarGridOption("-2:0:1cm,-2m:0m:0.01,-0.5:0.5:5cm");
  EXPECT_EQ(g.dims, 3);
  const SarBox b = g.boxFor(Eigen::Vector3d::Zero());
  EXPECT_EQ(b.n[0], 201);
  EXPECT_EQ(b.n[2], 21);
}

TEST(Sar, SpeedProfileAnd3dSearch) {
  const SarScenario s = loadSarScenario(example("sar_speed_profile_3d.json"));
  const SarRunResult r = runSarScenario(s, 1, s.seed);
  const SarTagResult& t = r.tags[0];
  std::printf("  3-D, speed profile: %d readings, estimate %.3f %.3f %.3f m, error %.2f cm\n", t.readings, t.estimate.x(), t.estimate.y(),
              t.estimate.z(), t.error_m * 100);
  EXPECT_LT(t.error_m, 0.1);
  const auto h = sarNormalisedHistory(simulateSarReadings(s.reader, s.errors, generateSarPath(s.trajectory, s.reader, 1), s.tags[0], 1));
  ASSERT_FALSE(h.empty());
  EXPECT_NEAR(std::abs(h[0] - std::complex<double>(1.0, 0.0)), 0.0, 1e-12);
}

}  // namespace
}  // namespace tagforge::readout
