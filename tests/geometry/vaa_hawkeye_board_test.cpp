// Hawkeye's real board (examples/hawkeye_tag.json) against the numbers measured from the
// authors' Gerbers (tests/data/hawkeye_board/board_numbers.json, with their source commit):
// outline, patch centres, copper area, vias; and the board's own checks (clearances, annular
// rings, closed fabrication solid). Docs: docs/geometry-vaa.md ("Hawkeye's board").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "core/error.h"
#include "core/json_reader.h"
#include "geometry/fab_gerber.h"
#include "geometry/solid.h"
#include "geometry/spec.h"
#include "support/cli.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::geometry;
namespace fs = std::filesystem;

namespace {

const std::string kSrc = TAGFORGE_SOURCE_DIR;

VaaTagParams board() { return std::get<VaaTagParams>(loadSpec(kSrc + "/examples/hawkeye_tag.json").shape); }
Json numbers() { return loadJsonFile(kSrc + "/tests/data/hawkeye_board/board_numbers.json"); }

// Gerber-frame point (mm) of a tag-frame point: both outlines' lower-left corners coincide.
Eigen::Vector2d toGerberMm(const VaaLayout& lay, const Eigen::Vector2d& tag, const Json& nums) {
  const Eigen::Vector2d g0(nums["outline_mm"]["x_lo"].get<double>(), nums["outline_mm"]["y_lo"].get<double>());
  return g0 + (tag - lay.board_lo) * 1e3;
}

double rectUnionArea(const std::vector<StripRect>& rects) {
  double a = 0;
  for (const Ring& r : rectUnionRings(rects)) a += ringArea(r);
  return a;
}

}  // namespace

TEST(HawkeyeBoard, OutlineMatchesTheGerberWithin0p1mm) {
  const VaaLayout lay = vaaLayout(board());
  const Json n = numbers();
  const double wx = n["outline_mm"]["x_hi"].get<double>() - n["outline_mm"]["x_lo"].get<double>();
  const double wy = n["outline_mm"]["y_hi"].get<double>() - n["outline_mm"]["y_lo"].get<double>();
  EXPECT_NEAR((lay.board_hi.x() - lay.board_lo.x()) * 1e3, wx, 0.1);
  EXPECT_NEAR((lay.board_hi.y() - lay.board_lo.y()) * 1e3, wy, 0.1);
}

TEST(HawkeyeBoard, EveryPatchCentreWithin0p1mmAndFedOnPlusX) {
  const VaaLayout lay = vaaLayout(board());
  const Json n = numbers();
  ASSERT_EQ(n["patches"].size(), 16u);
  ASSERT_EQ(lay.params.n * lay.params.m, 16);
  for (const Json& g : n["patches"]) {
    const Eigen::Vector2d want(g["centre_mm"][0].get<double>(), g["centre_mm"][1].get<double>());
    double best = 1e9;
    for (int j = 0; j < lay.params.m; ++j)
      for (int i = 0; i < lay.params.n; ++i)
        best = std::min(best, (toGerberMm(lay, lay.elementCentre(i, j), n) - want).norm());
    EXPECT_LE(best, 0.1) << "Gerber patch at (" << want.x() << ", " << want.y() << ") mm: nearest tagforge patch "
                         << best << " mm away";
    EXPECT_EQ(g["fed_edge"].get<std::string>(), "+x");
    EXPECT_NEAR(g["size_x_mm"].get<double>(), lay.params.patch_length * 1e3, 1e-3);
    EXPECT_NEAR(g["size_y_mm"].get<double>(), lay.params.patch_width * 1e3, 1e-3);
  }
  EXPECT_TRUE(lay.params.feed_x);
}

