// Gerber RS-274X / X2 and Excellon output for the Van Atta tag (docs/fabrication.md).
//
// | item                 | value                                                            |
// |----------------------|------------------------------------------------------------------|
// | units                | mm (%MOMM*%), Excellon METRIC                                    |
// | Gerber coordinates   | %FSLAX46Y46*%: integers in nm, leading zeros omitted, absolute    |
// | copper               | G36/G37 regions, one per EM-surface part (patch, line, ground)   |
// | holes in copper      | clear polarity (%LPC*%) after the dark regions they cut          |
// | outline              | 0.1 mm circular aperture strokes, .FileFunction Profile,NP        |
// | X2 attributes        | .FileFunction, .FilePolarity, .SameCoordinates, .AperFunction, .N |
// |                      | (or as G04 #@! comments: x2 = false, `tagforge fab --no-x2`)      |
// | drill                | Excellon, one tool per (diameter, plating); none for this model  |
//
// Files are deterministic (no creation date) so a rebuilt tag gives byte-identical Gerbers.
#include "geometry/fab_gerber.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "tagforge/version.h"

namespace tagforge::geometry {
namespace {

// Nanometre integer of a length in metres (the 4.6 mm grid).
long long nm(double metres) { return std::llround(metres * 1e9); }

std::string coord(const Vec2& v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "X%lldY%lld", nm(v.x()), nm(v.y()));
  return buf;
}

// mm with 6 decimals, for Excellon and aperture sizes.
std::string mm6(double metres) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6f", metres * 1e3);
  return buf;
}

