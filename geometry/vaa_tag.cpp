// Planar Van Atta array tag (Hawkeye, MobiSys '23): n x m inset-fed patches on a grounded
// substrate; centrosymmetric pairs (i, j) <-> (n-1-i, m-1-j) joined by microstrip lines whose
// lengths are L_min + k lambda_g. Formulas, references and the routing scheme: docs/geometry-vaa.md.
//
// | key                    | unit   | default                                        | valid range                  |
// |------------------------|--------|------------------------------------------------|------------------------------|
// | frequency              | Hz     | 24.125 GHz                                     | [1 GHz, 300 GHz]             |
// | n                      | -      | 4 (columns, along x)                           | [1, 32]                      |
// | m                      | -      | 4 (rows, along y)                              | [2, 32], even (n*m odd: no)  |
// | substrate.permittivity | -      | 3.55 (RO4003C design Dk)                       | (1, 30]                      |
// | substrate.thickness    | m      | 0.508 mm                                       | (0, lambda0/10]              |
// | substrate.loss_tangent | -      | 0.0027                                         | [0, 0.1]                     |
// | substrate.density      | kg/m^3 | 1790                                           | (0, 30000]                   |
// | substrate.material     | -      | "RO4003C"                                      | any name                     |
// | line_impedance         | ohm    | 50 (bare number)                               | [10, 200]                    |
// | line_width             | m      | Hammerstad-Wheeler width for line_impedance    | (0, patch width - 2 gap)     |
// | line_spacing           | m      | substrate thickness h                          | > 0                          |
// | lambda_g               | m      | c / (f sqrt(eps_eff(line_width)))              | > 0                          |
// | max_spread_lambda_g    | -      | 9                                              | [0, 1000]                    |
// | pitch                  | m      | [lambda0/2, max(lambda0/2, routing minimum)]   | L or [Lx, Ly]; see below     |
// | patch.width            | m      | c/(2f) sqrt(2/(er+1))            (along x)     | > notch width                |
// | patch.length           | m      | c/(2f sqrt(eps_eff)) - 2 dL      (along y)     | > 0                          |
// | patch.inset_rule       | -      | "matin_sayeed"                                 | "matin_sayeed", "cos2"       |
// | patch.inset_depth      | m      | from inset_rule                                | [0, patch.length)            |
// | patch.inset_gap        | m      | line_width / 4                                 | > 0                          |
// | copper_thickness       | m      | 35 um                                          | (0, 1 mm]                    |
// | copper_density         | kg/m^3 | 8960                                           | (0, 30000]                   |
// | margin                 | m      | 6 h (ground beyond the outermost copper)       | >= 0                         |
// | feed_edge              | -      | "-y" (y-polarised)                             | "-y", "+x" (x-pol.; hawkeye) |
// | mitre                  | -      | false (square bends in the Gerber)             | bool (Douville-James mitre)  |
// | routing.style          | -      | "perimeter" (below)                            | "perimeter", "hawkeye"       |
// | routing.*, modulators.*, bias.* | m / - | see geometry/vaa_board.cpp (Hawkeye's board)  | hawkeye routing only         |
//
// pitch: x needs pitch_x >= patch.width + line_spacing; y needs
// pitch_y >= patch.length + n (line_width + line_spacing) + line_spacing (the n traces of a row
// run in the gap below it). The routing, the meanders and the error cases are in the docs.
#include "geometry/vaa_tag.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/units.h"

