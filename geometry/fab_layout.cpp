// Layout drawing (SVG, DXF R12) and bill of materials of the CR-array tag (docs/fabrication.md).
//
// | item              | value                                                                 |
// |-------------------|-----------------------------------------------------------------------|
// | units             | mm in both files; SVG user unit = 1 mm, SVG y = -tag y                |
// | view              | top view of the tag frame (+x right, +y up), base plate outline        |
// | CR footprint      | convex hull of the mounted CR's EM surface projected on z = 0          |
// | bit reference     | circle at (-n d_x, 0) for every bit, labelled "b<n>=<0|1>"              |
// | dimensions        | overall length and width, d_x (bits 0-1), p_y (rows 0-1): lines + text |
// | DXF               | AC1009 (R12): POLYLINE/VERTEX/SEQEND, LINE, CIRCLE, TEXT; layers below |
// | DXF layers        | OUTLINE, CR_FOOTPRINT, BIT_REF, DIMENSION, NOTES                       |
// | BOM mass          | fabrication solid (CGAL union) x density; parts as modelled also given |
// | BOM stock         | bounding box of the solid (block to mill from) and the sheet gauges    |
#include "geometry/fab_layout.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "core/units.h"
#include "core/xml.h"
#include "tagforge/version.h"

namespace tagforge::geometry {
namespace {

using Vec2 = Eigen::Vector2d;

// Andrew's monotone chain; CCW, collinear points dropped.
std::vector<Vec2> convexHull(std::vector<Vec2> pts, double tol) {
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Vec2> h(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= tol) --k;
    h[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i - 1]) <= tol) --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k > 0 ? k - 1 : 0);
  return h;
}

std::string num(double v, int decimals = 4) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s == "-0.0000" || s == "-0.000") s = s.substr(1);
  return s;
}
std::string mmText(double metres) { return num(metres * 1e3, 3); }

// The drawing as primitives in tag-frame metres; both writers emit the same list.
struct Prim {
  enum Kind { Polygon, Line, Circle, Text } kind = Line;
  std::string layer;
  std::vector<Vec2> pts;  // polygon ring, line ends, circle centre, text anchor (centre)
  double size = 0.0;      // circle radius, text height (m)
  double rotation_deg = 0.0;
  std::string text;
  std::string attrs;  // SVG data attributes
};

