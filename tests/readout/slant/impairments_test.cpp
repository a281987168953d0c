// The impaired chain: "none" is the ideal chain bit for bit, parsing errors carry their JSON
// pointer, and the calibrated ti-iwr1443 preset against MilliSign's measured figures
// (Sec. 7.2.1, 7.3.2 / Fig. 11e, Fig. 17e) with ONE parameter set.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "core/error.h"
#include "readout/slant/scene.h"
#include "readout/slant/slant.h"
#include "readout/slant/synth.h"
#include "support/near.h"
#include "millisign_tag.h"

namespace tagforge::readout {
namespace {

constexpr double kDeg = M_PI / 180.0;

geometry::CrArrayParams millisign8() { return test::millisignTag("11000101"); }

Scene tagScene() {
  Scene s;
  SceneTag t;
  t.name = "tag";
  t.cr = millisign8();
  t.model = sbrCrModel(t.cr, 8.0);
  s.tags.push_back(t);
  return s;
}

RadarParams parse(const std::string& text) {
  const Json j = Json::parse(text);
  ObjectReader r(j, "radar.json", "");
  return parseRadar(r);
}

TEST(Impairments, NoneIsTheIdealChainBitForBit) {
  const RadarParams a = idealRadar(radarPreset("ti-iwr1443"));
  const RadarParams b = parse(R"({"preset": "ti-iwr1443", "impairments": "none"})");
  EXPECT_FALSE(b.impairments.any());
  std::vector<Scatterer> sc = {{Vec3(-0.1, 0.02, 0.0), cd(0.05, 0.01), 0, 0, 0}};
  const RadarPose pose = radarPoseAt(10.0, 45 * kDeg, 0.0, Vec3::Zero());
  SynthOptions o;
  const IfCube ca = synthesize(a, sc, pose, o), cb = synthesize(b, sc, pose, o);
  ASSERT_EQ(ca.data.size(), cb.data.size());
  for (size_t i = 0; i < ca.data.size(); ++i) ASSERT_EQ(ca.data[i], cb.data[i]) << "sample " << i;
  // Every block switched off one by one is also the ideal chain.
  const RadarParams c = parse(R"({"preset": "ti-iwr1443", "impairments": {"antenna": "none", "receiver": {"enabled": false},
    "phase_noise": "none", "chirp": "none", "channels": "none", "leakage": "none", "losses": "none", "ground": "none", "tag": "none"}})");
  EXPECT_FALSE(c.impairments.any());
  EXPECT_TRUE(radarPreset("ti-iwr1443").impairments.any()) << "the preset carries the calibrated impairments";
}

TEST(Impairments, BadKeysUnitsAndRangesNameTheirPointer) {
  auto expectPtr = [](const std::string& text, const std::string& ptr) {
    try {
      parse(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(ptr), std::string::npos) << e.what() << " (expected " << ptr << ")";
    }
  };
  expectPtr(R"({"preset": "ti-iwr1443", "impairments": {"receiver": {"bogus": 1}}})", "/impairments/receiver/bogus");
  expectPtr(R"({"preset": "ti-iwr1443", "impairments": {"nope": {}}})", "/impairments/nope");
  expectPtr(R"({"preset": "ti-iwr1443", "impairments": {"receiver": {"hpf_corner": "175 parsec"}}})", "/impairments/receiver/hpf_corner");
  expectPtr(R"({"preset": "ti-iwr1443", "impairments": {"losses": {"implementation": "-3 dB"}}})", "/impairments/losses/implementation");
  expectPtr(R"({"preset": "ti-iwr1443", "impairments": {"phase_noise": {"mask": [[1e6, -93], [1e5, -80]]}}})", "/impairments/phase_noise/mask/1/0");
  expectPtr(R"({"preset": "ti-iwr1443", "impairments": "some"})", "/impairments");
  const RadarParams ok = parse(R"({"preset": "ti-iwr1443", "impairments": {"losses": {"implementation": "3 dB"}, "channels": "none"}})");
  EXPECT_PRED_FORMAT3(tagforge::test::nearRel, ok.impairments.losses.implementation, std::pow(10.0, 0.3), 1e-12);
  EXPECT_FALSE(ok.impairments.channels.enabled);
  EXPECT_TRUE(ok.impairments.receiver.enabled) << "blocks not given keep the preset's";
}

SlantReadout readAt(const RadarParams& radar, double r, double thetaDeg, double phiDeg, int frames, uint64_t seed = 1) {
  SlantRun run;
  run.frames = frames;
  run.seed = seed;
  return readSlant(radar, tagScene(), SlantProcessing{}, r, thetaDeg * kDeg, phiDeg * kDeg, run);
}