// True when point q is inside ring r (crossing number; q must not lie on r).
bool insideRing(const Ring& r, const Vec2& q) {
  bool in = false;
  for (size_t i = 0, j = r.size() - 1; i < r.size(); j = i++) {
    const Vec2 &a = r[i], &b = r[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

// An X2 attribute command: extended (%TF...*%) or, for readers without X2, the standard
// comment form (G04 #@! TF...*) that X2 readers still take as the attribute.
std::string attr(const std::string& body, bool x2) { return x2 ? "%" + body + "*%\n" : "G04 #@! " + body + "*\n"; }

std::string header(const std::string& title, const std::string& function, bool x2) {
  std::ostringstream os;
  os << "G04 " << title << "*\n"
     << "G04 written by tagforge " << kVersion << ", units mm, tag frame seen from the top*\n"
     << attr("TF.GenerationSoftware,tagforge,tagforge," + std::string(kVersion), x2)
     << attr("TF.SameCoordinates,tagforge-tag-frame", x2) << attr("TF.FileFunction," + function, x2)
     << attr("TF.FilePolarity,Positive", x2) << attr("TF.Part,Single", x2) << "%FSLAX46Y46*%\n"
     << "%MOMM*%\n"
     << "%LPD*%\n"
     << "G01*\n";
  return os.str();
}

std::string aperFunction(const std::string& region) {
  if (region.rfind("patch/", 0) == 0) return "EtchedComponent";  // printed antenna copper
  return "Conductor";
}

void region(std::ostringstream& os, const Ring& r) {
  os << "G36*\n" << coord(r[0]) << "D02*\n";
  for (size_t i = 1; i < r.size(); ++i) os << coord(r[i]) << "D01*\n";
  os << coord(r[0]) << "D01*\nG37*\n";
}

}  // namespace

double ringArea(const Ring& r) {
  double a = 0.0;
  for (size_t i = 0, j = r.size() - 1; i < r.size(); j = i++) a += r[j].x() * r[i].y() - r[i].x() * r[j].y();
  return 0.5 * a;
}

std::vector<Ring> meshOutlines(const Mesh& mesh, const std::vector<bool>& mask) {
  TF_CHECK_EQ(mask.size(), mesh.numTriangles());
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (size_t t = 0; t < mesh.numTriangles(); ++t) {
    if (!mask[t]) continue;
    const double nz = mesh.triangleNormal(t).z();
    TF_CHECK_GT(nz, 0.5);  // a board layer seen from the top
    const Tri& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int uses = ++directed[std::make_pair(tri[k], tri[(k + 1) % 3])];
      TF_CHECK_EQ(uses, 1);
    }
  }
  // Boundary: directed edges whose reverse no kept triangle uses. Each boundary vertex has one
  // outgoing boundary edge (no pinch points in the tag's copper).
  std::map<uint32_t, uint32_t> next;
  for (const auto& [e, count] : directed) {
    (void)count;
    if (directed.count({e.second, e.first})) continue;
    TF_CHECK(next.emplace(e.first, e.second).second);
  }
  std::vector<Ring> out;
  std::set<uint32_t> used;
  for (const auto& [start, unused] : next) {
    (void)unused;
    if (used.count(start)) continue;
    std::vector<uint32_t> loop;
    for (uint32_t v = start; !used.count(v); v = next.at(v)) {
      used.insert(v);
      loop.push_back(v);
    }
    TF_CHECK_GE(loop.size(), 3u);
    // Drop collinear vertices (fan triangulation and conforming splits add them).
    Ring ring;
    const size_t n = loop.size();
    for (size_t i = 0; i < n; ++i) {
      const Vec3 &a = mesh.vertices[loop[(i + n - 1) % n]], &b = mesh.vertices[loop[i]], &c = mesh.vertices[loop[(i + 1) % n]];
      const Vec2 u(b.x() - a.x(), b.y() - a.y()), w(c.x() - b.x(), c.y() - b.y());
      const double cross = u.x() * w.y() - u.y() * w.x();
      if (std::abs(cross) <= 1e-9 * u.norm() * w.norm() && u.dot(w) > 0.0) continue;
      ring.emplace_back(b.x(), b.y());
    }
    TF_CHECK_GE(ring.size(), 3u);
    out.push_back(std::move(ring));
  }
  return out;
}

std::vector<Ring> rectUnionRings(const std::vector<StripRect>& rects) {
  // Exact union of axis-parallel rectangles on the grid of their edges (nm-snapped), traced as
  // rings with the copper on the left (outer rings CCW, holes CW).
  std::vector<long long> xs, ys;
  for (const StripRect& r : rects) {
    if (!(r.hi.x() > r.lo.x() && r.hi.y() > r.lo.y())) continue;
    xs.push_back(nm(r.lo.x())), xs.push_back(nm(r.hi.x())), ys.push_back(nm(r.lo.y())), ys.push_back(nm(r.hi.y()));
  }
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  std::sort(ys.begin(), ys.end());
  ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
  if (xs.size() < 2 || ys.size() < 2) return {};
  const size_t nx = xs.size() - 1, ny = ys.size() - 1;
  std::vector<char> on(nx * ny, 0);
  auto idx = [](const std::vector<long long>& v, long long q) {
    return static_cast<size_t>(std::lower_bound(v.begin(), v.end(), q) - v.begin());
  };
  for (const StripRect& r : rects) {
    if (!(r.hi.x() > r.lo.x() && r.hi.y() > r.lo.y())) continue;
    const size_t x0 = idx(xs, nm(r.lo.x())), x1 = idx(xs, nm(r.hi.x()));
    const size_t y0 = idx(ys, nm(r.lo.y())), y1 = idx(ys, nm(r.hi.y()));
    for (size_t iy = y0; iy < y1; ++iy)
      for (size_t ix = x0; ix < x1; ++ix) on[iy * nx + ix] = 1;
  }
  auto cell = [&](long long ix, long long iy) {
    return ix >= 0 && iy >= 0 && ix < static_cast<long long>(nx) && iy < static_cast<long long>(ny) &&
           on[static_cast<size_t>(iy) * nx + static_cast<size_t>(ix)];
  };
  // Directed boundary edges between grid nodes (ix, iy), interior on the left.
  using Node = std::pair<long long, long long>;
  std::multimap<Node, Node> out;
  for (long long iy = 0; iy < static_cast<long long>(ny); ++iy)
    for (long long ix = 0; ix < static_cast<long long>(nx); ++ix) {
      if (!cell(ix, iy)) continue;
      if (!cell(ix, iy - 1)) out.insert({{ix, iy}, {ix + 1, iy}});
      if (!cell(ix + 1, iy)) out.insert({{ix + 1, iy}, {ix + 1, iy + 1}});
      if (!cell(ix, iy + 1)) out.insert({{ix + 1, iy + 1}, {ix, iy + 1}});
      if (!cell(ix - 1, iy)) out.insert({{ix, iy + 1}, {ix, iy}});
    }
  std::vector<Ring> rings;
  while (!out.empty()) {
    std::vector<Node> loop;
    auto it = out.begin();
    const Node start = it->first;
    Node prev = start, cur = it->second;
    out.erase(it);
    loop.push_back(start);
    while (cur != start) {
      loop.push_back(cur);
      auto [b, e] = out.equal_range(cur);
      TF_CHECK(b != e);
      // At a pinch (two cells touching at a corner) take the left turn: rings stay simple.
      auto pick = b;
      if (std::next(b) != e) {
        const long long dx = cur.first - prev.first, dy = cur.second - prev.second;
        for (auto k = b; k != e; ++k) {
          const long long ex = k->second.first - cur.first, ey = k->second.second - cur.second;
          if (dx * ey - dy * ex > 0) pick = k;
        }
      }
      prev = cur;
      cur = pick->second;
      out.erase(pick);
    }
    Ring ring;
    const size_t n = loop.size();
    for (size_t i = 0; i < n; ++i) {
      const Node &a = loop[(i + n - 1) % n], &b = loop[i], &c = loop[(i + 1) % n];
      const long long ux = b.first - a.first, uy = b.second - a.second, wx = c.first - b.first, wy = c.second - b.second;
      if (ux * wy - uy * wx == 0) continue;  // collinear (on the coarse node grid)
      ring.emplace_back(static_cast<double>(xs[static_cast<size_t>(b.first)]) * 1e-9,
                        static_cast<double>(ys[static_cast<size_t>(b.second)]) * 1e-9);
    }
    if (ring.size() >= 3) rings.push_back(std::move(ring));
  }
  return rings;
}

double mitreLeg(double w, double h) {
  // Douville & James (IEEE Trans. MTT 26(3), 1978): optimal mitre M = x / d = 0.52 + 0.65 exp(-1.35 w / h)
  // (x: outer corner to the cut along the diagonal d = w sqrt 2), valid for w / h >= 0.25; the
  // removed triangle's legs are x sqrt 2 = 2 M w.
  return 2.0 * (0.52 + 0.65 * std::exp(-1.35 * w / h)) * w;
}

namespace {

// Cuts every line bend's outer corner (a ring vertex) by the mitre triangle.
void mitreRings(std::vector<Ring>& rings, const VaaLayout& lay) {
  const double w = lay.params.line_width, a = mitreLeg(w, lay.params.substrate_thickness);
  for (const VaaLine& line : lay.lines) {
    const auto& c = line.centreline;
    for (size_t k = 1; k + 1 < c.size(); ++k) {
      const Vec2 d1 = (c[k] - c[k - 1]).normalized(), d2 = (c[k + 1] - c[k]).normalized();
      if (std::abs(d1.dot(d2)) > 1e-9) continue;
      if ((c[k] - c[k - 1]).norm() < a + w || (c[k + 1] - c[k]).norm() < a + w) continue;
      const Vec2 q = c[k] + 0.5 * w * (d1 - d2);
      auto cut = [&]() {
        for (Ring& r : rings) {
          const double orient = ringArea(r) > 0 ? 1.0 : -1.0;
          for (size_t v = 0; v < r.size(); ++v) {
            if ((r[v] - q).norm() >= 1e-10) continue;
            const Vec2 A = r[(v + r.size() - 1) % r.size()], B = r[(v + 1) % r.size()];
            const Vec2 u = q - A, t = B - q;
            // a convex copper corner with both edges at least a long (else other copper meets it)
            if (orient * (u.x() * t.y() - u.y() * t.x()) <= 0 || u.norm() < a || t.norm() < a) return;
            r[v] = q - a * u.normalized();
            r.insert(r.begin() + static_cast<long>(v) + 1, q + a * t.normalized());
            return;
          }
        }
      };
      cut();  // no ring vertex there: the bend's corner touches other copper, left square
    }
  }
}

// Every top-copper rectangle of a Hawkeye-routed board: network, patches, line segments.
std::vector<StripRect> boardCopperRects(const VaaLayout& lay) {
  const VaaTagParams& p = lay.params;
  std::vector<StripRect> rects = lay.network;
  for (int j = 0; j < p.m; ++j)
    for (int i = 0; i < p.n; ++i)
      for (const StripRect& r : vaaPatchRects(lay, i, j)) rects.push_back(r);
  for (const VaaLine& line : lay.lines)
    for (const StripRect& r : stripRects(line.centreline, p.line_width)) rects.push_back(r);
  return rects;
}

VaaFabrication hawkeyeFabrication(const VaaLayout& lay) {
  VaaFabrication fab;
  fab.params = lay.params;
  fab.board_lo = lay.board_lo;
  fab.board_hi = lay.board_hi;
  const VaaTagParams& p = lay.params;
  const std::vector<StripRect> rects = boardCopperRects(lay);
  // One region: the lines, modulators and bias network are one connected copper net at DC.
  CopperRegion top{"top", "", rectUnionRings(rects)};
  if (p.mitre) mitreRings(top.rings, lay);
  for (const Ring& r : top.rings) fab.top_copper_area_m2 += ringArea(r);
  fab.top.push_back(std::move(top));
  const Vec2 lo = lay.board_lo, hi = lay.board_hi;
  fab.bottom.push_back({"ground", "GND", {{lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}}}});
  fab.bottom_copper_area_m2 = (hi - lo).prod();
  for (const VaaVia& v : lay.vias) fab.drills.push_back({v.at, v.drill, true});
  return fab;
}

}  // namespace

