// MilliSign Fig. 3: linear Van Atta array vs conventional vs elongated trihedral, same surface
// area, 79 GHz (em/compare.h). Coarse grid (theta 2 deg, phi 3 deg) to keep the runtime short.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "em/compare.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::em;

namespace {
const CompareResult& coarse() {
  static const CompareResult r = [] {
    CompareOptions o;
    o.theta_step_deg = 2.0;
    o.phi_step_deg = 3.0;
    return runCompare(o);
  }();
  return r;
}
const CompareTarget& target(const std::string& name) {
  for (const auto& t : coarse().targets)
    if (t.name == name) return t;
  throw std::logic_error("no target " + name);
}
}  // namespace

TEST(Compare, AreaAndSizes) {
  const CompareResult& r = coarse();
  std::printf("%s", compareTable(r).c_str());
  // Elongated CR 23 / 23 / 69.1 mm, triangular faces: (23^2 + 2 * 23 * 69.1) / 2 = 1853.8 mm^2.
  EXPECT_NEAR_REL(r.area_m2, 1853.8e-6, 1e-4);
  EXPECT_NEAR_REL(1.5 * r.cr_conventional_a * r.cr_conventional_a, r.area_m2, 1e-12);
  ASSERT_EQ(r.targets.size(), 3u);
  const double board = r.vaa.n * r.vaa.pitch_x * r.vaa.k * r.vaa.pitch_y;
  EXPECT_LE(board, r.area_m2);
  EXPECT_GT(board, 0.85 * r.area_m2);
  for (const auto& t : r.targets) {
    EXPECT_EQ(t.map.meta.theta_deg.size(), 46u);
    EXPECT_EQ(t.map.meta.phi_deg.size(), 31u);
  }
}

TEST(Compare, ElongatedCrReachesLargerThetaThanConventional) {
  const auto& ms = target("cr-millisign");
  const auto& cv = target("cr-conventional");
  EXPECT_GT(ms.theta_range_deg[1], cv.theta_range_deg[1] + 10);
  EXPECT_GE(ms.theta_range_deg[1], 64.0);   // MilliSign: high RCS out to ~60-65 deg
  // Lobe centres near the balanced-projection directions atan(s1 / sqrt 2): 35.3 and 64.8 deg
  // (the elongated CR's lobe is broad and flat, so its centre sits lower).
  const double cc = 0.5 * (cv.theta_range_deg[0] + cv.theta_range_deg[1]);
  const double cm = 0.5 * (ms.theta_range_deg[0] + ms.theta_range_deg[1]);
  EXPECT_NEAR(cc, 35.26, 6.0);
  EXPECT_GT(cm, cc + 8.0);
  // Same area, equal edges: the conventional CR has the larger effective aperture and peak.
  EXPECT_GT(cv.peak_dbsm, ms.peak_dbsm);
  EXPECT_GT(ms.peak_theta_deg, cv.peak_theta_deg);
  // Both CRs are 3-D retro-reflectors: their phi range at the peak is wide.
  for (const auto* t : {&ms, &cv}) EXPECT_GE(t->phi_range_deg[1] - t->phi_range_deg[0], 30.0) << t->name;
}