TEST(HawkeyeBoard, TopCopperAreaWithin5Percent) {
  const VaaFabrication fab = vaaFabrication(board());
  const double want = numbers()["top_copper_area_mm2_raster"].get<double>();
  std::cerr << "top copper: tagforge " << fab.top_copper_area_m2 * 1e6 << " mm^2, Gerber " << want << " mm^2\n";
  EXPECT_PRED_FORMAT3(tagforge::test::nearRel, fab.top_copper_area_m2 * 1e6, want, 0.05);
}

TEST(HawkeyeBoard, ViasMatchTheGerberCountDiameterAndPositions) {
  const VaaLayout lay = vaaLayout(board());
  const Json n = numbers();
  ASSERT_EQ(lay.vias.size(), n["vias"].size());
  for (const Json& g : n["vias"]) {
    const Eigen::Vector2d want(g["centre_mm"][0].get<double>(), g["centre_mm"][1].get<double>());
    double best = 1e9, dia = 0.0;
    for (const VaaVia& v : lay.vias) {
      const double d = (toGerberMm(lay, v.at, n) - want).norm();
      if (d < best) best = d, dia = v.drill;
    }
    EXPECT_LE(best, 0.1) << "Gerber via at (" << want.x() << ", " << want.y() << ") mm";
    EXPECT_NEAR(dia * 1e3, g["diameter_mm"].get<double>(), 1e-9);
  }
}

TEST(HawkeyeBoard, LinesFollowThePapersLengthRule) {
  // Hawkeye Sec. 3: line lengths L_min + k lambda_g (lambda_g = 7.56 mm), spread <= 9 lambda_g.
  const VaaLayout lay = vaaLayout(board());
  const double lg = 7.56e-3;
  ASSERT_EQ(lay.pairs.size(), 8u);
  double lo = 1e9, hi = 0;
  for (size_t k = 0; k < lay.pairs.size(); ++k) {
    const VaaPair& q = lay.pairs[k];
    EXPECT_EQ(q.i1, 3 - q.i0);
    EXPECT_EQ(q.j1, 3 - q.j0);
    double len = 0;
    const auto& c = lay.lines[k].centreline;
    for (size_t s = 1; s < c.size(); ++s) len += (c[s] - c[s - 1]).norm();
    EXPECT_NEAR(len + lay.modulator_path[k], q.line_length, 1e-9) << "pair " << k;
    const double waves = (q.line_length - lay.shortest) / lg;
    EXPECT_NEAR(waves, std::round(waves), 1e-9) << "pair " << k;
    lo = std::min(lo, q.line_length), hi = std::max(hi, q.line_length);
  }
  // The routed board reaches the paper's cap exactly: its longest line is 9 lambda_g longer.
  EXPECT_NEAR((hi - lo) / lg, 9.0, 1e-9);
}

TEST(HawkeyeBoard, DrcClearancesAndAnnularRings) {
  const VaaLayout lay = vaaLayout(board());
  const DrcReport r = vaaDrc(lay);
  std::cerr << "DRC: " << r.checked_pairs << " copper pairs, smallest clearance " << r.min_clearance * 1e3
            << " mm, smallest annular ring " << r.min_annular_ring * 1e3 << " mm; network copper "
            << rectUnionArea(lay.network) * 1e6 << " mm^2\n";
  for (const std::string& v : r.violations) ADD_FAILURE() << v;
  EXPECT_GT(r.checked_pairs, 0u);
  EXPECT_GE(r.min_annular_ring, 0.1e-3 - 1e-12);
}

TEST(HawkeyeBoard, DrcCatchesANarrowGapAndAThinAnnularRing) {
  VaaTagParams p = board();
  p.inset_gap = 0.05e-3;     // notch gap beside the feed line: 0.05 mm < 0.1 mm
  p.board.via_pad = 0.3e-3;  // annular ring (0.3 - 0.2) / 2 = 0.05 mm < 0.1 mm
  const DrcReport r = vaaDrc(vaaLayout(p));
  size_t gaps = 0, rings = 0;
  for (const std::string& v : r.violations) gaps += v.rfind("clearance", 0) == 0, rings += v.rfind("annular", 0) == 0;
  EXPECT_EQ(gaps, 32u);  // two sides of 16 notches
  EXPECT_EQ(rings, 22u);
  EXPECT_NEAR(r.min_clearance, 0.05e-3, 1e-12);
  EXPECT_NEAR(r.min_annular_ring, 0.05e-3, 1e-12);
}

