// readout/radar: the ti-iwr1443 preset, JSON overrides, the radar equation (MilliSign Eq. 1, 2).
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "readout/radar.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::readout;

namespace {
RadarParams parse(const Json& j) {
  ObjectReader r(j, "radar.json", "");
  return parseRadar(r);
}
}  // namespace

TEST(Radar, PresetIwr1443) {
  const RadarParams p = radarPreset("ti-iwr1443");
  EXPECT_NEAR_REL(p.center_freq_hz, 79e9, 1e-12);
  EXPECT_NEAR_REL(p.bandwidth_hz, 4e9, 1e-12);
  EXPECT_NEAR_REL(p.rangeResolution(), 0.0375, 1e-3);
  EXPECT_NEAR_REL(p.sample_rate_hz, 4.6545e6, 1e-4);
  EXPECT_NEAR_REL(p.maxUnaliasedRange(), 19.2, 2e-3);  // 512 samples x R_res / 1, c T f_s / 2B
  EXPECT_NEAR_REL(p.tx_power_w, 0.015849, 1e-4);      // 12 dBm
  EXPECT_NEAR_DB(p.antenna.peak_gain, fromDb(10.5), 1e-9);
  EXPECT_NEAR_DB(p.noise_figure, fromDb(15.0), 1e-9);
  EXPECT_THROW(radarPreset("nope"), std::invalid_argument);
}

TEST(Radar, JsonPresetWithOverridesAndUnknownKeys) {
  const RadarParams p = parse({{"preset", "ti-iwr1443"}, {"tx_power", "10 dBm"}, {"noise_figure", "12 dB"}});
  EXPECT_NEAR_REL(p.tx_power_w, 0.01, 1e-9);
  EXPECT_NEAR_DB(p.noise_figure, fromDb(12.0), 1e-9);
  EXPECT_NEAR_REL(p.bandwidth_hz, 4e9, 1e-12);
  try {
    parse({{"preset", "ti-iwr1443"}, {"txpower", "10 dBm"}});
    FAIL() << "unknown key accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/txpower");
  }
  try {
    parse({{"preset", "xyz"}});
    FAIL() << "unknown preset accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/preset");
  }
  try {
    parse({{"center_frequency", "79 GHz"}});
    FAIL() << "incomplete custom radar accepted";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("required"), std::string::npos) << e.what();
  }
}

TEST(Radar, CustomRadarWithoutPreset) {
  const RadarParams p = parse(Json::parse(R"({"center_frequency": "24 GHz", "bandwidth": "250 MHz",
      "chirp_duration": "100 us", "samples": 256, "tx_power": "10 dBm",
      "antenna": {"peak_gain": "12 dBi", "beamwidth_e": "20 deg", "beamwidth_h": "40 deg"},
      "noise_figure": "10 dB", "losses": "3 dB"})"));
  EXPECT_EQ(p.name, "custom");
  EXPECT_NEAR_REL(p.wavelength(), kSpeedOfLight / 24e9, 1e-12);
  EXPECT_NEAR_REL(p.sample_rate_hz, 2.56e6, 1e-12);  // samples span the chirp by default
  EXPECT_NEAR_REL(p.noise_bandwidth_hz, 2.56e6, 1e-12);
  EXPECT_NEAR_REL(p.rangeResolution(), 0.5995849, 1e-6);
  EXPECT_NEAR_DB(p.losses, fromDb(3.0), 1e-9);
  EXPECT_NEAR_REL(p.antenna.beamwidth_h, degToRad(40), 1e-12);
}

TEST(Radar, ReceivedPowerMatchesHandCalculation) {
  RadarParams p = radarPreset("ti-iwr1443");
  // Hand calculation: Pt = 15.849 mW, G = 11.220 (10.5 dBi), lambda = c / 79 GHz = 3.79484 mm,
  // sigma = 1 m^2, r = 10 m: Pt G^2 lambda^2 sigma / ((4 pi)^3 r^4)
  // = 0.015849 * 125.89 * 1.44008e-5 / (1984.40 * 1e4) = 1.44794e-12 W.
  const double g = fromDb(10.5);
  const double pr = receivedPower(p, 1.0, 10.0, g, g);
  EXPECT_NEAR_REL(pr, 1.44794e-12, 1e-4);
  // Noise: k T0 B F = 1.380649e-23 * 290 * 4.65455e6 * 31.6228 = 5.8932e-13 W.
  EXPECT_NEAR_REL(noisePower(p), 5.8932e-13, 1e-4);
  // SNR with G_p = 512: 1.44794e-12 * 512 / 5.8932e-13 = 1257.9 (31.0 dB).
  EXPECT_NEAR_REL(snr(p, 1.0, 10.0, g, g), 1257.9, 1e-3);
}

TEST(Radar, InverseFourthPowerLaw) {
  const RadarParams p = radarPreset("ti-iwr1443");
  const double g = p.antenna.peak_gain;
  for (double r : {1.0, 3.0, 12.6}) {
    EXPECT_NEAR_REL(receivedPower(p, 0.1, 2 * r, g, g), receivedPower(p, 0.1, r, g, g) / 16, 1e-12) << "r = " << r;
    EXPECT_NEAR_REL(receivedPower(p, 0.4, r, g, g), 4 * receivedPower(p, 0.1, r, g, g), 1e-12) << "r = " << r;
  }
}

TEST(Radar, MaxRangeIsTheInverseOfSnr) {
  RadarParams p = radarPreset("ti-iwr1443");
  const double g = p.antenna.peak_gain;
  for (double sigma : {1e-3, 0.05, 2.0}) {
    const double th = fromDb(17.5);
    const double r = maxRange(p, sigma, th, g, g);
    EXPECT_NEAR_REL(snr(p, sigma, r, g, g), th, 1e-9) << "sigma = " << sigma << " r = " << r;
    EXPECT_NEAR_REL(requiredRcs(p, r, th, g, g), sigma, 1e-9) << "r = " << r;
  }
  // Eq. 12: four times the RCS (n_y = 2) is sqrt(2) times the range.
  EXPECT_NEAR_REL(maxRange(p, 0.4, 10.0, g, g), std::sqrt(2.0) * maxRange(p, 0.1, 10.0, g, g), 1e-12);
  // Losses of 12 dB cost a factor 2 in range (10^(12/40) = 1.995: range goes as L^(-1/4)).
  RadarParams lossy = p;
  lossy.losses = fromDb(12.0);
  EXPECT_NEAR_REL(maxRange(p, 0.1, 10.0, g, g) / maxRange(lossy, 0.1, 10.0, g, g), std::pow(10.0, 12.0 / 40), 1e-12);
  EXPECT_NEAR_DB(snr(p, 0.1, 5.0, g, g), snr(lossy, 0.1, 5.0, g, g) * fromDb(12.0), 1e-9);
  // A minimum detectable power replaces the noise model.
  p.min_detectable_power_w = 1e-13;
  EXPECT_NEAR_REL(receivedPower(p, 0.1, maxRange(p, 0.1, 56.0, g, g), g, g), 1e-13, 1e-9);
}

TEST(Radar, GaussianPatternIsThreeDbDownAtHalfBeamwidth) {
  const AntennaPattern a = radarPreset("ti-iwr1443").antenna;
  EXPECT_NEAR_DB(a.gain(0, 0), a.peak_gain, 1e-12);
  EXPECT_NEAR_DB(a.gain(a.beamwidth_e / 2, 0), a.peak_gain / fromDb(3.0), 1e-9);
  EXPECT_NEAR_DB(a.gain(0, a.beamwidth_h / 2), a.peak_gain / fromDb(3.0), 1e-9);
}