void print(const char* what, const TagReadout& t) {
  std::printf("  %s: decoded %s rate %.3f SNR %.1f dB range err %.2f mm az %.3f el %.3f deg\n", what, t.decoded.c_str(),
              t.detection_rate, t.snr_db, 1e3 * t.range_error_m, t.azimuth_error_deg, t.elevation_error_deg);
}

// MilliSign 7.2.1: 3.5 mm, 0.55 / 0.97 deg at (12.6 m, 45, 0); accepted 1.75-7 mm, 0.28-1.1 / 0.5-1.9 deg.
TEST(CalibratedPreset, AccuracyAtThePapersPose) {
  const TagReadout t = readAt(radarPreset("ti-iwr1443"), 12.6, 45, 0, 32).tags.front();
  print("(12.6 m, 45, 0) impaired", t);
  std::printf("  measured (MilliSign 7.2.1): 3.5 mm, 0.55 / 0.97 deg\n");
  EXPECT_GE(t.range_error_m, 1.75e-3);
  EXPECT_LE(t.range_error_m, 7e-3);
  EXPECT_GE(t.azimuth_error_deg, 0.28);
  EXPECT_LE(t.azimuth_error_deg, 1.1);
  EXPECT_GE(t.elevation_error_deg, 0.5);
  EXPECT_LE(t.elevation_error_deg, 1.9);
}

// MilliSign 7.3.2 / Fig. 11e: detection >= 0.9 at 10 m, < 0.9 at 15 m at (45, 0), (60, 0); < 0.9
// at 15 m at (45, 15). One test per look angle (16 frames each, ~10 s).
void detectionAt(double th, double ph) {
  const RadarParams radar = radarPreset("ti-iwr1443");
  const int frames = 16;
  const TagReadout near10 = readAt(radar, 10.0, th, ph, frames).tags.front();
  const TagReadout far15 = readAt(radar, 15.0, th, ph, frames).tags.front();
  char buf[64];
  std::snprintf(buf, sizeof buf, "(10 m, %.0f, %.0f)", th, ph);
  print(buf, near10);
  std::snprintf(buf, sizeof buf, "(15 m, %.0f, %.0f)", th, ph);
  print(buf, far15);
  if (ph == 0.0) {
    EXPECT_GE(near10.detection_rate, 0.9) << "theta " << th << " (measured: >= 0.9)";
  }
  EXPECT_LT(far15.detection_rate, 0.9) << "theta " << th << " phi " << ph << " (measured: < 0.9)";
}

TEST(CalibratedPreset, DetectionRateAgainstDistanceAt45_0) { detectionAt(45.0, 0.0); }
TEST(CalibratedPreset, DetectionRateAgainstDistanceAt60_0) { detectionAt(60.0, 0.0); }
TEST(CalibratedPreset, DetectionRateAgainstDistanceAt45_15) { detectionAt(45.0, 15.0); }

// No reads from behind or below the tag plane (the --direct-sbr model does not read there either).
TEST(CalibratedPreset, NothingFromBehindOrBelowTheTagPlane) {
  const RadarParams radar = radarPreset("ti-iwr1443");
  for (double th : {85.0, 90.0, 95.0, 100.0, 180.0}) {
    const TagReadout t = readAt(radar, 10.0, th, 0.0, 4).tags.front();
    char buf[32];
    std::snprintf(buf, sizeof buf, "theta %.0f", th);
    print(buf, t);
    EXPECT_EQ(t.detection_rate, 0.0) << "theta " << th;
  }
}

}  // namespace
}  // namespace tagforge::readout

