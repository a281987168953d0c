// Hawkeye's board (MobiSys '23, the authors' public Gerbers): the `vaa_tag` generator with
// "routing": {"style": "hawkeye"}. 4 rows of x-fed patches; centrosymmetric pairs (i, 0) <-> (n-1-i, 3)
// routed round the left side (nested U's: top lanes above row 3, side lanes left of column 0,
// bottom lanes above row 0) and (i, 1) <-> (n-1-i, 2) through the middle and round the right side;
// one modulator (branch-line coupler + two PIN-diode pads with a via each) on the element of every
// pair in a modulator row; DC bias lines with lambda_g / 4 open-stub RF chokes to a bias bus and a
// bias pad with vias. Lengths: every line is padded to L_min + k lambda_g (the paper's rule) by
// moving its side lane outward. Formulas and the comparison with the Gerbers: docs/geometry-vaa.md.
//
// | key (under "routing" / "modulators" / "bias")| unit | default                      | valid range | source |
// |-------------------------------|------|---------------------------------------|-------------|--------|
// | routing.style                 | -    | "perimeter" (the generic tag)          | perimeter, hawkeye | - |
// | routing.board                 | m    | [0, 0]: copper + margin                | [L, L] > 0  | Gerber OUTLINE 66 x 66 mm |
// | routing.array_centre          | m    | centred                                | [L, L] >= 0 from the lower-left | Gerber patch centres |
// | routing.lane_pitch            | m    | [w + s, w + s]                         | [L, L] >= w + s | Gerber: 2.65 / 1.1 mm |
// | routing.lane_clearance        | m    | s + w / 2                              | > w / 2     | Gerber: 0.5 mm |
// | routing.side_clearance        | m    | [4 w, 4 w] (left, right)               | > w / 2     | Gerber: 3.397 / 4.811 mm |
// | routing.feed_stub             | m    | 4 w                                    | > w         | Gerber: 2.63 mm |
// | routing.length_rule           | -    | "lambda_g": pad to L_min + k lambda_g  | lambda_g, as_routed (uniform lanes, no padding) | paper Sec. 3.1 |
// | modulators.rows               | -    | [] (no modulators)                     | rows j      | Hawkeye: rows 0, 2 |
// | modulators.coupler.size       | m    | [2.675, 2.6] mm                        | > 2 w       | Gerber ring |
// | modulators.coupler.series_width | m  | 0.8 mm (35 ohm arm)                    | > 0         | Gerber |
// | modulators.coupler.offset     | m    | [3.2655, 2.824] mm from the patch centre | -         | Gerber |
// | modulators.via                | m    | {"drill": 0.2 mm, "pad": 0.4 mm}       | pad > drill | Gerber VIA, TOP |
// | modulators.rf_choke           | -    | true (lambda_g / 4 open stub on each patch bias line) | bool | paper Sec. 3.2, Gerber |
// | bias.line_width               | m    | 0.2 mm                                 | > 0         | Gerber |
// | bias.pad                      | m    | 4 mm square, 6 vias 0.6 mm apart       | >= 0        | Gerber |
// | bias.pad_centre               | m    | [60.425, 9.0] mm from the lower-left   | inside      | Gerber |
// | bias.bus_width                | m    | [1.55, 2.0] mm (right, bottom)         | > 0         | Gerber |
// | bias.corner                   | m    | [7.55, 5.0] mm (lower-right block)     | >= 0        | Gerber |
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/units.h"
#include "geometry/vaa_tag.h"