DrcReport vaaDrc(const VaaLayout& lay, double minClearance, double minRing) {
  DrcReport rep;
  const VaaTagParams& p = lay.params;
  const std::vector<StripRect> rects = boardCopperRects(lay);
  auto gap = [](const StripRect& a, const StripRect& b) {
    const double dx = std::max({0.0, a.lo.x() - b.hi.x(), b.lo.x() - a.hi.x()});
    const double dy = std::max({0.0, a.lo.y() - b.hi.y(), b.lo.y() - a.hi.y()});
    return std::hypot(dx, dy);
  };
  auto at = [](const StripRect& r) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "[%.3f, %.3f]-[%.3f, %.3f] mm", r.lo.x() * 1e3, r.lo.y() * 1e3, r.hi.x() * 1e3,
                  r.hi.y() * 1e3);
    return std::string(buf);
  };
  rep.min_clearance = std::numeric_limits<double>::infinity();
  const double touch = 1e-9;
  for (size_t a = 0; a < rects.size(); ++a)
    for (size_t b = a + 1; b < rects.size(); ++b) {
      const double g = gap(rects[a], rects[b]);
      if (g <= touch) continue;  // touching or overlapping: the same copper
      ++rep.checked_pairs;
      rep.min_clearance = std::min(rep.min_clearance, g);
      if (g < minClearance * (1 - 1e-9))
        rep.violations.push_back("clearance " + mm6(g) + " mm < " + mm6(minClearance) + " mm between " + at(rects[a]) +
                                 " and " + at(rects[b]));
    }
  rep.min_annular_ring = std::numeric_limits<double>::infinity();
  for (const VaaVia& v : lay.vias) {
    const double ring = 0.5 * (v.pad - v.drill);
    rep.min_annular_ring = std::min(rep.min_annular_ring, ring);
    if (ring < minRing * (1 - 1e-9))
      rep.violations.push_back("annular ring " + mm6(ring) + " mm < " + mm6(minRing) + " mm at via (" +
                               mm6(v.at.x()) + ", " + mm6(v.at.y()) + ") mm");
    // The hole sits in a pad (plated to the top copper).
    const StripRect hole{v.at - Vec2(0.5 * v.drill, 0.5 * v.drill), v.at + Vec2(0.5 * v.drill, 0.5 * v.drill)};
    bool inPad = false;
    for (const StripRect& r : rects)
      inPad = inPad || (r.lo.x() <= hole.lo.x() && r.lo.y() <= hole.lo.y() && r.hi.x() >= hole.hi.x() &&
                        r.hi.y() >= hole.hi.y());
    if (!inPad) rep.violations.push_back("via at " + at(hole) + " has no copper pad around it");
  }
  for (const StripRect& r : rects)
    if (r.lo.x() < lay.board_lo.x() - 1e-9 || r.lo.y() < lay.board_lo.y() - 1e-9 ||
        r.hi.x() > lay.board_hi.x() + 1e-9 || r.hi.y() > lay.board_hi.y() + 1e-9)
      rep.violations.push_back("copper " + at(r) + " outside the board outline");
  return rep;
}