std::string svgClass(const std::string& layer) {
  std::string s;
  for (char c : layer) s += c == '_' ? '-' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

struct Sheet {
  std::vector<Prim> prims;
  Vec2 lo{0, 0}, hi{0, 0};  // extent including dimensions and notes (m)
  double text = 0.0;        // text height (m)
};

Sheet buildSheet(const CrArrayDrawing& d, const FabricationParams& fab) {
  const CrArrayParams& p = d.params;
  Sheet s;
  const Vec2 lo = d.outline_lo, hi = d.outline_hi;
  const double size = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double th = std::max(1.5e-3, 0.025 * size);  // text height
  const double gap = 2.0 * th;                        // outline to the first dimension line
  s.text = th;
  auto line = [&](const Vec2& a, const Vec2& b, const std::string& layer) {
    s.prims.push_back({Prim::Line, layer, {a, b}, 0.0, 0.0, "", ""});
  };
  auto text = [&](const Vec2& at, const std::string& t, const std::string& layer, double rot = 0.0) {
    s.prims.push_back({Prim::Text, layer, {at}, th, rot, t, ""});
  };
  // A dimension between a and b measured along axis `ax` (0: x, 1: y), its line offset to
  // `at` on the other axis; extension lines from the features, 45-degree ticks at the ends.
  auto dimension = [&](Vec2 a, Vec2 b, int ax, double at, const std::string& label) {
    const int o = 1 - ax;
    Vec2 da = a, db = b;
    da[o] = at;
    db[o] = at;
    const double sign = at > a[o] ? 1.0 : -1.0;
    Vec2 ea = da, eb = db;
    ea[o] += sign * 0.5 * th;
    eb[o] += sign * 0.5 * th;
    line(a, ea, "DIMENSION");
    line(b, eb, "DIMENSION");
    line(da, db, "DIMENSION");
    const Vec2 tick(0.4 * th, 0.4 * th);
    line(da - tick, da + tick, "DIMENSION");
    line(db - tick, db + tick, "DIMENSION");
    Vec2 mid = 0.5 * (da + db);
    // Text anchors sit on the baseline and glyphs grow toward +y (rotated: toward -x): keep the
    // glyphs, not the baseline, clear of the dimension line.
    const bool glyphsTowardLine = ax == 0 ? sign < 0 : sign > 0;
    mid[o] += sign * (glyphsTowardLine ? 1.5 : 0.8) * th;
    text(mid, label, "DIMENSION", ax == 0 ? 0.0 : 90.0);
  };

  s.prims.push_back({Prim::Polygon, "OUTLINE", {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}}, 0.0, 0.0, "",
                     "id=\"base-outline\""});
  for (const CrFootprint& f : d.crs)
    s.prims.push_back({Prim::Polygon, "CR_FOOTPRINT", f.outline, 0.0, 0.0, "",
                       "data-bit=\"" + std::to_string(f.bit) + "\" data-row=\"" + std::to_string(f.row) + "\""});
  const double r = std::min(0.15 * p.d_x, 0.4 * th);
  for (size_t n = 0; n < d.bit_refs.size(); ++n) {
    s.prims.push_back({Prim::Circle, "BIT_REF", {d.bit_refs[n]}, r, 0.0, "",
                       "data-bit=\"" + std::to_string(n) + "\" data-value=\"" + p.bits[n] + "\""});
    text({d.bit_refs[n].x(), hi.y() + 0.8 * th}, "b" + std::to_string(n) + "=" + p.bits[n], "BIT_REF");
  }
  // Overall size below and left, pitches above and right.
  dimension(lo, {hi.x(), lo.y()}, 0, lo.y() - gap, mmText(hi.x() - lo.x()));
  dimension(lo, {lo.x(), hi.y()}, 1, lo.x() - gap, mmText(hi.y() - lo.y()));
  if (d.bit_refs.size() >= 2)
    dimension({d.bit_refs[1].x(), hi.y()}, {d.bit_refs[0].x(), hi.y()}, 0, hi.y() + 2.5 * th,
              "d_x " + mmText(p.d_x));
  if (p.n_y >= 2)
    dimension({hi.x(), rowOffset(p, 0)}, {hi.x(), rowOffset(p, 1)}, 1, hi.x() + gap, "p_y " + mmText(p.p_y));

  const std::string faces = p.faces == TrihedralFaces::Triangular ? "triangular" : "square";
  const std::vector<std::string> notes = {
      "tagforge " + std::string(kVersion) + " CR-array tag layout, top view, units mm, bit 0 at x = 0, bits along -x",
      "bits " + p.bits + " (" + std::to_string(d.crs.size()) + " CRs, n_y = " + std::to_string(p.n_y) + ")",
      "CR a1 = " + mmText(p.a1) + ", a2 = " + mmText(p.a2) + ", a3 = " + mmText(p.a3) + ", tilt " +
          num(p.tilt * 180.0 / kPi, 2) + " deg, " + faces + " faces",
      "d_x = " + mmText(p.d_x) + ", p_y = " + mmText(p.p_y) + "; circles: bit reference (-n d_x, 0)",
      "base plate " + mmText(hi.x() - lo.x()) + " x " + mmText(hi.y() - lo.y()) + " x " + mmText(p.base_thickness) +
          ", walls " + mmText(fab.wall_thickness) + ", " + fab.material};
  const double x0 = lo.x() - gap - 2.0 * th;
  double y = lo.y() - gap - 4.0 * th;
  for (const std::string& n : notes) {
    s.prims.push_back({Prim::Text, "NOTES", {{x0, y}}, th, 0.0, n, ""});
    y -= 1.6 * th;
  }
  // Extent: everything plus a border; note lines are estimated at 0.6 th per character.
  s.lo = Vec2(x0 - 2.0 * th, y - th);
  s.hi = Vec2(hi.x() + gap + 3.0 * th, hi.y() + 5.0 * th);
  for (const std::string& n : notes) s.hi.x() = std::max(s.hi.x(), x0 + 0.6 * th * static_cast<double>(n.size()) + th);
  return s;
}

}  // namespace

