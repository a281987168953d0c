// fsk scenarios end to end (examples/fsk_*.json): localization, Van Atta tags, moving tags.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "readout/fsk/fsk_scenario.h"

namespace tagforge::readout {
namespace {

std::string example(const std::string& name) { return std::string(TAGFORGE_SOURCE_DIR) + "/examples/" + name; }

TEST(FskScenario, HundredTagsLocalizedIn3dFromThreeRadars) {
  const FskScenario s = loadFskScenario(example("fsk_3d_100_tags.json"));
  ASSERT_EQ(s.tags.size(), 100u);
  const FskRunResult r = runFskScenario(s, 1, 1);
  std::printf("  100 tags, 3 radars: %d localized, median 3-D error %.2f mm, p90 %.2f mm, processing %.1f ms\n", r.detected,
              r.median_error_m * 1e3, r.p90_error_m * 1e3, r.seconds * 1e3);
  EXPECT_EQ(r.detected, 100);
  EXPECT_LT(r.median_error_m, 0.005) << "Hawkeye reports a median of a few mm";
}

TEST(FskScenario, TwoRadarsLocalizeIn2dAt100m) {
  const FskRunResult r = runFskScenario(loadFskScenario(example("fsk_2d_two_radars.json")), 1, 2);
  std::printf("  2-D, radars 100 m apart: %d/%d, median %.2f mm\n", r.detected, r.total, r.median_error_m * 1e3);
  EXPECT_EQ(r.detected, r.total);
  EXPECT_LT(r.median_error_m, 0.03);
}

TEST(FskScenario, RangingTo160mBeatsPlainFmcwSixtyFold) {
  const FskRunResult r = runFskScenario(loadFskScenario(example("fsk_1d_ranging.json")), 2, 3);
  double fft2 = 0.0, err2 = 0.0;
  for (const auto& t : r.tags) {
    fft2 += t.range_fft_error_m * t.range_fft_error_m;
    err2 += t.error_m * t.error_m;
    std::printf("  %6.1f m: error %.2f mm (CRB %.2f mm), plain FMCW %.1f mm\n", t.truth[0], t.error_m * 1e3, t.crb_m * 1e3,
                t.range_fft_error_m * 1e3);
  }
  EXPECT_EQ(r.detected, r.total);
  EXPECT_GT(std::sqrt(fft2 / err2), 60.0) << "RMS over 20-160 m: HD-FMCW vs the FFT peak of one chirp";
}

TEST(FskScenario, VanAttaTagWithOscillatorOffsetNeedsFmElimination) {
  FskScenario s = loadFskScenario(example("fsk_vaa_tag.json"));
  ASSERT_TRUE(s.tags[0].vaa);
  const FskRunResult with = runFskScenario(s, 1, 4);
  s.processing.fm_elimination = false;
  const FskRunResult without = runFskScenario(s, 1, 4);
  std::printf("  VAA tag at 40 m, +300 ppm: with f_m elimination %.3f mm; without: detected %d, error %.3g mm\n",
              with.tags[0].error_m * 1e3, without.detected, without.tags[0].error_m * 1e3);
  EXPECT_EQ(with.detected, 1);
  EXPECT_LT(with.tags[0].error_m, 0.004);
  EXPECT_TRUE(without.detected == 0 || without.tags[0].error_m > 0.02);
}

// The bundled 100-tag example is Hawkeye's own board on a grid (tag_grid "vaa"): every tag is a
// Van Atta tag with the board's two modulator states; "rcs" and "vaa" together are refused.
TEST(FskScenario, TagGridOfVanAttaTags) {
  const FskScenario s = loadFskScenario(example("fsk_3d_100_tags.json"));
  ASSERT_EQ(s.tags.size(), 100u);
  for (const auto& t : s.tags) ASSERT_TRUE(t.vaa);
  EXPECT_NE(s.tags[0].vaa_file.find("hawkeye_tag.json"), std::string::npos) << s.tags[0].vaa_file;
  const Json bad = Json::parse(R"({"tag_grid": {"nx": 2, "ny": 1, "x": [0, 1], "y": [0, 0], "z": 5, "fm": ["40 kHz", "60 kHz"],
                                   "rcs": "0 dBsm", "vaa": "hawkeye_tag.json"}})");
  try {
    parseFskScenario(bad, "s.json");
    FAIL() << "rcs and vaa together were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/tag_grid/rcs"), std::string::npos) << e.what();
  }
}

TEST(FskScenario, MovingTagIsTracked) {
  const FskRunResult r = runFskScenario(loadFskScenario(example("fsk_moving_tag.json")), 1, 5);
  ASSERT_EQ(r.tags.size(), 2u);
  const FskTagResult& m = r.tags[0];
  std::printf("  17 cm/s tag: mobile %d, %zu updates, track RMS error %.3f mm; static tag mobile %d\n", int(m.mobile),
              m.track.size(), m.track_rms_error_m * 1e3, int(r.tags[1].mobile));
  EXPECT_TRUE(m.mobile);
  EXPECT_FALSE(r.tags[1].mobile);
  EXPECT_GE(m.track.size(), 4u);
  EXPECT_LT(m.track_rms_error_m, 0.01);
}

TEST(FskScenario, BadScenarioNamesThePointer) {
  const Json j = Json::parse(R"({"tags": [{"fm": "50 kHz", "position": [0, 0, 5], "rcs": "0 dBsm", "colour": 2}]})");
  try {
    parseFskScenario(j, "s.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/tags/0/colour"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseFskScenario(Json::parse(R"({"mode": "3d", "tags": [{"fm": 5e4, "position": [0, 0, 5]}]})"), "s.json"),
               InputError);
  EXPECT_THROW(parseFskScenario(Json::parse(R"({"radar": {"preset": "tinyrad", "sample_rate": "1.1 MHz", "chirp_period": "33.3 us"},
                                  "tags": [{"fm": 5e4, "position": [0, 0, 5]}]})"), "s.json"),
               InputError);
}

}  // namespace
}  // namespace tagforge::readout

namespace tagforge::readout {
namespace {

TEST(FskScenario, SingleRadarRangeAndAngleOfArrival) {
  const FskRunResult r = runFskScenario(loadFskScenario(example("fsk_range_angle.json")), 1, 6);
  for (const auto& t : r.tags) {
    std::printf("  tag %d: (%.4f, %.4f) m vs (%.1f, %.1f) m, error %.1f mm\n", t.id, t.estimate[0], t.estimate[1], t.truth[0],
                t.truth[1], t.error_m * 1e3);
    EXPECT_LT(t.error_m, 0.05) << "AoA from 4 RX at lambda/2: ~0.1 deg at this SNR";
  }
  EXPECT_EQ(r.detected, 2);
}

}  // namespace
}  // namespace tagforge::readout