namespace tagforge::readout {
namespace {

// Per '1' bit: the coherent sum of its CRs' amplitudes, as one scatterer at the bit's mean corner.
std::vector<Scatterer> bitScatterers(const std::vector<Scatterer>& sc, int nbits) {
  std::vector<Scatterer> bits;
  for (int b = 0; b < nbits; ++b) {
    Scatterer s;
    int n = 0;
    for (const auto& x : sc)
      if (x.tag == 0 && x.bit == b && x.row >= 0) {
        s.s += x.s;
        s.position += x.position;
        ++n;
      }
    if (n == 0) continue;
    s.position /= n;
    s.bit = b;
    bits.push_back(s);
  }
  return bits;
}

// MilliSign Fig. 17e: at 5 m height and 45 deg slant the n_y = 8 tag stands ~20 dB (15-25) above
// sand and grass; water and metal return less than sand. Tag: the mean '1'-bit power; ground: the
// expected (incoherent) power of the ground cells in the tag's range cell, through the same pattern.
TEST(CalibratedPreset, Fig17eTagAboveGroundSurfaces) {
  const RadarParams radar = radarPreset("ti-iwr1443");
  const Scene scene = tagScene();
  const RadarPose pose = radarPoseAt(5.0 * std::sqrt(2.0), 45 * kDeg, 0.0, sceneLookAt(scene));
  const auto sc = sceneScatterers(scene, pose, radar.center_freq_hz, &radar.impairments);
  const auto bits = bitScatterers(sc, 8);
  ASSERT_FALSE(bits.empty());
  double ptag = 0.0;
  for (const auto& b : bits) ptag += scattererPower(radar, b, pose, 0.0);
  ptag /= double(bits.size());
  const double r0 = (bits.front().position - pose.position).norm(), rres = radar.rangeResolution();
  std::map<std::string, double> over;
  for (const std::string surf : {"sand", "grass", "asphalt", "water", "metal"}) {
    const double gamma = groundGamma(surf), cell = 0.01;
    double pg = 0.0;
    for (double x = -1.0; x <= 1.0; x += cell)
      for (double y = -6.0; y <= 6.0; y += cell) {
        const Vec3 c(x, y, 0.0);
        if (std::abs((c - pose.position).norm() - r0) > 0.5 * rres) continue;
        const double cosi = (pose.position - c).normalized().z();
        Scatterer s;
        s.position = c;
        s.s = std::sqrt(gamma * cosi * cell * cell);
        pg += scattererPower(radar, s, pose, 0.0);
      }
    over[surf] = 10 * std::log10(ptag / pg);
    std::printf("  Fig. 17e: tag over %-7s %.1f dB (measured: ~20 dB over sand and grass; water, metal below sand)\n",
                surf.c_str(), over[surf]);
  }
  for (const char* s : {"sand", "grass"}) {
    EXPECT_GE(over[s], 15.0) << s;
    EXPECT_LE(over[s], 25.0) << s;
  }
  EXPECT_GT(over["water"], over["sand"]);
  EXPECT_GT(over["metal"], over["sand"]);
}

}  // namespace
}  // namespace tagforge::readout

namespace tagforge::readout {
namespace {

class ConstantCr : public CrAmplitudeModel {
 public:
  explicit ConstantCr(double s) : s_(s) {}
  em::Amplitudes amplitude(const em::Direction&, double) const override {
    em::Amplitudes a;
    a[em::Pol::VV] = s_;
    a[em::Pol::HH] = s_;
    return a;
  }
  std::string describe() const override { return "constant"; }

 private:
  double s_;
};

// One SNR: the readout's coding-peak SNR (mu1 - mu0)^2 / sigma^2 against codingSnrFromBudget fed
// by the link budget alone: per-column SNR_b = P_r G_p / N of every bit (radar equation with the
// pattern, samples as G_p), their amplitude spread rho (1/r^2 over the tag) and C = 12 x 32
// columns. Equal point CRs (one row) so the budget knows every amplitude; two levels (SNR_b 27 and
// 16 dB). Every decodable level is spread-bound (2 C SNR_b >> 1 / rho^2): the readout's LS and
// root selection add spread of their own, so the relation holds to ~3 dB (docs/readout.md).
TEST(OneSnr, CodingSnrFollowsTheLinkBudget) {
  const RadarParams radar = idealRadar(radarPreset("ti-iwr1443"));
  for (const double s : {1.0, 0.3}) {
    Scene scene;
    SceneTag t;
    t.name = "tag";
    t.cr = millisign8();
    t.cr.n_y = 1;
    t.flat_zero_cells = false;
    t.model = std::make_shared<ConstantCr>(s);
    scene.tags.push_back(t);
    const RadarPose pose = radarPoseAt(12.6, 45 * kDeg, 0.0, sceneLookAt(scene));
    const auto sc = sceneScatterers(scene, pose, radar.center_freq_hz);
    const double n0 = noisePower(radar);
    double snrb = 0.0, mean = 0.0, m2 = 0.0;
    for (const auto& x : sc) {
      const double p = scattererPower(radar, x, pose, 0.0);
      snrb += p * radar.samples / n0;
      mean += std::sqrt(p);
      m2 += p;
    }
    const double nb = double(sc.size());
    snrb /= nb;
    mean /= nb;
    const double rho = std::sqrt(std::max(0.0, m2 / nb - mean * mean) * nb / (nb - 1)) / mean;
    const double predicted = 10 * std::log10(codingSnrFromBudget(snrb, 12.0 * 32.0, rho));
    SlantRun run;
    run.frames = 8;
    const TagReadout r = readSlant(radar, scene, SlantProcessing{}, 12.6, 45 * kDeg, 0.0, run).tags.front();
    std::printf("  s = %.2f: SNR_b %.1f dB, rho %.4f -> predicted coding SNR %.1f dB; readout %.1f dB (rate %.2f)\n", s,
                10 * std::log10(snrb), rho, predicted, r.snr_db, r.detection_rate);
    EXPECT_NEAR(r.snr_db, predicted, 3.5) << "s = " << s;
  }
}

}  // namespace
}  // namespace tagforge::readout