CrArrayDrawing crArrayDrawing(const CrArrayParams& p) {
  CrArrayDrawing d;
  d.params = p;
  const Eigen::AlignedBox3d fp = crArrayFootprint(p);
  d.outline_lo = fp.min().head<2>();
  d.outline_hi = fp.max().head<2>();
  // One CR's hull (corner at the origin); every CR is a translate of it.
  const Mesh cr = makeMountedCr(p.a1, p.a2, p.a3, p.tilt, p.faces);
  std::vector<Vec2> pts;
  for (const Vec3& v : cr.vertices) pts.emplace_back(v.x(), v.y());
  const std::vector<Vec2> hull = convexHull(pts, 1e-12 * std::pow(std::max({p.a1, p.a2, p.a3}), 2));
  TF_CHECK_GE(hull.size(), 3u);
  for (int n = 0; n < static_cast<int>(p.bits.size()); ++n) {
    d.bit_refs.emplace_back(-n * p.d_x, 0.0);
    if (p.bits[n] != '1') continue;
    for (int k = 0; k < p.n_y; ++k) {
      CrFootprint f;
      f.bit = n;
      f.row = k;
      f.corner = tagFromCr(p, n, k).translation().head<2>();
      for (const Vec2& h : hull) f.outline.push_back(h + f.corner);
      d.crs.push_back(std::move(f));
    }
  }
  return d;
}

std::string crLayoutSvg(const CrArrayDrawing& d, const FabricationParams& fab) {
  const Sheet s = buildSheet(d, fab);
  auto X = [](double x) { return num(x * 1e3); };
  auto Y = [](double y) { return num(-y * 1e3); };
  const double w = (s.hi.x() - s.lo.x()) * 1e3, h = (s.hi.y() - s.lo.y()) * 1e3;
  std::ostringstream os;
  os << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
     << "<!-- tagforge " << kVersion << ": CR-array tag layout. 1 user unit = 1 mm; SVG y = -tag y. -->\n"
     << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(w, 3) << "mm\" height=\"" << num(h, 3)
     << "mm\" viewBox=\"" << X(s.lo.x()) << " " << Y(s.hi.y()) << " " << num(w) << " " << num(h) << "\">\n"
     << "<style>.outline{fill:none;stroke:#000;stroke-width:" << num(0.08 * s.text * 1e3)
     << "}.cr-footprint{fill:#cde;stroke:#036;stroke-width:" << num(0.05 * s.text * 1e3)
     << "}.bit-ref{fill:none;stroke:#a00;stroke-width:" << num(0.05 * s.text * 1e3)
     << "}.dimension{stroke:#555;stroke-width:" << num(0.03 * s.text * 1e3)
     << ";fill:#555}.notes{fill:#000}text{font-family:sans-serif;font-size:" << num(s.text * 1e3)
     << "px;text-anchor:middle}.label{stroke:none;fill:#000}.bit-ref.label{fill:#a00}.dimension.label{fill:#555}.notes.label{text-anchor:start}</style>\n";
  std::string layer;
  for (const Prim& p : s.prims) {
    if (p.layer != layer) {
      if (!layer.empty()) os << "</g>\n";
      layer = p.layer;
      os << "<g id=\"" << svgClass(layer) << "\">\n";
    }
    // Texts also get "label" (no stroke; notes left-aligned), so the layer's stroke stays off them.
    const std::string cls = "class=\"" + svgClass(p.layer) + (p.kind == Prim::Text ? " label" : "") + "\"";
    const std::string extra = p.attrs.empty() ? "" : " " + p.attrs;
    switch (p.kind) {
      case Prim::Polygon: {
        os << "<polygon " << cls << extra << " points=\"";
        for (size_t i = 0; i < p.pts.size(); ++i) os << (i ? " " : "") << X(p.pts[i].x()) << "," << Y(p.pts[i].y());
        os << "\"/>\n";
        break;
      }
      case Prim::Line:
        os << "<line " << cls << " x1=\"" << X(p.pts[0].x()) << "\" y1=\"" << Y(p.pts[0].y()) << "\" x2=\""
           << X(p.pts[1].x()) << "\" y2=\"" << Y(p.pts[1].y()) << "\"/>\n";
        break;
      case Prim::Circle:
        os << "<circle " << cls << extra << " cx=\"" << X(p.pts[0].x()) << "\" cy=\"" << Y(p.pts[0].y())
           << "\" r=\"" << num(p.size * 1e3) << "\"/>\n";
        break;
      case Prim::Text: {
        const std::string x = X(p.pts[0].x()), y = Y(p.pts[0].y());
        os << "<text " << cls << extra << " x=\"" << x << "\" y=\"" << y << "\"";
        if (p.rotation_deg != 0.0) os << " transform=\"rotate(" << num(-p.rotation_deg, 2) << " " << x << " " << y << ")\"";
        os << ">" << xmlEscape(p.text) << "</text>\n";
        break;
      }
    }
  }
  if (!layer.empty()) os << "</g>\n";
  os << "</svg>\n";
  return os.str();
}