namespace tagforge::geometry {
namespace {

using Vec2 = Eigen::Vector2d;

using Rect = StripRect;

std::string mm(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v * 1e3 << " mm";
  return os.str();
}

[[noreturn]] void bad(const std::string& pointer, const std::string& message) {
  throw InputError("", pointer, message);
}

}  // namespace

std::vector<Rect> stripRects(const std::vector<Vec2>& c, double w) {
  std::vector<Rect> out;
  const size_t segs = c.size() - 1;
  for (size_t k = 0; k < segs; ++k) {
    const Vec2 a = c[k], b = c[k + 1];
    const double len = (b - a).norm();
    TF_CHECK_GT(len, 0.0);
    const Vec2 dir = (b - a) / len;
    TF_CHECK(dir.x() == 0.0 || dir.y() == 0.0);
    const double t0 = k > 0 ? 0.5 * w : 0.0;
    const double t1 = k + 1 < segs ? 0.5 * w : 0.0;
    if (len - t0 - t1 <= 1e-12 * w) continue;
    const Vec2 s0 = a + dir * t0, s1 = b - dir * t1;
    Rect r;
    if (dir.y() == 0.0) {
      r.lo = Vec2(std::min(s0.x(), s1.x()), s0.y() - 0.5 * w);
      r.hi = Vec2(std::max(s0.x(), s1.x()), s0.y() + 0.5 * w);
    } else {
      r.lo = Vec2(s0.x() - 0.5 * w, std::min(s0.y(), s1.y()));
      r.hi = Vec2(s0.x() + 0.5 * w, std::max(s0.y(), s1.y()));
    }
    out.push_back(r);
  }
  for (size_t k = 1; k < segs; ++k) out.push_back({c[k] - Vec2(0.5 * w, 0.5 * w), c[k] + Vec2(0.5 * w, 0.5 * w)});
  return out;
}

std::vector<Rect> stripPieceRects(const std::vector<Vec2>& c, double w, double intoPatch) {
  std::vector<Rect> out;
  const size_t segs = c.size() - 1;
  for (size_t k = 0; k < segs; ++k) {
    const Vec2 a = c[k], b = c[k + 1];
    const Vec2 dir = (b - a) / (b - a).norm();
    const Vec2 s0 = a - dir * (k > 0 ? 0.5 * w : intoPatch);
    const Vec2 s1 = b + dir * (k + 1 < segs ? 0.5 * w : intoPatch);
    const Vec2 half = dir.y() == 0.0 ? Vec2(0.0, 0.5 * w) : Vec2(0.5 * w, 0.0);
    out.push_back({s0.cwiseMin(s1) - half, s0.cwiseMax(s1) + half});
  }
  return out;
}

namespace {

// The patch outline as convex pieces (counter-clockwise about +z): the body above the notch
// (with vertices where the notch and the line meet it, so the mesh is conforming) and the two
// feet beside the notch.
std::vector<std::vector<Vec2>> patchPolygons(const VaaLayout& lay, int i, int j) {
  const VaaTagParams& p = lay.params;
  const Vec2 c = lay.elementCentre(i, j);
  if (p.feed_x) {
    // The -y-fed outline turned +90 deg about the centre: -y -> +x (counter-clockwise order kept).
    VaaLayout local = lay;
    local.params.feed_x = false;
    auto out = patchPolygons(local, i, j);
    for (auto& poly : out)
      for (Vec2& v : poly) v = c + Vec2(-(v - c).y(), (v - c).x());
    return out;
  }
  const double xl = c.x() - 0.5 * p.patch_width, xr = c.x() + 0.5 * p.patch_width;
  const double yb = c.y() - 0.5 * p.patch_length, yt = c.y() + 0.5 * p.patch_length;
  const double yn = lay.feedPoint(i, j).y();
  const double wl = c.x() - 0.5 * p.line_width, wr = c.x() + 0.5 * p.line_width;
  const double gl = wl - p.inset_gap, gr = wr + p.inset_gap;
  std::vector<std::vector<Vec2>> out;
  if (p.inset_depth > 0.0) {
    out.push_back({{xl, yt}, {xl, yn}, {gl, yn}, {wl, yn}, {wr, yn}, {gr, yn}, {xr, yn}, {xr, yt}});
    out.push_back({{xl, yb}, {gl, yb}, {gl, yn}, {xl, yn}});
    out.push_back({{gr, yb}, {xr, yb}, {xr, yn}, {gr, yn}});
  } else {
    out.push_back({{xl, yt}, {xl, yb}, {wl, yb}, {wr, yb}, {xr, yb}, {xr, yt}});
  }
  return out;
}

std::string patchName(int i, int j) { return "patch/" + std::to_string(i) + "," + std::to_string(j); }
std::string lineName(size_t k) { return "line/" + std::to_string(k); }

double routingPitchY(const VaaTagParams& p) {
  return p.patch_length + p.n * (p.line_width + p.line_spacing) + p.line_spacing;
}

void validateHawkeye(const VaaTagParams& p) {
  if (!p.feed_x) bad("/feed_edge", "routing \"hawkeye\" needs feed_edge \"+x\" (its lines leave every patch along +x)");
  if (p.m != 4 || p.n < 1) bad("/m", "routing \"hawkeye\" is defined for m = 4 rows (got " + std::to_string(p.m) + ")");
  if (p.pitch_x < p.patch_length + p.line_spacing)
    bad("/pitch", "pitch along x " + mm(p.pitch_x) + " leaves less than line_spacing between the x-fed patches (length " +
                      mm(p.patch_length) + " along x)");
  if (p.pitch_y < p.patch_width + p.line_spacing)
    bad("/pitch", "pitch along y " + mm(p.pitch_y) + " leaves less than line_spacing between the x-fed patches (width " +
                      mm(p.patch_width) + " along y)");
}

void validate(const VaaTagParams& p) {
  if (p.n < 1 || p.n > 32) bad("/n", "n = " + std::to_string(p.n) + " out of range: must be in [1, 32]");
  if (p.m < 1 || p.m > 32) bad("/m", "m = " + std::to_string(p.m) + " out of range: must be in [2, 32]");
  if ((p.n * p.m) % 2 == 1)
    bad("/m", "n*m = " + std::to_string(p.n * p.m) +
                  " is odd: the centre element would pair with itself and cannot take part in the "
                  "Van Atta array; make n or m even");
  if (p.m % 2 == 1)
    bad("/m", "m = " + std::to_string(p.m) +
                  " is odd: rows pair across the horizontal midline, so m must be even; for an odd "
                  "number of rows swap n and m and rotate the tag by 90 deg with \"transform\"");
  const double lambda0 = kSpeedOfLight / p.frequency;
  if (!(p.substrate_thickness > 0.0) || p.substrate_thickness > 0.1 * lambda0)
    bad("/substrate/thickness", "thickness " + mm(p.substrate_thickness) +
                                    " outside the thin-substrate range of the patch formulas: must be in (0, " +
                                    mm(0.1 * lambda0) + "] (lambda0/10)");
  if (!(p.patch_width > 0.0)) bad("/patch/width", "patch width must be > 0");
  if (!(p.patch_length > 0.0)) bad("/patch/length", "patch length must be > 0");
  if (!(p.line_width > 0.0)) bad("/line_width", "line width must be > 0");
  if (!(p.line_spacing > 0.0)) bad("/line_spacing", "line spacing must be > 0");
  if (!(p.lambda_g > 0.0)) bad("/lambda_g", "lambda_g must be > 0");
  if (!(p.inset_gap > 0.0)) bad("/patch/inset_gap", "inset gap must be > 0");
  if (!(p.copper_thickness > 0.0)) bad("/copper_thickness", "copper thickness must be > 0");
  if (p.margin < 0.0) bad("/margin", "margin must be >= 0");
  if (p.inset_depth < 0.0 || p.inset_depth >= p.patch_length)
    bad("/patch/inset_depth", "inset depth " + mm(p.inset_depth) + " must be in [0, patch length " +
                                  mm(p.patch_length) + "): an inset cannot be deeper than the patch");
  const double notch = p.line_width + 2.0 * p.inset_gap;
  if (p.inset_depth > 0.0 ? notch >= p.patch_width : p.line_width >= p.patch_width)
    bad("/patch/inset_gap", "notch width line_width + 2 inset_gap = " + mm(notch) +
                                " must be smaller than the patch width " + mm(p.patch_width));
  if (p.routing == VaaRouting::Hawkeye) return validateHawkeye(p);
  if (p.feed_x) bad("/feed_edge", "feed_edge \"+x\" needs routing \"hawkeye\"; the perimeter routing feeds on -y");
  if (p.pitch_x <= p.patch_width)
    bad("/pitch", "pitch along x " + mm(p.pitch_x) + " makes patches of width " + mm(p.patch_width) +
                      " overlap: need >= " + mm(p.patch_width + p.line_spacing) + " (width + line_spacing)");
  if (p.pitch_x < p.patch_width + p.line_spacing * (1.0 - 1e-12))
    bad("/pitch", "pitch along x " + mm(p.pitch_x) + " leaves less than line_spacing between patches: need >= " +
                      mm(p.patch_width + p.line_spacing) + " (width + line_spacing)");
  if (p.pitch_y <= p.patch_length)
    bad("/pitch", "pitch along y " + mm(p.pitch_y) + " makes patches of length " + mm(p.patch_length) +
                      " overlap: need >= " + mm(routingPitchY(p)));
  if (p.pitch_y < routingPitchY(p) * (1.0 - 1e-12))
    bad("/pitch", "pitch along y " + mm(p.pitch_y) + " is too small for the " + std::to_string(p.n) +
                      " traces that run in the gap below each row: need >= " + mm(routingPitchY(p)) +
                      " (patch length + n (line_width + line_spacing) + line_spacing)");
  if (p.max_spread_lambda_g < 0.0) bad("/max_spread_lambda_g", "max_spread_lambda_g must be >= 0");
}

}  // namespace

// ---------------------------------------------------------------- closed forms

double microstripEpsEff(double w, double er, double h) {
  const double u = w / h;
  double e = 0.5 * (er + 1.0) + 0.5 * (er - 1.0) / std::sqrt(1.0 + 12.0 / u);
  if (u < 1.0) e += 0.5 * (er - 1.0) * 0.04 * (1.0 - u) * (1.0 - u);
  return e;
}

PatchDimensions patchTransmissionLine(double f, double er, double h, double width) {
  PatchDimensions d;
  d.width = width > 0.0 ? width : kSpeedOfLight / (2.0 * f) * std::sqrt(2.0 / (er + 1.0));
  const double u = d.width / h;
  d.eps_eff = 0.5 * (er + 1.0) + 0.5 * (er - 1.0) / std::sqrt(1.0 + 12.0 / u);
  d.delta_l = 0.412 * h * (d.eps_eff + 0.3) * (u + 0.264) / ((d.eps_eff - 0.258) * (u + 0.8));
  d.length = kSpeedOfLight / (2.0 * f * std::sqrt(d.eps_eff)) - 2.0 * d.delta_l;
  return d;
}

double microstripWidth(double z0, double er, double h) {
  const double a = z0 / 60.0 * std::sqrt(0.5 * (er + 1.0)) + (er - 1.0) / (er + 1.0) * (0.23 + 0.11 / er);
  double u = 8.0 * std::exp(a) / (std::exp(2.0 * a) - 2.0);
  if (!(u < 2.0) || !(u > 0.0)) {
    const double b = 377.0 * kPi / (2.0 * z0 * std::sqrt(er));
    u = 2.0 / kPi *
        (b - 1.0 - std::log(2.0 * b - 1.0) + (er - 1.0) / (2.0 * er) * (std::log(b - 1.0) + 0.39 - 0.61 / er));
  }
  return u * h;
}

double guidedWavelength(double f, double w, double er, double h) {
  return kSpeedOfLight / (f * std::sqrt(microstripEpsEff(w, er, h)));
}

SlotConductance patchSlotConductance(double f, double width, double length) {
  const double k0 = 2.0 * kPi * f / kSpeedOfLight;
  const int steps = 4000;  // midpoint rule; theta = pi/2 is never a node
  const double dt = kPi / steps;
  double i1 = 0.0, i12 = 0.0;
  for (int s = 0; s < steps; ++s) {
    const double t = (s + 0.5) * dt;
    const double ct = std::cos(t), st = std::sin(t);
    const double x = 0.5 * k0 * width * ct;
    const double q = std::abs(ct) > 1e-12 ? std::sin(x) / ct : 0.5 * k0 * width;
    const double g = q * q * st * st * st;
    i1 += g;
    i12 += g * std::cyl_bessel_j(0.0, k0 * length * st);
  }
  SlotConductance c;
  c.g1 = i1 * dt / (120.0 * kPi * kPi);
  c.g12 = i12 * dt / (120.0 * kPi * kPi);
  return c;
}

double insetDepthMatinSayeed(double er, double length) {
  const double poly = 0.001699 * std::pow(er, 7) + 0.13761 * std::pow(er, 6) - 6.1783 * std::pow(er, 5) +
                      93.187 * std::pow(er, 4) - 682.69 * std::pow(er, 3) + 2561.9 * er * er - 4043.0 * er + 6697.0;
  return 1e-4 * poly * 0.5 * length;
}

double insetDepthCos2(double f, double width, double length, double z0) {
  const SlotConductance c = patchSlotConductance(f, width, length);
  const double r0 = 1.0 / (2.0 * (c.g1 + c.g12));
  if (!(r0 >= z0)) return std::numeric_limits<double>::quiet_NaN();
  return length / kPi * std::acos(std::sqrt(z0 / r0));
}

// ---------------------------------------------------------------- parameters

VaaTagParams vaaCompleted(const VaaTagParams& in) {
  VaaTagParams p = in;
  const double f = p.frequency, er = p.permittivity, h = p.substrate_thickness;
  const double lambda0 = kSpeedOfLight / f;
  if (!(p.patch_width > 0.0) || !(p.patch_length > 0.0)) {
    const PatchDimensions d = patchTransmissionLine(f, er, h, p.patch_width > 0.0 ? p.patch_width : 0.0);
    if (!(p.patch_width > 0.0)) p.patch_width = d.width;
    if (!(p.patch_length > 0.0)) p.patch_length = d.length;
  }
  if (!(p.line_width > 0.0)) p.line_width = microstripWidth(p.line_impedance, er, h);
  if (!(p.lambda_g > 0.0)) p.lambda_g = guidedWavelength(f, p.line_width, er, h);
  if (!(p.line_spacing > 0.0)) p.line_spacing = h;
  if (!(p.inset_gap > 0.0)) p.inset_gap = 0.25 * p.line_width;
  if (p.margin < 0.0) p.margin = 6.0 * h;
  if (p.inset_depth < 0.0) {
    if (p.inset_rule == VaaInsetRule::MatinSayeed) {
      if (er < 2.0 || er > 10.0)
        bad("/patch/inset_rule", "the matin_sayeed inset rule is a fit for 2 <= permittivity <= 10 (got " +
                                     std::to_string(er) + "): use \"cos2\" or give patch.inset_depth");
      if (std::abs(p.line_impedance - 50.0) > 1e-9)
        bad("/patch/inset_rule", "the matin_sayeed inset rule matches 50 ohm only (line_impedance is " +
                                     std::to_string(p.line_impedance) + "): use \"cos2\" or give patch.inset_depth");
      p.inset_depth = insetDepthMatinSayeed(er, p.patch_length);
    } else {
      p.inset_depth = insetDepthCos2(f, p.patch_width, p.patch_length, p.line_impedance);
      if (!std::isfinite(p.inset_depth))
        bad("/patch/inset_rule",
            "the patch edge resistance is below line_impedance: no inset depth matches; "
            "give patch.inset_depth or change the patch width");
    }
  }
  if (!(p.pitch_x > 0.0)) p.pitch_x = std::max(0.5 * lambda0, p.patch_width + p.line_spacing);
  if (!(p.pitch_y > 0.0)) p.pitch_y = std::max(0.5 * lambda0, routingPitchY(p));
  return p;
}

void parsePitchXY(ObjectReader& r, double& x, double& y) {
  if (const Json* pitch = r.rawOptional("pitch")) {
    if (pitch->is_array()) {
      if (pitch->size() != 2)
        r.fail("pitch",
               "expected a length or an array of two lengths [x, y], got an array of " + std::to_string(pitch->size()));
      x = ObjectReader::quantityValue((*pitch)[0], Quantity::Length, r.file(),
                              jsonPointerChild(r.pointer("pitch"), 0), Bounds::positive());
      y = ObjectReader::quantityValue((*pitch)[1], Quantity::Length, r.file(),
                              jsonPointerChild(r.pointer("pitch"), 1), Bounds::positive());
    } else {
      x = y = ObjectReader::quantityValue(*pitch, Quantity::Length, r.file(), r.pointer("pitch"), Bounds::positive());
    }
  }
}

VaaTagParams parseVaaTag(ObjectReader& r) {
  VaaTagParams p;
  p.frequency = r.quantity("frequency", Quantity::Frequency, p.frequency, Bounds::closed(1e9, 300e9));
  p.n = static_cast<int>(r.integer("n", p.n, Bounds::closed(1, 32)));
  p.m = static_cast<int>(r.integer("m", p.m, Bounds::closed(1, 32)));
  if (auto s = r.objectOptional("substrate")) {
    p.permittivity =
        s->quantity("permittivity", Quantity::Dimensionless, p.permittivity, Bounds{1.0, 30.0, true, false});
    p.substrate_thickness = s->quantity("thickness", Quantity::Length, p.substrate_thickness, Bounds::positive());
    p.loss_tangent = s->quantity("loss_tangent", Quantity::Dimensionless, p.loss_tangent, Bounds::closed(0.0, 0.1));
    p.substrate_density =
        s->quantity("density", Quantity::Density, p.substrate_density, Bounds{0.0, 30000.0, true, false});
    p.substrate_material = s->string("material", p.substrate_material);
    s->finish();
  }
  p.line_impedance =
      r.quantity("line_impedance", Quantity::Dimensionless, p.line_impedance, Bounds::closed(10.0, 200.0));
  p.line_width = r.quantity("line_width", Quantity::Length, 0.0, Bounds::positive());
  p.line_spacing = r.quantity("line_spacing", Quantity::Length, 0.0, Bounds::positive());
  p.lambda_g = r.quantity("lambda_g", Quantity::Length, 0.0, Bounds::positive());
  p.max_spread_lambda_g =
      r.quantity("max_spread_lambda_g", Quantity::Dimensionless, p.max_spread_lambda_g, Bounds::closed(0.0, 1000.0));
  parsePitchXY(r, p.pitch_x, p.pitch_y);
  if (auto pr = r.objectOptional("patch")) {
    p.patch_width = pr->quantity("width", Quantity::Length, 0.0, Bounds::positive());
    p.patch_length = pr->quantity("length", Quantity::Length, 0.0, Bounds::positive());
    const std::string rule = pr->string("inset_rule", "matin_sayeed");
    if (rule == "matin_sayeed")
      p.inset_rule = VaaInsetRule::MatinSayeed;
    else if (rule == "cos2")
      p.inset_rule = VaaInsetRule::Cos2;
    else
      pr->fail("inset_rule", "unknown inset rule '" + rule + "'; allowed: matin_sayeed, cos2");
    p.inset_depth = pr->quantity("inset_depth", Quantity::Length, -1.0, Bounds::nonNegative());
    if (pr->has("inset_depth") && pr->has("inset_rule"))
      pr->fail("inset_rule", "give either inset_depth or inset_rule, not both");
    p.inset_gap = pr->quantity("inset_gap", Quantity::Length, 0.0, Bounds::positive());
    pr->finish();
  }
  p.copper_thickness =
      r.quantity("copper_thickness", Quantity::Length, p.copper_thickness, Bounds{0.0, 1e-3, true, false});
  p.copper_density =
      r.quantity("copper_density", Quantity::Density, p.copper_density, Bounds{0.0, 30000.0, true, false});
  p.margin = r.quantity("margin", Quantity::Length, -1.0, Bounds::nonNegative());
  const std::string edge = r.string("feed_edge", "-y");
  if (edge == "+x")
    p.feed_x = true;
  else if (edge != "-y")
    r.fail("feed_edge", "unknown feed edge '" + edge + "'; allowed: \"-y\" (y-polarised), \"+x\" (x-polarised)");
  p.mitre = r.boolean("mitre", false);
  parseVaaBoard(r, p);
  r.finish();
  // Completion, consistency and routing checks report their pointer relative to this object.
  // Returns the completed parameters, so the spec carries the numbers actually used.
  try {
    return vaaLayout(p).params;
  } catch (const InputError& e) {
    throw InputError(r.file(), r.pointer() + e.pointer(), e.message());
  }
}

// ---------------------------------------------------------------- layout and routing

Vec2 VaaLayout::elementCentre(int i, int j) const {
  return {(i - 0.5 * (params.n - 1)) * params.pitch_x, (j - 0.5 * (params.m - 1)) * params.pitch_y};
}

Vec2 VaaLayout::feedPoint(int i, int j) const {
  const Vec2 c = elementCentre(i, j);
  if (params.feed_x) return {c.x() + 0.5 * params.patch_length - params.inset_depth, c.y()};
  return {c.x(), (c.y() - 0.5 * params.patch_length) + params.inset_depth};
}

VaaLayout vaaLayout(const VaaTagParams& in) {
  VaaLayout lay;
  lay.params = vaaCompleted(in);
  const VaaTagParams& p = lay.params;
  validate(p);
  if (p.routing == VaaRouting::Hawkeye) {
    vaaHawkeyeLayout(lay);
    return lay;
  }
  const int n = p.n, m = p.m, half = m / 2;
  const double w = p.line_width, s = p.line_spacing, T = w + s, lg = p.lambda_g;
  // Track t of the routing gap below row `row` (t = 0 next to the row).
  auto trackY = [&](int row, int t) {
    return lay.elementCentre(0, row).y() - 0.5 * p.patch_length - s - 0.5 * w - t * T;
  };
  for (int j = 0; j < half; ++j)
    for (int i = 0; i < n; ++i)  // innermost row pair right, then alternating
      lay.pairs.push_back(vaaCentrosymmetricPair(i, j, n, m, (half - 1 - j) % 2 == 0 ? +1 : -1));
  auto trackBottom = [&](const VaaPair& q) { return q.side > 0 ? n - 1 - q.i0 : q.i0; };
  auto trackTop = [&](const VaaPair& q) { return q.side > 0 ? q.i0 : n - 1 - q.i0; };
  const double u0 = lay.elementCentre(n - 1, 0).x() + 0.5 * p.patch_width + s + 0.5 * w;
  auto routed = [&](const VaaPair& q, double u) {
    const double x = q.side * u;
    const double yb = trackY(q.j0, trackBottom(q)), yt = trackY(q.j1, trackTop(q));
    return (lay.feedPoint(q.i0, q.j0).y() - yb) + std::abs(x - lay.elementCentre(q.i0, q.j0).x()) + (yt - yb) +
           std::abs(x - lay.elementCentre(q.i1, q.j1).x()) + (lay.feedPoint(q.i1, q.j1).y() - yt);
  };
  // Lanes of each perimeter, inside out: inner rows first, then by the track in the row's gap.
  std::vector<std::vector<size_t>> lanes(2);
  for (size_t k = 0; k < lay.pairs.size(); ++k) lanes[lay.pairs[k].side > 0 ? 0 : 1].push_back(k);
  for (auto& lane : lanes)
    std::sort(lane.begin(), lane.end(), [&](size_t a, size_t b) {
      const VaaPair &qa = lay.pairs[a], &qb = lay.pairs[b];
      if (qa.j0 != qb.j0) return qa.j0 > qb.j0;
      return trackBottom(qa) < trackBottom(qb);
    });
  lay.shortest = std::numeric_limits<double>::infinity();
  for (const auto& lane : lanes)
    if (!lane.empty()) lay.shortest = std::min(lay.shortest, routed(lay.pairs[lane.front()], u0));
  lay.lines.resize(lay.pairs.size());
  for (const auto& lane : lanes) {
    double u = u0;
    for (size_t k : lane) {
      VaaPair& q = lay.pairs[k];
      VaaLine& line = lay.lines[k];
      q.routed_distance = routed(q, u);
      const double waves = (q.routed_distance - lay.shortest) / lg;
      q.extra_lambda_g = std::max(0, static_cast<int>(std::ceil(waves - 1e-9)));
      q.line_length = lay.shortest + q.extra_lambda_g * lg;
      const double extra = std::max(0.0, q.line_length - q.routed_distance);
      const double yb = trackY(q.j0, trackBottom(q)), yt = trackY(q.j1, trackTop(q));
      // Meander: N teeth of height T, T apart, on the perimeter run, each adding 2a; fall back
      // to shifting the run outward by extra/2 when the extra is too short for a tooth of
      // amplitude >= T or the run too short for one tooth.
      const double zone = (yt - yb) - 2.0 * T;
      const int maxTeeth = zone >= T ? static_cast<int>(std::floor((zone / T + 1.0) / 2.0 + 1e-12)) : 0;
      const int teeth = std::min(maxTeeth, static_cast<int>(std::floor(extra / (2.0 * T))));
      if (teeth >= 1) {
        line.teeth = teeth;
        line.amplitude = extra / (2.0 * teeth);
      } else {
        line.shift = 0.5 * extra;
      }
      const double uLine = u + line.shift;
      const double x = q.side * uLine, xa = q.side * (uLine + line.amplitude);
      const Vec2 f0 = lay.feedPoint(q.i0, q.j0), f1 = lay.feedPoint(q.i1, q.j1);
      auto& c = line.centreline;
      c = {f0, {f0.x(), yb}, {x, yb}};
      const double y0 = yb + T + 0.5 * (zone - (2 * teeth - 1) * T);
      for (int t = 0; t < teeth; ++t) {
        const double y1 = y0 + 2.0 * t * T;
        c.insert(c.end(), {{x, y1}, {xa, y1}, {xa, y1 + T}, {x, y1 + T}});
      }
      c.insert(c.end(), {{x, yt}, {f1.x(), yt}, f1});
      u = uLine + line.amplitude + T;
    }
  }
  double longest = 0.0;
  for (const auto& q : lay.pairs) longest = std::max(longest, q.line_length);
  const double spread = longest - lay.shortest;
  if (spread > p.max_spread_lambda_g * lg * (1.0 + 1e-12)) {
    std::ostringstream os;
    os << "the longest line exceeds the shortest by " << std::lround(spread / lg) << " lambda_g (" << mm(spread)
       << "), more than max_spread_lambda_g = " << p.max_spread_lambda_g << " (" << mm(p.max_spread_lambda_g * lg)
       << "); raise the limit or make the array smaller";
    bad("/max_spread_lambda_g", os.str());
  }
  // Substrate outline: all copper plus the margin.
  Eigen::AlignedBox2d box;
  for (int j = 0; j < m; ++j)
    for (int i = 0; i < n; ++i) {
      const Vec2 c = lay.elementCentre(i, j), h(0.5 * p.patch_width, 0.5 * p.patch_length);
      box.extend(c - h);
      box.extend(c + h);
    }
  for (const auto& line : lay.lines)
    for (const Rect& r : stripRects(line.centreline, w)) {
      box.extend(r.lo);
      box.extend(r.hi);
    }
  lay.board_lo = box.min() - Vec2(p.margin, p.margin);
  lay.board_hi = box.max() + Vec2(p.margin, p.margin);
  return lay;
}

std::vector<VaaPair> vaaPairTable(const VaaTagParams& p) { return vaaLayout(p).pairs; }

VaaPair vaaCentrosymmetricPair(int i, int j, int n, int m, int side) {
  VaaPair q;
  q.i0 = i;
  q.j0 = j;
  q.i1 = n - 1 - i;
  q.j1 = m - 1 - j;
  q.side = side;
  return q;
}

std::vector<StripRect> vaaPatchRects(const VaaLayout& lay, int i, int j) {
  std::vector<StripRect> out;
  for (const auto& poly : patchPolygons(lay, i, j)) {
    Eigen::AlignedBox2d b;
    for (const Vec2& v : poly) b.extend(v);
    out.push_back({b.min(), b.max()});
  }
  return out;
}

// ---------------------------------------------------------------- EM surface and pieces

Mesh makeVaaTag(const VaaTagParams& params) {
  const VaaLayout lay = vaaLayout(params);
  const VaaTagParams& p = lay.params;
  Mesh mesh;
  auto at = [](const Vec2& v, double z) { return Vec3(v.x(), v.y(), z); };
  for (int j = 0; j < p.m; ++j)
    for (int i = 0; i < p.n; ++i) {
      const uint32_t pid = mesh.part(patchName(i, j));
      for (const auto& poly : patchPolygons(lay, i, j)) {
        std::vector<Vec3> corners;
        for (const Vec2& v : poly) corners.push_back(at(v, 0.0));
        mesh.addConvexPolygon(corners, pid);
      }
    }
  for (size_t k = 0; k < lay.lines.size(); ++k) {
    const uint32_t pid = mesh.part(lineName(k));
    for (const Rect& r : stripRects(lay.lines[k].centreline, p.line_width))
      mesh.addConvexPolygon(
          {at(r.lo, 0.0), at({r.hi.x(), r.lo.y()}, 0.0), at(r.hi, 0.0), at({r.lo.x(), r.hi.y()}, 0.0)}, pid);
  }
  // Ground: seen from above through the substrate, so its normal is +z like the top copper.
  const double zg = -p.substrate_thickness;
  const Vec2 lo = lay.board_lo, hi = lay.board_hi;
  mesh.addConvexPolygon({at(lo, zg), at({hi.x(), lo.y()}, zg), at(hi, zg), at({lo.x(), hi.y()}, zg)},
                        mesh.part("ground"));
  mesh.weld(1e-9);
  return mesh;
}

double vaaPieceFeedOverlap(const VaaTagParams& p) {
  return std::min(0.5 * p.line_width, 0.5 * (p.patch_length - p.inset_depth));
}

void addBoardPieces(std::vector<SolidPiece>& out, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double h,
                    double t, const std::string& substrateMaterial, double substrateDensity, double copperDensity) {
  out.push_back({makeBox(Vec3(lo.x(), lo.y(), -h), Vec3(hi.x(), hi.y(), 0.0), "substrate"), substrateMaterial,
                 substrateDensity});
  out.push_back({makeBox(Vec3(lo.x(), lo.y(), -h - t), Vec3(hi.x(), hi.y(), -h), "ground"), "copper", copperDensity});
}

std::vector<SolidPiece> vaaPieces(const VaaTagParams& params, const FabricationParams& /*fab*/) {
  const VaaLayout lay = vaaLayout(params);
  const VaaTagParams& p = lay.params;
  const double h = p.substrate_thickness, t = p.copper_thickness;
  std::vector<SolidPiece> out;
  auto copper = [&](const Vec2& lo, const Vec2& hi, double z0, double z1, const std::string& part) {
    out.push_back({makeBox(Vec3(lo.x(), lo.y(), z0), Vec3(hi.x(), hi.y(), z1), part), "copper", p.copper_density});
  };
  addBoardPieces(out, lay.board_lo, lay.board_hi, h, t, p.substrate_material, p.substrate_density, p.copper_density);
  for (int j = 0; j < p.m; ++j)
    for (int i = 0; i < p.n; ++i)
      for (const auto& poly : patchPolygons(lay, i, j)) {
        Eigen::AlignedBox2d b;
        for (const Vec2& v : poly) b.extend(v);
        copper(b.min(), b.max(), 0.0, t, patchName(i, j));
      }
  const double intoPatch = vaaPieceFeedOverlap(p);
  for (size_t k = 0; k < lay.lines.size(); ++k)
    for (const Rect& r : stripPieceRects(lay.lines[k].centreline, p.line_width, intoPatch))
      copper(r.lo, r.hi, 0.0, t, lineName(k));
  // Hawkeye board: modulator and bias copper, and each via as a square copper post (drill-wide)
  // from the ground's underside to its pad's top, through the substrate.
  for (const Rect& r : lay.network) copper(r.lo, r.hi, 0.0, t, "network");
  for (const VaaVia& v : lay.vias) {
    const Vec2 hp(0.5 * v.pad, 0.5 * v.pad), hd(0.5 * v.drill, 0.5 * v.drill);
    copper(v.at - hp, v.at + hp, 0.0, t, "via_pad");
    copper(v.at - hd, v.at + hd, -h - t, t, "via");
  }
  return out;
}

}  // namespace tagforge::geometry
