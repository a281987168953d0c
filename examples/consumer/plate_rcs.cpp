// A square plate's monostatic RCS from the installed tagforge::em, against the closed forms
// 4 pi A^2 / lambda^2 at normal incidence and the PO pattern off normal. Exit 0 when both agree.
#include <cmath>
#include <cstdio>

#include "em/analytic.h"
#include "em/po_solver.h"
#include "em/sweep.h"
#include "geometry/generators.h"
#include "tagforge/version.h"

int main() {
  using namespace tagforge;
  const double side = 0.1, freq = 10e9, lambda = kSpeedOfLight / freq;  // 10 cm plate at 10 GHz
  const geometry::Mesh plate = geometry::makePlate({side, side});
  const em::PoSolver po(plate, em::PoOptions{lambda / 4, 0});
  em::SweepSpec spec;
  spec.freqs_hz = {freq};
  spec.theta = {0.0, degToRad(5.0)};
  spec.phi = {0.0};
  spec.pols = {em::Pol::VV};
  const em::SweepResult r = em::runSweep(po, spec);
  int failures = 0;
  for (size_t ti = 0; ti < spec.theta.size(); ++ti) {
    const double sigma = std::norm(r.map.at(0, ti, 0, 0));
    const double expected = em::analytic::squarePlatePattern(side, lambda, spec.theta[ti]);
    const double rel = std::abs(sigma - expected) / expected;
    const bool ok = rel < 0.02;
    failures += ok ? 0 : 1;
    std::printf("tagforge %s: plate %.0f mm at %.0f GHz, theta %.0f deg: PO %.6g m^2, closed form %.6g m^2 (%.2g%%) %s\n",
                kVersion, side * 1e3, freq * 1e-9, radToDeg(spec.theta[ti]), sigma, expected, 100 * rel,
                ok ? "ok" : "MISMATCH");
  }
  return failures == 0 ? 0 : 1;
}
