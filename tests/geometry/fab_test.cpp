// Fabrication files: the Van Atta Gerbers re-read by a small RS-274X parser (copper area, patch
// centres, outline, nets against the EM model, to 1 um), Excellon round trip, the CR-array
// layout drawings parsed back (SVG and DXF footprints at their hand-computed positions), the
// BOM against hand calculation, and the `tagforge fab` command end to end.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/units.h"
#include "geometry/fab_gerber.h"
#include "geometry/fab_layout.h"
#include "geometry/solid.h"
#include "geometry/spec.h"
#include "support/cli.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::geometry;
namespace fs = std::filesystem;

namespace {

constexpr double kUm = 1e-6;

// ---------------------------------------------------------------- a small Gerber reader

struct GRegion {
  bool dark = true;
  std::string name, net;  // the preceding G04 comment and .N attribute
  std::vector<Vec2> pts;  // closed: last == first (m)
};
struct GStroke {
  Vec2 a, b;
};
struct Gerber {
  std::vector<GRegion> regions;
  std::vector<GStroke> strokes;
  std::set<std::string> attributes;  // every %T...*% command text
  bool mm = false;
  int xInt = 0, xDec = 0;
  double area() const {  // dark minus clear (clear regions lie inside dark ones here)
    double a = 0.0;
    for (const GRegion& r : regions) {
      double s = 0.0;
      for (size_t i = 0; i + 1 < r.pts.size(); ++i) s += r.pts[i].x() * r.pts[i + 1].y() - r.pts[i + 1].x() * r.pts[i].y();
      a += (r.dark ? 1.0 : -1.0) * std::abs(0.5 * s);
    }
    return a;
  }
};

// Reads the subset of RS-274X tagforge writes (and any writer using it): FS, MO, LP, TF/TA/TO/TD,
// AD (ignored), G01, G04, G36/G37, D01/D02/Dnn, M02. Unknown commands fail the test.
Gerber parseGerber(const std::string& text) {
  Gerber g;
  Vec2 cur(0, 0);
  bool inRegion = false, dark = true, ended = false;
  std::string comment, net;
  GRegion region;
  auto number = [&](const std::string& s) {
    EXPECT_TRUE(g.mm) << "coordinates before %MOMM*%";
    EXPECT_EQ(g.xDec, 6);
    return std::stod(s) / std::pow(10.0, g.xDec) * 1e-3;
  };
  size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n' || c == '\r') {
      ++i;
      continue;
    }
    if (c == '%') {
      const size_t end = text.find('%', i + 1);
      EXPECT_NE(end, std::string::npos);
      const std::string block = text.substr(i + 1, end - i - 1);
      i = end + 1;
      EXPECT_EQ(block.back(), '*') << block;
      const std::string cmd = block.substr(0, block.size() - 1);
      if (cmd.rfind("FSLAX", 0) == 0) {
        g.xInt = cmd[5] - '0';
        g.xDec = cmd[6] - '0';
        EXPECT_EQ(cmd.substr(7), "Y" + cmd.substr(5, 2)) << cmd;
      } else if (cmd == "MOMM") {
        g.mm = true;
      } else if (cmd == "LPD" || cmd == "LPC") {
        dark = cmd == "LPD";
      } else if (cmd[0] == 'T') {
        g.attributes.insert(cmd);
        if (cmd.rfind("TO.N,", 0) == 0) net = cmd.substr(5);
        if (cmd == "TD.N" || cmd == "TD") net.clear();
      } else if (cmd.rfind("AD", 0) == 0) {
      } else {
        ADD_FAILURE() << "unknown extended command " << cmd;
      }
      continue;
    }
    const size_t end = text.find('*', i);
    EXPECT_NE(end, std::string::npos);
    const std::string w = text.substr(i, end - i);
    i = end + 1;
    if (w.rfind("G04 #@! ", 0) == 0) {  // an attribute in comment form
      const std::string cmd = w.substr(8);
      g.attributes.insert(cmd);
      if (cmd.rfind("TO.N,", 0) == 0) net = cmd.substr(5);
      if (cmd == "TD.N" || cmd == "TD") net.clear();
    } else if (w.rfind("G04", 0) == 0) {
      comment = w.size() > 4 ? w.substr(4) : "";
    } else if (w == "G01") {
    } else if (w == "G36") {
      inRegion = true;
      region = GRegion{dark, comment, net, {}};
    } else if (w == "G37") {
      EXPECT_TRUE(inRegion);
      EXPECT_GE(region.pts.size(), 4u);
      EXPECT_LT((region.pts.front() - region.pts.back()).norm(), 1e-12) << "region " << region.name << " not closed";
      g.regions.push_back(region);
      inRegion = false;
    } else if (w == "M02") {
      ended = true;
    } else if (w[0] == 'X' || w[0] == 'Y') {
      static const std::regex re("(?:X(-?[0-9]+))?(?:Y(-?[0-9]+))?D0([12])");
      std::smatch m;
      EXPECT_TRUE(std::regex_match(w, m, re)) << w;
      Vec2 p = cur;
      if (m[1].matched) p.x() = number(m[1]);
      if (m[2].matched) p.y() = number(m[2]);
      if (m[3] == "2") {
        if (inRegion) {
          EXPECT_TRUE(region.pts.empty()) << "one contour per region";
          region.pts.push_back(p);
        }
      } else if (inRegion) {
        region.pts.push_back(p);
      } else {
        g.strokes.push_back({cur, p});
      }
      cur = p;
    } else if (w[0] == 'D') {
    } else {
      ADD_FAILURE() << "unknown word " << w;
    }
  }
  EXPECT_TRUE(ended) << "no M02";
  return g;
}

