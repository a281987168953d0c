// design steps: CR size (Fig. 5b), side ratio (Fig. 5d), pitch (Eq. 11), n_y (Eq. 12), framing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "design/steps.h"
#include "em/analytic.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::design;

namespace {
constexpr double kF = 79e9;
}

TEST(CrSize, FourLambdaAt79GHzIs15_2mm) {
  CrSizeOptions o;
  o.run_sweep = false;
  const CrSizeResult r = chooseCrSize(kF, o);
  // 4 c / 79 GHz = 15.1793 mm, rounded up on the 0.1 mm grid.
  EXPECT_NEAR_REL(r.a_min_m, 4 * kSpeedOfLight / kF, 1e-12);
  EXPECT_NEAR_REL(r.a_m, 0.0152, 1e-9) << r.reason;
  EXPECT_NEAR_REL(roundUpToGrid(0.0152, 1e-4), 0.0152, 1e-12);  // on the grid stays
}

TEST(CrSize, SbrCurveApproachesClosedFormAboveSixLambda) {
  std::vector<double> ns;
  for (double n = 1.0; n <= 10.0 + 1e-9; n += 0.5) ns.push_back(n);
  const auto curve = rcsVersusEdge(kF, ns, em::SbrOptions{});
  ASSERT_EQ(curve.size(), ns.size());
  for (const auto& p : curve) {
    std::printf("a = %5.2f lambda (%5.2f mm): SBR %7.2f dBsm, 4 pi a^4/(3 lambda^2) %7.2f dBsm, diff %+5.2f dB\n",
                p.a_over_lambda, p.a_m * 1e3, 10 * std::log10(p.sigma_sbr_m2), 10 * std::log10(p.sigma_closed_m2),
                10 * std::log10(p.sigma_sbr_m2 / p.sigma_closed_m2));
    if (p.a_over_lambda >= 6.0) {
      EXPECT_NEAR_DB(p.sigma_sbr_m2, p.sigma_closed_m2, 1.0) << "a = " << p.a_over_lambda << " lambda";
    }
  }
}

TEST(SideRatio, TradeOffCurve) {
  SideRatioOptions o;
  o.s1_values = {1.0, 2.0, 3.0};
  ReadRegion region;
  region.theta_min = degToRad(30);
  region.theta_max = degToRad(65);
  const double a = 0.0152;
  const SideRatioResult r = chooseSideRatio(a, kF, region, 0.0, o);
  for (const auto& c : r.curve)
    std::printf("s1 = %.2f: peak %.1f dBsm at theta %.0f deg; theta %.0f..%.0f deg, phi %.0f..%.0f deg (width %.0f)%s\n",
                c.s1, c.peak_dbsm, radToDeg(c.theta_peak), radToDeg(c.theta_min), radToDeg(c.theta_max),
                radToDeg(c.phi_min), radToDeg(c.phi_max), radToDeg(c.phi_width), c.covers ? " covers" : "");
  std::printf("%s\n", r.reason.c_str());
  ASSERT_EQ(r.curve.size(), 3u);
  EXPECT_FALSE(r.curve[0].covers) << "s1 = 1: theta " << radToDeg(r.curve[0].theta_min) << ".."
                                  << radToDeg(r.curve[0].theta_max);
  EXPECT_TRUE(r.curve[2].covers) << "s1 = 3: theta " << radToDeg(r.curve[2].theta_min) << ".."
                                 << radToDeg(r.curve[2].theta_max);
  EXPECT_GT(r.curve[2].theta_max, r.curve[0].theta_max);
  EXPECT_TRUE(r.curve[r.chosen].covers);
}

