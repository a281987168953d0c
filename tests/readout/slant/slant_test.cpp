// The slant-range readout against MilliSign (Fig. 7, Sec. 7.2.1, 7.2.2, 7.3.5).
#include <gtest/gtest.h>

#include <cmath>

#include "readout/slant/scene.h"
#include "readout/slant/slant.h"
#include "readout/slant/synth.h"
#include "support/near.h"
#include "millisign_tag.h"

namespace tagforge::readout {
namespace {

constexpr double kDeg = M_PI / 180.0;

using test::millisignTag;

SceneTag sceneTag(const std::string& name, const std::string& bits) {
  SceneTag t;
  t.name = name;
  t.cr = millisignTag(bits);
  t.model = sbrCrModel(t.cr, 8.0);
  return t;
}

// Fig. 7: four point reflectors "1101", sigma1 / sigma0 = 20 dB, d_x = 2 R_res, r = 10 m.
struct Fig7 {
  RadarParams radar = idealRadar(radarPreset("ti-iwr1443"));
  std::vector<Scatterer> scat;
  RadarPose pose;
  std::vector<double> bitRange;
  Fig7(double thetaDeg, double sigma1 = 1.0) {
    const double dx = 2 * radar.rangeResolution();
    pose = radarPoseAt(10.0, thetaDeg * kDeg, 0.0, Vec3(-1.5 * dx, 0, 0));
    const std::string bits = "1101";
    for (int n = 0; n < 4; ++n) {
      const double sigma = bits[size_t(n)] == '1' ? sigma1 : sigma1 / 100.0;
      scat.push_back({Vec3(-n * dx, 0, 0), cd(std::sqrt(sigma), 0.0), 0, n, 0});
      bitRange.push_back((Vec3(-n * dx, 0, 0) - pose.position).norm());
    }
  }
  IfCube cube(uint64_t seed) const {
    SynthOptions o;
    o.seed = seed;
    return synthesize(radar, scat, pose, o);
  }
};

// Power ratio P10 (dB) between the weakest '1' and what the engine reports at the '0' slot
// (the strongest point within R_res / 4 of it, or nothing: then the weakest point overall).
double p10Db(const std::vector<CloudPoint>& cloud, const Fig7& f, double rres) {
  double weakest1 = 1e300, at0 = 0.0, floor = 1e300;
  for (const auto& c : cloud) floor = std::min(floor, c.power_w);
  for (int n = 0; n < 4; ++n) {
    double best = 0.0;
    for (const auto& c : cloud)
      if (std::abs(c.range_m - f.bitRange[size_t(n)]) <= 0.25 * rres) best = std::max(best, c.power_w);
    if (n == 2) at0 = best > 0 ? best : floor;
    else weakest1 = std::min(weakest1, best > 0 ? best : 1e-300);
  }
  return 10 * std::log10(weakest1 / at0);
}

TEST(SlantFig7, RootMusicDecodes1101AndFftDoesNot) {
  const Fig7 f(45.0);
  const IfCube cube = f.cube(7);
  SlantProcessing music;
  const FrameResult rm = processFrame(cube, f.radar, f.pose, music, 4);
  ASSERT_FALSE(rm.tags.empty()) << "Root-MUSIC found no tag cluster among " << rm.cloud.size() << " points";
  EXPECT_EQ(rm.tags.front().bits, "1101");
  SlantProcessing fft;
  fft.engine = Engine::Fft;
  const FrameResult ff = processFrame(cube, f.radar, f.pose, fft, 4);
  const bool fftDecoded = !ff.tags.empty() && ff.tags.front().bits == "1101";
  EXPECT_FALSE(fftDecoded) << "the range FFT (R_res " << f.radar.rangeResolution() << " m) should not resolve bits "
                           << 2 * f.radar.rangeResolution() * std::sin(45 * kDeg) << " m apart in slant range";
}

TEST(SlantFig7, RootMusicKeepsBitPowerRatioAcrossLookAngles) {
  const double rres = idealRadar(radarPreset("ti-iwr1443")).rangeResolution();
  double minMusic = 1e9, minFft = 1e9;
  for (double th = 30.0; th <= 60.0 + 1e-9; th += 5.0) {
    const Fig7 f(th);
    const IfCube cube = f.cube(uint64_t(th));
    SlantProcessing music;
    music.music.keep_noise_roots = true;
    const auto pm = pointCloud(spectralPoints(cube, music), f.radar, f.pose, music);
    // The FFT's bit powers: its (Hann, 4x zero-padded) range profile at the bits' ranges.
    RangeFftParams fp;
    int nfft = 0;
    const std::vector<double> prof = rangeProfile(cube, fp, &nfft);
    auto at = [&](double range) {
      long b = std::lround(f.radar.freqOfRange(range) * nfft);
      b = ((b % nfft) + nfft) % nfft;
      return prof[size_t(b)];
    };
    const double weakest1 = std::min({at(f.bitRange[0]), at(f.bitRange[1]), at(f.bitRange[3])});
    const double rm = p10Db(pm, f, rres), rf = 10 * std::log10(weakest1 / at(f.bitRange[2]));
    std::printf("  theta %4.1f deg: P10 Root-MUSIC %6.1f dB, FFT %6.1f dB\n", th, rm, rf);
    minMusic = std::min(minMusic, rm);
    minFft = std::min(minFft, rf);
  }
  EXPECT_GT(minMusic, 10.0) << "Root-MUSIC's bit-1/bit-0 power ratio (sigma1/sigma0 = 20 dB) over theta 30-60 deg";
  EXPECT_LT(minFft, minMusic) << "the FFT baseline degrades at some look angles";
}

TEST(SlantReadout, MilliSign11000101At12p6m) {
  Scene s;
  s.tags.push_back(sceneTag("tag", "11000101"));
  SlantRun run;
  run.frames = 8;
  run.seed = 3;
  const SlantReadout r = readSlant(idealRadar(radarPreset("ti-iwr1443")), s, SlantProcessing{}, 12.6, 45 * kDeg, 0.0, run);
  const TagReadout& t = r.tags.front();
  std::printf("  decoded %s rate %.3f SNR %.1f dB range err %.2f mm az %.3f el %.3f deg\n", t.decoded.c_str(),
              t.detection_rate, t.snr_db, t.range_error_m * 1e3, t.azimuth_error_deg, t.elevation_error_deg);
  EXPECT_EQ(t.decoded, "11000101");
  EXPECT_GE(t.detection_rate, 0.99);
  EXPECT_LT(t.range_error_m, 0.01) << "MilliSign measured 3.5 mm";
  EXPECT_LT(t.azimuth_error_deg, 2.0) << "MilliSign measured 0.55 deg";
  EXPECT_LT(t.elevation_error_deg, 2.0) << "MilliSign measured 0.97 deg";
  EXPECT_GT(t.snr_db, 17.5) << "MilliSign's detection threshold";
}

TEST(SlantReadout, DeterministicForSeed) {
  Scene s;
  s.tags.push_back(sceneTag("tag", "11000101"));
  SlantRun run;
  run.frames = 2;
  run.seed = 11;
  const RadarParams radar = idealRadar(radarPreset("ti-iwr1443"));
  const SlantReadout a = readSlant(radar, s, SlantProcessing{}, 10.0, 50 * kDeg, 5 * kDeg, run);
  const SlantReadout b = readSlant(radar, s, SlantProcessing{}, 10.0, 50 * kDeg, 5 * kDeg, run);
  EXPECT_EQ(a.tags[0].snr_db, b.tags[0].snr_db);
  EXPECT_EQ(a.last.cloud.size(), b.last.cloud.size());
}

TEST(SlantReadout, TwoTagsHorizontalAndVerticalInOneFrame) {
  Scene s;
  s.tags.push_back(sceneTag("horizontal", "10000101"));
  SceneTag v = sceneTag("vertical", "10001001");
  // Standing up, facing the radar's side, its CRs opening upward: tag x -> world z,
  // tag y -> world -y, tag z -> world x.
  Eigen::Matrix3d rot;
  // tag y -> world -y, tag z -> world x, then turned 13.1 deg about z to face the radar's ground track.
  rot << 0, 0, 1, 0, -1, 0, 1, 0, 0;
  v.worldFromTag.linear() = Eigen::AngleAxisd(13.1 * kDeg, Vec3::UnitZ()).toRotationMatrix() * rot;
  v.worldFromTag.translation() = Vec3(-4.0, -3.0, 0.6);
  s.tags.push_back(v);
  SlantRun run;
  run.frames = 4;
  const SlantReadout r = readSlant(idealRadar(radarPreset("ti-iwr1443")), s, SlantProcessing{}, 12.6, 45 * kDeg, 0.0, run);
  for (const auto& t : r.tags)
    std::printf("  %s: decoded %s rate %.3f SNR %.1f dB\n", t.name.c_str(), t.decoded.c_str(), t.detection_rate, t.snr_db);
  ASSERT_EQ(r.tags.size(), 2u);
  EXPECT_EQ(r.tags[0].decoded, "10000101");
  EXPECT_EQ(r.tags[1].decoded, "10001001");
  EXPECT_GE(r.tags[0].detection_rate, 0.75);
  EXPECT_GE(r.tags[1].detection_rate, 0.75);
}

TEST(SlantReadout, MetalWallAndVanDoNotStopDetection) {
  Scene s;
  s.tags.push_back(sceneTag("tag", "11000101"));
  // A 2 m x 2 m metal wall 1 m beyond the tag's far end, facing the radar side, and a van-sized
  // scatterer (20 dBsm) 1.5 m behind the tag.
  PlateClutter wall;
  wall.centre = Vec3(-0.6 - 1.0, 0.0, 1.0);
  wall.normal = Vec3::UnitX();
  wall.u = Vec3::UnitY();
  wall.width = wall.height = 2.0;
  wall.cell = 0.1;
  s.plates.push_back(wall);
  s.points.push_back({Vec3(-0.6 - 1.5, 1.0, 1.0), 100.0});
  SlantRun run;
  run.frames = 4;
  const SlantReadout r = readSlant(idealRadar(radarPreset("ti-iwr1443")), s, SlantProcessing{}, 12.6, 45 * kDeg, 0.0, run);
  const TagReadout& t = r.tags.front();
  std::printf("  with wall and van: decoded %s rate %.3f SNR %.1f dB (%zu cloud points)\n", t.decoded.c_str(),
              t.detection_rate, t.snr_db, r.last.cloud.size());
  EXPECT_EQ(t.decoded, "11000101");
  EXPECT_GE(t.detection_rate, 0.75);
}

}  // namespace
}  // namespace tagforge::readout