using tagforge::test::slurp;

VaaTagParams hawkeye() {
  const Spec s = loadSpec(std::string(TAGFORGE_SOURCE_DIR) + "/examples/hawkeye_vaa_4x4.json");
  return std::get<VaaTagParams>(s.shape);
}

const FabFile& fileEndingWith(const std::vector<FabFile>& files, const std::string& suffix) {
  for (const FabFile& f : files)
    if (f.name.size() >= suffix.size() && f.name.compare(f.name.size() - suffix.size(), suffix.size(), suffix) == 0)
      return f;
  throw std::runtime_error("no file ending in " + suffix);
}

// ---------------------------------------------------------------- Gerber

TEST(FabGerber, TopCopperAreaAndPatchCentresMatchTheModel) {
  const VaaTagParams p = hawkeye();
  const VaaFabrication fab = vaaFabrication(p);
  const std::vector<FabFile> files = vaaFabFiles(fab, "tag");
  const Gerber g = parseGerber(fileEndingWith(files, "-F_Cu.gtl").contents);
  EXPECT_TRUE(g.attributes.count("TF.FileFunction,Copper,L1,Top"));
  EXPECT_TRUE(g.attributes.count("TF.FilePolarity,Positive"));

  // The model: the EM surface, part by part (independent of the outline extraction).
  const Mesh mesh = makeVaaTag(p);
  const VaaLayout lay = vaaLayout(p);
  double modelArea = 0.0, perimeter = 0.0;
  for (size_t t = 0; t < mesh.numTriangles(); ++t)
    if (mesh.partOf(t) != "ground") modelArea += mesh.triangleArea(t);
  for (const GRegion& r : g.regions)
    for (size_t i = 0; i + 1 < r.pts.size(); ++i) perimeter += (r.pts[i + 1] - r.pts[i]).norm();
  // Every outline vertex within 1 um of the model moves the area by at most perimeter x 1 um.
  EXPECT_NEAR(g.area(), modelArea, perimeter * kUm) << "Gerber " << g.area() * 1e6 << " mm^2, model "
                                                     << modelArea * 1e6 << " mm^2";
  // Tighter: only the 1 nm grid of the file separates them.
  EXPECT_NEAR(g.area(), fab.top_copper_area_m2, perimeter * 1e-9);

  // One region per patch; its bounding box is the patch (the notch only cuts the -y edge).
  const int n = lay.params.n, m = lay.params.m;
  int patches = 0, lines = 0;
  for (const GRegion& r : g.regions) {
    EXPECT_TRUE(r.dark);
    if (r.name.rfind("line/", 0) == 0) {
      ++lines;
      continue;
    }
    int i = -1, j = -1;
    ASSERT_EQ(std::sscanf(r.name.c_str(), "patch/%d,%d", &i, &j), 2) << r.name;
    ++patches;
    Eigen::AlignedBox2d box;
    for (const Vec2& v : r.pts) box.extend(v);
    const Vec2 centre = box.center(), expected = lay.elementCentre(i, j);
    EXPECT_LT((centre - expected).norm(), kUm) << r.name << ": Gerber centre (" << centre.x() * 1e3 << ", "
                                               << centre.y() * 1e3 << ") mm, model (" << expected.x() * 1e3 << ", "
                                               << expected.y() * 1e3 << ") mm";
    EXPECT_NEAR(box.sizes().x(), lay.params.patch_width, kUm) << r.name;
    EXPECT_NEAR(box.sizes().y(), lay.params.patch_length, kUm) << r.name;
    // The notch: the region reaches the feed point's height inside the patch.
    bool feed = false;
    for (const Vec2& v : r.pts) feed |= std::abs(v.y() - lay.feedPoint(i, j).y()) < kUm;
    EXPECT_TRUE(feed) << r.name << " has no vertex at the inset depth";
  }
  EXPECT_EQ(patches, n * m);
  EXPECT_EQ(lines, static_cast<int>(lay.pairs.size()));

  // Nets: the two patches of pair k and line k carry "VA<k>".
  std::map<std::string, std::string> netOf;
  for (const GRegion& r : g.regions) netOf[r.name] = r.net;
  for (size_t k = 0; k < lay.pairs.size(); ++k) {
    const VaaPair& q = lay.pairs[k];
    const std::string net = "VA" + std::to_string(k);
    EXPECT_EQ(netOf["line/" + std::to_string(k)], net);
    EXPECT_EQ(netOf["patch/" + std::to_string(q.i0) + "," + std::to_string(q.j0)], net);
    EXPECT_EQ(netOf["patch/" + std::to_string(q.i1) + "," + std::to_string(q.j1)], net);
  }
}