TEST(Pitch, MilliSign75mm) {
  const PitchResult p = choosePitch(4e9, degToRad(30), 0.0, 1e-3, 0.046);
  EXPECT_NEAR_REL(p.r_res_m, 0.0374740573, 1e-8);
  // c / 2B = 37.47 mm (MilliSign rounds to 37.5 mm); / sin 30 deg = 74.95 mm -> 75 mm.
  EXPECT_NEAR_REL(p.d_x_m, 0.075, 1e-12) << p.reason;
  // With |phi| up to 15 deg: 74.948 / cos 15 deg = 77.59 mm -> 78 mm.
  EXPECT_NEAR_REL(choosePitch(4e9, degToRad(30), degToRad(15), 1e-3, 0.046).d_x_m, 0.078, 1e-12);
  // The CR footprint wins when it is longer.
  EXPECT_NEAR_REL(choosePitch(4e9, degToRad(30), 0.0, 1e-3, 0.0901).d_x_m, 0.091, 1e-12);
  // Exactly on the grid stays on it: R_res 0.0375 m (B = c / 0.075) at 30 deg gives 75 mm exactly.
  EXPECT_NEAR_REL(choosePitch(kSpeedOfLight / 0.075, degToRad(30), 0.0, 1e-3, 0.0).d_x_m, 0.075, 1e-12);
}

TEST(Pitch, ResolutionMarginScalesTheFloor) {
  // 1.05 x 74.948 mm = 78.70 mm -> 79 mm.
  const PitchResult p = choosePitch(4e9, degToRad(30), 0.0, 1e-3, 0.046, 1.05);
  EXPECT_NEAR_REL(p.d_min_m, 1.05 * 0.0374740573 / 0.5, 1e-8);
  EXPECT_NEAR_REL(p.d_x_m, 0.079, 1e-12) << p.reason;
}

TEST(SideRatio, RegionCornerDecidesNotTheCut) {
  // At a = 15.2 mm, s1 = 1.75 covers theta 30..65 deg on the phi = 0 cut, but the region's corner
  // (theta 65, phi 15 deg) is more than 5 dB below the maximum: the operating range does not
  // hold the region.
  SideRatioOptions o;
  o.s1_values = {1.75};
  o.theta_step = o.phi_step = degToRad(1.0);  // the design run's cuts
  ReadRegion region;
  region.theta_min = degToRad(30);
  region.theta_max = degToRad(65);
  region.phi_min = degToRad(-15);
  region.phi_max = degToRad(15);
  const SideRatioResult r = chooseSideRatio(0.0152, kF, region, 0.0, o);
  const auto& c = r.curve.at(0);
  std::printf("%s\n", r.reason.c_str());
  EXPECT_LE(c.theta_min, region.theta_min + 1e-9);
  EXPECT_GE(c.theta_max, region.theta_max - 1e-9);
  EXPECT_LT(c.region_min_rel_db, -5.0) << "weakest at theta " << radToDeg(c.region_theta_worst) << ", phi "
                                       << radToDeg(c.region_phi_worst);
  EXPECT_NEAR(std::abs(radToDeg(c.region_phi_worst)), 15.0, 1e-9);
  EXPECT_FALSE(c.covers);
  EXPECT_NE(r.reason.find("NO candidate"), std::string::npos);
}

namespace {
Requirements edgeRequirements(double phi_deg) {
  Requirements req;
  req.radar = readout::radarPreset("ti-iwr1443");
  req.region.theta_min = degToRad(30);
  req.region.theta_max = degToRad(60);
  req.region.phi_min = degToRad(-phi_deg);
  req.region.phi_max = degToRad(phi_deg);
  req.region.max_range = 10.0;
  req.snr_threshold = readout::fromDb(17.5);
  req.payload = "100010";
  req.fabrication.max_footprint_x = 0.65;
  req.fabrication.max_footprint_y = 0.3;
  req.fabrication.max_height = 0.025;
  return req;
}
}  // namespace

