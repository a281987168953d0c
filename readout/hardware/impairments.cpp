// Parsing of the radar's "impairments" key (impairments.h).
#include "readout/hardware/impairments.h"

#include <cmath>

#include "core/error.h"
#include "core/units.h"

namespace tagforge::readout::hardware {

namespace {

double dbToLin(double d) { return std::pow(10.0, d / 10.0); }
double linToDb(double l) { return 10.0 * std::log10(l); }

// A value in dB read as a plain number or "N dB" (Quantity::Gain would return linear; the
// table's dB keys are read through it and converted back where the model wants dB).
double readDb(ObjectReader& r, const std::string& key, double def_db, double lo, double hi) {
  if (!r.has(key)) return def_db;
  const Json& v = r.raw(key);
  double d = 0.0;
  if (v.is_number()) {
    d = v.get<double>();
  } else if (v.is_string()) {
    std::string s = v.get<std::string>();
    const auto p = s.find("dB");
    if (p == std::string::npos || p + 2 != s.size()) r.fail(key, "expected a number of dB or \"N dB\", got \"" + s + "\"");
    try {
      size_t used = 0;
      d = std::stod(s.substr(0, p), &used);
      if (s.substr(0, p).find_first_not_of(" \t", used) != std::string::npos) throw std::invalid_argument("junk");
    } catch (const std::exception&) {
      r.fail(key, "expected a number of dB or \"N dB\", got \"" + s + "\"");
    }
  } else {
    r.fail(key, "expected a number of dB or \"N dB\", got " + jsonTypeName(v));
  }
  if (!std::isfinite(d) || d < lo || d > hi)
    r.fail(key, "must be within [" + std::to_string(lo) + ", " + std::to_string(hi) + "] dB");
  return d;
}

// Opens block `key`: nullopt when absent; "none" or "enabled": false disables it.
template <class Block, class Fn>
void block(ObjectReader& r, const std::string& key, Block& b, Fn&& read) {
  const Json* v = r.rawOptional(key);
  if (!v) return;
  if (v->is_string()) {
    if (v->get<std::string>() != "none") r.fail(key, "expected an object or \"none\"");
    b.enabled = false;
    return;
  }
  ObjectReader o(*v, r.file(), r.pointer(key));
  b.enabled = o.boolean("enabled", true);
  read(o);
  o.finish();
}

}  // namespace

Impairments parseImpairments(ObjectReader& r, const std::string& key, const Impairments& base) {
  Impairments imp = base;
  const Json* v = r.rawOptional(key);
  if (!v) return imp;
  if (v->is_string()) {
    if (v->get<std::string>() != "none") r.fail(key, "expected \"none\" or an object of impairment blocks");
    return Impairments::none();
  }
  ObjectReader o(*v, r.file(), r.pointer(key));
  block(o, "antenna", imp.antenna, [&](ObjectReader& b) {
    const std::string m = b.string("model", imp.antenna.kind == AntennaModel::Kind::Gaussian ? "gaussian" : "patch_array");
    if (m == "gaussian") imp.antenna.kind = AntennaModel::Kind::Gaussian;
    else if (m == "patch_array") imp.antenna.kind = AntennaModel::Kind::PatchArray;
    else b.fail("model", "expected \"gaussian\" or \"patch_array\", got \"" + m + "\"");
    imp.antenna.elements_e = int(b.integer("elements_e", imp.antenna.elements_e, Bounds::closed(1, 32)));
    imp.antenna.spacing_e = b.quantity("spacing_e", Quantity::Dimensionless, imp.antenna.spacing_e, Bounds{0.0, 1.0, true, false});
    imp.antenna.front_to_back = dbToLin(readDb(b, "front_to_back", linToDb(imp.antenna.front_to_back), 0.0, 60.0));
  });
  block(o, "receiver", imp.receiver, [&](ObjectReader& b) {
    auto& x = imp.receiver;
    x.noise_figure = dbToLin(readDb(b, "noise_figure", linToDb(x.noise_figure), 0.0, 40.0));
    x.filter.hpf_corner_hz = b.quantity("hpf_corner", Quantity::Frequency, x.filter.hpf_corner_hz, Bounds::closed(0.0, 10e6));
    x.filter.hpf_order = int(b.integer("hpf_order", x.filter.hpf_order, Bounds::closed(1, 8)));
    x.filter.lpf_corner_hz = b.quantity("lpf_corner", Quantity::Frequency, x.filter.lpf_corner_hz, Bounds::closed(0.0, 1e9));
    x.filter.lpf_order = int(b.integer("lpf_order", x.filter.lpf_order, Bounds::closed(1, 8)));
    x.adc_bits = int(b.integer("adc_bits", x.adc_bits, Bounds::closed(0, 24)));
    if (x.adc_bits == 1) b.fail("adc_bits", "must be 0 (no quantization) or 2 .. 24");
    x.adc_headroom = dbToLin(readDb(b, "adc_headroom", linToDb(x.adc_headroom), 0.0, 120.0));
    x.iq_gain = std::pow(10.0, readDb(b, "iq_gain", 20.0 * std::log10(x.iq_gain), -6.0, 6.0) / 20.0);
    x.iq_phase = b.quantity("iq_phase", Quantity::Angle, x.iq_phase, Bounds::closed(-degToRad(30.0), degToRad(30.0)));
    x.dc_offset = dbToLin(readDb(b, "dc_offset", linToDb(x.dc_offset), -200.0, 40.0));
  });
  block(o, "phase_noise", imp.phase_noise, [&](ObjectReader& b) {
    if (!b.has("mask")) return;
    const Json& m = b.raw("mask");
    const std::string ptr = b.pointer("mask");
    if (!m.is_array() || m.empty() || m.size() > 32)
      throw InputError(b.file(), ptr, "expected 1..32 [offset, dBc/Hz] pairs");
    PhaseNoiseMask mask;
    for (size_t i = 0; i < m.size(); ++i) {
      const std::string pi = jsonPointerChild(ptr, i);
      if (!m[i].is_array() || m[i].size() != 2 || !m[i][1].is_number())
        throw InputError(b.file(), pi, "expected [offset (Hz or \"100 kHz\"), L (dBc/Hz, a number)]");
      const double f = ObjectReader::quantityValue(m[i][0], Quantity::Frequency, b.file(), jsonPointerChild(pi, 0),
                                                   Bounds{0.0, 1e9, true, false});
      const double l = m[i][1].get<double>();
      if (!std::isfinite(l) || l < -200.0 || l > -20.0)
        throw InputError(b.file(), jsonPointerChild(pi, 1), "L must be within [-200, -20] dBc/Hz");
      if (!mask.points.empty() && f <= mask.points.back().first)
        throw InputError(b.file(), jsonPointerChild(pi, 0), "offsets must increase");
      mask.points.push_back({f, l});
    }
    imp.phase_noise.mask = mask;
  });
  block(o, "chirp", imp.chirp, [&](ObjectReader& b) {
    imp.chirp.slope_error = 1e-6 * b.quantity("slope_error_ppm", Quantity::Dimensionless, 1e6 * imp.chirp.slope_error,
                                              Bounds::closed(-1e4, 1e4));
    imp.chirp.quadratic_hz = b.quantity("quadratic", Quantity::Frequency, imp.chirp.quadratic_hz, Bounds::closed(-1e9, 1e9));
  });
  block(o, "channels", imp.channels, [&](ObjectReader& b) {
    auto& c = imp.channels;
    c.tx_phase_rms = b.quantity("tx_phase_rms", Quantity::Angle, c.tx_phase_rms, Bounds::closed(0.0, kPi));
    c.rx_phase_rms = b.quantity("rx_phase_rms", Quantity::Angle, c.rx_phase_rms, Bounds::closed(0.0, kPi));
    c.gain_rms_db = readDb(b, "gain_rms", c.gain_rms_db, 0.0, 10.0);
    c.position_rms = b.quantity("position_rms", Quantity::Length, c.position_rms, Bounds::closed(0.0, 0.01));
    c.seed = uint64_t(b.integer("seed", int64_t(c.seed), Bounds::closed(0, 1e15)));
  });
  block(o, "leakage", imp.leakage, [&](ObjectReader& b) {
    imp.leakage.isolation = dbToLin(readDb(b, "isolation", linToDb(imp.leakage.isolation), 0.0, 120.0));
    imp.leakage.distance = b.quantity("distance", Quantity::Length, imp.leakage.distance, Bounds::closed(0.0, 1.0));
  });
  block(o, "losses", imp.losses, [&](ObjectReader& b) {
    imp.losses.radome = dbToLin(readDb(b, "radome", linToDb(imp.losses.radome), 0.0, 30.0));
    imp.losses.implementation = dbToLin(readDb(b, "implementation", linToDb(imp.losses.implementation), 0.0, 40.0));
  });
  block(o, "ground", imp.ground, [&](ObjectReader& b) {
    imp.ground.multipath = b.boolean("multipath", imp.ground.multipath);
    imp.ground.height = b.quantity("height", Quantity::Length, imp.ground.height, Bounds::closed(0.0, 100.0));
  });
  block(o, "tag", imp.tag, [&](ObjectReader& b) {
    auto& t = imp.tag;
    t.face_angle_rms = b.quantity("face_angle_rms", Quantity::Angle, t.face_angle_rms, Bounds::closed(0.0, degToRad(5.0)));
    t.roughness_rms = b.quantity("roughness_rms", Quantity::Length, t.roughness_rms, Bounds::closed(0.0, 1e-3));
    t.variants = int(b.integer("variants", t.variants, Bounds::closed(1, 64)));
    t.seed = uint64_t(b.integer("seed", int64_t(t.seed), Bounds::closed(0, 1e15)));
    t.occlusion = b.boolean("occlusion", t.occlusion);
    t.rcs_loss = dbToLin(readDb(b, "rcs_loss", linToDb(t.rcs_loss), 0.0, 40.0));
  });
  o.finish();
  return imp;
}

Json impairmentsJson(const Impairments& imp) {
  if (!imp.any()) return "none";
  Json j = Json::object();
  auto off = [](bool e) { return e ? Json() : Json("none"); };
  j["antenna"] = imp.antenna.enabled
                     ? Json{{"model", imp.antenna.kind == AntennaModel::Kind::Gaussian ? "gaussian" : "patch_array"},
                            {"elements_e", imp.antenna.elements_e},
                            {"spacing_e", imp.antenna.spacing_e},
                            {"front_to_back_db", linToDb(imp.antenna.front_to_back)}}
                     : off(false);
  const auto& x = imp.receiver;
  j["receiver"] = x.enabled ? Json{{"noise_figure_db", linToDb(x.noise_figure)},
                                   {"hpf_corner_hz", x.filter.hpf_corner_hz},
                                   {"hpf_order", x.filter.hpf_order},
                                   {"lpf_corner_hz", x.filter.lpf_corner_hz},
                                   {"lpf_order", x.filter.lpf_order},
                                   {"adc_bits", x.adc_bits},
                                   {"adc_headroom_db", linToDb(x.adc_headroom)},
                                   {"iq_gain_db", 20.0 * std::log10(x.iq_gain)},
                                   {"iq_phase_deg", radToDeg(x.iq_phase)},
                                   {"dc_offset_db", linToDb(x.dc_offset)}}
                            : off(false);
  if (imp.phase_noise.enabled) {
    Json m = Json::array();
    for (auto [f, l] : imp.phase_noise.mask.points) m.push_back({f, l});
    j["phase_noise"] = {{"mask_hz_dbc", m}};
  } else {
    j["phase_noise"] = "none";
  }
  j["chirp"] = imp.chirp.enabled ? Json{{"slope_error_ppm", 1e6 * imp.chirp.slope_error}, {"quadratic_hz", imp.chirp.quadratic_hz}}
                                 : off(false);
  const auto& c = imp.channels;
  j["channels"] = c.enabled ? Json{{"tx_phase_rms_deg", radToDeg(c.tx_phase_rms)},
                                   {"rx_phase_rms_deg", radToDeg(c.rx_phase_rms)},
                                   {"gain_rms_db", c.gain_rms_db},
                                   {"position_rms_m", c.position_rms},
                                   {"seed", c.seed}}
                            : off(false);
  j["leakage"] = imp.leakage.enabled ? Json{{"isolation_db", linToDb(imp.leakage.isolation)}, {"distance_m", imp.leakage.distance}}
                                     : off(false);
  j["losses"] = imp.losses.enabled ? Json{{"radome_db", linToDb(imp.losses.radome)},
                                          {"implementation_db", linToDb(imp.losses.implementation)}}
                                   : off(false);
  j["ground"] = imp.ground.enabled ? Json{{"multipath", imp.ground.multipath}, {"height_m", imp.ground.height}} : off(false);
  const auto& t = imp.tag;
  j["tag"] = t.enabled ? Json{{"face_angle_rms_deg", radToDeg(t.face_angle_rms)},
                              {"roughness_rms_m", t.roughness_rms},
                              {"variants", t.variants},
                              {"seed", t.seed},
                              {"occlusion", t.occlusion},
                              {"rcs_loss_db", linToDb(t.rcs_loss)}}
                       : off(false);
  return j;
}

}  // namespace tagforge::readout::hardware