TEST(FabGerber, GroundAndOutlineAreTheBoard) {
  const VaaTagParams p = hawkeye();
  const VaaFabrication fab = vaaFabrication(p);
  const VaaLayout lay = vaaLayout(p);
  const std::vector<FabFile> files = vaaFabFiles(fab, "tag");
  const Vec2 size = lay.board_hi - lay.board_lo;

  const Gerber ground = parseGerber(fileEndingWith(files, "-B_Cu.gbl").contents);
  EXPECT_TRUE(ground.attributes.count("TF.FileFunction,Copper,L2,Bot"));
  ASSERT_EQ(ground.regions.size(), 1u);
  EXPECT_NEAR(ground.area(), size.x() * size.y(), 4 * (size.x() + size.y()) * kUm);
  EXPECT_EQ(ground.regions[0].pts.size(), 5u);  // a rectangle, collinear mesh vertices dropped

  const Gerber edge = parseGerber(fileEndingWith(files, "-Edge_Cuts.gm1").contents);
  EXPECT_TRUE(edge.attributes.count("TF.FileFunction,Profile,NP"));
  EXPECT_TRUE(edge.regions.empty());
  ASSERT_EQ(edge.strokes.size(), 4u);
  Eigen::AlignedBox2d box;
  double length = 0.0;
  for (const GStroke& s : edge.strokes) {
    box.extend(s.a);
    box.extend(s.b);
    length += (s.b - s.a).norm();
  }
  EXPECT_LT((box.min() - lay.board_lo).norm(), kUm);
  EXPECT_LT((box.max() - lay.board_hi).norm(), kUm);
  EXPECT_NEAR(length, 2.0 * (size.x() + size.y()), 4 * kUm);
  EXPECT_LT((edge.strokes.back().b - edge.strokes.front().a).norm(), 1e-12) << "outline not closed";
  // The model has no holes: no drill file.
  EXPECT_TRUE(fab.drills.empty());
  EXPECT_EQ(files.size(), 3u);
}

TEST(FabGerber, CommentAttributesGiveTheSameFile) {
  const VaaFabrication fab = vaaFabrication(hawkeye());
  const std::string x2 = fileEndingWith(vaaFabFiles(fab, "t", true), ".gtl").contents;
  const std::string old = fileEndingWith(vaaFabFiles(fab, "t", false), ".gtl").contents;
  EXPECT_EQ(old.find("%T"), std::string::npos);
  EXPECT_NE(old.find("G04 #@! TF.FileFunction,Copper,L1,Top*"), std::string::npos);
  const Gerber a = parseGerber(x2), b = parseGerber(old);
  EXPECT_EQ(a.attributes, b.attributes);
  ASSERT_EQ(a.regions.size(), b.regions.size());
  for (size_t i = 0; i < a.regions.size(); ++i) {
    EXPECT_EQ(a.regions[i].name, b.regions[i].name);
    EXPECT_EQ(a.regions[i].net, b.regions[i].net);
    EXPECT_EQ(a.regions[i].pts, b.regions[i].pts);
  }
}

