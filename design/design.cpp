// designTag chains the steps; the option table is in design.h.
#include "design/design.h"

#include <chrono>
#include <cmath>
#include <cstdio>

namespace tagforge::design {

namespace {
std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
}  // namespace

Design designTag(const Requirements& req, const DesignOptions& optIn) {
  const auto t0 = std::chrono::steady_clock::now();
  DesignOptions opt = optIn;
  opt.cr_size.sbr = opt.sbr;
  opt.side_ratio.sbr = opt.sbr;
  opt.array_size.sbr = opt.sbr;
  opt.cr_size.grid = req.fabrication.grid;

  Design d;
  d.requirements = req;
  const double f = req.radar.center_freq_hz;
  d.lambda_m = req.radar.wavelength();

  // 1. CR size.
  d.cr_size = chooseCrSize(f, opt.cr_size);
  d.a1 = d.a2 = d.cr_size.a_m;
  d.reasons["a1_m"] = d.cr_size.reason;
  d.reasons["a2_m"] = "a2 = a1: the CR is symmetric about the xz-plane (MilliSign: a1 = a2)";

  // 2. Side ratio.
  opt.side_ratio.tilt_values = req.tilt_free ? opt.tilt_values : std::vector<double>{};
  opt.side_ratio.max_cr_height = req.fabrication.max_height - req.fabrication.base_thickness -
                                 req.fabrication.wall_thickness;
  try {
    d.side_ratio = chooseSideRatio(d.a1, f, req.region, req.tilt, opt.side_ratio);
  } catch (const InputError& e) {
    throw e.file().empty() ? e.withFile(req.file) : e;
  }
  // 2b. A larger CR instead of rows when the rows cannot add in phase over the region.
  d.cr_edge = growCrEdge(req, d.a1, d.side_ratio, static_cast<int>(req.payload.size()) + 2, opt.side_ratio, opt.cr_edge);
  if (d.cr_edge.grown) {
    d.a1 = d.a2 = d.cr_edge.a_m;
    d.side_ratio = d.cr_edge.side_ratio;
    d.reasons["a1_m"] = d.cr_size.reason + "; " + d.cr_edge.reason;
    if (!d.cr_edge.met) d.warnings.push_back("the largest CR the fabrication limits allow misses the link budget: " + d.cr_edge.reason);
  }
  d.s1 = d.side_ratio.s1;
  d.tilt = d.side_ratio.tilt;
  d.reasons["tilt_deg"] = req.tilt_free ? "searched with s1 (" + std::to_string(opt.tilt_values.size()) +
                                              " tilts): " + d.side_ratio.reason
                                        : "tilt " + fmt("%.3g", radToDeg(req.tilt)) +
                                              " deg fixed by the requirements (\"cr\": {\"tilt\": \"free\"} searches it)";
  d.a3 = roundUpToGrid(d.s1 * d.a1, req.fabrication.grid);
  d.reasons["s1"] = d.side_ratio.reason;
  d.reasons["a3_m"] = "a3 = s1 a1 = " + fmt("%.3g", d.s1) + " * " + fmt("%.1f", d.a1 * 1e3) + " mm, on the " +
                      fmt("%.3g", req.fabrication.grid * 1e3) + " mm grid: " + fmt("%.1f", d.a3 * 1e3) + " mm";
  if (!d.side_ratio.curve[d.side_ratio.chosen].covers)
    d.warnings.push_back("no swept s1 holds the whole required region within the operating range (see the s1 reason)");

  // 3. Pitch.
  const Eigen::AlignedBox3d box = mountedCrBox(d.a1, d.a2, d.a3, d.tilt);
  const double crLengthX = box.max().x() - box.min().x(), crWidthY = box.max().y() - box.min().y();
  d.pitch = choosePitch(req.radar.bandwidth_hz, req.region.theta_min, req.region.phiAbsMax(),
                        req.fabrication.pitch_grid, crLengthX, req.resolution_margin);
  d.d_x = d.pitch.d_x_m;
  d.reasons["d_x_m"] = d.pitch.reason;

  // 4. Row pitch: CRs side by side.
  d.p_y = roundUpToGrid(crWidthY, req.fabrication.pitch_grid);
  d.reasons["p_y_m"] = "rows side by side: the CR's width along y (" + fmt("%.2f", crWidthY * 1e3) +
                       " mm = a sqrt(2) for the 45-degree mounting) rounded up to the " +
                       fmt("%.3g", req.fabrication.pitch_grid * 1e3) + " mm grid";

  // 5. n_y.
  d.array_size = chooseArraySize(req, d.a1, d.a2, d.a3, d.tilt, d.p_y, d.d_x, opt.array_size);
  d.n_y = d.array_size.n_y;
  d.reasons["n_y"] = d.array_size.reason;
  d.predicted_range_m = d.array_size.sbr_checked ? d.array_size.range_sbr_m : d.array_size.range_law_m;
  d.reasons["predicted_range_m"] =
      std::string("maximum range at the SNR threshold and the weakest look direction of the region, from ") +
      (d.array_size.sbr_checked ? "the SBR RCS of the one-bit tag with n_y rows" : "the n_y^2 law");
  if (d.predicted_range_m < req.region.max_range)
    d.warnings.push_back("predicted range " + fmt("%.2f", d.predicted_range_m) + " m (SBR, far field, weakest look "
                         "direction) is below the required " + fmt("%.2f", req.region.max_range) +
                         " m: off phi = 0 the rows do not add in phase (the n_y^2 law gives " +
                         fmt("%.2f", d.array_size.range_law_m) + " m, SBR at phi = 0 " +
                         fmt("%.2f", d.array_size.range_sbr_phi0_m) + " m)");

  // 6. Framing.
  d.framing = chooseFraming(req.payload, d.d_x, crLengthX, req.fabrication.max_footprint_x, req.fabrication.margin);
  d.bits = d.framing.bits;
  d.reasons["bits"] = d.framing.reason;

  // The tag.
  geometry::CrArrayParams& t = d.tag;
  t.bits = d.bits;
  t.d_x = d.d_x;
  t.n_y = d.n_y;
  t.p_y = d.p_y;
  t.a1 = d.a1;
  t.a2 = d.a2;
  t.a3 = d.a3;
  t.tilt = d.tilt;
  t.base_thickness = req.fabrication.base_thickness;
  t.margin = req.fabrication.margin;
  const Eigen::AlignedBox3d fp = geometry::crArrayFootprint(t);
  d.footprint_x = fp.max().x() - fp.min().x();
  d.footprint_y = fp.max().y() - fp.min().y();
  d.height = t.base_thickness + box.max().z() + req.fabrication.wall_thickness;
  d.reasons["footprint_m"] = "base plate: (bits - 1) d_x + CR length along x, (n_y - 1) p_y + CR width along y, "
                             "plus the margin on each side";
  d.reasons["height_m"] = "base thickness + CR top above the base (" + fmt("%.2f", box.max().z() * 1e3) +
                          " mm) + wall thickness (conservative)";
  const FabricationLimits& L = req.fabrication;
  if (d.footprint_x > L.max_footprint_x + 1e-12)
    d.warnings.push_back("footprint along x " + fmt("%.1f", d.footprint_x * 1e3) + " mm exceeds the limit " +
                         fmt("%.1f", L.max_footprint_x * 1e3) + " mm");
  if (d.footprint_y > L.max_footprint_y + 1e-12)
    d.warnings.push_back("footprint along y " + fmt("%.1f", d.footprint_y * 1e3) + " mm exceeds the limit " +
                         fmt("%.1f", L.max_footprint_y * 1e3) + " mm");
  if (d.height > L.max_height + 1e-12)
    d.warnings.push_back("height " + fmt("%.1f", d.height * 1e3) + " mm exceeds the limit " +
                         fmt("%.1f", L.max_height * 1e3) + " mm");
  d.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return d;
}

Json designSpecJson(const Design& d) {
  const Requirements& r = d.requirements;
  return {{"type", "cr_array_tag"},
          {"bits", d.bits},
          {"d_x", d.d_x},
          {"n_y", d.n_y},
          {"p_y", d.p_y},
          {"cr", {{"a1", d.a1}, {"a2", d.a2}, {"a3", d.a3}, {"tilt", fmt("%.17g deg", radToDeg(d.tilt))}}},
          {"base", {{"thickness", r.fabrication.base_thickness}, {"margin", r.fabrication.margin}}},
          {"fabrication",
           {{"wall_thickness", r.fabrication.wall_thickness},
            {"density", r.fabrication.density},
            {"material", r.fabrication.material}}}};
}

Json tradeoffJson(const Design& d) {
  Json cr = Json::array();
  for (const auto& p : d.cr_size.curve)
    cr.push_back({{"a_over_lambda", p.a_over_lambda},
                  {"a_m", p.a_m},
                  {"rcs_sbr_dbsm", 10 * std::log10(p.sigma_sbr_m2)},
                  {"rcs_closed_form_dbsm", 10 * std::log10(p.sigma_closed_m2)}});
  Json s1 = Json::array();
  for (const auto& o : d.side_ratio.curve)
    s1.push_back({{"s1", o.s1},
                  {"theta_peak_deg", radToDeg(o.theta_peak)},
                  {"peak_dbsm", o.peak_dbsm},
                  {"theta_min_deg", radToDeg(o.theta_min)},
                  {"theta_max_deg", radToDeg(o.theta_max)},
                  {"phi_min_deg", radToDeg(o.phi_min)},
                  {"phi_max_deg", radToDeg(o.phi_max)},
                  {"phi_width_deg", radToDeg(o.phi_width)},
                  {"tilt_deg", radToDeg(o.tilt)},
                  {"covers", o.covers},
                  {"region_min_dbsm", o.region_min_dbsm},
                  {"region_min_rel_db", o.region_min_rel_db},
                  {"region_theta_worst_deg", radToDeg(o.region_theta_worst)},
                  {"region_phi_worst_deg", radToDeg(o.region_phi_worst)},
                  {"theta_cut_dbsm", o.theta_cut_dbsm},
                  {"phi_cut_dbsm", o.phi_cut_dbsm}});
  Json tg = Json::array(), pg = Json::array();
  for (double t : d.side_ratio.theta_grid) tg.push_back(radToDeg(t));
  for (double p : d.side_ratio.phi_grid) pg.push_back(radToDeg(p));
  return {{"cr_size", {{"freq_hz", d.cr_size.freq_hz}, {"lambda_m", d.cr_size.lambda_m}, {"curve", cr}}},
          // The s1 sweep at the final edge a1 (after step 2b).
          {"side_ratio", {{"a_m", d.a1}, {"theta_grid_deg", tg}, {"phi_grid_deg", pg}, {"chosen", d.side_ratio.chosen}, {"curve", s1}}}};
}

Json designJson(const Design& d) {
  const ArraySizeResult& a = d.array_size;
  Json evidence = {
      {"lambda_m", d.lambda_m},
      {"cr_size", {{"a_min_m", d.cr_size.a_min_m}, {"min_edge_lambdas", d.cr_size.a_min_m / d.lambda_m}}},
      {"cr_edge",
       {{"rows_coherent", d.cr_edge.rows_coherent},
        {"phi_coherent_max_deg", radToDeg(d.cr_edge.phi_coherent_max)},
        {"grown", d.cr_edge.grown},
        {"a_start_m", d.cr_edge.a_start_m},
        {"a_m", d.cr_edge.a_m},
        {"a_cap_m", d.cr_edge.a_cap_m},
        {"cap_by", d.cr_edge.cap_by},
        {"sigma_required_one_cr_dbsm", 10 * std::log10(d.cr_edge.sigma_required_m2)},
        {"sigma_worst_dbsm", 10 * std::log10(std::max(d.cr_edge.sigma_worst_m2, 1e-30))},
        {"met", d.cr_edge.met}}},
      {"pitch", {{"r_res_m", d.pitch.r_res_m}, {"d_min_m", d.pitch.d_min_m}, {"cr_length_x_m", d.pitch.cr_length_x}}},
      {"array_size",
       {{"theta_worst_deg", radToDeg(a.theta_worst)},
        {"phi_worst_deg", radToDeg(a.phi_worst)},
        {"sigma_cr_dbsm", 10 * std::log10(a.sigma_cr_m2)},
        {"sigma_required_dbsm", 10 * std::log10(a.sigma_required_m2)},
        {"n_y_exact", a.n_y_exact},
        {"gain_dbi", 10 * std::log10(a.gain)},
        {"sigma_array_law_dbsm", 10 * std::log10(a.sigma_array_law_m2)},
        {"range_law_m", a.range_law_m},
        {"snr_law_db", a.snr_law_db},
        {"sbr_checked", a.sbr_checked}}},
      {"framing",
       {{"payload_bits", d.framing.payload_bits},
        {"payload_capacity", d.framing.payload_capacity},
        {"max_bits_footprint", d.framing.max_bits_footprint},
        {"max_payload_footprint", d.framing.max_payload_footprint}}},
      {"seconds", d.seconds}};
  if (a.sbr_checked) {
    evidence["array_size"]["sigma_array_sbr_dbsm"] = 10 * std::log10(a.sigma_array_sbr_m2);
    evidence["array_size"]["range_sbr_m"] = a.range_sbr_m;
    evidence["array_size"]["snr_sbr_db"] = a.snr_sbr_db;
    evidence["array_size"]["sigma_array_sbr_phi0_dbsm"] = 10 * std::log10(a.sigma_array_sbr_phi0_m2);
    evidence["array_size"]["range_sbr_phi0_m"] = a.range_sbr_phi0_m;
    evidence["array_size"]["far_field_m"] = a.far_field_m;
  }
  Json reasons = Json::object();
  for (const auto& [k, v] : d.reasons) reasons[k] = v;
  return {{"a1_m", d.a1},
          {"a2_m", d.a2},
          {"a3_m", d.a3},
          {"s1", d.s1},
          {"tilt_deg", radToDeg(d.tilt)},
          {"d_x_m", d.d_x},
          {"n_y", d.n_y},
          {"p_y_m", d.p_y},
          {"bits", d.bits},
          {"footprint_m", {d.footprint_x, d.footprint_y}},
          {"height_m", d.height},
          {"predicted_range_m", d.predicted_range_m},
          {"reasons", reasons},
          {"warnings", d.warnings},
          {"evidence", evidence},
          {"spec", designSpecJson(d)},
          {"requirements", requirementsJson(d.requirements)}};
}

}  // namespace tagforge::design
