// Requirements JSON; the parameter table is in requirements.h.
#include "design/requirements.h"

#include <algorithm>
#include <cmath>

namespace tagforge::design {

double ReadRegion::phiAbsMax() const { return std::max(std::abs(phi_min), std::abs(phi_max)); }

namespace {
// A [min, max] pair of quantities.
std::pair<double, double> readRange(ObjectReader& r, const std::string& key, Quantity q, Bounds b, bool allowEqual) {
  const Json& v = r.raw(key);
  if (!v.is_array() || v.size() != 2)
    r.fail(key, "must be an array [min, max] of two values, got " + jsonTypeName(v));
  const std::string ptr = r.pointer(key);
  const double lo = ObjectReader::quantityValue(v[0], q, r.file(), jsonPointerChild(ptr, size_t{0}), b);
  const double hi = ObjectReader::quantityValue(v[1], q, r.file(), jsonPointerChild(ptr, size_t{1}), b);
  if (allowEqual ? hi < lo : hi <= lo)
    r.fail(key, std::string("max must be ") + (allowEqual ? ">=" : ">") + " min, got [" + formatQuantity(lo, q) +
                    ", " + formatQuantity(hi, q) + "]");
  return {lo, hi};
}
}  // namespace

Requirements parseRequirements(const Json& j, const std::string& file) {
  ObjectReader r(j, file, "");
  Requirements q;
  q.file = file;
  {
    ObjectReader rr = r.object("radar");
    // The design layer runs the ideal budget ([design-true] is where it learns the impairments;
    // docs/readout.md, Known gaps).
    q.radar = readout::idealRadar(readout::parseRadar(rr));
  }
  {
    ObjectReader g = r.object("read_region");
    std::tie(q.region.theta_min, q.region.theta_max) =
        readRange(g, "theta", Quantity::Angle, Bounds{0.0, degToRad(89.0), true, false}, false);
    // [ux] Bare numbers are degrees: [0.5, 1.0] meant as radians is a 0.5-deg sliver next to the
    // tag normal, whose bit pitch (MilliSign Eq. 4) runs to metres and whose design then fails far
    // from this file. Say so here, with the field.
    if (const Json& t = g.raw("theta"); t[0].is_number() && t[1].is_number() && q.region.theta_max < degToRad(2.0))
      g.fail("theta", "[" + formatQuantity(q.region.theta_min, Quantity::Angle) + ", " +
                          formatQuantity(q.region.theta_max, Quantity::Angle) +
                          "] is within 2 deg of the tag normal: bare numbers are degrees; for radians write the unit (\"0.5 rad\")");
    if (g.has("phi"))
      std::tie(q.region.phi_min, q.region.phi_max) =
          readRange(g, "phi", Quantity::Angle, Bounds::closed(degToRad(-89.0), degToRad(89.0)), true);
    q.region.max_range = g.quantity("max_range", Quantity::Length, Bounds{0.0, 1000.0, true, false});
    g.finish();
  }
  q.snr_threshold = readout::fromDb(17.5);
  if (auto d = r.objectOptional("detection")) {
    q.snr_threshold = d->quantity("snr_threshold", Quantity::Gain, q.snr_threshold, Bounds::closed(1.0, 1e6));
    q.link_margin = d->quantity("link_margin", Quantity::Gain, q.link_margin, Bounds::closed(1.0, 100.0));
    q.resolution_margin = d->quantity("resolution_margin", Quantity::Dimensionless, q.resolution_margin, Bounds::closed(1.0, 2.0));
    d->finish();
  }
  q.payload = r.string("payload");
  if (q.payload.size() > 1022) r.fail("payload", "at most 1022 bits (1024 with the framing bits), got " + std::to_string(q.payload.size()));
  for (size_t i = 0; i < q.payload.size(); ++i)
    if (q.payload[i] != '0' && q.payload[i] != '1')
      r.fail("payload", "bit " + std::to_string(i) + " is '" + q.payload[i] + "'; bits must be '0' or '1'");
  if (auto f = r.objectOptional("fabrication")) {
    FabricationLimits& L = q.fabrication;
    if (f->has("max_footprint")) {
      const Json& v = f->raw("max_footprint");
      if (!v.is_array() || v.size() != 2) f->fail("max_footprint", "must be an array [x, y] of two lengths");
      const std::string ptr = f->pointer("max_footprint");
      L.max_footprint_x = ObjectReader::quantityValue(v[0], Quantity::Length, file, jsonPointerChild(ptr, size_t{0}),
                                                      Bounds{0.0, 10.0, true, false});
      L.max_footprint_y = ObjectReader::quantityValue(v[1], Quantity::Length, file, jsonPointerChild(ptr, size_t{1}),
                                                      Bounds{0.0, 10.0, true, false});
    }
    L.max_height = f->quantity("max_height", Quantity::Length, L.max_height, Bounds{0.0, 1.0, true, false});
    L.wall_thickness = f->quantity("wall_thickness", Quantity::Length, L.wall_thickness, Bounds{0.0, 0.02, true, false});
    L.material = f->string("material", L.material);
    L.density = f->quantity("density", Quantity::Density, L.density, Bounds{0.0, 30000.0, true, false});
    L.grid = f->quantity("grid", Quantity::Length, L.grid, Bounds{0.0, 0.01, true, false});
    L.pitch_grid = f->quantity("pitch_grid", Quantity::Length, L.pitch_grid, Bounds{0.0, 0.01, true, false});
    L.base_thickness = f->quantity("base_thickness", Quantity::Length, L.base_thickness, Bounds{0.0, 0.1, true, false});
    L.margin = f->quantity("margin", Quantity::Length, L.margin, Bounds::closed(0.0, 1.0));
    f->finish();
  }
  if (auto c = r.objectOptional("cr")) {
    const Json* t = c->rawOptional("tilt");
    if (t && t->is_string() && t->get<std::string>() == "free")
      q.tilt_free = true;
    else if (t)
      q.tilt = c->quantity("tilt", Quantity::Angle, Bounds::closed(0.0, degToRad(45.0)));
    c->finish();
  }
  r.finish();
  return q;
}

Requirements loadRequirements(const std::string& path) {
  const Json j = loadJsonFile(path);
  return parseRequirements(j, path);
}

Json requirementsJson(const Requirements& r) {
  const FabricationLimits& L = r.fabrication;
  return {{"radar", readout::radarJson(r.radar)},
          {"read_region",
           {{"theta_deg", {radToDeg(r.region.theta_min), radToDeg(r.region.theta_max)}},
            {"phi_deg", {radToDeg(r.region.phi_min), radToDeg(r.region.phi_max)}},
            {"max_range_m", r.region.max_range}}},
          {"snr_threshold_db", readout::toDb(r.snr_threshold)},
          {"link_margin_db", readout::toDb(r.link_margin)},
          {"resolution_margin", r.resolution_margin},
          {"payload", r.payload},
          {"fabrication",
           {{"max_footprint_m", {L.max_footprint_x, L.max_footprint_y}},
            {"max_height_m", L.max_height},
            {"wall_thickness_m", L.wall_thickness},
            {"material", L.material},
            {"density_kg_m3", L.density},
            {"grid_m", L.grid},
            {"pitch_grid_m", L.pitch_grid},
            {"base_thickness_m", L.base_thickness},
            {"margin_m", L.margin}}},
          {"tilt", r.tilt_free ? Json("free") : Json(radToDeg(r.tilt))}};
}

}  // namespace tagforge::design