namespace tagforge::readout {
namespace {

// The error budget of docs/readout.md: the paper's pose with the ideal chain plus one impairment
// block at a time, then all (run by hand: --gtest_also_run_disabled_tests).
TEST(ErrorBudget, DISABLED_OneBlockAtATime) {
  const hardware::Impairments all = iwr1443Impairments();
  auto with = [&](const char* name) {
    RadarParams r = idealRadar(radarPreset("ti-iwr1443"));
    const std::string n = name;
    if (n == "antenna") r.impairments.antenna = all.antenna;
    if (n == "receiver") r.impairments.receiver = all.receiver;
    if (n == "phase_noise") r.impairments.phase_noise = all.phase_noise;
    if (n == "chirp") r.impairments.chirp = all.chirp;
    if (n == "channels") r.impairments.channels = all.channels;
    if (n == "leakage") r.impairments.leakage = all.leakage;
    if (n == "losses") r.impairments.losses = all.losses;
    if (n == "tag") r.impairments.tag = all.tag;
    if (n == "all") r.impairments = all;
    return r;
  };
  for (const char* n : {"none", "antenna", "receiver", "phase_noise", "chirp", "channels", "leakage", "losses", "tag", "all"}) {
    const TagReadout t = readAt(with(n), 12.6, 45, 0, 16).tags.front();
    print(n, t);
  }
}

}  // namespace
}  // namespace tagforge::readout

namespace tagforge::readout {
namespace {

// Ground bounce: a tag lying on the ground has none (the image radar is below its plane, the
// base blocks); a vertical tag facing the radar over metal gets one image per CR, at the CR's
// mirror position, |s'| = |s_CR(toward the image radar)| (|Gamma| = 1).
TEST(GroundBounce, ImagesOnlyWhereTheTagCanSeeTheImageRadar) {
  RadarParams radar = radarPreset("ti-iwr1443");
  Scene flat = tagScene();
  GroundClutter g;
  g.surface = "metal";
  g.gamma = groundGamma("metal");
  g.extent = 0.5;
  g.cell = 0.25;
  flat.ground = g;
  const RadarPose pose = radarPoseAt(10.0, 45 * kDeg, 0.0, sceneLookAt(flat));
  auto images = [](const std::vector<Scatterer>& sc) {
    int n = 0;
    for (const auto& s : sc) n += s.row == -2 ? 1 : 0;
    return n;
  };
  EXPECT_EQ(images(sceneScatterers(flat, pose, radar.center_freq_hz, &radar.impairments)), 0);
  // Vertical tag: normal +x (toward the radar at phi = 0), 1 m above the ground.
  Scene vert = flat;
  vert.tags[0].worldFromTag = Eigen::Translation3d(0, 0, 1.0) * Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY());
  const RadarPose pv = radarPoseAt(10.0, 80 * kDeg, 0.0, sceneLookAt(vert));
  const auto sc = sceneScatterers(vert, pv, radar.center_freq_hz, &radar.impairments);
  std::printf("  vertical tag over metal: %d image scatterers of %zu\n", images(sc), sc.size());
  EXPECT_GT(images(sc), 0);
  for (const auto& s : sc) {
    if (s.row == -2) {
      EXPECT_LT(s.position.z(), 0.0) << "images lie below the ground plane";
    }
  }
  radar.impairments.ground.enabled = false;
  EXPECT_EQ(images(sceneScatterers(vert, pv, radar.center_freq_hz, &radar.impairments)), 0);
}

// The --direct-sbr model (the whole tag mesh by SBR) does not read from below the tag plane
// either: both models agree on where the tag cannot be read.
TEST(CalibratedPreset, DirectSbrReadsNothingFromBelowEither) {
  const RadarParams radar = radarPreset("ti-iwr1443");
  for (double th : {95.0, 180.0}) {
    SlantRun run;
    run.frames = 2;
    run.direct_sbr = true;
    run.direct.frequencies = 8;
    run.direct.rays_per_lambda = 3.0;
    const TagReadout t = readSlant(radar, tagScene(), SlantProcessing{}, 10.0, th * kDeg, 0.0, run).tags.front();
    print(th == 95.0 ? "direct SBR theta 95" : "direct SBR theta 180", t);
    EXPECT_EQ(t.detection_rate, 0.0) << "theta " << th;
  }
}

}  // namespace
}  // namespace tagforge::readout