namespace tagforge::geometry {
namespace {

using Vec2 = Eigen::Vector2d;

// Reflective-network and choke placement, measured from the authors' Gerbers
// (tests/data/hawkeye_board/board_numbers.json probes), relative to the ring's far edge / the
// patch edge, m: via centre offset (x from the ring centre, y beyond the far edge), diode lead,
// diode gap, hairpin reach, choke stub distance from the patch edge.
constexpr double kViaDx = 0.35e-3, kViaDy = 0.391e-3, kLead = 1.21e-3, kDiodeGap = 0.34e-3, kHairpin = 2.525e-3;
constexpr double kChokeOffset = 2.22e-3;

[[noreturn]] void bad(const std::string& pointer, const std::string& message) {
  throw InputError("", pointer, message);
}

std::string mm(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v * 1e3 << " mm";
  return os.str();
}

double polylineLength(const std::vector<Vec2>& c) {
  double L = 0.0;
  for (size_t k = 1; k < c.size(); ++k) L += (c[k] - c[k - 1]).norm();
  return L;
}

StripRect box(double x0, double y0, double x1, double y1) {
  return {{std::min(x0, x1), std::min(y0, y1)}, {std::max(x0, x1), std::max(y0, y1)}};
}

void pair2(ObjectReader& r, const std::string& key, double& a, double& b, Bounds bounds) {
  if (const Json* v = r.rawOptional(key)) {
    if (!v->is_array() || v->size() != 2) r.fail(key, "expected an array of two lengths [x, y]");
    a = ObjectReader::quantityValue((*v)[0], Quantity::Length, r.file(), jsonPointerChild(r.pointer(key), 0), bounds);
    b = ObjectReader::quantityValue((*v)[1], Quantity::Length, r.file(), jsonPointerChild(r.pointer(key), 1), bounds);
  }
}

}  // namespace

void parseVaaBoard(ObjectReader& r, VaaTagParams& p) {
  VaaBoardParams& b = p.board;
  if (auto ro = r.objectOptional("routing")) {
    const std::string style = ro->string("style", "perimeter");
    if (style == "hawkeye")
      p.routing = VaaRouting::Hawkeye;
    else if (style != "perimeter")
      ro->fail("style", "unknown routing style '" + style + "'; allowed: perimeter, hawkeye");
    pair2(*ro, "board", b.board_width, b.board_height, Bounds::positive());
    pair2(*ro, "array_centre", b.array_x, b.array_y, Bounds::nonNegative());
    pair2(*ro, "lane_pitch", b.lane_pitch_x, b.lane_pitch_y, Bounds::positive());
    b.lane_clearance = ro->quantity("lane_clearance", Quantity::Length, 0.0, Bounds::positive());
    pair2(*ro, "side_clearance", b.side_clearance_left, b.side_clearance_right, Bounds::positive());
    b.feed_stub = ro->quantity("feed_stub", Quantity::Length, 0.0, Bounds::positive());
    const std::string rule = ro->string("length_rule", "lambda_g");
    if (rule == "as_routed")
      b.pad_to_lambda_g = false;
    else if (rule != "lambda_g")
      ro->fail("length_rule", "unknown length rule '" + rule + "'; allowed: lambda_g, as_routed");
    ro->finish();
  }
  const bool hawkeye = p.routing == VaaRouting::Hawkeye;
  if (auto mo = r.objectOptional("modulators")) {
    if (!hawkeye) mo->failHere("modulators are drawn with routing.style \"hawkeye\" only");
    if (const Json* rows = mo->rawOptional("rows")) {
      if (!rows->is_array()) mo->fail("rows", "expected an array of row indices");
      for (size_t k = 0; k < rows->size(); ++k) {
        if (!(*rows)[k].is_number_integer() || (*rows)[k].get<int>() < 0 || (*rows)[k].get<int>() >= p.m)
          throw InputError(mo->file(), jsonPointerChild(mo->pointer("rows"), k),
                           "row index must be an integer in [0, m - 1]");
        b.modulator_rows.push_back((*rows)[k].get<int>());
      }
    }
    if (auto co = mo->objectOptional("coupler")) {
      pair2(*co, "size", b.coupler_width, b.coupler_height, Bounds::positive());
      b.coupler_series_width = co->quantity("series_width", Quantity::Length, b.coupler_series_width, Bounds::positive());
      pair2(*co, "offset", b.coupler_dx, b.coupler_dy, Bounds::nonNegative());
      co->finish();
    }
    if (auto vo = mo->objectOptional("via")) {
      b.via_drill = vo->quantity("drill", Quantity::Length, b.via_drill, Bounds::positive());
      b.via_pad = vo->quantity("pad", Quantity::Length, b.via_pad, Bounds::positive());
      vo->finish();
    }
    b.rf_choke = mo->boolean("rf_choke", b.rf_choke);
    mo->finish();
  }
  if (auto bo = r.objectOptional("bias")) {
    if (!hawkeye) bo->failHere("the bias network is drawn with routing.style \"hawkeye\" only");
    b.bias_line_width = bo->quantity("line_width", Quantity::Length, b.bias_line_width, Bounds::positive());
    b.bias_pad_size = bo->quantity("pad", Quantity::Length, b.bias_pad_size, Bounds::nonNegative());
    pair2(*bo, "pad_centre", b.bias_pad_x, b.bias_pad_y, Bounds::nonNegative());
    b.bias_pad_vias = static_cast<int>(bo->integer("pad_vias", b.bias_pad_vias, Bounds::closed(0, 64)));
    b.bias_pad_via_pitch = bo->quantity("pad_via_pitch", Quantity::Length, b.bias_pad_via_pitch, Bounds::positive());
    pair2(*bo, "bus_width", b.bias_bus_width, b.bias_bus_bottom, Bounds::positive());
    pair2(*bo, "corner", b.bias_corner_x, b.bias_corner_y, Bounds::nonNegative());
    bo->finish();
  }
}

void vaaHawkeyeLayout(VaaLayout& lay) {
  VaaTagParams& p = lay.params;
  VaaBoardParams& b = p.board;
  const int n = p.n, m = p.m;
  const double w = p.line_width, s = p.line_spacing, lg = p.lambda_g;
  const double L = p.patch_length, W = p.patch_width;  // x-fed: L along x, W along y
  if (!(b.lane_pitch_x > 0.0)) b.lane_pitch_x = w + s;
  if (!(b.lane_pitch_y > 0.0)) b.lane_pitch_y = w + s;
  if (!(b.lane_clearance > 0.0)) b.lane_clearance = s + 0.5 * w;
  if (!(b.side_clearance_left > 0.0)) b.side_clearance_left = 4.0 * w;
  if (!(b.side_clearance_right > 0.0)) b.side_clearance_right = 4.0 * w;
  if (!(b.feed_stub > 0.0)) b.feed_stub = 4.0 * w;
  if (b.lane_pitch_x < w + s * (1 - 1e-9) || b.lane_pitch_y < w + s * (1 - 1e-9))
    bad("/routing/lane_pitch", "lane pitch must be >= line_width + line_spacing = " + mm(w + s));
  auto C = [&](int i, int j) { return lay.elementCentre(i, j); };
  auto modulated = [&](int j) {
    return std::find(b.modulator_rows.begin(), b.modulator_rows.end(), j) != b.modulator_rows.end();
  };
  for (int j : b.modulator_rows)
    if (j != 0 && j != 2) bad("/modulators/rows", "the hawkeye routing places modulators in rows 0 and 2 only");
  // Modulator of element (i, j): ring centre, the port facing the patch row (A: to the patch,
  // B: to the pair line), the ring's far edge (diodes, bias).
  struct Mod {
    Vec2 rc, a, bport;
    double yFar = 0.0;
    int sg = 0;
  };
  auto mod = [&](int i, int j) {
    Mod q;
    q.sg = j < m / 2 ? -1 : +1;
    const Vec2 c = C(i, j);
    q.rc = c + Vec2(b.coupler_dx, q.sg * b.coupler_dy);
    const double yNear = q.rc.y() - q.sg * 0.5 * b.coupler_height;
    q.a = {q.rc.x() - 0.5 * b.coupler_width + 0.5 * b.coupler_series_width, yNear};
    q.bport = {q.rc.x() + 0.5 * b.coupler_width - 0.5 * b.coupler_series_width, yNear};
    q.yFar = q.rc.y() + q.sg * 0.5 * b.coupler_height;
    return q;
  };
  // Electrical path through a modulator: feed connector + one series and one shunt arm.
  const double couplerPath = (b.coupler_height - w) + (b.coupler_width - b.coupler_series_width);
  auto connector = [&](int i, int j) {
    const Mod q = mod(i, j);
    const Vec2 f = lay.feedPoint(i, j);
    return std::vector<Vec2>{f, {q.a.x(), f.y()}, q.a};
  };
  // Pairs: outer (i, 0) <-> (n-1-i, 3), nest o = n-1-i; inner (i, 1) <-> (n-1-i, 2), nest o = n-1-i.
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < n; ++i) lay.pairs.push_back(vaaCentrosymmetricPair(i, j, n, m, j == 0 ? -1 : +1));
  const double lpx = b.lane_pitch_x, lpy = b.lane_pitch_y, lc = b.lane_clearance;
  // Route of pair k with its side lane moved outward by `shift`; centreline from element (i0, j0)'s
  // port to (i1, j1)'s port, and the modulator path length it adds.
  auto route = [&](const VaaPair& q, double shift, double& modPath) {
    std::vector<Vec2> c;
    modPath = 0.0;
    const int o = n - 1 - q.i0;
    if (q.j0 == 0) {
      // (c, 3) top element, c = o; partner (n-1-c, 0) = (i0, 0).
      const Vec2 ft = lay.feedPoint(q.i1, 3);
      const double xr = C(q.i1, 3).x() + 0.5 * L + b.feed_stub;
      const double yT = C(0, 3).y() + 0.5 * W + lc + o * lpy;
      const double xL = C(0, 0).x() - 0.5 * L - b.side_clearance_left - o * lpx - shift;
      const double yB = C(0, 0).y() + 0.5 * W + lc + (n - 1 - o) * lpy;
      Vec2 end;
      if (modulated(0)) {
        end = mod(q.i0, 0).bport;
        modPath = polylineLength(connector(q.i0, 0)) + couplerPath;
      } else {
        end = lay.feedPoint(q.i0, 0);
      }
      c = {end, {end.x(), yB}, {xL, yB}, {xL, yT}, {xr, yT}, {xr, ft.y()}, ft};
      if (!modulated(0)) c.insert(c.begin() + 1, Vec2(C(q.i0, 0).x() + 0.5 * L + b.feed_stub, end.y()));
      if (!modulated(0)) c[2].x() = c[1].x();
    } else {
      const Vec2 f1 = lay.feedPoint(q.i0, 1);
      const double xr1 = C(q.i0, 1).x() + 0.5 * L + b.feed_stub;
      const double yM = C(0, 2).y() - 0.5 * W - lc - (n - 1 - o) * lpy;
      const double xR = C(n - 1, 1).x() + 0.5 * L + b.side_clearance_right + o * lpx + shift;
      const double yD = C(0, 1).y() - 0.5 * W - lc - o * lpy;
      Vec2 start;
      if (modulated(2)) {
        start = mod(q.i1, 2).bport;
        modPath = polylineLength(connector(q.i1, 2)) + couplerPath;
        c = {f1, {xr1, f1.y()}, {xr1, yD}, {xR, yD}, {xR, yM}, {start.x(), yM}, start};
      } else {
        const Vec2 f2 = lay.feedPoint(q.i1, 2);
        const double xr2 = C(q.i1, 2).x() + 0.5 * L + b.feed_stub;
        c = {f1, {xr1, f1.y()}, {xr1, yD}, {xR, yD}, {xR, yM}, {xr2, yM}, {xr2, f2.y()}, f2};
      }
    }
    return c;
  };
  // L_min from the unpadded routes, then each side (inside out) padded to L_min + k lambda_g.
  std::vector<double> base(lay.pairs.size());
  lay.shortest = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < lay.pairs.size(); ++k) {
    double mp = 0.0;
    base[k] = polylineLength(route(lay.pairs[k], 0.0, mp)) + mp;
    lay.shortest = std::min(lay.shortest, base[k]);
  }
  lay.lines.assign(lay.pairs.size(), {});
  lay.modulator_path.assign(lay.pairs.size(), 0.0);
  for (int side = 0; side < 2; ++side) {
    double acc = 0.0;
    for (int o = 0; o < n; ++o) {
      const size_t k = static_cast<size_t>(side * n + (n - 1 - o));
      VaaPair& q = lay.pairs[k];
      double mp = 0.0;
      const double routed = polylineLength(route(q, acc, mp)) + mp;
      q.routed_distance = routed;
      q.extra_lambda_g = std::max(0, static_cast<int>(std::ceil((routed - lay.shortest) / lg - 1e-9)));
      q.line_length = b.pad_to_lambda_g ? lay.shortest + q.extra_lambda_g * lg : routed;
      if (!b.pad_to_lambda_g) q.extra_lambda_g = static_cast<int>(std::lround((routed - lay.shortest) / lg));
      const double extra = q.line_length - routed;
      lay.lines[k].shift = acc + 0.5 * extra;
      lay.lines[k].centreline = route(q, lay.lines[k].shift, mp);
      lay.modulator_path[k] = mp;
      acc = lay.lines[k].shift;
    }
  }
  double longest = 0.0;
  for (const auto& q : lay.pairs) longest = std::max(longest, q.line_length);
  if (longest - lay.shortest > p.max_spread_lambda_g * lg * (1 + 1e-12))
    bad("/max_spread_lambda_g", "the longest line exceeds the shortest by " + mm(longest - lay.shortest) +
                                    ", more than max_spread_lambda_g lambda_g = " + mm(p.max_spread_lambda_g * lg));
  // Outline.
  Eigen::AlignedBox2d cu;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i)
      for (const StripRect& r : vaaPatchRects(lay, i, j)) cu.extend(r.lo), cu.extend(r.hi);
  for (const auto& line : lay.lines)
    for (const StripRect& r : stripRects(line.centreline, w)) cu.extend(r.lo), cu.extend(r.hi);
  if (b.board_width > 0.0) {
    const Vec2 size(b.board_width, b.board_height);
    const Vec2 at = b.array_x >= 0.0 ? Vec2(b.array_x, b.array_y) : Vec2(0.5 * size);
    lay.board_lo = -at;
    lay.board_hi = lay.board_lo + size;
  } else {
    lay.board_lo = cu.min() - Vec2(p.margin, p.margin);
    lay.board_hi = cu.max() + Vec2(p.margin, p.margin);
  }
  const Vec2 lo = lay.board_lo, hi = lay.board_hi;
  // Modulator network and bias copper.
  auto& net = lay.network;
  const double bw = b.bias_line_width;
  const double frameY = modulated(2) ? mod(0, 2).yFar + 5.1e-3 : hi.y();
  const double busTop = lo.y() + b.bias_bus_bottom;
  const bool any = !b.modulator_rows.empty();
  for (int j : b.modulator_rows)
    for (int i = 0; i < n; ++i) {
      const Mod q = mod(i, j);
      const double x0 = q.rc.x() - 0.5 * b.coupler_width, x1 = q.rc.x() + 0.5 * b.coupler_width;
      const double y0 = q.rc.y() - 0.5 * b.coupler_height, y1 = q.rc.y() + 0.5 * b.coupler_height;
      net.push_back(box(x0, y0, x0 + b.coupler_series_width, y1));  // series arms (35 ohm)
      net.push_back(box(x1 - b.coupler_series_width, y0, x1, y1));
      net.push_back(box(x0, y0, x1, y0 + w));  // shunt arms (50 ohm)
      net.push_back(box(x0, y1 - w, x1, y1));
      // Segments overlapping in the bend square (stripPieceRects): the solid union refuses
      // boxes that meet along an edge only.
      for (const StripRect& r : stripPieceRects(connector(i, j), w, 0.0)) net.push_back(r);
      const double yTo = q.sg > 0 ? frameY : busTop;
      // Reflective network at each far corner of the ring: a lead, the PIN diode's gap, and a
      // hairpin back to a via to the ground (the diode's return); all bias_line_width wide.
      for (int side = -1; side <= 1; side += 2) {
        const double xd = side < 0 ? q.a.x() : q.bport.x();
        const Vec2 via(q.rc.x() + side * kViaDx, q.yFar + q.sg * kViaDy);
        auto y = [&](double d) { return q.yFar + q.sg * d; };
        net.push_back(box(xd - 0.5 * bw, y(0.0), xd + 0.5 * bw, y(kLead)));                 // lead
        net.push_back(box(xd - 0.5 * bw, y(kLead + kDiodeGap), xd + 0.5 * bw, y(kHairpin)));  // outer leg
        net.push_back(box(std::min(xd, via.x()) - 0.5 * bw, y(kHairpin - bw), std::max(xd, via.x()) + 0.5 * bw,
                          y(kHairpin)));                                                     // bar
        net.push_back(box(via.x() - 0.5 * bw, via.y(), via.x() + 0.5 * bw, y(kHairpin)));    // inner leg
        lay.vias.push_back({via, b.via_drill, b.via_pad});
        net.push_back(box(via.x() - 0.5 * b.via_pad, via.y() - 0.5 * b.via_pad, via.x() + 0.5 * b.via_pad,
                          via.y() + 0.5 * b.via_pad));
      }
      // Patch bias line (its DC return) from the patch's non-radiating edge.
      const Vec2 c = C(i, j);
      const double xb = c.x() - 0.122e-3;
      net.push_back(box(xb - 0.5 * bw, c.y() + q.sg * 0.5 * W, xb + 0.5 * bw, yTo));
      // RF choke on it: a lambda_g / 4 open stub (line_width wide) toward -x (Hawkeye Sec. 3.2).
      if (b.rf_choke) {
        const double ys = c.y() + q.sg * (0.5 * W + kChokeOffset);
        net.push_back(box(xb - 0.5 * bw - 0.25 * lg, ys - 0.5 * w, xb + 0.5 * bw, ys + 0.5 * w));
      }
    }
  if (any) {
    const double xFrame = C(0, 0).x() - 0.122e-3 - 0.5 * bw;
    net.push_back(box(xFrame, lo.y(), hi.x(), busTop));                          // bottom bus
    net.push_back(box(hi.x() - b.bias_bus_width, lo.y(), hi.x(), frameY + 0.5 * bw));  // right bus
    net.push_back(box(xFrame, frameY - 0.5 * bw, hi.x(), frameY + 0.5 * bw));    // frame line
    if (b.bias_corner_x > 0.0 && b.bias_corner_y > 0.0)
      net.push_back(box(hi.x() - b.bias_corner_x, lo.y(), hi.x(), lo.y() + b.bias_corner_y));
    if (b.bias_pad_size > 0.0) {
      const Vec2 pc = b.bias_pad_x >= 0.0 ? lo + Vec2(b.bias_pad_x, b.bias_pad_y)
                                          : Vec2(hi.x() - 5.575e-3, lo.y() + 9.0e-3);
      const double h = 0.5 * b.bias_pad_size;
      net.push_back(box(pc.x() - h, pc.y() - h, pc.x() + h, pc.y() + h));
      for (int v = 0; v < b.bias_pad_vias; ++v)
        lay.vias.push_back({Vec2(pc.x() + (v - 0.5 * (b.bias_pad_vias - 1)) * b.bias_pad_via_pitch,
                                 pc.y() + h - 0.276e-3),
                            b.via_drill, b.via_pad});
    }
  }
  // Everything inside the outline.
  Eigen::AlignedBox2d all = cu;
  for (const StripRect& r : net) all.extend(r.lo), all.extend(r.hi);
  if ((all.min() - lo).minCoeff() < -1e-9 || (hi - all.max()).minCoeff() < -1e-9)
    bad("/routing/board", "the copper (" + mm(all.sizes().x()) + " x " + mm(all.sizes().y()) +
                              ") does not fit the board outline; enlarge routing.board or move routing.array_centre");
  for (const VaaVia& v : lay.vias)
    if (!(v.pad > v.drill)) bad("/modulators/via", "via pad must be larger than the drill");
}

}  // namespace tagforge::geometry
