// Step 4: CRs per '1' bit along y. With sigma_array = n_y^2 sigma_cr (MilliSign Eq. 12, rows in
// phase: exact at phi = 0, approximate elsewhere) the link budget of readout/radar.h gives
//   sigma_required = S_min (4 pi)^3 r_max^4 / (P_t G^2 lambda^2),  S_min = k T0 B_n F SNR_min / G_p
//   n_y = ceil(sqrt(sigma_required / sigma_cr)),  R_max = n_y^(1/2) [P_t G^2 lambda^2 sigma_cr / ((4 pi)^3 S_min)]^(1/4)
// where sigma_cr is the mounted CR's SBR RCS at the weakest look direction of the required
// region (grid with both ends included) and G the radar's peak gain (boresight on the tag:
// documented assumption, the UAV searches with the tag in its beam). An SBR run of a one-bit
// tag (bits "1", n_y rows at p_y, with its base plate) at that direction checks the n_y^2 law;
// both numbers (and the ranges and SNRs they give) are reported.
//
// | option      | unit | default | valid range |
// |-------------|------|---------|-------------|
// | theta_step  | rad  | 5 deg   | > 0         |
// | phi_step    | rad  | 5 deg   | > 0         |
// | pol         | -    | VV      | VV, HH      |
// | max_n_y     | -    | 64      | >= 1        |
// | verify_sbr  | -    | true    |             |
// | sbr         | -    | SbrOptions defaults | em/sbr.h |
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "design/steps.h"
#include "em/sweep.h"
#include "geometry/generators.h"