VaaFabrication vaaFabrication(const VaaTagParams& p) {
  VaaFabrication fab;
  const VaaLayout lay = vaaLayout(p);
  if (lay.params.routing == VaaRouting::Hawkeye) return hawkeyeFabrication(lay);
  fab.params = lay.params;
  fab.board_lo = lay.board_lo;
  fab.board_hi = lay.board_hi;
  const Mesh mesh = makeVaaTag(p);
  // Net of every patch: the pair (line) it belongs to.
  std::map<std::pair<int, int>, size_t> pairOf;
  for (size_t k = 0; k < lay.pairs.size(); ++k) {
    pairOf[{lay.pairs[k].i0, lay.pairs[k].j0}] = k;
    pairOf[{lay.pairs[k].i1, lay.pairs[k].j1}] = k;
  }
  auto netOfPair = [](size_t k) { return "VA" + std::to_string(k); };
  auto regionOf = [&](const std::string& part) {
    std::vector<bool> mask(mesh.numTriangles());
    for (size_t t = 0; t < mesh.numTriangles(); ++t) mask[t] = mesh.partOf(t) == part;
    return CopperRegion{part, "", meshOutlines(mesh, mask)};
  };
  auto partArea = [&](const std::string& part) {
    double a = 0.0;
    for (size_t t = 0; t < mesh.numTriangles(); ++t)
      if (mesh.partOf(t) == part) a += mesh.triangleArea(t);
    return a;
  };
  const VaaTagParams& q = lay.params;
  for (int j = 0; j < q.m; ++j)
    for (int i = 0; i < q.n; ++i) {
      const std::string part = "patch/" + std::to_string(i) + "," + std::to_string(j);
      CopperRegion r = regionOf(part);
      const auto it = pairOf.find({i, j});
      r.net = it != pairOf.end() ? netOfPair(it->second) : "";  // n*m odd: the centre patch is unpaired
      fab.top.push_back(std::move(r));
      fab.top_copper_area_m2 += partArea(part);
    }
  for (size_t k = 0; k < lay.lines.size(); ++k) {
    const std::string part = "line/" + std::to_string(k);
    CopperRegion r = regionOf(part);
    r.net = netOfPair(k);
    fab.top.push_back(std::move(r));
    fab.top_copper_area_m2 += partArea(part);
  }
  CopperRegion ground = regionOf("ground");
  ground.net = "GND";
  fab.bottom.push_back(std::move(ground));
  fab.bottom_copper_area_m2 = partArea("ground");
  return fab;
}