TEST(FabGerber, SmallTagsAndOddArraysGiveValidFiles) {
  // 2 x 2 (one row pair), 3 x 2 with cos2 insets, 1 x 2 edge-fed (no notch), 6 x 6 with
  // meanders: area and region count still match.
  for (const char* text : {R"({"n": 2, "m": 2})", R"({"n": 3, "m": 2, "patch": {"inset_rule": "cos2"}})",
                           R"({"n": 1, "m": 2, "patch": {"inset_depth": 0}})",
                           R"({"n": 6, "m": 6, "max_spread_lambda_g": 1000})"}) {
    const Json j = Json::parse(text);
    ObjectReader r(j, "spec.json", "");
    const VaaTagParams p = parseVaaTag(r);
    const VaaFabrication fab = vaaFabrication(p);
    const Gerber g = parseGerber(gerberCopper(fab.top, "Copper,L1,Top", "t"));
    const Mesh mesh = makeVaaTag(p);
    double modelArea = 0.0;
    for (size_t t = 0; t < mesh.numTriangles(); ++t)
      if (mesh.partOf(t) != "ground") modelArea += mesh.triangleArea(t);
    double perimeter = 0.0;
    for (const GRegion& reg : g.regions)
      for (size_t i = 0; i + 1 < reg.pts.size(); ++i) perimeter += (reg.pts[i + 1] - reg.pts[i]).norm();
    EXPECT_NEAR(g.area(), modelArea, perimeter * 1e-9) << text;
    EXPECT_EQ(g.regions.size(), static_cast<size_t>(p.n * p.m) + vaaLayout(p).pairs.size()) << text;
  }
}

TEST(FabGerber, HolesBecomeClearRegions) {
  // A 10 mm square with a 4 mm square hole, as +z triangles: outlines give a CCW outer ring and
  // a CW hole; the Gerber draws the hole with clear polarity.
  const double a = 10e-3, b = 3e-3, c = 7e-3;
  // Eight quads around the hole, sharing vertices (a conforming mesh).
  Mesh conforming;
  const uint32_t q = conforming.part("ring");
  const double xs[4] = {0, b, c, a};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      if (i == 1 && k == 1) continue;
      conforming.addConvexPolygon(
          {{xs[i], xs[k], 0}, {xs[i + 1], xs[k], 0}, {xs[i + 1], xs[k + 1], 0}, {xs[i], xs[k + 1], 0}}, q);
    }
  conforming.weld(1e-12);
  const std::vector<Ring> rings = meshOutlines(conforming, [](const std::string&) { return true; });
  ASSERT_EQ(rings.size(), 2u);
  double outer = 0.0, hole = 0.0;
  for (const Ring& r : rings) {
    EXPECT_EQ(r.size(), 4u);
    (ringArea(r) > 0 ? outer : hole) = ringArea(r);
  }
  EXPECT_NEAR(outer, a * a, 1e-15);
  EXPECT_NEAR(hole, -(c - b) * (c - b), 1e-15);
  const std::string text = gerberCopper({{"ring", "N1", rings}}, "Copper,L1,Top", "ring");
  EXPECT_NE(text.find("%LPC*%"), std::string::npos);
  const Gerber g = parseGerber(text);
  ASSERT_EQ(g.regions.size(), 2u);
  EXPECT_TRUE(g.regions[0].dark);
  EXPECT_FALSE(g.regions[1].dark);
  EXPECT_NEAR(g.area(), a * a - (c - b) * (c - b), 1e-15);
}

TEST(FabGerber, ExcellonRoundTrip) {
  const std::vector<DrillHit> hits = {
      {{1e-3, -2.5e-3}, 0.3e-3, true}, {{-4.25e-3, 7e-3}, 1.0e-3, false}, {{2e-3, 3e-3}, 0.3e-3, true}};
  const std::string text = excellonDrill(hits, "test");
  std::istringstream in(text);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "M48");
  std::map<int, double> toolDiameter;
  std::multimap<int, Vec2> at;
  bool metric = false, header = true, end = false;
  int tool = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == ';') continue;
    if (line == "METRIC") metric = true;
    else if (line == "%") header = false;
    else if (line == "M30") end = true;
    else if (line[0] == 'T' && header) {
      int t = 0;
      double d = 0;
      ASSERT_EQ(std::sscanf(line.c_str(), "T%dC%lf", &t, &d), 2) << line;
      toolDiameter[t] = d * 1e-3;
    } else if (line[0] == 'T') {
      tool = std::stoi(line.substr(1));
    } else if (line[0] == 'X') {
      double x = 0, y = 0;
      ASSERT_EQ(std::sscanf(line.c_str(), "X%lfY%lf", &x, &y), 2) << line;
      at.insert({tool, Vec2(x * 1e-3, y * 1e-3)});
    }
  }
  EXPECT_TRUE(metric);
  EXPECT_TRUE(end);
  ASSERT_EQ(toolDiameter.size(), 2u);  // 0.3 mm plated, 1.0 mm non-plated
  ASSERT_EQ(at.size(), hits.size());
  for (const DrillHit& h : hits) {
    bool found = false;
    for (const auto& [t, v] : at) found |= (v - h.at).norm() < 1e-9 && std::abs(toolDiameter[t] - h.diameter) < 1e-9;
    EXPECT_TRUE(found) << "hole at (" << h.at.x() << ", " << h.at.y() << ") d " << h.diameter;
  }
  EXPECT_THROW(excellonDrill({}, "empty"), InternalError);
}