namespace tagforge::design {

namespace {
std::vector<double> gridIncl(double lo, double hi, double step) {
  std::vector<double> g;
  if (hi - lo <= 1e-12) return {lo};
  const int n = std::max(1, static_cast<int>(std::ceil((hi - lo) / step - 1e-9)));
  for (int i = 0; i <= n; ++i) g.push_back(lo + (hi - lo) * i / n);
  return g;
}
}  // namespace

double crWorstRcs(double a1, double a2, double a3, double tilt, double freq_hz, const ReadRegion& region,
                  const ArraySizeOptions& opt, double* theta_worst, double* phi_worst, em::RcsMap* map) {
  const em::SbrSolver solver(geometry::makeMountedCr(a1, a2, a3, tilt), opt.sbr);
  em::SweepSpec sw;
  sw.freqs_hz = {freq_hz};
  sw.theta = gridIncl(region.theta_min, region.theta_max, opt.theta_step);
  sw.phi = gridIncl(region.phi_min, region.phi_max, opt.phi_step);
  sw.pols = {opt.pol};
  const em::SweepResult r = em::runSweep(solver, sw);
  double worst = std::numeric_limits<double>::infinity();
  for (size_t t = 0; t < sw.theta.size(); ++t)
    for (size_t q = 0; q < sw.phi.size(); ++q) {
      const double s = std::norm(r.map.at(0, t, q, 0));
      if (s < worst) {
        worst = s;
        if (theta_worst) *theta_worst = sw.theta[t];
        if (phi_worst) *phi_worst = sw.phi[q];
      }
    }
  if (map) *map = r.map;
  return worst;
}

ArraySizeResult arrayRowsFromLaw(const readout::RadarParams& radar, double sigma_cr_m2, double r_max_m,
                                 double snr_threshold, double gain, int max_n_y) {
  TF_CHECK_GT(sigma_cr_m2, 0.0);
  TF_CHECK_GE(max_n_y, 1);
  ArraySizeResult r;
  r.sigma_cr_m2 = sigma_cr_m2;
  r.gain = gain;
  r.sigma_required_m2 = readout::requiredRcs(radar, r_max_m, snr_threshold, gain, gain);
  r.n_y_exact = std::sqrt(r.sigma_required_m2 / sigma_cr_m2);
  r.n_y = static_cast<int>(std::clamp(std::ceil(r.n_y_exact - 1e-9), 1.0, static_cast<double>(max_n_y)));
  r.sigma_array_law_m2 = double(r.n_y) * r.n_y * sigma_cr_m2;
  r.range_law_m = readout::maxRange(radar, r.sigma_array_law_m2, snr_threshold, gain, gain);
  r.snr_law_db = readout::toDb(readout::snr(radar, r.sigma_array_law_m2, r_max_m, gain, gain));
  return r;
}

ArraySizeResult chooseArraySize(const Requirements& req, double a1, double a2, double a3, double tilt, double p_y,
                                double d_x, const ArraySizeOptions& opt) {
  const readout::RadarParams& radar = req.radar;
  double thetaWorst = 0, phiWorst = 0;
  em::RcsMap regionMap;
  const double sigmaCr =
      crWorstRcs(a1, a2, a3, tilt, radar.center_freq_hz, req.region, opt, &thetaWorst, &phiWorst, &regionMap);
  const double rmax = req.region.max_range;
  ArraySizeResult r = arrayRowsFromLaw(radar, sigmaCr, rmax, req.designSnr(), radar.antenna.peak_gain, opt.max_n_y);
  r.theta_worst = thetaWorst;
  r.phi_worst = phiWorst;
  r.range_law_m = readout::maxRange(radar, r.sigma_array_law_m2, req.snr_threshold, r.gain, r.gain);  // at the threshold
  r.cr_region_map = std::move(regionMap);
  char buf[700];
  std::snprintf(buf, sizeof buf,
                "reach %.3g m at SNR %.1f dB: sigma_required %.2f dBsm; CR's weakest look direction in the region "
                "theta %.1f deg, phi %.1f deg: sigma_cr %.2f dBsm (SBR); n_y = ceil(sqrt(%.4g / %.4g)) = "
                "ceil(%.3f) = %d; n_y^2 law: %.2f dBsm, range %.2f m, SNR at %.3g m %.1f dB (MilliSign Eq. 12)",
                rmax, readout::toDb(req.designSnr()), readout::toDb(r.sigma_required_m2), radToDeg(r.theta_worst),
                radToDeg(r.phi_worst), readout::toDb(r.sigma_cr_m2), r.sigma_required_m2, r.sigma_cr_m2, r.n_y_exact,
                r.n_y, readout::toDb(r.sigma_array_law_m2), r.range_law_m, rmax, r.snr_law_db);
  r.reason = buf;
  if (r.n_y_exact > opt.max_n_y) r.reason += "; CAPPED at max_n_y = " + std::to_string(opt.max_n_y);
  if (opt.verify_sbr) {
    geometry::CrArrayParams p;
    p.bits = "1";
    p.d_x = d_x;
    p.p_y = p_y;
    p.a1 = a1;
    p.a2 = a2;
    p.a3 = a3;
    p.tilt = tilt;
    p.base_thickness = req.fabrication.base_thickness;
    p.margin = req.fabrication.margin;
    const Eigen::AlignedBox3d crBox = mountedCrBox(a1, a2, a3, tilt);
    const double crWidth = crBox.max().y() - crBox.min().y();
    // Rows the footprint allows: (n_y - 1) p_y + CR width + 2 margins <= max footprint y.
    const int nFit = std::max(1, static_cast<int>(std::floor(
                                     (req.fabrication.max_footprint_y - 2 * req.fabrication.margin - crWidth) / p_y + 1e-9)) + 1);
    const int nCap = std::min(opt.max_n_y, std::max(nFit, r.n_y));
    const int lawN = r.n_y;
    // Off phi = 0 the rows do not add in phase and the n_y^2 law is optimistic: grow n_y until the
    // SBR of the one-bit tag at the weakest look direction meets the threshold (or the footprint
    // stops it).
    int bestN = lawN;
    double bestSnr = -std::numeric_limits<double>::infinity(), bestSigma = 0.0;
    for (int n = lawN; n <= nCap; ++n) {
      p.n_y = n;
      const em::SbrSolver solver(geometry::makeCrArrayTag(p), opt.sbr);
      const auto amp = solver.solve({r.theta_worst, r.phi_worst}, std::nullopt, {radar.center_freq_hz});
      const double sig = std::norm(amp[0][opt.pol]);
      const double snrDb = readout::toDb(readout::snr(radar, sig, rmax, r.gain, r.gain));
      if (snrDb > bestSnr + 1e-9) {
        bestSnr = snrDb;
        bestN = n;
        bestSigma = sig;
      }
      if (snrDb >= readout::toDb(req.designSnr())) break;
    }
    // Met: the first n_y that meets it. Not met: the n_y with the best SBR-checked SNR (off
    // phi = 0 the rows' array factor has grating lobes and nulls, so more rows can be worse).
    r.n_y = bestN;
    r.sigma_array_sbr_m2 = bestSigma;
    r.sbr_checked = true;
    r.range_sbr_m = readout::maxRange(radar, r.sigma_array_sbr_m2, req.snr_threshold, r.gain, r.gain);
    r.snr_sbr_db = bestSnr;
    r.sigma_array_law_m2 = double(r.n_y) * r.n_y * sigmaCr;
    r.range_law_m = readout::maxRange(radar, r.sigma_array_law_m2, req.snr_threshold, r.gain, r.gain);
    r.snr_law_db = readout::toDb(readout::snr(radar, r.sigma_array_law_m2, rmax, r.gain, r.gain));
    if (r.n_y != lawN)
      r.reason += "; the SBR check raised n_y from the law's " + std::to_string(lawN) + " to " + std::to_string(r.n_y);
    if (r.snr_sbr_db < readout::toDb(req.designSnr()))
      r.reason += "; NOT MET: no n_y from " + std::to_string(lawN) + " to " + std::to_string(nCap) +
                  " (the footprint allows " + std::to_string(nFit) + ") reaches the threshold in the SBR check at the weakest "
                  "look direction; " + std::to_string(r.n_y) + (r.n_y == 1 ? " row gives" : " rows give") + " the best SNR there";
    p.n_y = r.n_y;
    const em::SbrSolver solver(geometry::makeCrArrayTag(p), opt.sbr);
    const auto amp0 = solver.solve({r.theta_worst, 0.0}, std::nullopt, {radar.center_freq_hz});
    r.sigma_array_sbr_phi0_m2 = std::norm(amp0[0][opt.pol]);
    r.range_sbr_phi0_m = readout::maxRange(radar, r.sigma_array_sbr_phi0_m2, req.snr_threshold, r.gain, r.gain);
    const double extentY = (r.n_y - 1) * p_y + crWidth;
    r.far_field_m = 2 * extentY * extentY / radar.wavelength();
    std::snprintf(buf, sizeof buf,
                  "; SBR of the one-bit tag with %d rows at p_y %.1f mm there: %.2f dBsm (%+.2f dB vs the n_y^2 law), "
                  "range %.2f m, SNR at %.3g m %.1f dB",
                  r.n_y, p_y * 1e3, readout::toDb(r.sigma_array_sbr_m2),
                  readout::toDb(r.sigma_array_sbr_m2 / r.sigma_array_law_m2), r.range_sbr_m, rmax, r.snr_sbr_db);
    r.reason += buf;
    std::snprintf(buf, sizeof buf,
                  "; at phi = 0 (rows in phase, the law's own case): %.2f dBsm (%+.2f dB vs the law), range %.2f m; "
                  "far-field distance of the rows 2 D^2 / lambda = %.1f m%s",
                  readout::toDb(r.sigma_array_sbr_phi0_m2), readout::toDb(r.sigma_array_sbr_phi0_m2 / r.sigma_array_law_m2),
                  r.range_sbr_phi0_m, r.far_field_m,
                  r.far_field_m > rmax ? " (beyond max_range: the far-field RCS is a conservative model there)" : "");
    r.reason += buf;
  }
  return r;
}

}  // namespace tagforge::design