std::string gerberCopper(const std::vector<CopperRegion>& regions, const std::string& function,
                         const std::string& title, bool x2) {
  std::ostringstream os;
  os << header(title, function, x2);
  // Regions use no aperture; one is defined anyway because some readers (gerbv 2.9) only take
  // a file for RS-274X when it has an %ADD.
  os << "%ADD10C," << mm6(0.1e-3) << "*%\nD10*\n";
  // Nesting depth of every ring: even depth is copper (dark), odd a hole (clear). Emitting all
  // depth-0 rings, then depth 1, ... with alternating polarity is right for any nesting.
  struct Item {
    size_t region, ring;
    int depth;
  };
  std::vector<Item> items;
  for (size_t a = 0; a < regions.size(); ++a)
    for (size_t r = 0; r < regions[a].rings.size(); ++r) {
      const Ring& ring = regions[a].rings[r];
      // Test point just left of the first edge's midpoint: in this ring's copper, never on a
      // boundary it shares with a touching region (a line meets its patch edge to edge).
      const Vec2 e = ring[1] - ring[0];
      const Vec2 probe = 0.5 * (ring[0] + ring[1]) + 1e-3 * Vec2(-e.y(), e.x());
      int depth = 0;
      for (size_t b = 0; b < regions.size(); ++b)
        for (size_t s = 0; s < regions[b].rings.size(); ++s)
          if ((a != b || r != s) && insideRing(regions[b].rings[s], probe)) ++depth;
      // Orientation must agree with the nesting (outer rings CCW, holes CW).
      TF_CHECK_EQ(depth % 2 == 0, ringArea(ring) > 0.0);
      items.push_back({a, r, depth});
    }
  std::stable_sort(items.begin(), items.end(), [](const Item& x, const Item& y) { return x.depth < y.depth; });
  int polarityDepth = 0;
  std::string aperture, net;
  for (const Item& it : items) {
    if (it.depth != polarityDepth) {
      os << (it.depth % 2 == 0 ? "%LPD*%\n" : "%LPC*%\n");
      polarityDepth = it.depth;
    }
    const CopperRegion& reg = regions[it.region];
    const std::string af = aperFunction(reg.name);
    if (af != aperture) {
      os << attr("TA.AperFunction," + af, x2);
      aperture = af;
    }
    if (reg.net != net) {
      os << attr(reg.net.empty() ? std::string("TD.N") : "TO.N," + reg.net, x2);
      net = reg.net;
    }
    os << "G04 " << reg.name << "*\n";
    region(os, reg.rings[it.ring]);
  }
  os << attr("TD", x2) << "M02*\n";
  return os.str();
}

