// MilliSign Fig. 3 / 5c: the elongated CR (a3 = 3 a1) keeps its return over a larger theta range
// than a conventional CR (a1 = a2 = a3), both mounted as CONVENTIONS prescribes (rotate_deg
// [90, -45, 90] is exactly tagFromCr's mounting: checked here too).
#include <gtest/gtest.h>

#include <cmath>

#include "em/sbr.h"
#include "em/sweep.h"
#include "geometry/spec.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::em;
using namespace tagforge::geometry;

namespace {
struct Range {
  double lo_deg = 0, hi_deg = 0, peak_deg = 0, peak_dbsm = 0;
};

Range operatingRange(const std::string& spec, double phi_deg) {
  const Mesh m = buildSurface(loadSpec(std::string(TAGFORGE_SOURCE_DIR) + "/examples/" + spec));
  SbrSolver solver(m, {});
  SweepSpec sw;
  sw.freqs_hz = {79e9};
  for (int t = 0; t <= 90; ++t) sw.theta.push_back(degToRad(t));
  sw.phi = {degToRad(phi_deg)};
  sw.pols = {Pol::VV};
  const SweepResult r = runSweep(solver, sw);
  std::vector<double> db;
  for (size_t t = 0; t < sw.theta.size(); ++t) db.push_back(10 * std::log10(std::norm(r.map.at(0, t, 0, 0))));
  // Near theta = 0 the two 45-degree faces of a mounted CR form a 90-degree dihedral with its
  // fold along x: a double-bounce spike about lambda/a3 wide. The operating range is the
  // triple-bounce lobe, so the maximum is taken from theta = 10 deg on.
  const size_t peak = static_cast<size_t>(std::max_element(db.begin() + 10, db.end()) - db.begin());
  Range out;
  out.peak_deg = static_cast<double>(peak);
  out.peak_dbsm = db[peak];
  size_t lo = peak, hi = peak;
  while (lo > 10 && db[lo - 1] >= db[peak] - 5) --lo;
  while (hi + 1 < db.size() && db[hi + 1] >= db[peak] - 5) ++hi;
  out.lo_deg = static_cast<double>(lo);
  out.hi_deg = static_cast<double>(hi);
  return out;
}
}  // namespace

TEST(CrComparison, ExampleTransformIsTheTagMounting) {
  const Spec s = loadSpec(std::string(TAGFORGE_SOURCE_DIR) + "/examples/cr_millisign.json");
  CrArrayParams p;
  p.d_x = 0.075;
  p.n_y = 1;
  EXPECT_LT((s.worldFromShape.linear() - tagFromCr(p, 0, 0).linear()).norm(), 1e-12);
}

TEST(CrComparison, ElongatedCrReachesLargerTheta) {
  const Range ms = operatingRange("cr_millisign.json", 0);
  const Range cv = operatingRange("cr_conventional.json", 0);
  std::printf("MilliSign CR (s1 = 3.0): peak %.1f dBsm at theta %.0f deg, within 5 dB for theta %.0f..%.0f deg\n",
              ms.peak_dbsm, ms.peak_deg, ms.lo_deg, ms.hi_deg);
  std::printf("conventional CR (s1 = 1): peak %.1f dBsm at theta %.0f deg, within 5 dB for theta %.0f..%.0f deg\n",
              cv.peak_dbsm, cv.peak_deg, cv.lo_deg, cv.hi_deg);
  EXPECT_GT(ms.hi_deg, cv.hi_deg + 10) << "elongated CR must reach larger theta";
  // The lobes are centred near the balanced-projection directions atan(s1/sqrt2), 35 and 65 deg;
  // the elongated CR's lobe is broad (flat within ~1 dB from 40 to 65 deg), so test the centre.
  EXPECT_NEAR(0.5 * (cv.lo_deg + cv.hi_deg), 35.26, 6.0);
  EXPECT_GT(0.5 * (ms.lo_deg + ms.hi_deg), 0.5 * (cv.lo_deg + cv.hi_deg) + 8.0);
  // MilliSign's design goal: the read range reaches theta = 65 deg and beyond.
  EXPECT_GE(ms.hi_deg, 65.0);
}
