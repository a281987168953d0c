// Step 3: bit pitch. Neighbouring bits must be at least one range bin apart in slant range at
// every look angle of the region: d_x sin(theta) cos(phi) >= R_res = c / (2 B) (MilliSign
// Eq. 4, Sec. 5.3.1), hardest at theta_min and the largest |phi|:
//   d_x = R_res / (sin(theta_min) cos(phi_max)), rounded up to the grid, and never below the CR
// footprint along x (neighbouring CRs must not overlap). theta_min = 30 deg, phi = 0,
// B = 4 GHz: 37.5 mm / 0.5 = 75 mm (MilliSign Eq. 11).
//
// | input        | unit | default | valid range    |
// |--------------|------|---------|----------------|
// | bandwidth_hz | Hz   | -       | > 0            |
// | theta_min    | rad  | -       | (0, 90 deg)    |
// | phi_abs_max  | rad  | -       | [0, 90 deg)    |
// | grid         | m    | 1 mm    | > 0            |
// | cr_length_x  | m    | -       | >= 0           |
// | resolution_margin | - | 1      | [1, 2]         | requirements detection.resolution_margin: d_x >= margin x the above
#include <cmath>
#include <cstdio>

#include "design/steps.h"

namespace tagforge::design {

PitchResult choosePitch(double bandwidth_hz, double theta_min, double phi_abs_max, double grid, double cr_length_x,
                        double resolution_margin) {
  TF_CHECK_GE(resolution_margin, 1.0);
  TF_CHECK_GT(bandwidth_hz, 0.0);
  TF_CHECK_GT(theta_min, 0.0);
  TF_CHECK_LT(phi_abs_max, kPi / 2);
  PitchResult r;
  r.r_res_m = kSpeedOfLight / (2.0 * bandwidth_hz);
  r.d_min_m = resolution_margin * r.r_res_m / (std::sin(theta_min) * std::cos(phi_abs_max));
  r.cr_length_x = cr_length_x;
  const double slant = roundUpToGrid(r.d_min_m, grid);
  const double cr = roundUpToGrid(cr_length_x, grid);
  r.d_x_m = std::max(slant, cr);
  char buf[400];
  if (slant >= cr)
    std::snprintf(buf, sizeof buf,
                  "one range bin between bits at the hardest look angle: %.3g x R_res / (sin(theta_min) cos(phi_max)) = "
                  "%.3g x %.2f mm / (sin %.1f deg * cos %.1f deg) = %.3f mm, rounded up to the %.3g mm grid: %.0f mm "
                  "(MilliSign Eq. 4, 11; the factor is the requirements' resolution_margin)",
                  resolution_margin, resolution_margin, r.r_res_m * 1e3, radToDeg(theta_min), radToDeg(phi_abs_max),
                  r.d_min_m * 1e3, grid * 1e3, r.d_x_m * 1e3);
  else
    std::snprintf(buf, sizeof buf,
                  "the CR footprint along x (%.3f mm) exceeds R_res / (sin(theta_min) cos(phi_max)) = %.3f mm: "
                  "d_x = footprint rounded up to the %.3g mm grid: %.0f mm",
                  cr_length_x * 1e3, r.d_min_m * 1e3, grid * 1e3, r.d_x_m * 1e3);
  r.reason = buf;
  return r;
}

}  // namespace tagforge::design
