// Step 2b: the CR edge for range. MilliSign grows the read range with rows of CRs per bit
// (sigma_array = n_y^2 sigma_cr, Eq. 12), which holds while the rows add in phase: within the
// rows' main lobe |n psi / 2| < 1.39 (3 dB), psi = 2 k p_y sin(theta) sin(phi) the round-trip
// phase step between rows. Two rows at the smallest pitch (p_y = a sqrt 2) keep 3 dB only up to
//   sin(phi_c) = 1.39 / (k p_y sin(theta_max)),
// about 1 deg for the MilliSign CR at 79 GHz. A read region wider in phi sees the rows' grating
// lobes and nulls (docs/design.md), so rows cannot be relied on there; a larger CR can: the
// optical-region trihedral RCS grows as a^4 without nulls (4 pi a^4 / 3 lambda^2 on its axis).
// So when the region's |phi| exceeds phi_c and the smallest CR misses the link budget, the edge
// grows on the fabrication grid:
//   a_next = ceil_grid(a (sigma_required / sigma_worst)^(1/4)), at least one grid step more,
// the side ratio is re-chosen at the new size (the lobes narrow as a / lambda grows) and the
// weakest region RCS re-measured with SBR, until it meets sigma_required or the fabrication cap
// (height, footprint) stops it. Rows (the n_y step) then cover what is still missing.
//
// | option           | unit   | default | valid range |
// |------------------|--------|---------|-------------|
// | max_iterations   | -      | 6       | >= 1        |
// | max_edge_lambdas | lambda | 40      | > min edge  |
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "design/steps.h"
#include "readout/radar.h"