// ---------------------------------------------------------------- CR-array layout and BOM

CrArrayParams smallCrTag(const std::string& bits, int n_y) {
  const Json j = Json::parse(R"({"bits": ")" + bits + R"(", "d_x": "30 mm", "n_y": )" + std::to_string(n_y) +
                             R"(, "p_y": "30 mm", "cr": {"a1": "20 mm", "a3": "20 mm"}})");
  ObjectReader r(j, "spec.json", "");
  return parseCrArray(r);
}

// Hand calculation: tilt 0, triangular faces; the corner at (-n d_x, y_k), a1 and a2 at +-45 deg
// from vertical in the plane x = const, a3 along +x, so the footprint is the triangle
// (x, y + a1/sqrt2), (x, y - a2/sqrt2), (x + a3, y).
std::vector<Vec2> handFootprint(const CrArrayParams& p, int bit, int row) {
  const double s = std::sqrt(0.5), x = -bit * p.d_x, y = (row - 0.5 * (p.n_y - 1)) * p.p_y;
  return {{x, y + s * p.a1}, {x, y - s * p.a2}, {x + p.a3, y}};
}

// Every expected vertex has a parsed vertex within 1 um, and the counts agree.
void expectSameVertices(const std::vector<Vec2>& got, const std::vector<Vec2>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (const Vec2& w : want) {
    double best = 1e9;
    for (const Vec2& g : got) best = std::min(best, (g - w).norm());
    EXPECT_LT(best, kUm) << what << ": no vertex near (" << w.x() * 1e3 << ", " << w.y() * 1e3 << ") mm";
  }
}

struct SvgPolygon {
  std::string cls;
  int bit = -1, row = -1;
  std::vector<Vec2> pts;  // tag frame (m): x = X mm, y = -Y mm
};

std::vector<SvgPolygon> svgPolygons(const std::string& svg) {
  std::vector<SvgPolygon> out;
  static const std::regex poly("<polygon ([^>]*)/>");
  static const std::regex attr("([a-z-]+)=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), poly); it != std::sregex_iterator(); ++it) {
    const std::string body = (*it)[1];
    SvgPolygon p;
    for (auto a = std::sregex_iterator(body.begin(), body.end(), attr); a != std::sregex_iterator(); ++a) {
      const std::string k = (*a)[1], v = (*a)[2];
      if (k == "class") p.cls = v;
      if (k == "data-bit") p.bit = std::stoi(v);
      if (k == "data-row") p.row = std::stoi(v);
      if (k == "points") {
        std::istringstream in(v);
        std::string pair;
        while (in >> pair) {
          const size_t comma = pair.find(',');
          p.pts.emplace_back(std::stod(pair.substr(0, comma)) * 1e-3, -std::stod(pair.substr(comma + 1)) * 1e-3);
        }
      }
    }
    out.push_back(p);
  }
  return out;
}

