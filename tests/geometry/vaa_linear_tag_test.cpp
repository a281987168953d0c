// Linear Van Atta array tag (vaa_linear_tag): defaults, the line table (whole-lambda_g steps,
// nested routes), the EM surface (areas, normals, patch count, board size), the fabrication
// pieces, and the spec errors (file + JSON pointer).
#include "geometry/vaa_linear_tag.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "core/error.h"
#include "core/units.h"
#include "geometry/spec.h"
#include "geometry/vaa_tag.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::geometry;

namespace {

Spec parseText(const std::string& text) { return parseSpec(Json::parse(text), "lin.json"); }

const VaaLinearTagParams& lin(const Spec& s) { return std::get<VaaLinearTagParams>(s.shape); }

double partArea(const Mesh& m, const std::string& name) {
  for (const auto& p : m.parts())
    if (p.name == name) return p.area_m2;
  ADD_FAILURE() << "no part " << name;
  return 0.0;
}

void expectInputError(const std::string& text, const std::string& pointer, const std::string& fragment = "") {
  try {
    parseText(text);
    ADD_FAILURE() << "no InputError for " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), pointer) << e.what();
    EXPECT_EQ(e.file(), "lin.json") << e.what();
    if (!fragment.empty()) {
      EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
    }
  }
}
}  // namespace

TEST(VaaLinearTag, ExampleDefaultsAndLineTable) {
  const Spec s = loadSpec(std::string(TAGFORGE_SOURCE_DIR) + "/examples/vaa_linear_79ghz.json");
  ASSERT_EQ(s.type, "vaa_linear_tag");
  const VaaLinearTagParams& p = lin(s);
  EXPECT_EQ(p.n, 22);
  EXPECT_EQ(p.k, 18);
  // Completed: 50-ohm line on RO3003 at 79 GHz, pitch_y one guided wavelength (the compare's board).
  EXPECT_NEAR_REL(p.line_width, microstripWidth(50.0, 3.0, 0.127e-3), 1e-12);
  EXPECT_NEAR_REL(p.lambda_g, guidedWavelength(79e9, p.line_width, 3.0, 0.127e-3), 1e-12);
  EXPECT_NEAR(p.pitch_y, p.lambda_g, 1e-6);
  EXPECT_NEAR(p.modulator_loss_db[1], 1.0, 0);
  const VaaLinearLayout lay = vaaLinearLayout(p);
  ASSERT_EQ(lay.line_length.size(), 11u);
  double prevDepth = 0.0;
  for (size_t q = 0; q < lay.line_length.size(); ++q) {
    // Whole guided wavelengths above the shortest, drawn length equal to the table's.
    EXPECT_NEAR(lay.line_length[q], lay.shortest + lay.extra_lambda_g[q] * p.lambda_g, 1e-12) << q;
    double drawn = 0.0;
    for (size_t v = 0; v + 1 < lay.lines[q].size(); ++v) drawn += (lay.lines[q][v + 1] - lay.lines[q][v]).norm();
    EXPECT_NEAR_REL(drawn, lay.line_length[q], 1e-12);
    // Ends at the feeds of columns n/2-1-q and n/2+q; tracks nested at least one trace pitch apart.
    EXPECT_NEAR((lay.lines[q].front() - lay.feedPoint(lay.leftColumn(q))).norm(), 0.0, 1e-15);
    EXPECT_NEAR((lay.lines[q].back() - lay.feedPoint(p.n - 1 - lay.leftColumn(q))).norm(), 0.0, 1e-15);
    if (q > 0) {
      EXPECT_GE(lay.track_depth[q] - prevDepth, p.line_width + p.line_spacing - 1e-12) << q;
      EXPECT_GT(lay.extra_lambda_g[q], lay.extra_lambda_g[q - 1] - 1) << q;
    }
    prevDepth = lay.track_depth[q];
  }
  EXPECT_EQ(lay.extra_lambda_g[0], 0);
  EXPECT_GT(lay.extra_lambda_g.back(), 0);
}

