// FMCW radar presets and the link budget; the parameter table is in radar.h.
#include "readout/radar.h"

#include <algorithm>
#include <stdexcept>

#include "core/error.h"

namespace tagforge::readout {

hardware::Impairments iwr1443Impairments() {
  // Calibrated defaults; every value and its source is in the parameter tables of
  // readout/hardware/*.h and in docs/readout.md (error budget, calibration).
  hardware::Impairments m;
  m.antenna.enabled = true;
  m.receiver.enabled = true;
  m.phase_noise.enabled = true;
  m.chirp.enabled = true;
  m.chirp.slope_error = 1e-4;     // fit: range error at (12.6 m, 45, 0) (MilliSign 7.2.1)
  m.chirp.quadratic_hz = 0.5e6;
  m.channels.enabled = true;
  m.channels.tx_phase_rms = degToRad(2.5);
  m.channels.rx_phase_rms = degToRad(5.0);
  m.channels.gain_rms_db = 0.5;
  m.channels.position_rms = 50e-6;
  m.channels.seed = 1;
  m.leakage.enabled = true;
  m.losses.enabled = true;
  m.losses.radome = fromDb(2.0);
  m.losses.implementation = fromDb(0.0);  // fit: with tag.rcs_loss, MilliSign Fig. 11e (docs/readout.md)
  m.ground.enabled = true;
  m.tag.enabled = true;
  m.tag.roughness_rms = 3.2e-6;   // CNC-machined aluminium, Ra 3.2 um (MilliSign 8.2: CNC)
  m.tag.face_angle_rms = degToRad(0.25);  // ISO 2768-m angular tolerance (tag_as_built.h)
  m.tag.rcs_loss = fromDb(12.0);          // fit: MilliSign Fig. 17e (tag_as_built.h)
  return m;
}

RadarParams idealRadar(RadarParams p) {
  p.impairments = hardware::Impairments::none();
  return p;
}

hardware::AntennaModel antennaModel(const RadarParams& radar) {
  hardware::AntennaModel a;
  a.peak_gain = radar.antenna.peak_gain;
  a.beamwidth_e = radar.antenna.beamwidth_e;
  a.beamwidth_h = radar.antenna.beamwidth_h;
  const auto& b = radar.impairments.antenna;
  if (b.enabled) {
    a.kind = b.kind;
    a.elements_e = b.elements_e;
    a.spacing_e = b.spacing_e;
    a.front_to_back = b.front_to_back;
  }
  a.prepare();
  return a;
}

double effectiveNoiseFigure(const RadarParams& radar) {
  return radar.impairments.receiver.enabled ? radar.impairments.receiver.noise_figure : radar.noise_figure;
}

double impairmentLoss(const RadarParams& radar) {
  const auto& l = radar.impairments.losses;
  double loss = l.enabled ? l.radome * l.implementation : 1.0;
  loss *= effectiveNoiseFigure(radar) / radar.noise_figure;
  return loss;
}

double impairedSnr(const RadarParams& radar, double sigma_m2, double r_m, double u_h, double u_e, double u_b) {
  const double g = antennaModel(radar).gain(u_h, u_e, u_b);
  return snr(radar, sigma_m2, r_m, g, g) / impairmentLoss(radar);
}

double codingSnrFromBudget(double snr_b, double columns, double rho) {
  if (!(snr_b > 1.0)) return 0.0;
  const double m = 1.0 - 1.0 / std::sqrt(snr_b);
  return m * m / (1.0 / (2.0 * columns * snr_b) + rho * rho);
}

double AntennaPattern::gain(double off_e, double off_h) const {
  const double ue = off_e / beamwidth_e, uh = off_h / beamwidth_h;
  return peak_gain * std::pow(10.0, -1.2 * (ue * ue + uh * uh));
}

double RadarParams::wavelength() const { return kSpeedOfLight / center_freq_hz; }
double RadarParams::rangeResolution() const { return kSpeedOfLight / (2.0 * bandwidth_hz); }
double RadarParams::maxUnaliasedRange() const {
  return sample_rate_hz * kSpeedOfLight * chirp_duration_s / (2.0 * bandwidth_hz);
}
double RadarParams::processingGain() const {
  return static_cast<double>(samples) * static_cast<double>(chirps_integrated);
}

double RadarParams::chirpSlope() const { return bandwidth_hz / chirp_duration_s; }

double RadarParams::rangeOfFreq(double freq) const {
  double u = -freq - std::floor(-freq);  // in [0, 1)
  return u * maxUnaliasedRange();
}

double RadarParams::freqOfRange(double range_m) const {
  double f = -range_m / maxUnaliasedRange();
  f -= std::floor(f + 0.5);
  return f;
}

std::vector<VirtualElement> RadarParams::virtualArray() const {
  std::vector<VirtualElement> v;
  const double half = 0.5 * wavelength();
  for (int t = 0; t < txCount(); ++t)
    for (int r = 0; r < rxCount(); ++r)
      v.push_back({t, r, (mimo.tx[t][0] + mimo.rx[r][0]) * half, (mimo.tx[t][1] + mimo.rx[r][1]) * half});
  return v;
}

std::vector<std::string> radarPresetNames() { return {"ti-iwr1443", "generic"}; }

RadarParams radarPreset(const std::string& name) {
  if (name == "ti-iwr1443") {
    RadarParams p;
    p.name = name;
    p.center_freq_hz = 79e9;
    p.bandwidth_hz = 4e9;
    p.chirp_duration_s = 110e-6;
    p.samples = 512;
    p.sample_rate_hz = 512.0 / 110e-6;  // 4.6545 Msps
    p.chirps = 32;
    p.chirps_integrated = 1;
    p.tx_power_w = fromDb(12.0) * 1e-3;
    p.antenna.peak_gain = fromDb(10.5);
    p.antenna.beamwidth_e = degToRad(28.0);
    p.antenna.beamwidth_h = degToRad(56.0);
    p.noise_figure = fromDb(15.0);
    p.noise_bandwidth_hz = p.sample_rate_hz;
    p.chirp_interval_s = 200e-6;
    p.mimo.tx = {{0, 0}, {2, 1}, {4, 0}};
    p.mimo.rx = {{0, 0}, {1, 0}, {2, 0}, {3, 0}};
    p.impairments = iwr1443Impairments();
    return p;
  }
  if (name == "generic") {
    RadarParams p;
    p.name = name;
    p.center_freq_hz = 77e9;
    p.bandwidth_hz = 1e9;
    p.chirp_duration_s = 50e-6;
    p.samples = 256;
    p.sample_rate_hz = 256.0 / 50e-6;
    p.chirps = 64;
    p.tx_power_w = fromDb(10.0) * 1e-3;
    p.antenna.peak_gain = fromDb(12.0);
    p.antenna.beamwidth_e = degToRad(30.0);
    p.antenna.beamwidth_h = degToRad(60.0);
    p.noise_figure = fromDb(12.0);
    p.noise_bandwidth_hz = p.sample_rate_hz;
    p.chirp_interval_s = 60e-6;
    p.mimo.tx = {{0, 0}};
    p.mimo.rx = {{0, 0}, {1, 0}, {2, 0}, {3, 0}};
    return p;
  }
  std::string known;
  for (const auto& n : radarPresetNames()) known += (known.empty() ? "" : ", ") + ("\"" + n + "\"");
  throw std::invalid_argument("unknown radar preset \"" + name + "\"; known presets: " + known);
}

RadarParams parseRadar(ObjectReader& r) {
  RadarParams p;
  const bool hasPreset = r.has("preset");
  if (hasPreset) {
    const std::string name = r.string("preset");
    try {
      p = radarPreset(name);
    } catch (const std::invalid_argument& e) {
      r.fail("preset", e.what());
    }
  } else {
    p.name = "custom";
  }
  // Without a preset every key without a default is required: reading with the current
  // (zero) value as default and checking afterwards keeps one code path.
  auto q = [&](const std::string& key, Quantity qu, double cur, Bounds b) {
    if (!hasPreset && !r.has(key)) r.fail(key, "required (no \"preset\" given)");
    return r.quantity(key, qu, cur, b);
  };
  p.center_freq_hz = q("center_frequency", Quantity::Frequency, p.center_freq_hz, Bounds::closed(1e9, 1e12));
  p.bandwidth_hz = q("bandwidth", Quantity::Frequency, p.bandwidth_hz, Bounds{0.0, 0.5 * p.center_freq_hz, true, false});
  p.chirp_duration_s = q("chirp_duration", Quantity::Time, p.chirp_duration_s, Bounds{0.0, 10e-3, true, false});
  if (!hasPreset && !r.has("samples")) r.fail("samples", "required (no \"preset\" given)");
  p.samples = static_cast<int>(r.integer("samples", p.samples, Bounds::closed(1, 65536)));
  const bool rateGiven = r.has("sample_rate");
  p.sample_rate_hz = r.quantity("sample_rate", Quantity::Frequency,
                                rateGiven || hasPreset ? p.sample_rate_hz : p.samples / p.chirp_duration_s,
                                Bounds{0.0, 1e9, true, false});
  if (!rateGiven && hasPreset && (r.has("samples") || r.has("chirp_duration")))
    p.sample_rate_hz = p.samples / p.chirp_duration_s;  // keep the preset's "samples span the chirp"
  p.chirps = static_cast<int>(r.integer("chirps", p.chirps, Bounds::closed(1, 65536)));
  p.chirps_integrated = static_cast<int>(r.integer("chirps_integrated", p.chirps_integrated,
                                                   Bounds::closed(1, static_cast<double>(p.chirps))));
  p.tx_power_w = q("tx_power", Quantity::Power, p.tx_power_w, Bounds{0.0, 100.0, true, false});
  if (auto a = r.objectOptional("antenna")) {
    p.antenna.peak_gain = a->quantity("peak_gain", Quantity::Gain, hasPreset ? p.antenna.peak_gain : 1.0,
                                      Bounds::closed(1.0, 1e6));
    p.antenna.beamwidth_e = a->quantity("beamwidth_e", Quantity::Angle,
                                        hasPreset ? p.antenna.beamwidth_e : degToRad(180.0),
                                        Bounds{0.0, kPi, true, false});
    p.antenna.beamwidth_h = a->quantity("beamwidth_h", Quantity::Angle,
                                        hasPreset ? p.antenna.beamwidth_h : degToRad(180.0),
                                        Bounds{0.0, kPi, true, false});
    a->finish();
  } else if (!hasPreset) {
    r.fail("antenna", "required (no \"preset\" given): {\"peak_gain\", \"beamwidth_e\", \"beamwidth_h\"}");
  }
  const bool nbGiven = r.has("noise_bandwidth");
  p.noise_bandwidth_hz = r.quantity("noise_bandwidth", Quantity::Frequency, p.sample_rate_hz, Bounds{0.0, 1e9, true, false});
  if (!nbGiven) p.noise_bandwidth_hz = p.sample_rate_hz;
  p.temperature_k = r.quantity("temperature", Quantity::Dimensionless, p.temperature_k, Bounds{0.0, 1000.0, true, false});
  p.losses = r.quantity("losses", Quantity::Gain, p.losses, Bounds::closed(1.0, 1e6));
  p.min_detectable_power_w = r.quantityOptional("min_detectable_power", Quantity::Power, Bounds::positive());
  const bool nfNeeded = !p.min_detectable_power_w.has_value();
  if (!hasPreset && nfNeeded && !r.has("noise_figure"))
    r.fail("noise_figure", "required (no \"preset\" and no \"min_detectable_power\" given)");
  p.noise_figure = r.quantity("noise_figure", Quantity::Gain, p.noise_figure, Bounds::closed(1.0, 1e4));
  p.chirp_interval_s = r.quantity("chirp_interval", Quantity::Time,
                                  hasPreset ? std::max(p.chirp_interval_s, p.chirp_duration_s) : p.chirp_duration_s,
                                  Bounds::closed(p.chirp_duration_s, 1.0));
  if (hasPreset && !r.has("chirp_interval") && p.chirp_interval_s < p.chirp_duration_s) p.chirp_interval_s = p.chirp_duration_s;
  if (auto m = r.objectOptional("mimo")) {
    auto readPairs = [&](const std::string& key) {
      std::vector<std::array<double, 2>> out;
      const Json& a = m->raw(key);
      const std::string ptr = m->pointer(key);
      if (!a.is_array() || a.empty() || a.size() > 16)
        throw InputError(m->file(), ptr, "expected an array of 1..16 [h, e] pairs (units of lambda/2)");
      for (size_t i = 0; i < a.size(); ++i) {
        const Json& e = a[i];
        if (!e.is_array() || e.size() != 2 || !e[0].is_number() || !e[1].is_number() ||
            !std::isfinite(e[0].get<double>()) || !std::isfinite(e[1].get<double>()) ||
            std::abs(e[0].get<double>()) > 1e3 || std::abs(e[1].get<double>()) > 1e3)
          throw InputError(m->file(), jsonPointerChild(ptr, i), "expected [h, e]: two finite numbers (lambda/2 units, |.| <= 1000)");
        out.push_back({e[0].get<double>(), e[1].get<double>()});
      }
      return out;
    };
    p.mimo.tx = readPairs("tx");
    p.mimo.rx = readPairs("rx");
    m->finish();
  } else if (!hasPreset) {
    p.mimo.tx = {{0, 0}};
    p.mimo.rx = {{0, 0}};
  }
  p.impairments = hardware::parseImpairments(r, "impairments", p.impairments);
  r.finish();
  return p;
}

Json radarJson(const RadarParams& p) {
  Json j = {{"name", p.name},
            {"center_frequency_hz", p.center_freq_hz},
            {"bandwidth_hz", p.bandwidth_hz},
            {"chirp_duration_s", p.chirp_duration_s},
            {"sample_rate_hz", p.sample_rate_hz},
            {"samples", p.samples},
            {"chirps", p.chirps},
            {"chirps_integrated", p.chirps_integrated},
            {"tx_power_w", p.tx_power_w},
            {"tx_power_dbm", toDb(p.tx_power_w * 1e3)},
            {"antenna",
             {{"peak_gain_dbi", toDb(p.antenna.peak_gain)},
              {"beamwidth_e_deg", radToDeg(p.antenna.beamwidth_e)},
              {"beamwidth_h_deg", radToDeg(p.antenna.beamwidth_h)},
              {"pattern", "gaussian: G_dB = G0_dB - 12 ((e/bw_e)^2 + (h/bw_h)^2)"}}},
            {"noise_figure_db", toDb(p.noise_figure)},
            {"noise_bandwidth_hz", p.noise_bandwidth_hz},
            {"temperature_k", p.temperature_k},
            {"losses_db", toDb(p.losses)},
            {"range_resolution_m", p.rangeResolution()},
            {"max_unaliased_range_m", p.maxUnaliasedRange()},
            {"processing_gain_db", toDb(p.processingGain())},
            {"chirp_interval_s", p.chirp_interval_s},
            {"mimo", {{"tx_lambda_half", p.mimo.tx}, {"rx_lambda_half", p.mimo.rx}, {"virtual_channels", p.txCount() * p.rxCount()}}}};
  if (p.min_detectable_power_w) j["min_detectable_power_w"] = *p.min_detectable_power_w;
  // Only an impaired radar writes the key: ideal radars' JSON (design.json) stays as before.
  if (p.impairments.any()) j["impairments"] = hardware::impairmentsJson(p.impairments);
  return j;
}

double receivedPower(const RadarParams& radar, double sigma_m2, double r_m, double gain_tx, double gain_rx) {
  const double lambda = radar.wavelength();
  const double fourPi3 = std::pow(4.0 * kPi, 3);
  return radar.tx_power_w * gain_tx * gain_rx * lambda * lambda * sigma_m2 / (fourPi3 * std::pow(r_m, 4));
}

double noisePower(const RadarParams& radar) {
  return kBoltzmann * radar.temperature_k * radar.noise_bandwidth_hz * radar.noise_figure;
}

double minDetectablePower(const RadarParams& radar, double snr_threshold) {
  if (radar.min_detectable_power_w) return *radar.min_detectable_power_w;
  return noisePower(radar) * radar.losses * snr_threshold / radar.processingGain();
}

double snr(const RadarParams& radar, double sigma_m2, double r_m, double gain_tx, double gain_rx) {
  const double pr = receivedPower(radar, sigma_m2, r_m, gain_tx, gain_rx);
  if (radar.min_detectable_power_w) return pr / *radar.min_detectable_power_w;
  return pr * radar.processingGain() / (noisePower(radar) * radar.losses);
}

double maxRange(const RadarParams& radar, double sigma_m2, double snr_threshold, double gain_tx, double gain_rx) {
  // receivedPower at 1 m over S_min, to the 1/4 (Eq. 2).
  const double pr1 = receivedPower(radar, sigma_m2, 1.0, gain_tx, gain_rx);
  return std::pow(pr1 / minDetectablePower(radar, snr_threshold), 0.25);
}

double requiredRcs(const RadarParams& radar, double r_m, double snr_threshold, double gain_tx, double gain_rx) {
  const double prPerSigma = receivedPower(radar, 1.0, r_m, gain_tx, gain_rx);
  return minDetectablePower(radar, snr_threshold) / prPerSigma;
}

}  // namespace tagforge::readout