TEST(HawkeyeBoard, GenericExampleUnchangedByTheNewKeys) {
  const VaaTagParams p = std::get<VaaTagParams>(loadSpec(kSrc + "/examples/hawkeye_vaa_4x4.json").shape);
  EXPECT_FALSE(p.feed_x);
  EXPECT_FALSE(p.mitre);
  EXPECT_EQ(p.routing, VaaRouting::Perimeter);
  const VaaLayout lay = vaaLayout(p);
  EXPECT_TRUE(lay.network.empty());
  EXPECT_TRUE(lay.vias.empty());
  EXPECT_TRUE(vaaFabrication(p).drills.empty());
}

TEST(HawkeyeBoard, BadKeysAreInputErrors) {
  auto fails = [](const std::string& extra, const std::string& pointer) {
    Json j = loadJsonFile(kSrc + "/examples/hawkeye_tag.json");
    j.merge_patch(Json::parse(extra));
    try {
      parseSpec(j, "board.json");
      ADD_FAILURE() << extra << ": no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.pointer(), pointer) << extra << ": " << e.what();
    }
  };
  fails(R"({"feed_edge": "+z"})", "/feed_edge");
  fails(R"({"routing": {"style": "star"}})", "/routing/style");
  fails(R"({"routing": {"board": ["30 mm", "30 mm"]}})", "/routing/board");
  fails(R"({"modulators": {"rows": [7]}})", "/modulators/rows/0");
  fails(R"({"routing": {"lane_pitch": ["0.3 mm", "1.1 mm"]}})", "/routing/lane_pitch");
}

TEST(HawkeyeBoard, FabricationSolidWithViasIsClosed) {
  const VaaTagParams p = board();
  const std::vector<SolidPiece> pieces = vaaPieces(p, FabricationParams{});
  size_t vias = 0;
  for (const SolidPiece& s : pieces) vias += s.mesh.numTriangles() > 0 && s.mesh.partOf(0) == "via";
  EXPECT_EQ(vias, 22u);
  const Solid solid = unionPiecesInProcess(pieces);
  EXPECT_TRUE(solid.report.closed);
  EXPECT_TRUE(solid.report.manifold);
  EXPECT_FALSE(solid.report.self_intersecting);
  EXPECT_TRUE(solid.report.outward);
  // Volume: the substrate + ground slab plus the top copper's union area (square bends: the
  // pieces are not mitred) times its thickness; the via posts lie inside the slab and the pads.
  VaaTagParams square = p;
  square.mitre = false;
  const VaaFabrication fab = vaaFabrication(square);
  const double expect = fab.bottom_copper_area_m2 * (p.substrate_thickness + p.copper_thickness) +
                        fab.top_copper_area_m2 * p.copper_thickness;
  EXPECT_PRED_FORMAT3(tagforge::test::nearRel, solid.report.volume_m3, expect, 1e-6);
}