std::string crLayoutDxf(const CrArrayDrawing& d, const FabricationParams& fab) {
  const Sheet s = buildSheet(d, fab);
  std::ostringstream os;
  auto g = [&](int code, const std::string& value) { os << code << "\n" << value << "\n"; };
  auto gx = [&](int code, double metres) { g(code, num(metres * 1e3, 6)); };
  g(999, "tagforge " + std::string(kVersion) + " CR-array tag layout, units mm, top view of the tag frame");
  g(0, "SECTION");
  g(2, "HEADER");
  g(9, "$ACADVER");
  g(1, "AC1009");
  g(9, "$INSUNITS");
  g(70, "4");
  g(9, "$EXTMIN");
  gx(10, s.lo.x());
  gx(20, s.lo.y());
  g(9, "$EXTMAX");
  gx(10, s.hi.x());
  gx(20, s.hi.y());
  g(0, "ENDSEC");
  const std::vector<std::pair<std::string, int>> layers = {
      {"OUTLINE", 7}, {"CR_FOOTPRINT", 5}, {"BIT_REF", 1}, {"DIMENSION", 8}, {"NOTES", 7}};
  g(0, "SECTION");
  g(2, "TABLES");
  g(0, "TABLE");
  g(2, "LTYPE");
  g(70, "1");
  g(0, "LTYPE");
  g(2, "CONTINUOUS");
  g(70, "0");
  g(3, "Solid line");
  g(72, "65");
  g(73, "0");
  g(40, "0.0");
  g(0, "ENDTAB");
  g(0, "TABLE");
  g(2, "LAYER");
  g(70, std::to_string(layers.size()));
  for (const auto& [name, colour] : layers) {
    g(0, "LAYER");
    g(2, name);
    g(70, "0");
    g(62, std::to_string(colour));
    g(6, "CONTINUOUS");
  }
  g(0, "ENDTAB");
  g(0, "ENDSEC");
  g(0, "SECTION");
  g(2, "ENTITIES");
  for (const Prim& p : s.prims) {
    switch (p.kind) {
      case Prim::Polygon:
        g(0, "POLYLINE");
        g(8, p.layer);
        g(66, "1");
        gx(10, 0.0);
        gx(20, 0.0);
        gx(30, 0.0);
        g(70, "1");  // closed
        for (const Vec2& v : p.pts) {
          g(0, "VERTEX");
          g(8, p.layer);
          gx(10, v.x());
          gx(20, v.y());
          gx(30, 0.0);
        }
        g(0, "SEQEND");
        g(8, p.layer);
        break;
      case Prim::Line:
        g(0, "LINE");
        g(8, p.layer);
        gx(10, p.pts[0].x());
        gx(20, p.pts[0].y());
        gx(30, 0.0);
        gx(11, p.pts[1].x());
        gx(21, p.pts[1].y());
        gx(31, 0.0);
        break;
      case Prim::Circle:
        g(0, "CIRCLE");
        g(8, p.layer);
        gx(10, p.pts[0].x());
        gx(20, p.pts[0].y());
        gx(30, 0.0);
        gx(40, p.size);
        break;
      case Prim::Text: {
        // Centred texts use the alignment point (11/21) with 72 = 1; notes are left-aligned.
        const bool left = p.layer == "NOTES";
        g(0, "TEXT");
        g(8, p.layer);
        gx(10, p.pts[0].x());
        gx(20, p.pts[0].y());
        gx(30, 0.0);
        gx(40, p.size);
        g(1, p.text);
        if (p.rotation_deg != 0.0) g(50, num(p.rotation_deg, 2));
        if (!left) {
          g(72, "1");
          gx(11, p.pts[0].x());
          gx(21, p.pts[0].y());
          gx(31, 0.0);
        }
        break;
      }
    }
  }
  g(0, "ENDSEC");
  g(0, "EOF");
  return os.str();
}

