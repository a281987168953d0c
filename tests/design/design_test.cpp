// designTag on the bundled MilliSign requirements.
#include <gtest/gtest.h>

#include "design/design.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::design;

#include <cstdio>

#include "geometry/spec.h"

namespace {
const std::string kExample = std::string(TAGFORGE_SOURCE_DIR) + "/examples/requirements_millisign.json";
}

TEST(Design, MilliSignExample) {
  const Requirements req = loadRequirements(kExample);
  const Design d = designTag(req);
  const Json j = designJson(d);
  std::printf("%s\n", j.dump(2).c_str());
  std::printf("designTag: %.2f s\n", d.seconds);
  for (const auto& c : d.side_ratio.curve)
    std::printf("tilt %2.0f s1 = %.2f: peak %.1f dBsm at theta %.0f deg; theta %.0f..%.0f deg, phi_width %.0f deg%s\n", radToDeg(c.tilt),
                c.s1, c.peak_dbsm, radToDeg(c.theta_peak), radToDeg(c.theta_min), radToDeg(c.theta_max),
                radToDeg(c.phi_width), c.covers ? " (covers)" : "");
  for (const char* k : {"a1_m", "a2_m", "a3_m", "s1", "tilt_deg", "d_x_m", "n_y", "p_y_m", "bits", "footprint_m",
                        "height_m", "predicted_range_m"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"a1_m", "a2_m", "a3_m", "s1", "tilt_deg", "d_x_m", "n_y", "p_y_m", "bits", "footprint_m",
                        "height_m", "predicted_range_m"})
    EXPECT_FALSE(j["reasons"].value(k, std::string()).empty()) << "no reason for " << k;
  // Both numbers of the n_y check are reported.
  EXPECT_TRUE(j["evidence"]["array_size"].contains("range_law_m"));
  EXPECT_TRUE(j["evidence"]["array_size"].contains("range_sbr_m"));
  const Json t = tradeoffJson(d);
  EXPECT_EQ(t["side_ratio"]["curve"].size(), 13u);  // tilt fixed at 0 (the requirements' default)
  EXPECT_EQ(d.tilt, 0.0);
  EXPECT_EQ(t["cr_size"]["curve"].size(), 37u);
  // Read region theta 30..60, phi +-10 deg (MilliSign's design goal, Sec. 5.2, and its measured
  // 0.9 region at 10 m, Sec. 7.3.2): rows would not add in phase over +-10 deg, so the CR grows
  // from 4 lambda = 15.2 mm until one CR per bit reaches 10 m with the 2 dB link margin
  // (MilliSign's own CR: 23 mm).
  EXPECT_TRUE(d.cr_edge.grown) << d.cr_edge.reason;
  EXPECT_FALSE(d.cr_edge.rows_coherent);
  EXPECT_TRUE(d.cr_edge.met) << d.cr_edge.reason;
  EXPECT_GT(d.a1, 0.0152);
  EXPECT_LE(d.a1, 0.0282 + 1e-12);  // the height cap (25 mm - base 3 - wall 2)
  EXPECT_GE(d.cr_edge.sigma_worst_m2, d.cr_edge.sigma_required_m2);
  EXPECT_NEAR_REL(d.a2, d.a1, 1e-12);
  EXPECT_GE(d.s1, 1.0);
  EXPECT_LE(d.s1, 3.5);
  EXPECT_TRUE(d.side_ratio.curve[d.side_ratio.chosen].covers) << d.reasons.at("s1");
  // 1.05 x 37.47 mm / (sin 30 deg cos 10 deg) = 79.91 mm -> 80 mm.
  EXPECT_NEAR_REL(d.d_x, 0.080, 1e-9);
  EXPECT_EQ(d.bits, "11000101");
  EXPECT_EQ(d.n_y, 1);
  EXPECT_GE(d.predicted_range_m, 10.0);
  EXPECT_TRUE(d.warnings.empty()) << d.warnings.front();
  // (No wall-clock limit here: bench/ measures time; d.seconds is reported, not tested.)
  // The spec parses and builds.
  const geometry::Spec s = geometry::parseSpec(designSpecJson(d), "design.json");
  const auto& p = std::get<geometry::CrArrayParams>(s.shape);
  EXPECT_EQ(p.bits, d.bits);
  EXPECT_EQ(p.n_y, d.n_y);
  EXPECT_NEAR_REL(p.a3, d.a3, 1e-12);
  EXPECT_GT(geometry::buildSurface(s).numTriangles(), 0u);
}

TEST(Design, FreeTiltIsSearched) {
  Requirements req = loadRequirements(kExample);
  req.tilt_free = true;
  DesignOptions o;
  o.side_ratio.s1_values = {1.0, 2.0, 3.0};
  o.side_ratio.theta_step = o.side_ratio.phi_step = degToRad(3.0);
  o.tilt_values = {0.0, degToRad(10.0)};
  o.cr_size.run_sweep = false;
  o.array_size.verify_sbr = false;
  const Design d = designTag(req, o);
  EXPECT_EQ(d.side_ratio.curve.size(), 6u);
  EXPECT_EQ(d.tag.tilt, d.tilt);
  EXPECT_TRUE(d.side_ratio.curve[d.side_ratio.chosen].covers) << d.reasons.at("s1");
  EXPECT_NE(d.reasons.at("tilt_deg").find("searched"), std::string::npos);
}

TEST(Design, HeightLimitBelowEveryCandidateIsBadInput) {
  Requirements req = loadRequirements(kExample);
  req.fabrication.max_height = 0.006;  // base 3 mm + wall 2 mm leave 1 mm for the CR
  DesignOptions o;
  o.cr_size.run_sweep = false;
  try {
    designTag(req, o);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), kExample);
    EXPECT_EQ(e.pointer(), "/fabrication/max_height");
  }
}