TEST(CrEdge, CapByHand) {
  // Tilt 0: the CR's top is a1 cos 45 deg = 0.7071 a above the base; 25 mm - 3 mm base - 2 mm
  // wall leave 20 mm: a <= 28.28 mm -> 28.2 mm on the 0.1 mm grid.
  const Requirements req = edgeRequirements(10);
  std::string by;
  const double cap = crEdgeCap(req, 1.25, 0.0, 8, 0.0152, 1.0, &by);
  EXPECT_EQ(by, "height");
  const double top = mountedCrBox(cap, cap, roundUpToGrid(1.25 * cap, 1e-4), 0.0).max().z();
  EXPECT_NEAR_REL(top / cap, std::sqrt(0.5), 1e-6);
  EXPECT_NEAR_REL(cap, 0.0282, 1e-9);
  // A footprint 100 mm wide: CR width a sqrt 2 + 2 x 3 mm margin <= 100 mm -> a <= 66.5 mm; with
  // a tall limit the y footprint binds first... unless the x footprint does: 8 bits at d_x >= CR
  // length 1.25 a: 8 x 1.25 a + 6 mm <= 650 mm -> a <= 64.4 mm.
  Requirements wide = req;
  wide.fabrication.max_height = 1.0;
  wide.fabrication.max_footprint_y = 0.1;
  const double capX = crEdgeCap(wide, 1.25, 0.0, 8, 0.0152, 1.0, &by);
  EXPECT_EQ(by, "footprint x");
  EXPECT_LT(capX, 0.0645);
  EXPECT_GT(capX, 0.063);
}

TEST(CrEdge, RowsInPhaseAtPhiZeroKeepTheSmallestCr) {
  const Requirements req = edgeRequirements(0);
  SideRatioOptions so;
  so.s1_values = {1.25, 2.0};
  const SideRatioResult sr = chooseSideRatio(0.0152, kF, req.region, 0.0, so);
  const CrEdgeResult e = growCrEdge(req, 0.0152, sr, 8, so);
  std::printf("%s\n", e.reason.c_str());
  EXPECT_TRUE(e.rows_coherent);
  EXPECT_FALSE(e.grown);
  EXPECT_EQ(e.a_m, 0.0152);
}

TEST(CrEdge, GrowsUntilTheWeakestRegionRcsMeetsTheBudget) {
  const Requirements req = edgeRequirements(10);
  SideRatioOptions so;
  so.s1_values = {1.25, 2.0};
  const SideRatioResult sr = chooseSideRatio(0.0152, kF, req.region, 0.0, so);
  const double sigma0 = std::pow(10.0, sr.curve[sr.chosen].region_min_dbsm / 10.0);
  const CrEdgeResult e = growCrEdge(req, 0.0152, sr, 8, so);
  std::printf("%s\n", e.reason.c_str());
  EXPECT_FALSE(e.rows_coherent) << "phi_c " << radToDeg(e.phi_coherent_max) << " deg";
  EXPECT_LT(radToDeg(e.phi_coherent_max), 3.0);
  ASSERT_TRUE(e.grown);
  EXPECT_TRUE(e.met);
  EXPECT_GE(e.sigma_worst_m2, e.sigma_required_m2);
  EXPECT_GT(e.a_m, 0.0152);
  // The a^4 law the growth steps use: the weakest region RCS grew about as (a / a0)^4 (SBR; the
  // shape may have been re-chosen, and the worst point moves: 2 dB).
  EXPECT_NEAR_DB(e.sigma_worst_m2, sigma0 * std::pow(e.a_m / 0.0152, 4.0), 2.0)
      << "a0 15.2 mm, sigma0 " << 10 * std::log10(sigma0) << " dBsm, a " << e.a_m * 1e3 << " mm";
  // Not more than one grid step beyond what the budget needs (the steps land on it from below).
  EXPECT_LT(e.a_m, 0.0152 * std::pow(e.sigma_required_m2 / sigma0, 0.25) * 1.1);
}