CrArrayBom crArrayBom(const CrArrayParams& p, const FabricationParams& fab, const Solid& solid) {
  CrArrayBom b;
  b.material = fab.material;
  b.density = fab.density;
  b.bits = static_cast<int>(p.bits.size());
  b.ones = static_cast<int>(std::count(p.bits.begin(), p.bits.end(), '1'));
  b.cr_count = crCount(p);
  const Eigen::AlignedBox3d fp = crArrayFootprint(p);
  const Vec3 base = fp.max() - fp.min();
  b.lines.push_back({"base plate", 1, "rectangle", base.x(), base.y(), base.z(),
                     base.x() * base.y() * base.z() * fab.density});
  if (b.cr_count > 0) {
    // The three face plates of one CR in its canonical frame: face k lies in the plane normal
    // to axis k - 1, so the other two bbox extents are its legs / sides and this one the wall.
    const std::vector<SolidPiece> faces = trihedralPieces(TrihedralParams{p.a1, p.a2, p.a3, p.faces}, fab);
    TF_CHECK_EQ(faces.size(), 3u);
    const char* spans[3] = {"a2 x a3", "a3 x a1", "a1 x a2"};
    for (int k = 0; k < 3; ++k) {
      const Vec3 ext = faces[k].mesh.bbox().max() - faces[k].mesh.bbox().min();
      const int u = (k + 1) % 3, v = (k + 2) % 3;
      BomLine l;
      l.item = "CR face " + std::to_string(k + 1) + " (" + spans[k] + ")";
      l.count = b.cr_count;
      l.shape = p.faces == TrihedralFaces::Triangular ? "right triangle" : "rectangle";
      l.size_x = ext[u];
      l.size_y = ext[v];
      l.thickness = ext[k];
      l.unit_mass_kg = faces[k].mesh.signedVolume() * fab.density;
      b.lines.push_back(l);
    }
  }
  for (const BomLine& l : b.lines) {
    b.part_count += l.count;
    b.parts_mass_kg += l.count * l.unit_mass_kg;
  }
  b.mass_kg = solid.report.mass_kg;
  const Eigen::AlignedBox3d box = solid.mesh.bbox();
  b.stock_block = box.max() - box.min();
  return b;
}

Json crBomJson(const CrArrayBom& b) {
  Json j;
  j["tag"] = "cr_array_tag";
  j["units"] = "mm, kg";
  j["material"] = b.material;
  j["density_kg_m3"] = b.density;
  j["bits"] = b.bits;
  j["one_bits"] = b.ones;
  j["cr_count"] = b.cr_count;
  j["part_count"] = b.part_count;
  Json lines = Json::array();
  for (const BomLine& l : b.lines)
    lines.push_back({{"item", l.item},
                     {"count", l.count},
                     {"shape", l.shape},
                     {"size_mm", {l.size_x * 1e3, l.size_y * 1e3}},
                     {"thickness_mm", l.thickness * 1e3},
                     {"unit_mass_kg", l.unit_mass_kg},
                     {"mass_kg", l.count * l.unit_mass_kg}});
  j["parts"] = lines;
  j["mass_kg"] = b.mass_kg;
  j["mass_source"] = "fabrication solid (CGAL union of the pieces) x density";
  j["parts_mass_kg"] = b.parts_mass_kg;
  j["parts_mass_note"] = "sum of the parts as modelled; their seams overlap, so it exceeds mass_kg slightly";
  j["stock_block_mm"] = {b.stock_block.x() * 1e3, b.stock_block.y() * 1e3, b.stock_block.z() * 1e3};
  Json sheets = Json::array();
  for (const BomLine& l : b.lines)
    if (std::find(sheets.begin(), sheets.end(), Json(l.thickness * 1e3)) == sheets.end())
      sheets.push_back(l.thickness * 1e3);
  j["sheet_thickness_mm"] = sheets;
  return j;
}

}  // namespace tagforge::geometry
