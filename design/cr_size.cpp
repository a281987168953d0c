// Step 1: CR size. The smallest edge a with a >= 4 lambda (MilliSign Sec. 5.1: below ~4 lambda
// the RCS oscillates around the 4 pi a^4 / (3 lambda^2) law, the resonance region), rounded up
// to the fabrication grid; the evidence is an SBR sweep of a triangular trihedral (a1 = a2 =
// a3 = a) on its symmetric axis (theta = 54.7356 deg, phi = 45 deg, VV) over a / lambda,
// compared with the closed form (MilliSign Fig. 5b, Eq. 10).
//
// | option           | unit | default              | valid range |
// |------------------|------|----------------------|-------------|
// | min_edge_lambdas | -    | 4                    | > 0         |
// | grid             | m    | 0.1 mm               | > 0         |
// | sweep_lambdas    | -    | 1, 1.25, ..., 10     | > 0 each    |
// | sbr              | -    | SbrOptions defaults  | em/sbr.h    |
// | run_sweep        | -    | true                 |             |
#include <cmath>
#include <cstdio>

#include "design/steps.h"
#include "em/analytic.h"
#include "geometry/generators.h"

namespace tagforge::design {

double roundUpToGrid(double v, double grid) {
  TF_CHECK_GT(grid, 0.0);
  return std::ceil(v / grid - 1e-9) * grid;
}

Eigen::AlignedBox3d mountedCrBox(double a1, double a2, double a3, double tilt) {
  return geometry::makeMountedCr(a1, a2, a3, tilt).bbox();
}

std::vector<CrSizePoint> rcsVersusEdge(double freq_hz, const std::vector<double>& a_over_lambda,
                                       const em::SbrOptions& sbr) {
  const double lambda = kSpeedOfLight / freq_hz;
  const em::Direction axis{std::acos(1.0 / std::sqrt(3.0)), kPi / 4};
  std::vector<CrSizePoint> out;
  for (double n : a_over_lambda) {
    TF_CHECK_GT(n, 0.0);
    CrSizePoint pt;
    pt.a_over_lambda = n;
    pt.a_m = n * lambda;
    const geometry::Mesh m = geometry::makeTrihedral({pt.a_m, pt.a_m, pt.a_m, geometry::TrihedralFaces::Triangular});
    const em::SbrSolver solver(m, sbr);
    const auto amp = solver.solve(axis, std::nullopt, {freq_hz});
    pt.sigma_sbr_m2 = std::norm(amp[0][em::Pol::VV]);
    pt.sigma_closed_m2 = em::analytic::triangularTrihedralPeak(pt.a_m, lambda);
    out.push_back(pt);
  }
  return out;
}

CrSizeResult chooseCrSize(double freq_hz, const CrSizeOptions& opt) {
  TF_CHECK_GT(freq_hz, 0.0);
  TF_CHECK_GT(opt.min_edge_lambdas, 0.0);
  CrSizeResult r;
  r.freq_hz = freq_hz;
  r.lambda_m = kSpeedOfLight / freq_hz;
  r.a_min_m = opt.min_edge_lambdas * r.lambda_m;
  r.a_m = roundUpToGrid(r.a_min_m, opt.grid);
  if (opt.run_sweep) {
    std::vector<double> ns = opt.sweep_lambdas;
    if (ns.empty())
      for (int i = 0; i <= 36; ++i) ns.push_back(1.0 + 0.25 * i);
    r.curve = rcsVersusEdge(freq_hz, ns, opt.sbr);
  }
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "smallest edge above the resonance region: a >= %.3g lambda = %.3f mm at %.4g GHz (lambda = %.4f mm), "
                "rounded up to the %.3g mm grid: %.1f mm (MilliSign Sec. 5.1, Fig. 5b)",
                opt.min_edge_lambdas, r.a_min_m * 1e3, freq_hz * 1e-9, r.lambda_m * 1e3, opt.grid * 1e3, r.a_m * 1e3);
  r.reason = buf;
  if (!r.curve.empty()) {
    double maxDevBelow = 0, maxDevAbove = 0;
    for (const auto& pt : r.curve) {
      const double dev = std::abs(10 * std::log10(pt.sigma_sbr_m2 / pt.sigma_closed_m2));
      if (pt.a_over_lambda < opt.min_edge_lambdas) maxDevBelow = std::max(maxDevBelow, dev);
      else maxDevAbove = std::max(maxDevAbove, dev);
    }
    std::snprintf(buf, sizeof buf,
                  "; SBR vs 4 pi a^4/(3 lambda^2): max deviation %.1f dB below %.3g lambda, %.1f dB at or above",
                  maxDevBelow, opt.min_edge_lambdas, maxDevAbove);
    r.reason += buf;
  }
  return r;
}

}  // namespace tagforge::design