std::string gerberProfile(const Vec2& lo, const Vec2& hi, const std::string& title, bool x2) {
  TF_CHECK(hi.x() > lo.x() && hi.y() > lo.y());
  std::ostringstream os;
  os << header(title, "Profile,NP", x2) << attr("TA.AperFunction,Profile", x2) << "%ADD10C," << mm6(0.1e-3)
     << "*%\n"
     << attr("TD", x2)
     << "D10*\n"
     << coord(lo) << "D02*\n"
     << coord({hi.x(), lo.y()}) << "D01*\n"
     << coord(hi) << "D01*\n"
     << coord({lo.x(), hi.y()}) << "D01*\n"
     << coord(lo) << "D01*\n"
     << "M02*\n";
  return os.str();
}

std::string excellonDrill(const std::vector<DrillHit>& hits, const std::string& title) {
  TF_CHECK(!hits.empty());
  // Tools by (diameter in nm, plated), in a fixed order.
  std::map<std::pair<long long, bool>, std::vector<Vec2>> tools;
  for (const DrillHit& h : hits) {
    TF_CHECK_GT(h.diameter, 0.0);
    tools[{nm(h.diameter), h.plated}].push_back(h.at);
  }
  std::ostringstream os;
  os << "M48\n"
     << "; " << title << "\n"
     << "; written by tagforge " << kVersion << ", units mm, tag frame seen from the top\n"
     << "; #@! TF.GenerationSoftware,tagforge,tagforge," << kVersion << "\n"
     << "; #@! TF.SameCoordinates,tagforge-tag-frame\n"
     << "FMAT,2\n"
     << "METRIC\n";
  int t = 1;
  for (const auto& [key, pts] : tools) {
    (void)pts;
    os << "; #@! TA.AperFunction," << (key.second ? "Plated,PTH,ViaDrill" : "NonPlated,NPTH,OtherDrill") << "\n"
       << "T" << t++ << "C" << mm6(static_cast<double>(key.first) * 1e-9) << "\n";
  }
  os << "%\nG90\nG05\n";
  t = 1;
  for (const auto& [key, pts] : tools) {
    (void)key;
    os << "T" << t++ << "\n";
    for (const Vec2& v : pts) os << "X" << mm6(v.x()) << "Y" << mm6(v.y()) << "\n";
  }
  os << "M30\n";
  return os.str();
}