// `tagforge fab` on the board: copper, ground, outline and an Excellon drill file with the 22 vias.
TEST(HawkeyeBoard, FabCommandWritesTheDrillFile) {
  const fs::path dir = fs::temp_directory_path() / ("tf_hawkeye_fab_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto r = tagforge::test::runCommand(TAGFORGE_CLI, "fab " + kSrc + "/examples/hawkeye_tag.json -o " +
                                                              (dir / "out").string() + " --json", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["drill_hits"].get<size_t>(), 22u);
  for (const char* f : {"hawkeye_tag-F_Cu.gtl", "hawkeye_tag-B_Cu.gbl", "hawkeye_tag-Edge_Cuts.gm1", "hawkeye_tag.drl"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  const std::string drl = tagforge::test::slurp(dir / "out" / "hawkeye_tag.drl");
  size_t hits = 0;
  for (size_t at = drl.find("\nX"); at != std::string::npos; at = drl.find("\nX", at + 1)) ++hits;
  EXPECT_EQ(hits, 22u);
  EXPECT_NE(drl.find("T1C0.200000"), std::string::npos);
  fs::remove_all(dir);
}

// The authors' four left lanes (probe y = -32 mm of board_numbers.json) are uniformly 2.65 mm
// apart: `length_rule: "as_routed"` puts tagforge's there (0.05 mm: the probe's step), while the
// paper's lambda_g rule moves them outward (docs/geometry-vaa.md, "Finding"); both printed.
TEST(HawkeyeBoard, LeftLanesAsRoutedMatchTheGerber) {
  const Json n = numbers();
  std::vector<double> want;
  for (const Json& pr : n["probes"])
    if (pr["line"].get<std::string>() == "y = -32")
      for (const Json& run : pr["copper_mm"])
        if (run[1].get<double>() < -45.0) want.push_back(0.5 * (run[0].get<double>() + run[1].get<double>()));
  ASSERT_EQ(want.size(), 4u);
  for (const bool asRouted : {true, false}) {
    VaaTagParams p = board();
    p.board.pad_to_lambda_g = !asRouted;
    const VaaLayout lay = vaaLayout(p);
    std::vector<double> got;
    for (size_t k = 0; k < 4; ++k) {  // outer pairs (j0 = 0)
      double xmin = 1e9;
      for (const auto& v : lay.lines[k].centreline) xmin = std::min(xmin, v.x());
      got.push_back(toGerberMm(lay, {xmin, 0.0}, n).x());
    }
    std::sort(got.begin(), got.end());
    std::cerr << (asRouted ? "as_routed" : "lambda_g ") << " left lanes (mm):";
    for (size_t k = 0; k < 4; ++k) std::cerr << " " << got[k] << " (Gerber " << want[k] << ")";
    std::cerr << "; outer lengths - L_min in lambda_g:";
    for (size_t k = 0; k < 4; ++k) std::cerr << " " << (lay.pairs[k].line_length - lay.shortest) / p.lambda_g;
    std::cerr << "\n";
    if (asRouted)
      for (size_t k = 0; k < 4; ++k) EXPECT_NEAR(got[k], want[k], 0.05) << "lane " << k;
  }
}

// Substrate from the line: on RO4003C the Hammerstad-Wheeler 50-ohm width for the 8 mil
// (0.203 mm) core is the Gerber's 0.45 mm line, and the paper's lambda_g = 7.56 mm lies between
// the quasi-static guided wavelengths of that line at Rogers' design Dk 3.55 and process Dk 3.38
// (the example gives width and lambda_g explicitly).
TEST(HawkeyeBoard, EightMilSubstrateExplainsTheLineAndLambdaG) {
  const double w = microstripWidth(50.0, 3.55, 0.203e-3);
  const double lgDesign = guidedWavelength(24.125e9, 0.45e-3, 3.55, 0.203e-3);
  const double lgProcess = guidedWavelength(24.125e9, 0.45e-3, 3.38, 0.203e-3);
  std::cerr << "50-ohm width on 0.203 mm RO4003C: " << w * 1e3 << " mm (Gerber 0.45); lambda_g of 0.45 mm: "
            << lgDesign * 1e3 << " mm (Dk 3.55) .. " << lgProcess * 1e3 << " mm (Dk 3.38), paper 7.56\n";
  EXPECT_NEAR(w * 1e3, 0.45, 0.03);
  EXPECT_LT(lgDesign, 7.56e-3);
  EXPECT_GT(lgProcess, 7.56e-3);
}