namespace tagforge::readout {
namespace {

double meanTagPowerDb(const SlantReadout& r) {
  double sum = 0.0;
  int n = 0;
  for (const auto& t : r.last.tags)
    for (int i : t.points) {
      sum += 10 * std::log10(r.last.cloud[size_t(i)].power_w);
      ++n;
    }
  return n ? sum / n : -1e9;
}

TEST(SlantReadout, DirectSbrOfWholeTagAgreesWithPointModel) {
  Scene s;
  s.tags.push_back(sceneTag("tag", "11000101"));
  SlantRun run;
  run.frames = 2;
  const RadarParams radar = idealRadar(radarPreset("ti-iwr1443"));
  const SlantReadout points = readSlant(radar, s, SlantProcessing{}, 12.6, 45 * kDeg, 0.0, run);
  run.direct_sbr = true;
  run.direct.rays_per_lambda = 6.0;
  const SlantReadout direct = readSlant(radar, s, SlantProcessing{}, 12.6, 45 * kDeg, 0.0, run);
  const double pp = meanTagPowerDb(points), pd = meanTagPowerDb(direct);
  std::printf("  bit power: point model %.2f dBW, direct SBR %.2f dBW; decoded %s / %s\n", pp, pd,
              points.tags[0].decoded.c_str(), direct.tags[0].decoded.c_str());
  EXPECT_EQ(direct.tags[0].decoded, "11000101");
  EXPECT_NEAR(pd, pp, 4.0) << "whole-tag SBR (couplings, base plate) vs independent CRs";
  EXPECT_LT(direct.tags[0].range_error_m, 0.01);
}

TEST(SlantReadout, MovingRadarAndFogStillDecode) {
  Scene s;
  s.tags.push_back(sceneTag("tag", "11000101"));
  s.velocity = Vec3(5.0, 5.0, 0.0);  // MilliSign 7.3.4 flew up to 10 m/s
  s.atmospheric_loss_db_per_m = weatherLoss("fog");
  SlantRun run;
  run.frames = 4;
  const SlantReadout r = readSlant(idealRadar(radarPreset("ti-iwr1443")), s, SlantProcessing{}, 12.0, 45 * kDeg, 0.0, run);
  const TagReadout& t = r.tags.front();
  std::printf("  7 m/s in fog: decoded %s rate %.2f SNR %.1f dB range err %.2f mm\n", t.decoded.c_str(), t.detection_rate,
              t.snr_db, t.range_error_m * 1e3);
  EXPECT_EQ(t.decoded, "11000101");
  EXPECT_GE(t.detection_rate, 0.75);
  // Range-Doppler coupling: 2 v_r / lambda shifts the beat by v_r f_c T_c / B of range (a few mm).
  EXPECT_LT(t.range_error_m, 0.02);
}

TEST(SlantReadout, SandGroundClutterKeepsTheTagAbove) {
  Scene s;
  s.tags.push_back(sceneTag("tag", "11000101"));
  GroundClutter g;
  g.surface = "sand";
  g.gamma = groundGamma("sand");
  g.extent = 2.0;
  g.cell = 0.05;
  s.ground = g;
  SlantRun run;
  run.frames = 2;
  const SlantReadout r = readSlant(idealRadar(radarPreset("ti-iwr1443")), s, SlantProcessing{}, 5.0 * std::sqrt(2.0), 45 * kDeg, 0.0, run);
  const TagReadout& t = r.tags.front();
  std::printf("  on sand: decoded %s rate %.2f SNR %.1f dB\n", t.decoded.c_str(), t.detection_rate, t.snr_db);
  EXPECT_EQ(t.decoded, "11000101");
}

}  // namespace
}  // namespace tagforge::readout