TEST(VaaLinearTag, SurfaceAreasNormalsPatchCountBoard) {
  const Spec s = parseText(R"({"type": "vaa_linear_tag", "n": 6, "k": 4})");
  const VaaLinearLayout lay = vaaLinearLayout(lin(s));
  const VaaLinearTagParams& p = lay.params;
  const Mesh m = buildSurface(s);
  int patches = 0, feeds = 0, lines = 0;
  for (const auto& part : m.parts()) {
    if (part.name.rfind("patch/", 0) == 0) {
      ++patches;
      EXPECT_NEAR_REL(part.area_m2, p.patch_width * p.patch_length, 1e-9) << part.name;
    } else if (part.name.rfind("feed/", 0) == 0) {
      ++feeds;
      EXPECT_NEAR_REL(part.area_m2, (p.k - 1) * p.line_width * (p.pitch_y - p.patch_length), 1e-9) << part.name;
    } else if (part.name.rfind("line/", 0) == 0) {
      const size_t q = std::stoul(part.name.substr(5));
      ++lines;
      EXPECT_NEAR_REL(part.area_m2, p.line_width * lay.line_length.at(q), 1e-9) << part.name;
    }
  }
  EXPECT_EQ(patches, p.n * p.k);
  EXPECT_EQ(feeds, p.n);
  EXPECT_EQ(lines, p.n / 2);
  // Board: patches span n pitch_x - (pitch_x - W) in x; in y the columns plus the deepest track, plus margins.
  const double bw = (p.n - 1) * p.pitch_x + p.patch_width + 2 * p.margin;
  const double bh = (p.k - 1) * p.pitch_y + p.patch_length + lay.track_depth.back() + 0.5 * p.line_width + 2 * p.margin;
  EXPECT_NEAR_REL(lay.board_hi.x() - lay.board_lo.x(), bw, 1e-12);
  EXPECT_NEAR_REL(lay.board_hi.y() - lay.board_lo.y(), bh, 1e-12);
  EXPECT_NEAR_REL(partArea(m, "ground"), bw * bh, 1e-9);
  for (size_t t = 0; t < m.numTriangles(); ++t) {
    EXPECT_NEAR(m.triangleNormal(t).z(), 1.0, 1e-12) << m.partOf(t);
    const double z = m.triangleCentroid(t).z();
    EXPECT_NEAR(z, m.partOf(t) == "ground" ? -p.substrate_thickness : 0.0, 1e-15) << m.partOf(t);
  }
  // The top copper is one welded sheet: no non-manifold or misoriented edges.
  const EdgeReport er = m.edgeReport();
  EXPECT_EQ(er.nonManifold, 0u);
  EXPECT_EQ(er.misoriented, 0u);
  // Transform of the spec applies to the surface.
  const Spec moved = parseText(R"({"type": "vaa_linear_tag", "n": 2, "k": 1, "transform": {"translate": ["0", "0", "1 mm"]}})");
  EXPECT_NEAR(buildSurface(moved).bbox().max().z(), 1e-3, 1e-12);
}

TEST(VaaLinearTag, FabricationPieces) {
  const Spec s = parseText(R"({"type": "vaa_linear_tag", "n": 4, "k": 3})");
  const VaaLinearLayout lay = vaaLinearLayout(lin(s));
  const auto pieces = buildPieces(s);
  // substrate, ground, n k patches, n (k - 1) feed strips, 3 segments per line.
  EXPECT_EQ(pieces.size(), 2u + 4 * 3 + 4 * 2 + 3 * 2);
  EXPECT_EQ(pieces[0].material, "RO3003");
  const double h = lay.params.substrate_thickness;
  EXPECT_NEAR_REL(std::abs(pieces[0].mesh.signedVolume()),
                  (lay.board_hi.x() - lay.board_lo.x()) * (lay.board_hi.y() - lay.board_lo.y()) * h, 1e-9);
  for (const auto& piece : pieces) EXPECT_TRUE(piece.mesh.isClosed());
}

TEST(VaaLinearTag, SpecErrorsCarryFileAndPointer) {
  expectInputError(R"({"type": "vaa_linear_tag", "n": 5})", "/n", "even");
  expectInputError(R"({"type": "vaa_linear_tag", "colour": 1})", "/colour", "unknown");
  expectInputError(R"({"type": "vaa_linear_tag", "element": {"cosq": 1}})", "/element/cosq", "unknown");
  expectInputError(R"({"type": "vaa_linear_tag", "frequency": "79 parsecs"})", "/frequency");
  expectInputError(R"({"type": "vaa_linear_tag", "substrate": {"thickness": "3 furlong"}})", "/substrate/thickness");
  expectInputError(R"({"type": "vaa_linear_tag", "pitch": ["1 mm", "2.4 mm"]})", "/pitch", "pitch_x");
  expectInputError(R"({"type": "vaa_linear_tag", "pitch": ["2 mm", "1 mm"]})", "/pitch", "pitch_y");
  expectInputError(R"({"type": "vaa_linear_tag", "modulator": {"loss_db": [1]}})", "/modulator/loss_db");
  expectInputError(R"({"type": "vaa_linear_tag", "modulator": {"loss_db": [1, -2]}})", "/modulator/loss_db/1");
  expectInputError(R"({"type": "vaa_linear_tag", "line_width": "2 mm"})", "/line_width", "patch width");
}