TEST(FabLayout, SvgHasEveryFootprintAtItsPosition) {
  const CrArrayParams p = smallCrTag("1011", 2);
  const FabricationParams fab;
  const std::string svg = crLayoutSvg(crArrayDrawing(p), fab);
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  const std::vector<SvgPolygon> polys = svgPolygons(svg);
  int crs = 0, outlines = 0;
  std::set<std::pair<int, int>> seen;
  for (const SvgPolygon& poly : polys) {
    if (poly.cls == "outline") {
      ++outlines;
      const Eigen::AlignedBox3d fp = crArrayFootprint(p);
      // Hand: x from -(nb-1) d_x - margin to a3 + margin; y from -p_y/2 - a/sqrt2 - margin.
      const double s = std::sqrt(0.5), mg = p.margin;
      expectSameVertices(poly.pts,
                         {{-3 * p.d_x - mg, -0.5 * p.p_y - s * p.a2 - mg},
                          {p.a3 + mg, -0.5 * p.p_y - s * p.a2 - mg},
                          {p.a3 + mg, 0.5 * p.p_y + s * p.a1 + mg},
                          {-3 * p.d_x - mg, 0.5 * p.p_y + s * p.a1 + mg}},
                         "outline");
      EXPECT_NEAR(fp.min().x(), -3 * p.d_x - mg, 1e-12);
      continue;
    }
    ASSERT_EQ(poly.cls, "cr-footprint");
    ++crs;
    EXPECT_EQ(p.bits[poly.bit], '1') << "footprint on a '0' bit " << poly.bit;
    EXPECT_TRUE(seen.insert({poly.bit, poly.row}).second);
    expectSameVertices(poly.pts, handFootprint(p, poly.bit, poly.row),
                       "bit " + std::to_string(poly.bit) + " row " + std::to_string(poly.row));
  }
  EXPECT_EQ(outlines, 1);
  EXPECT_EQ(crs, 3 * 2);
  // Bit references for all four bits, and the pitch labels.
  const std::regex bitRe("<circle class=\"bit-ref\" data-bit=\"([0-9]+)\" data-value=\"([01])\" cx=\"([-0-9.]+)\"");
  int bits = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), bitRe); it != std::sregex_iterator(); ++it) {
    const int n = std::stoi((*it)[1]);
    EXPECT_EQ((*it)[2].str()[0], p.bits[n]);
    EXPECT_NEAR(std::stod((*it)[3]) * 1e-3, -n * p.d_x, kUm) << "bit " << n;
    ++bits;
  }
  EXPECT_EQ(bits, 4);
  EXPECT_NE(svg.find(">d_x 30.000<"), std::string::npos);
  EXPECT_NE(svg.find(">p_y 30.000<"), std::string::npos);
}

struct DxfPolyline {
  std::string layer;
  std::vector<Vec2> pts;
  bool closed = false;
};

// Group-code pairs; POLYLINE ... VERTEX ... SEQEND (R12) on any layer.
std::vector<DxfPolyline> dxfPolylines(const std::string& dxf, std::map<std::string, int>& entityCount) {
  std::istringstream in(dxf);
  std::vector<std::pair<int, std::string>> g;
  std::string code, value;
  while (std::getline(in, code) && std::getline(in, value)) g.push_back({std::stoi(code), value});
  EXPECT_FALSE(g.empty());
  EXPECT_EQ(g.back(), (std::pair<int, std::string>{0, "EOF"}));
  std::vector<DxfPolyline> out;
  bool inEntities = false;
  for (size_t i = 0; i < g.size(); ++i) {
    if (g[i].first == 2 && g[i].second == "ENTITIES") inEntities = true;
    if (!inEntities || g[i].first != 0) continue;
    const std::string e = g[i].second;
    ++entityCount[e];
    if (e == "POLYLINE") {
      DxfPolyline pl;
      for (size_t k = i + 1; k < g.size() && g[k].first != 0; ++k) {
        if (g[k].first == 8) pl.layer = g[k].second;
        if (g[k].first == 70) pl.closed = (std::stoi(g[k].second) & 1) != 0;
      }
      out.push_back(pl);
    } else if (e == "VERTEX") {
      Vec2 v(0, 0);
      for (size_t k = i + 1; k < g.size() && g[k].first != 0; ++k) {
        if (g[k].first == 10) v.x() = std::stod(g[k].second) * 1e-3;
        if (g[k].first == 20) v.y() = std::stod(g[k].second) * 1e-3;
      }
      EXPECT_FALSE(out.empty());
      out.back().pts.push_back(v);
    }
  }
  return out;
}

TEST(FabLayout, TiltedCrFootprintsFollowTheTilt) {
  // Tilt t rotates about y, raising a3: a3's tip projects to (a3 cos t, 0), a1's and a2's to
  // (-a sin t / sqrt2, +-a / sqrt2); the corner falls inside that triangle.
  const Json j = Json::parse(R"({"bits": "11", "d_x": "30 mm", "cr": {"a1": "20 mm", "a3": "20 mm", "tilt": "20 deg"}})");
  ObjectReader r(j, "spec.json", "");
  const CrArrayParams p = parseCrArray(r);
  const double s = std::sqrt(0.5), t = 20.0 * kPi / 180.0, a = 20e-3;
  const std::vector<SvgPolygon> polys = svgPolygons(crLayoutSvg(crArrayDrawing(p), FabricationParams{}));
  int crs = 0;
  for (const SvgPolygon& poly : polys) {
    if (poly.cls != "cr-footprint") continue;
    ++crs;
    const double x = -poly.bit * p.d_x;
    expectSameVertices(poly.pts, {{x - s * a * std::sin(t), s * a}, {x - s * a * std::sin(t), -s * a},
                                  {x + a * std::cos(t), 0.0}},
                       "tilted bit " + std::to_string(poly.bit));
  }
  EXPECT_EQ(crs, 2);
}