namespace tagforge::design {

double crEdgeCap(const Requirements& req, double s1, double tilt, int bits, double a_start, double ceiling,
                 std::string* cap_by) {
  const FabricationLimits& L = req.fabrication;
  const double grid = L.grid;
  auto fits = [&](double a, std::string* why) {
    const Eigen::AlignedBox3d box = mountedCrBox(a, a, roundUpToGrid(s1 * a, grid), tilt);
    const double lx = box.max().x() - box.min().x(), wy = box.max().y() - box.min().y();
    if (L.base_thickness + box.max().z() + L.wall_thickness > L.max_height + 1e-12) {
      *why = "height";
      return false;
    }
    if (wy + 2 * L.margin > L.max_footprint_y + 1e-12) {
      *why = "footprint y";
      return false;
    }
    const PitchResult p = choosePitch(req.radar.bandwidth_hz, req.region.theta_min, req.region.phiAbsMax(),
                                      L.pitch_grid, lx, req.resolution_margin);
    if ((bits - 1) * p.d_x_m + lx + 2 * L.margin > L.max_footprint_x + 1e-12) {
      *why = "footprint x";
      return false;
    }
    return true;
  };
  std::string why = "ceiling";
  double a = a_start;
  // The limits are monotone in a: walk up the grid (a few hundred cheap box evaluations).
  while (a + grid <= ceiling + 1e-12) {
    if (!fits(roundUpToGrid(a + grid, grid), &why)) break;
    a = roundUpToGrid(a + grid, grid);
  }
  if (cap_by) *cap_by = why;
  return a;
}

CrEdgeResult growCrEdge(const Requirements& req, double a_start, const SideRatioResult& side_ratio, int bits,
                        const SideRatioOptions& so, const CrEdgeOptions& opt) {
  TF_CHECK_GE(opt.max_iterations, 1);
  const readout::RadarParams& radar = req.radar;
  const double f = radar.center_freq_hz, lambda = radar.wavelength(), k = 2 * 3.14159265358979323846 / lambda;
  CrEdgeResult r;
  r.a_start_m = r.a_m = a_start;
  r.side_ratio = side_ratio;
  const double gain = radar.antenna.peak_gain;
  r.sigma_required_m2 = readout::requiredRcs(radar, req.region.max_range, req.designSnr(), gain, gain);

  const auto& c0 = side_ratio.curve[side_ratio.chosen];
  const Eigen::AlignedBox3d box0 = mountedCrBox(a_start, a_start, roundUpToGrid(c0.s1 * a_start, req.fabrication.grid), c0.tilt);
  const double pyMin = roundUpToGrid(box0.max().y() - box0.min().y(), req.fabrication.pitch_grid);
  const double sphi = 1.39 / (k * pyMin * std::sin(req.region.theta_max));
  r.phi_coherent_max = sphi >= 1.0 ? 3.14159265358979323846 / 2 : std::asin(sphi);
  r.rows_coherent = req.region.phiAbsMax() <= r.phi_coherent_max + 1e-12;

  auto measure = [&]() {
    const auto& c = r.side_ratio.curve[r.side_ratio.chosen];
    r.sigma_worst_m2 = std::pow(10.0, c.region_min_dbsm / 10.0);
    r.theta_worst = c.region_theta_worst;
    r.phi_worst = c.region_phi_worst;
    r.met = r.sigma_worst_m2 >= r.sigma_required_m2;
  };
  measure();
  char buf[900];
  if (r.rows_coherent || r.met) {
    std::snprintf(buf, sizeof buf,
                  "%s: the smallest CR (a %.1f mm) is kept; its weakest region RCS %.2f dBsm vs %.2f dBsm needed for one "
                  "CR per bit at %.3g m (rows stay in phase up to |phi| %.2f deg at theta_max with p_y %.1f mm)",
                  r.met ? "one CR per bit already reaches the range" : "rows add in phase over the required phi range",
                  a_start * 1e3, readout::toDb(r.sigma_worst_m2), readout::toDb(r.sigma_required_m2),
                  req.region.max_range, radToDeg(r.phi_coherent_max), pyMin * 1e3);
    r.reason = buf;
    r.a_cap_m = a_start;
    return r;
  }
  r.grown = true;
  const double ceiling = opt.max_edge_lambdas * lambda;
  ArraySizeOptions ro;
  ro.theta_step = ro.phi_step = so.region_step;
  ro.pol = so.pol;
  ro.sbr = so.sbr;
  // Size steps at a fixed shape (one region sweep each); then the shape is re-chosen at the new
  // size (the full s1 sweep) and, if that shape falls short, the size steps resume.
  bool shapeFresh = true;
  for (r.iterations = 1; r.iterations <= opt.max_iterations; ++r.iterations) {
    const auto& c = r.side_ratio.curve[r.side_ratio.chosen];
    const double s1 = c.s1, tilt = c.tilt;
    r.a_cap_m = crEdgeCap(req, s1, tilt, bits, r.a_m, std::max(ceiling, r.a_m), &r.cap_by);
    if (r.met || r.a_m >= r.a_cap_m - 1e-12) {
      if (shapeFresh) break;
      r.side_ratio = chooseSideRatio(r.a_m, f, req.region, tilt, so);
      measure();
      shapeFresh = true;
      if (r.met || r.a_m >= r.a_cap_m - 1e-12) break;
      continue;
    }
    double next = roundUpToGrid(r.a_m * std::pow(r.sigma_required_m2 / r.sigma_worst_m2, 0.25), req.fabrication.grid);
    next = std::min(std::max(next, roundUpToGrid(r.a_m + req.fabrication.grid, req.fabrication.grid)), r.a_cap_m);
    r.a_m = next;
    r.sigma_worst_m2 = crWorstRcs(r.a_m, r.a_m, roundUpToGrid(s1 * r.a_m, req.fabrication.grid), tilt, f, req.region, ro,
                                  &r.theta_worst, &r.phi_worst);
    r.met = r.sigma_worst_m2 >= r.sigma_required_m2;
    shapeFresh = false;
  }
  if (!shapeFresh) {
    r.side_ratio = chooseSideRatio(r.a_m, f, req.region, r.side_ratio.tilt, so);
    measure();
  }
  std::snprintf(buf, sizeof buf,
                "rows would not add in phase over |phi| <= %.1f deg (two rows at p_y %.1f mm keep 3 dB only up to %.2f deg "
                "at theta %.0f deg), so the CR grows instead: a %.1f -> %.1f mm in %d steps (a^4 law, SBR over the region "
                "grid, s1 re-chosen at the new size); weakest region RCS %.2f dBsm at theta %.1f, phi %.1f deg vs %.2f dBsm "
                "needed at %.3g m: %s (fabrication cap a <= %.1f mm, set by the %s limit)",
                radToDeg(req.region.phiAbsMax()), pyMin * 1e3, radToDeg(r.phi_coherent_max), radToDeg(req.region.theta_max),
                a_start * 1e3, r.a_m * 1e3, std::min(r.iterations, opt.max_iterations), readout::toDb(r.sigma_worst_m2),
                radToDeg(r.theta_worst), radToDeg(r.phi_worst), readout::toDb(r.sigma_required_m2), req.region.max_range,
                r.met ? "met with one CR per bit" : "NOT met at the cap; rows make up the rest where they can",
                r.a_cap_m * 1e3, r.cap_by.c_str());
  r.reason = buf;
  return r;
}

}  // namespace tagforge::design
