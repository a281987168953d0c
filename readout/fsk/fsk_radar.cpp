// HD-FMCW radar presets for the fsk engine (parameter table in fsk.h).
//
// "tinyrad": Analog Devices EV-TINYRAD24G (Hawkeye Sec. 4.3, 5.2): 24.00-24.25 GHz, 8 dBm, periodic
// back-to-back chirps of T = 32 us, N = 1025 chirps (a 32.8 ms interrogation: 1024 tag IDs 30.5 Hz
// apart), complex IF at 1 MHz, so N_s = 32 samples per chirp and a maximum range of
// f_s c / (2 S) = 19.2 m (S = B / T = 7.8 THz/s, 52 kHz per metre of range): the indoor set-up.
// "tinyrad-outdoor": T = 8.192 ms with 8192 samples per chirp at 1 MHz (Hawkeye 5.2), N = 2048
// (a 16.8 s interrogation; IDs 0.06 Hz apart), S = 30.5 GHz/s, 203 Hz per metre, maximum range
// 4.9 km at complex sampling; the long chirp trades update rate for range.
// "tinyrad-hawkeye": the same with N_s = 8191 (T = 8.191 ms), the sample count the authors'
// published script indexes (see the preset).
// Antenna gains (13 dBi patch arrays) and the noise figure (12 dB) are assumptions for the
// EV-TINYRAD24G's 4-patch arrays and its ADF5901/ADF5904 chain.
#include <cmath>
#include <stdexcept>

#include "core/error.h"
#include "core/units.h"
#include "readout/fsk/fsk.h"

namespace tagforge::readout {

namespace {
constexpr double kC = 299792458.0;
double dbToLin(double db) { return std::pow(10.0, db / 10.0); }
}  // namespace

int FskRadar::samplesPerChirp() const { return static_cast<int>(std::lround(period_s * sample_rate_hz)); }
double FskRadar::slope() const { return bandwidth_hz / period_s; }
double FskRadar::centreFrequency() const { return f_start_hz + 0.5 * bandwidth_hz; }
double FskRadar::wavelength() const { return kC / centreFrequency(); }
double FskRadar::rangeOfBeat(double f) const { return f * kC / (2.0 * slope()); }
double FskRadar::beatOfRange(double r) const { return 2.0 * r * slope() / kC; }
double FskRadar::maxRange() const { return rangeOfBeat(sample_rate_hz); }
double FskRadar::maxRangeReal() const { return rangeOfBeat(0.5 * sample_rate_hz); }
double FskRadar::idSpacingHz() const { return 1.0 / (chirps * period_s); }
double FskRadar::interrogationS() const { return chirps * period_s; }

std::vector<std::string> fskRadarPresetNames() { return {"tinyrad", "tinyrad-outdoor", "tinyrad-hawkeye"}; }

FskRadar fskRadarPreset(const std::string& name) {
  FskRadar r;
  r.name = name;
  r.tx_power_w = dbToLin(8.0) * 1e-3;
  r.gain_tx = r.gain_rx = dbToLin(13.0);
  r.noise_figure = dbToLin(12.0);
  if (name == "tinyrad") return r;
  if (name == "tinyrad-outdoor") {
    r.period_s = 8.192e-3;
    r.chirps = 2048;
    return r;
  }
  if (name == "tinyrad-hawkeye") {
    // Hawkeye Sec. 5's default set-up as the authors' HawkeyeSuperResolution.m reads it: 1 TX,
    // 1 RX, 2048 chirps; the script's index arithmetic (8 * 8192 / (N + 1) bins) needs N + 1 a
    // power of two, so its files hold N = 8191 samples per chirp (docs/readout-capture.md); the
    // "8192 samples per chirp" of the paper is that setting. T = N / f_s = 8.191 ms.
    r.period_s = 8.191e-3;
    r.chirps = 2048;
    return r;
  }
  throw std::invalid_argument("unknown fsk radar preset \"" + name +
                              "\"; known: \"tinyrad\", \"tinyrad-outdoor\", \"tinyrad-hawkeye\"");
}

FskRadar parseFskRadar(ObjectReader& r) {
  FskRadar p;
  if (r.has("preset")) {
    const std::string name = r.string("preset");
    try {
      p = fskRadarPreset(name);
    } catch (const std::invalid_argument& e) {
      r.fail("preset", e.what());
    }
  } else {
    p = fskRadarPreset("tinyrad");
    p.name = "custom";
  }
  p.f_start_hz = r.quantity("start_frequency", Quantity::Frequency, p.f_start_hz, Bounds::closed(1e9, 1e12));
  p.bandwidth_hz = r.quantity("bandwidth", Quantity::Frequency, p.bandwidth_hz, Bounds{0.0, 10e9, true, false});
  p.period_s = r.quantity("chirp_period", Quantity::Time, p.period_s, Bounds{0.0, 1.0, true, false});
  p.sample_rate_hz = r.quantity("sample_rate", Quantity::Frequency, p.sample_rate_hz, Bounds{0.0, 1e9, true, false});
  const double ns = p.period_s * p.sample_rate_hz;
  if (std::abs(ns - std::round(ns)) > 1e-6 * ns || ns < 4)
    r.fail(r.has("sample_rate") ? "sample_rate" : "chirp_period",
           "chirp_period x sample_rate must be an integer number of samples >= 4, got " + std::to_string(ns));
  p.chirps = static_cast<int>(r.integer("chirps", p.chirps, Bounds::closed(2, 1e6)));
  if (double(p.chirps) * ns > 2e8) r.fail("chirps", "the interrogation exceeds 2e8 samples");
  p.tx_power_w = r.quantity("tx_power", Quantity::Power, p.tx_power_w, Bounds{0.0, 10.0, true, false});
  p.gain_tx = r.quantity("gain_tx", Quantity::Gain, p.gain_tx, Bounds::closed(1.0, 1e4));
  p.gain_rx = r.quantity("gain_rx", Quantity::Gain, p.gain_rx, Bounds::closed(1.0, 1e4));
  p.noise_figure = r.quantity("noise_figure", Quantity::Gain, p.noise_figure, Bounds::closed(1.0, 1e4));
  p.rx_count = static_cast<int>(r.integer("rx_count", p.rx_count, Bounds::closed(1, 16)));
  p.impairments = parseFskImpairments(r);
  auto vec = [&](const std::string& key, Eigen::Vector3d def, bool unit) {
    if (!r.has(key)) return def;
    const auto t = r.triple(key, unit ? Quantity::Dimensionless : Quantity::Length, unit);
    return Eigen::Vector3d(t[0], t[1], t[2]);
  };
  p.position = vec("position", p.position, false);
  p.boresight = vec("boresight", p.boresight, true);
  p.array_axis = vec("array_axis", p.array_axis, true);
  if (std::abs(p.array_axis.dot(p.boresight)) > 1e-6) r.fail("array_axis", "must be perpendicular to \"boresight\"");
  r.finish();
  return p;
}

}  // namespace tagforge::readout
