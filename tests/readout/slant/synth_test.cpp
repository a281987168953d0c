// IF synthesis and scene geometry against closed forms (radar equation, beat frequency, array
// phase, Doppler, thermal noise, PO plate).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "core/error.h"
#include "em/po_solver.h"
#include "geometry/generators.h"
#include "readout/slant/scene.h"
#include "readout/slant/synth.h"
#include "support/near.h"

namespace tagforge::readout {
namespace {

constexpr double kC = 299792458.0;

RadarParams iwr() { return idealRadar(radarPreset("ti-iwr1443")); }

// A radar at (r, 0, 0) looking along -x (boresight), h = -y, e = +z.
RadarPose poseOnX(double r) { return radarPoseAt(r, M_PI / 2, 0.0, Vec3::Zero()); }

TEST(Synth, PosePointsBoresightAtTarget) {
  const RadarPose p = radarPoseAt(12.6, 45.0 * M_PI / 180, 0.0, Vec3(-0.3, 0, 0));
  EXPECT_NEAR((p.b() - (Vec3(-0.3, 0, 0) - p.position).normalized()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(p.h().z(), 0.0, 1e-12) << "h must be horizontal";
  EXPECT_NEAR((p.h().cross(p.e()) - p.b()).norm(), 0.0, 1e-12) << "(h, e, b) right-handed";
  EXPECT_GT(p.e().z(), 0.0) << "e points up";
}

TEST(Synth, RangeFrequencyRoundTrip) {
  const RadarParams r = iwr();
  EXPECT_NEAR(r.maxUnaliasedRange(), 19.2, 0.05);
  for (double R : {0.3, 5.0, 9.5, 9.7, 12.6, 15.0, 19.0}) {
    const double f = r.freqOfRange(R);
    EXPECT_GE(f, -0.5);
    EXPECT_LT(f, 0.5);
    EXPECT_NEAR(r.rangeOfFreq(f), R, 1e-9) << "R " << R << " f " << f;
  }
}

TEST(Synth, SingleScattererMatchesRadarEquationAndBeatFrequency) {
  const RadarParams radar = iwr();
  const RadarPose pose = poseOnX(10.0);
  const std::vector<Scatterer> sc = {{Vec3::Zero(), cd(1.0, 0.0), -1, -1, -1}};  // sigma = 1 m^2 at boresight
  SynthOptions o;
  o.noise = false;
  const IfCube cube = synthesize(radar, sc, pose, o);
  const double pr = receivedPower(radar, 1.0, 10.0, radar.antenna.peak_gain, radar.antenna.peak_gain);
  const cd* x = cube.seq(0, 0);
  EXPECT_NEAR_REL(std::norm(x[0]), pr, 2e-3) << "P_r from Eq. 1 at 10 m, 1 m^2";
  // Beat frequency: the phase step between samples. Channel 0's two-way path is 2 R up to the
  // element offsets (mm), so compare with the range the channel actually sees.
  const double step = std::arg(x[1] / x[0]) / (2 * M_PI);
  const double expected = radar.freqOfRange(10.0);
  EXPECT_NEAR(step, expected, 2e-4) << "cycles/sample";
  EXPECT_NEAR(radar.rangeOfFreq(step), 10.0, 5e-3) << "m";
}

TEST(Synth, ArrayPhaseGivesAzimuthAndElevation) {
  const RadarParams radar = iwr();
  const RadarPose pose = poseOnX(10.0);
  const double az = 12.0 * M_PI / 180, el = -7.0 * M_PI / 180;
  const Vec3 u = std::sin(az) * std::cos(el) * pose.h() + std::sin(el) * pose.e() + std::cos(az) * std::cos(el) * pose.b();
  const std::vector<Scatterer> sc = {{pose.position + 10.0 * u, cd(0.1, 0.0), -1, -1, -1}};
  SynthOptions o;
  o.noise = false;
  const IfCube cube = synthesize(radar, sc, pose, o);
  const auto va = radar.virtualArray();
  ASSERT_EQ(va.size(), 12u);
  // TX0 x RX0..3 are row positions 0..3; TX2 (index 2) x RX gives 4..7; TX1 is the upper row at 2..5.
  const double uh = std::arg(cube.seq(1, 0)[0] * std::conj(cube.seq(0, 0)[0])) / M_PI;
  const double ue = std::arg(cube.seq(4, 0)[0] * std::conj(cube.seq(2, 0)[0])) / M_PI;  // (tx1, rx0) at (2, 1) vs (tx0, rx2) at (2, 0)
  // Sample 0 is at the chirp's start frequency f_0: the element phase step is pi (f_0 / f_c) u.
  const double scale = (radar.center_freq_hz - 0.5 * radar.bandwidth_hz) / radar.center_freq_hz;
  EXPECT_NEAR(uh, scale * std::sin(az) * std::cos(el), 2e-4);
  EXPECT_NEAR(ue, scale * std::sin(el), 2e-4);
  EXPECT_NEAR(va[4].h, va[2].h, 1e-15);
  EXPECT_NEAR(va[4].e - va[2].e, 0.5 * radar.wavelength(), 1e-15);
}

TEST(Synth, DopplerPhaseAcrossChirps) {
  const RadarParams radar = iwr();
  RadarPose pose = poseOnX(10.0);
  pose.velocity = Vec3(-2.0, 0, 0);  // closing at 2 m/s
  const std::vector<Scatterer> sc = {{Vec3::Zero(), cd(1.0, 0.0), -1, -1, -1}};
  SynthOptions o;
  o.noise = false;
  const IfCube cube = synthesize(radar, sc, pose, o);
  const double loop = radar.txCount() * radar.chirp_interval_s;
  const double dphi = std::arg(cube.seq(0, 1)[0] * std::conj(cube.seq(0, 0)[0]));
  // The path shrinks by 2 v T: the phase -k d grows by 2 k v T (k at the chirp start frequency).
  const double k0 = 2 * M_PI * (radar.center_freq_hz - 0.5 * radar.bandwidth_hz) / kC;
  const double expected = std::remainder(2.0 * k0 * 2.0 * loop, 2 * M_PI);
  EXPECT_NEAR(std::remainder(dphi - expected, 2 * M_PI), 0.0, 1e-3) << "dphi " << dphi << " expected " << expected;
}

TEST(Synth, ThermalNoisePowerIsKTBF) {
  const RadarParams radar = iwr();
  SynthOptions o;
  o.seed = 42;
  const IfCube cube = synthesize(radar, {}, poseOnX(10.0), o);
  double p = 0.0;
  for (const cd& v : cube.data) p += std::norm(v);
  p /= double(cube.data.size());
  const double n0 = kBoltzmann * radar.temperature_k * radar.noise_bandwidth_hz * radar.noise_figure;
  EXPECT_NEAR_REL(p, n0, 0.01) << "mean |w|^2 over " << cube.data.size() << " samples";
  // Deterministic for a seed.
  const IfCube again = synthesize(radar, {}, poseOnX(10.0), o);
  EXPECT_EQ(cube.data[12345], again.data[12345]);
}

TEST(Synth, FogAttenuatesTwoWay) {
  const RadarParams radar = iwr();
  const std::vector<Scatterer> sc = {{Vec3::Zero(), cd(1.0, 0.0), -1, -1, -1}};
  SynthOptions clear, fog;
  clear.noise = fog.noise = false;
  fog.atmospheric_loss_db_per_m = weatherLoss("fog");
  const double a = std::norm(synthesize(radar, sc, poseOnX(50.0), clear).seq(0, 0)[0]);
  const double b = std::norm(synthesize(radar, sc, poseOnX(50.0), fog).seq(0, 0)[0]);
  EXPECT_NEAR(10 * std::log10(a / b), 2.0 * 50.0 * 0.02, 1e-3) << "2 dB/100 m over 2 x 50 m";
}

TEST(Synth, PlateAmplitudeMatchesPoSolver) {
  const double f = 79e9, w = 0.075, h = 0.05;
  geometry::PlateParams pp{w, h};
  const geometry::Mesh plate = geometry::makePlate(pp);
  em::PoOptions po;
  const em::PoSolver solver(plate, po);
  for (double thetaDeg : {0.0, 0.3, 1.0}) {
    em::Direction d{thetaDeg * M_PI / 180, 0.0};
    const cd ref = solver.solve(d, std::nullopt, {f})[0][em::Pol::VV];
    const Vec3 radar = 1e4 * em::directionVector(d);
    const cd mine = platePoAmplitude(Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), w, h, radar, f);
    EXPECT_NEAR_REL(std::abs(mine), std::abs(ref), 2e-3) << "theta " << thetaDeg;
    EXPECT_LT(std::abs(std::remainder(std::arg(mine) - std::arg(ref), 2 * M_PI)), 1e-2) << "theta " << thetaDeg;
  }
  const double lambda = kC / f;
  EXPECT_NEAR_REL(std::norm(platePoAmplitude(Vec3::Zero(), Vec3::UnitZ(), Vec3::UnitX(), w, h, Vec3(0, 0, 100), f)),
                  4 * M_PI * std::pow(w * h, 2) / (lambda * lambda), 1e-9);
}

TEST(Synth, SceneRejectsUnknownKeysWithPointer) {
  const Json j = Json::parse(R"({"points": [{"position": [0, 0, 1], "rcs": "10 dBsm", "colour": 1}]})");
  try {
    parseScene(j, "scene.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/points/0/colour"), std::string::npos) << e.what();
  }
  const Json bad = Json::parse(R"({"ground": {"surface": "lava"}})");
  EXPECT_THROW(parseScene(bad, "scene.json"), InputError);
}

TEST(Synth, SceneTagsGiveOneScattererPerCrAndFlatZeros) {
  Scene s;
  SceneTag t;
  t.cr.bits = "1101";
  t.cr.d_x = 0.075;
  t.cr.n_y = 3;
  t.cr.p_y = 0.036;
  t.cr.a1 = t.cr.a2 = 0.023;
  t.cr.a3 = 0.069;
  t.model = sbrCrModel(t.cr, 6.0);
  s.tags.push_back(t);
  const RadarPose pose = radarPoseAt(10.0, 45 * M_PI / 180, 0.0, sceneLookAt(s));
  const auto sc = sceneScatterers(s, pose, 79e9);
  ASSERT_EQ(sc.size(), 3u * 3u + 1u);
  double sig1 = 0.0, sig0 = 0.0;
  for (const auto& x : sc) (x.row >= 0 ? sig1 : sig0) = std::max(x.row >= 0 ? sig1 : sig0, std::norm(x.s));
  EXPECT_GT(10 * std::log10(sig1 / sig0), 15.0) << "CR " << sig1 << " m^2 vs flat '0' cell " << sig0 << " m^2";
}

}  // namespace
}  // namespace tagforge::readout