TEST(Framing, FirstAndLastBitsAreOne) {
  EXPECT_EQ(frameBits("100010"), "11000101");  // the MilliSign tag
  EXPECT_EQ(frameBits(""), "11");
  EXPECT_EQ(payloadCapacity(8), 6);
  EXPECT_EQ(payloadCapacity(1), 0);
  EXPECT_THROW(validatePayload("10a"), std::invalid_argument);
  EXPECT_THROW(validatePayload(std::string(1023, '1')), std::invalid_argument);
  // 8 bits at 75 mm: 7 * 75 + 46 + 2 * 3 = 577 mm.
  EXPECT_EQ(maxBitsInLength(0.577, 0.075, 0.046, 0.003), 8);
  EXPECT_EQ(maxBitsInLength(0.576, 0.075, 0.046, 0.003), 7);
  const FramingResult f = chooseFraming("100010", 0.075, 0.046, 0.6, 0.003);
  EXPECT_EQ(f.bits, "11000101");
  EXPECT_EQ(f.payload_capacity, 6);
  EXPECT_EQ(f.max_bits_footprint, 8);
  EXPECT_EQ(f.max_payload_footprint, 6);
}

TEST(ArraySize, LawByHand) {
  const readout::RadarParams radar = readout::radarPreset("ti-iwr1443");
  const double g = readout::fromDb(10.5);
  // S_min = k T0 B_n F SNR / G_p = 5.8932e-13 W * 56.234 / 512 = 6.4727e-14 W;
  // P_r per m^2 at 10 m = 1.44794e-12 W (radar_test) -> sigma_required = 0.044703 m^2.
  // sigma_cr = 0.01 m^2: n_y = ceil(sqrt(4.4703)) = ceil(2.1143) = 3;
  // R_max = 10 m * (9 * 0.01 / 0.044703)^(1/4) = 11.912 m (Eq. 12).
  const ArraySizeResult r = arrayRowsFromLaw(radar, 0.01, 10.0, readout::fromDb(17.5), g, 64);
  EXPECT_NEAR_REL(r.sigma_required_m2, 0.044703, 2e-4);
  EXPECT_NEAR_REL(r.n_y_exact, 2.1143, 2e-4);
  EXPECT_EQ(r.n_y, 3);
  EXPECT_NEAR_REL(r.sigma_array_law_m2, 0.09, 1e-12);
  EXPECT_NEAR_REL(r.range_law_m, 11.912, 2e-4);
  EXPECT_NEAR(r.snr_law_db, 17.5 + 10 * std::log10(0.09 / r.sigma_required_m2), 1e-9);
  // Exactly enough stays: sigma_cr = sigma_required / 4 gives n_y = 2, range = 10 m.
  const ArraySizeResult e = arrayRowsFromLaw(radar, r.sigma_required_m2 / 4, 10.0, readout::fromDb(17.5), g, 64);
  EXPECT_EQ(e.n_y, 2);
  EXPECT_NEAR_REL(e.range_law_m, 10.0, 1e-9);
  EXPECT_EQ(arrayRowsFromLaw(radar, 1e-9, 10.0, readout::fromDb(17.5), g, 5).n_y, 5);  // capped
}

TEST(ArraySize, SbrCheckAtPhiZeroFollowsTheLaw) {
  // At phi = 0 the rows are equidistant from the radar and add in phase: the n_y^2 law holds
  // up to the base plate and the CRs' mutual shadowing.
  Requirements req;
  req.radar = readout::radarPreset("ti-iwr1443");
  req.region.theta_min = degToRad(40);
  req.region.theta_max = degToRad(50);
  req.region.max_range = 20.0;
  req.snr_threshold = readout::fromDb(17.5);
  const double a = 0.0152, a3 = 3 * a;
  const ArraySizeResult r = chooseArraySize(req, a, a, a3, 0.0, 0.022, 0.078);
  std::printf("%s\n", r.reason.c_str());
  EXPECT_GE(r.n_y, 3);
  EXPECT_TRUE(r.sbr_checked);
  EXPECT_EQ(r.phi_worst, 0.0);
  EXPECT_NEAR_DB(r.sigma_array_sbr_m2, r.sigma_array_law_m2, 1.5) << "n_y = " << r.n_y << " at theta "
                                                                   << radToDeg(r.theta_worst) << " deg";
  EXPECT_NEAR_REL(r.range_law_m, std::pow(double(r.n_y) * r.n_y * r.sigma_cr_m2 / r.sigma_required_m2, 0.25) * 20.0,
                  1e-9);
}
