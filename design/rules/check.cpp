// checkDesign runs the rules of design/rules.h in order; parseDesignForCheck reads what they
// need from a design.json: "spec" (cr_array_tag), "requirements" (requirementsJson format:
// SI numbers with the unit in the key, angles in degrees, dB where the key says _db/_dbi/_dbm)
// and "evidence" (array_size numbers, optional). Other keys of the file are not read.
#include <chrono>
#include <cmath>
#include <cstdio>

#include "design/rules.h"
#include "em/sbr.h"

namespace tagforge::design {

std::string ruleFmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

namespace {

double number(ObjectReader& r, const std::string& key, Bounds b = {}) {
  return r.quantity(key, Quantity::Dimensionless, b);
}
double numberOr(ObjectReader& r, const std::string& key, double def, Bounds b = {}) {
  return r.has(key) ? number(r, key, b) : def;
}
std::pair<double, double> pair(ObjectReader& r, const std::string& key, Quantity q, Bounds b, bool ordered = true) {
  const Json& v = r.raw(key);
  if (!v.is_array() || v.size() != 2) r.fail(key, "must be an array of two numbers, got " + jsonTypeName(v));
  const std::string ptr = r.pointer(key);
  const double lo = ObjectReader::quantityValue(v[0], q, r.file(), jsonPointerChild(ptr, size_t{0}), b);
  const double hi = ObjectReader::quantityValue(v[1], q, r.file(), jsonPointerChild(ptr, size_t{1}), b);
  if (ordered && hi < lo) r.fail(key, "max must be >= min");
  return {lo, hi};
}

readout::RadarParams parseRadarJson(ObjectReader& r) {
  readout::RadarParams p;
  p.name = r.string("name", "custom");
  p.center_freq_hz = number(r, "center_frequency_hz", Bounds::closed(1e9, 1e12));
  p.bandwidth_hz = number(r, "bandwidth_hz", Bounds{0.0, 0.5 * p.center_freq_hz, true, false});
  p.chirp_duration_s = number(r, "chirp_duration_s", Bounds{0.0, 10e-3, true, false});
  p.sample_rate_hz = number(r, "sample_rate_hz", Bounds{0.0, 1e9, true, false});
  p.samples = static_cast<int>(r.integer("samples", Bounds::closed(1, 65536)));
  p.chirps = static_cast<int>(r.integer("chirps", 1, Bounds::closed(1, 65536)));
  p.chirps_integrated = static_cast<int>(r.integer("chirps_integrated", 1, Bounds::closed(1, p.chirps)));
  p.tx_power_w = number(r, "tx_power_w", Bounds{0.0, 100.0, true, false});
  ObjectReader a = r.object("antenna");
  p.antenna.peak_gain = readout::fromDb(number(a, "peak_gain_dbi", Bounds::closed(0.0, 60.0)));
  p.antenna.beamwidth_e = degToRad(number(a, "beamwidth_e_deg", Bounds{0.0, 180.0, true, false}));
  p.antenna.beamwidth_h = degToRad(number(a, "beamwidth_h_deg", Bounds{0.0, 180.0, true, false}));
  p.noise_figure = readout::fromDb(numberOr(r, "noise_figure_db", 0.0, Bounds::closed(0.0, 40.0)));
  p.noise_bandwidth_hz = numberOr(r, "noise_bandwidth_hz", p.sample_rate_hz, Bounds{0.0, 1e9, true, false});
  p.temperature_k = numberOr(r, "temperature_k", readout::kT0, Bounds{0.0, 1000.0, true, false});
  p.losses = readout::fromDb(numberOr(r, "losses_db", 0.0, Bounds::closed(0.0, 60.0)));
  if (r.has("min_detectable_power_w")) p.min_detectable_power_w = number(r, "min_detectable_power_w", Bounds::positive());
  p.chirp_interval_s = numberOr(r, "chirp_interval_s", p.chirp_duration_s, Bounds::closed(p.chirp_duration_s, 1.0));
  // Designs written before the MIMO layout was stored take the preset's layout (or 1 x 1).
  p.mimo.tx = {{0, 0}};
  p.mimo.rx = {{0, 0}};
  for (const auto& known : readout::radarPresetNames())
    if (known == p.name) p.mimo = readout::radarPreset(known).mimo;
  if (auto m = r.objectOptional("mimo")) {
    auto pairs = [&](const std::string& key) {
      std::vector<std::array<double, 2>> out;
      const Json& v = m->raw(key);
      if (!v.is_array() || v.empty()) m->fail(key, "expected an array of [h, e] pairs");
      for (size_t i = 0; i < v.size(); ++i) {
        if (!v[i].is_array() || v[i].size() != 2 || !v[i][0].is_number() || !v[i][1].is_number())
          throw InputError(m->file(), jsonPointerChild(m->pointer(key), i), "expected [h, e] (two numbers)");
        out.push_back({v[i][0].get<double>(), v[i][1].get<double>()});
      }
      return out;
    };
    p.mimo.tx = pairs("tx_lambda_half");
    p.mimo.rx = pairs("rx_lambda_half");
    m->consume("virtual_channels");
  }
  return p;
}

Requirements parseRequirementsJson(ObjectReader& r) {
  Requirements q;
  q.file = r.file();
  {
    ObjectReader rr = r.object("radar");
    q.radar = parseRadarJson(rr);
  }
  {
    ObjectReader g = r.object("read_region");
    std::tie(q.region.theta_min, q.region.theta_max) =
        pair(g, "theta_deg", Quantity::Angle, Bounds{0.0, degToRad(89.0), true, false});
    std::tie(q.region.phi_min, q.region.phi_max) =
        pair(g, "phi_deg", Quantity::Angle, Bounds::closed(degToRad(-89.0), degToRad(89.0)));
    q.region.max_range = number(g, "max_range_m", Bounds{0.0, 1000.0, true, false});
  }
  q.snr_threshold = readout::fromDb(number(r, "snr_threshold_db", Bounds::closed(0.0, 60.0)));
  q.link_margin = readout::fromDb(numberOr(r, "link_margin_db", 0.0, Bounds::closed(0.0, 20.0)));
  q.resolution_margin = numberOr(r, "resolution_margin", 1.0, Bounds::closed(1.0, 2.0));
  q.payload = r.string("payload");
  {
    ObjectReader f = r.object("fabrication");
    FabricationLimits& L = q.fabrication;
    std::tie(L.max_footprint_x, L.max_footprint_y) =
        pair(f, "max_footprint_m", Quantity::Length, Bounds{0.0, 10.0, true, false}, false);
    L.max_height = number(f, "max_height_m", Bounds{0.0, 1.0, true, false});
    L.wall_thickness = number(f, "wall_thickness_m", Bounds{0.0, 0.02, true, false});
    L.material = f.string("material", L.material);
    L.base_thickness = numberOr(f, "base_thickness_m", L.base_thickness, Bounds{0.0, 0.1, true, false});
    L.margin = numberOr(f, "margin_m", L.margin, Bounds::closed(0.0, 1.0));
    L.grid = numberOr(f, "grid_m", L.grid, Bounds{0.0, 0.01, true, false});
    L.pitch_grid = numberOr(f, "pitch_grid_m", L.pitch_grid, Bounds{0.0, 0.01, true, false});
    L.density = numberOr(f, "density_kg_m3", L.density, Bounds{0.0, 30000.0, true, false});
  }
  return q;
}

}  // namespace

CheckInput parseDesignForCheck(const Json& j, const std::string& file) {
  ObjectReader top(j, file, "");
  CheckInput in;
  in.file = file;
  {
    ObjectReader s = top.object("spec");
    const std::string type = s.string("type");
    if (type != "cr_array_tag") s.fail("type", "the check needs a cr_array_tag design, got '" + type + "'");
    if (s.has("transform")) s.fail("transform", "a design's tag has no transform");
    if (auto f = s.objectOptional("fabrication")) in.fabrication = geometry::parseFabrication(*f);
    in.tag = geometry::parseCrArray(s);
    s.finish();
  }
  {
    ObjectReader r = top.object("requirements");
    in.requirements = parseRequirementsJson(r);
  }
  if (auto e = top.objectOptional("evidence")) {
    if (auto a = e->objectOptional("array_size")) {
      DesignEvidence& ev = in.evidence;
      ev.has_array_size = true;
      ev.theta_worst = a->quantity("theta_worst_deg", Quantity::Angle);
      ev.phi_worst = a->quantity("phi_worst_deg", Quantity::Angle);
      ev.sigma_cr_m2 = readout::fromDb(number(*a, "sigma_cr_dbsm"));
      ev.sbr_checked = a->boolean("sbr_checked", false);
      if (ev.sbr_checked) {
        ev.snr_sbr_db = number(*a, "snr_sbr_db");
        ev.range_sbr_m = number(*a, "range_sbr_m", Bounds::nonNegative());
      }
    }
  }
  return in;
}

CheckInput loadDesignForCheck(const std::string& path) { return parseDesignForCheck(loadJsonFile(path), path); }

std::vector<RuleResult> checkDesign(const CheckInput& in) {
  std::vector<RuleResult> out;
  // Each rule's wall time goes to JUnit; the CR RCS both EM rules use is timed with the first.
  auto clock = std::chrono::steady_clock::now();
  auto timed = [&out, &clock](RuleResult r) {
    const auto now = std::chrono::steady_clock::now();
    r.time_s = std::chrono::duration<double>(now - clock).count();
    clock = now;
    out.push_back(std::move(r));
  };
  timed(ruleCrSize(in));
  timed(rulePitch(in));
  timed(ruleOverlap(in));
  if (in.options.run_em) {
    const CrRcs rcs = computeCrRcs(in);
    timed(ruleOperatingRange(in, rcs));
    timed(ruleLinkBudget(in, rcs));
  }
  if (in.options.run_readout) timed(ruleReadout(in));
  timed(ruleFraming(in));
  timed(ruleFootprint(in));
  timed(ruleHeight(in));
  if (in.options.run_solid) timed(ruleSolid(in));
  return out;
}

}  // namespace tagforge::design