std::vector<FabFile> vaaFabFiles(const VaaFabrication& fab, const std::string& stem, bool x2) {
  const VaaTagParams& p = fab.params;
  const std::string what = "Van Atta tag " + std::to_string(p.n) + " x " + std::to_string(p.m) + ", ";
  std::vector<FabFile> out;
  out.push_back({stem + "-F_Cu.gtl", gerberCopper(fab.top, "Copper,L1,Top", what + "top copper: patches and lines", x2)});
  out.push_back(
      {stem + "-B_Cu.gbl", gerberCopper(fab.bottom, "Copper,L2,Bot", what + "bottom copper: ground plane", x2)});
  out.push_back({stem + "-Edge_Cuts.gm1", gerberProfile(fab.board_lo, fab.board_hi, what + "board outline", x2)});
  if (!fab.drills.empty()) out.push_back({stem + ".drl", excellonDrill(fab.drills, what + "drill")});
  return out;
}

Json vaaFabJson(const VaaFabrication& fab, const std::vector<FabFile>& files) {
  const VaaTagParams& p = fab.params;
  Json j;
  j["tag"] = "vaa_tag";
  j["units"] = "mm";
  j["board_mm"] = {(fab.board_hi.x() - fab.board_lo.x()) * 1e3, (fab.board_hi.y() - fab.board_lo.y()) * 1e3};
  j["board_origin_mm"] = {fab.board_lo.x() * 1e3, fab.board_lo.y() * 1e3};
  j["stackup"] = {{"layers", 2},
                  {"substrate", p.substrate_material},
                  {"substrate_thickness_mm", p.substrate_thickness * 1e3},
                  {"permittivity", p.permittivity},
                  {"loss_tangent", p.loss_tangent},
                  {"copper_thickness_um", p.copper_thickness * 1e6},
                  {"copper_weight_oz", p.copper_thickness / 34.79e-6},
                  {"solder_mask", "none (bare copper; the EM model has no mask)"}};
  Json layers = Json::array();
  for (const FabFile& f : files) {
    Json l{{"file", f.name}};
    if (f.name.size() > 4 && f.name.compare(f.name.size() - 4, 4, ".gtl") == 0) {
      l["layer"] = "top copper (L1): patches, lines";
      l["regions"] = fab.top.size();
      l["copper_area_mm2"] = fab.top_copper_area_m2 * 1e6;
    } else if (f.name.size() > 4 && f.name.compare(f.name.size() - 4, 4, ".gbl") == 0) {
      l["layer"] = "bottom copper (L2): ground plane";
      l["regions"] = fab.bottom.size();
      l["copper_area_mm2"] = fab.bottom_copper_area_m2 * 1e6;
    } else if (f.name.size() > 4 && f.name.compare(f.name.size() - 4, 4, ".gm1") == 0) {
      l["layer"] = "board outline (profile)";
    } else {
      l["layer"] = "drill (Excellon)";
      l["hits"] = fab.drills.size();
    }
    layers.push_back(l);
  }
  j["files"] = layers;
  j["patches"] = p.n * p.m;
  j["lines"] = p.routing == VaaRouting::Hawkeye ? static_cast<size_t>(p.n * p.m / 2)
                                                : fab.top.size() - static_cast<size_t>(p.n * p.m);
  j["drill_hits"] = fab.drills.size();
  if (fab.drills.empty())
    j["drill"] = "none: the model's patches are inset-fed from top-layer microstrip and the ground is a plain plane, "
                 "so the board has no vias or holes and no drill file is written";
  return j;
}

}  // namespace tagforge::geometry