TEST(FabLayout, DxfHasEveryFootprintAtItsPosition) {
  const CrArrayParams p = smallCrTag("110", 3);
  const std::string dxf = crLayoutDxf(crArrayDrawing(p), FabricationParams{});
  EXPECT_NE(dxf.find("$ACADVER\n1\nAC1009"), std::string::npos);
  EXPECT_NE(dxf.find("$INSUNITS\n70\n4\n"), std::string::npos);
  std::map<std::string, int> count;
  const std::vector<DxfPolyline> pls = dxfPolylines(dxf, count);
  int crs = 0;
  for (const DxfPolyline& pl : pls) {
    EXPECT_TRUE(pl.closed);
    if (pl.layer != "CR_FOOTPRINT") continue;
    ++crs;
    // Which CR: the one whose hand footprint's first vertex is nearest.
    double best = 1e9;
    int bit = -1, row = -1;
    for (int n = 0; n < 3; ++n)
      for (int k = 0; k < 3; ++k) {
        double d = 1e9;
        for (const Vec2& v : pl.pts) d = std::min(d, (v - handFootprint(p, n, k)[0]).norm());
        if (d < best) best = d, bit = n, row = k;
      }
    ASSERT_LT(best, kUm);
    EXPECT_EQ(p.bits[bit], '1');
    expectSameVertices(pl.pts, handFootprint(p, bit, row), "DXF bit " + std::to_string(bit));
  }
  EXPECT_EQ(crs, 2 * 3);
  EXPECT_EQ(count["CIRCLE"], 3);  // bit references
  EXPECT_EQ(count["POLYLINE"], count["SEQEND"]);
  EXPECT_GE(count["TEXT"], 3 + 2 + 2);  // bit labels, overall dimensions, pitches
  EXPECT_NE(dxf.find("\nd_x 30.000\n"), std::string::npos);
  EXPECT_NE(dxf.find("\np_y 30.000\n"), std::string::npos);
}

TEST(FabBom, AllZeroTagIsTheBasePlate) {
  const CrArrayParams p = smallCrTag("00", 1);
  const FabricationParams fab;  // aluminium 2700 kg/m^3, 2 mm walls
  const Solid solid = unionPieces(crArrayPieces(p, fab));
  const CrArrayBom bom = crArrayBom(p, fab, solid);
  // Hand: base L = d_x + a3 + 2 margin = 30 + 20 + 6 = 56 mm; W = a1 sqrt2 + 2 margin
  // (a1 = a2 = 20 mm) = 28.284 + 6 mm; t = 3 mm.
  const double L = 56e-3, W = 20e-3 * std::sqrt(2.0) + 6e-3, t = 3e-3;
  EXPECT_EQ(bom.cr_count, 0);
  EXPECT_EQ(bom.part_count, 1);
  ASSERT_EQ(bom.lines.size(), 1u);
  EXPECT_NEAR(bom.lines[0].size_x, L, 1e-12);
  EXPECT_NEAR(bom.lines[0].size_y, W, 1e-12);
  EXPECT_NEAR(bom.lines[0].thickness, t, 1e-12);
  EXPECT_NEAR_REL(bom.mass_kg, L * W * t * 2700.0, 1e-9);
  EXPECT_NEAR_REL(bom.parts_mass_kg, L * W * t * 2700.0, 1e-12);
  EXPECT_NEAR(bom.stock_block.x(), L, 1e-9);
  EXPECT_NEAR(bom.stock_block.y(), W, 1e-9);
  EXPECT_NEAR(bom.stock_block.z(), t, 1e-9);
}