TEST(Compare, VanAttaIsRetroInThetaNarrowInPhi) {
  const auto& v = target("vaa-linear");
  const auto& ms = target("cr-millisign");
  const auto& cv = target("cr-conventional");
  // Retro-directive in the xz-plane: sigma ~ cos^2(theta) (cos^1 element), 5 dB down at 55.8 deg.
  EXPECT_DOUBLE_EQ(v.peak_theta_deg, 10.0);
  EXPECT_DOUBLE_EQ(v.peak_phi_deg, 0.0);
  EXPECT_DOUBLE_EQ(v.theta_range_deg[0], 10.0);
  EXPECT_NEAR(v.theta_range_deg[1], 55.0, 1.1);
  // The whole board is aperture: the VAA's peak is the highest of the three for the same area.
  EXPECT_GT(v.peak_dbsm, cv.peak_dbsm);
  EXPECT_GT(v.peak_dbsm, ms.peak_dbsm);
  // Narrow fixed beam in the non-retro plane: its phi range is the narrowest, even at theta = 10
  // deg where phi widths are stretched by 1 / sin(theta).
  const double wv = v.phi_range_deg[1] - v.phi_range_deg[0];
  EXPECT_LT(wv, ms.phi_range_deg[1] - ms.phi_range_deg[0]);
  EXPECT_LT(wv, cv.phi_range_deg[1] - cv.phi_range_deg[0]);
  EXPECT_LT(wv, 30.0);
  // At a slant-reading theta the phi beam is only a few degrees wide (1 / sin(theta) stretch of
  // the two-way column beam): print and check the run at theta = 46 deg.
  const auto& th = v.map.meta.theta_deg;
  const auto& ph = v.map.meta.phi_deg;
  const size_t ti = static_cast<size_t>(std::find(th.begin(), th.end(), 46.0) - th.begin());
  ASSERT_LT(ti, th.size());
  size_t p0 = static_cast<size_t>(std::find(ph.begin(), ph.end(), 0.0) - ph.begin());
  ASSERT_LT(p0, ph.size());
  const double ref = std::norm(v.map.at(0, ti, p0, 0));
  size_t hi = p0;
  while (hi + 1 < ph.size() && std::norm(v.map.at(0, ti, hi + 1, 0)) >= ref * std::pow(10.0, -0.5)) ++hi;
  std::printf("vaa-linear at theta = 46 deg: %.2f dBsm at phi = 0, within 5 dB for |phi| <= %.0f deg (grid %.0f deg)\n",
              10 * std::log10(ref), ph[hi], ph[1] - ph[0]);
  EXPECT_LE(ph[hi], 3.0);
}

TEST(Compare, AnalyseMapFindsRangesOnASyntheticMap) {
  RcsMap m;
  m.meta.frequencies_hz = {79e9};
  m.meta.theta_deg = {0, 10, 20, 30, 40};
  m.meta.phi_deg = {-10, 0, 10};
  m.meta.pols = {Pol::VV};
  m.allocate();
  // sigma in dB: peak 0 dB at (20, 0); theta cut 0 / -4 / 0 / -3 / -6 at phi 0 -> but theta 0 is
  // below theta_min 10 and is never part of the range.
  const double cut[5] = {10, -4, 0, -3, -6};
  for (size_t t = 0; t < 5; ++t)
    for (size_t p = 0; p < 3; ++p) {
      const double dbv = (p == 1 ? cut[t] : cut[t] - (p == 0 ? 4.0 : 6.0));
      m.at(0, t, p, 0) = std::sqrt(std::pow(10.0, dbv / 10));
    }
  CompareTarget t;
  analyseMap(m, 0, 10.0, 5.0, t);
  EXPECT_DOUBLE_EQ(t.peak_theta_deg, 20.0);
  EXPECT_DOUBLE_EQ(t.peak_phi_deg, 0.0);
  EXPECT_NEAR(t.peak_dbsm, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(t.theta_range_deg[0], 10.0);
  EXPECT_DOUBLE_EQ(t.theta_range_deg[1], 30.0);
  EXPECT_DOUBLE_EQ(t.phi_range_deg[0], -10.0);
  EXPECT_DOUBLE_EQ(t.phi_range_deg[1], 0.0);
}

TEST(Compare, MapsRoundTripThroughTheReader) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("tagforge_compare_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  for (const auto& t : coarse().targets) {
    const std::string path = (dir / (t.name + ".csv")).string();
    writeRcsMap(t.map, path);
    const RcsMap back = readRcsMap(path);
    EXPECT_EQ(back.meta.method, t.map.meta.method);
    ASSERT_EQ(back.s.size(), t.map.s.size());
    EXPECT_NEAR_DB(std::norm(back.s[100]), std::norm(t.map.s[100]), 1e-6) << t.name;
  }
  fs::remove_all(dir);
}
