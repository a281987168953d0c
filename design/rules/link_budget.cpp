// Rule link-budget: the SNR at the maximum range reaches the detection threshold, with the
// array RCS from the n_y^2 law (MilliSign Eq. 12) at the CR's weakest look direction of the
// required region (computeCrRcs, recomputed here) and the radar's peak gain for Tx and Rx
// (the design's boresight assumption):
//   sigma = n_y^2 sigma_cr,worst;  value = 10 log10(readout::snr(radar, sigma, max_range, G0, G0)) (dB)
//   limit = detection.snr_threshold (dB); pass when value >= limit.
// When the design carries the SBR-checked SNR of the one-bit tag with n_y rows (evidence
// "snr_sbr_db"), the rule enforces the lower of the two: the n_y^2 law is an approximation that
// misses the rows' array factor off phi = 0, and a design rule should not pass on it alone.
#include <cmath>

#include "design/rules.h"

namespace tagforge::design {

RuleResult ruleLinkBudget(const CheckInput& in, const CrRcs& rcs) {
  const Requirements& q = in.requirements;
  const double g0 = q.radar.antenna.peak_gain;
  const double ny = in.tag.n_y;
  const double sigma = ny * ny * rcs.worst_m2;
  RuleResult r;
  r.id = std::string("link-budget");
  r.unit = std::string("dB");
  const double lawDb = readout::toDb(readout::snr(q.radar, sigma, q.region.max_range, g0, g0));
  const DesignEvidence& e = in.evidence;
  r.value = e.sbr_checked ? std::min(lawDb, e.snr_sbr_db) : lawDb;
  r.limit = readout::toDb(q.snr_threshold);
  r.pass = r.value >= r.limit - 1e-9;
  r.message = "SNR at the maximum range " + ruleFmt("%.2f", q.region.max_range) + " m " + ruleFmt("%.2f", r.value) +
              " dB " + (r.pass ? ">=" : "<") + " threshold " + ruleFmt("%.2f", r.limit) +
              " dB (" + (e.sbr_checked && e.snr_sbr_db < lawDb ? "SBR of the whole tag" : "n_y^2 law") +
              " enforced; n_y^2 law " + ruleFmt("%.2f", lawDb) + " dB: n_y = " + std::to_string(in.tag.n_y) + ", sigma_cr " +
              ruleFmt("%.2f", readout::toDb(rcs.worst_m2)) + " dBsm at theta " +
              ruleFmt("%.1f", radToDeg(rcs.theta_worst)) + " deg, phi " + ruleFmt("%.1f", radToDeg(rcs.phi_worst)) +
              " deg, sigma_array " + ruleFmt("%.2f", readout::toDb(sigma)) + " dBsm, gain " +
              ruleFmt("%.1f", readout::toDb(g0)) + " dBi)";
  if (e.sbr_checked)
    r.message += "; SBR of the one-bit tag with n_y rows: SNR " + ruleFmt("%.2f", e.snr_sbr_db) + " dB, range " +
                 ruleFmt("%.2f", e.range_sbr_m) + " m";
  else
    r.message += "; the design has no SBR-checked number";
  return r;
}

}  // namespace tagforge::design