TEST(FabBom, OneCrTagAgainstHandCalculation) {
  const CrArrayParams p = smallCrTag("10", 1);
  const FabricationParams fab;
  const Solid solid = unionPieces(crArrayPieces(p, fab));
  const CrArrayBom bom = crArrayBom(p, fab, solid);
  const double a = 20e-3, w = fab.wall_thickness, s = std::sqrt(0.5);
  const double L = 56e-3, W = 2 * s * a + 6e-3, t = 3e-3;
  EXPECT_EQ(bom.cr_count, 1);
  EXPECT_EQ(bom.part_count, 1 + 3);
  ASSERT_EQ(bom.lines.size(), 4u);
  // Each face: a right triangle grown by the wall on its two legs: legs a (1 + w/a) + w = a + 2w.
  const double leg = a + 2 * w, faceMass = 0.5 * leg * leg * w * 2700.0;
  for (int k = 1; k <= 3; ++k) {
    EXPECT_EQ(bom.lines[k].count, 1);
    EXPECT_EQ(bom.lines[k].shape, "right triangle");
    EXPECT_NEAR(bom.lines[k].size_x, leg, 1e-12) << bom.lines[k].item;
    EXPECT_NEAR(bom.lines[k].size_y, leg, 1e-12) << bom.lines[k].item;
    EXPECT_NEAR(bom.lines[k].thickness, w, 1e-12);
    EXPECT_NEAR_REL(bom.lines[k].unit_mass_kg, faceMass, 1e-9);
  }
  const double baseMass = L * W * t * 2700.0;
  EXPECT_NEAR_REL(bom.parts_mass_kg, baseMass + 3 * faceMass, 1e-9);
  // The union is the base plus the faces minus their seams and the parts sunk into the base.
  EXPECT_GT(bom.mass_kg, baseMass + 0.6 * 3 * faceMass) << bom.mass_kg;
  EXPECT_LT(bom.mass_kg, baseMass + 3 * faceMass) << bom.mass_kg;
  // Stock: the base plate in x, y; in z the base plus the highest face corner: faces 1 and 2
  // reach (a + w) / sqrt2 above the tag plane.
  EXPECT_NEAR(bom.stock_block.x(), L, 1e-9);
  EXPECT_NEAR(bom.stock_block.y(), W, 1e-9);
  EXPECT_NEAR(bom.stock_block.z(), t + s * (a + w), 1e-9);
  const Json j = crBomJson(bom);
  EXPECT_EQ(j["part_count"], 4);
  EXPECT_NEAR(j["stock_block_mm"][2].get<double>(), (t + s * (a + w)) * 1e3, 1e-6);
}

// ---------------------------------------------------------------- the command

using tagforge::test::RunResult;

class FabCli : public tagforge::test::TempDirTest {
 protected:
  FabCli() : TempDirTest("tagforge_fab_") {}
};

TEST_F(FabCli, VaaTagWritesGerbersAndManifest) {
  const fs::path out = dir_ / "fab";
  const RunResult r = run("fab " + std::string(TAGFORGE_SOURCE_DIR) + "/examples/hawkeye_vaa_4x4.json -o " + out.string() +
                    " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["type"], "vaa_tag");
  EXPECT_EQ(j["drill_hits"], 0);
  for (const char* f : {"hawkeye_vaa_4x4-F_Cu.gtl", "hawkeye_vaa_4x4-B_Cu.gbl", "hawkeye_vaa_4x4-Edge_Cuts.gm1",
                        "fab.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "hawkeye_vaa_4x4.drl"));
  // The written top copper is the library's, byte for byte.
  const VaaFabrication fab = vaaFabrication(hawkeye());
  EXPECT_EQ(slurp(out / "hawkeye_vaa_4x4-F_Cu.gtl"), fileEndingWith(vaaFabFiles(fab, "x"), ".gtl").contents);
  const Json manifest = Json::parse(slurp(out / "fab.json"));
  EXPECT_NEAR(manifest["stackup"]["substrate_thickness_mm"].get<double>(), 0.508, 1e-12);
  EXPECT_NEAR(j["top_copper_area_mm2"].get<double>(), fab.top_copper_area_m2 * 1e6, 1e-9);
}

TEST_F(FabCli, CrTagWritesLayoutBomAndSolid) {
  const fs::path spec = dir_ / "small.json";
  std::ofstream(spec) << R"({"type": "cr_array_tag", "bits": "101", "d_x": "30 mm",
                             "cr": {"a1": "20 mm", "a3": "20 mm"}})";
  const fs::path out = dir_ / "out";
  const RunResult r = run("fab " + spec.string() + " -o " + out.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["cr_count"], 2);
  EXPECT_EQ(j["part_count"], 1 + 2 * 3);
  for (const char* f : {"layout.svg", "layout.dxf", "bom.json", "small_solid_mm.stl"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  int footprints = 0;
  for (const SvgPolygon& poly : svgPolygons(slurp(out / "layout.svg"))) footprints += poly.cls == "cr-footprint";
  EXPECT_EQ(footprints, 2);
  const Json bom = Json::parse(slurp(out / "bom.json"));
  EXPECT_EQ(bom["cr_count"], 2);
  EXPECT_GT(bom["mass_kg"].get<double>(), 0.0);
}

TEST_F(FabCli, OtherSpecTypesAreRejectedWithoutOutput) {
  const fs::path spec = dir_ / "plate.json";
  std::ofstream(spec) << R"({"type": "plate", "width": "10 cm", "height": "10 cm"})";
  const fs::path out = dir_ / "out";
  const RunResult r = run("fab " + spec.string() + " -o " + out.string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("error: " + spec.string() + ": /type: "), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(r.out.empty());
}

}  // namespace
