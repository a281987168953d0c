// Linear (1-D, RoS / Millimetro style) Van Atta array tag: n series-fed columns of k edge-fed
// patches; column i <-> n-1-i joined by U-shaped microstrips below the array with lengths
// L_min + k lambda_g. Routing and formulas: docs/geometry-vaa.md, section "vaa_linear_tag".
//
// | key                    | unit   | default                                   | valid range                     |
// |------------------------|--------|-------------------------------------------|---------------------------------|
// | frequency              | Hz     | 79 GHz                                    | [1 GHz, 300 GHz]                |
// | n                      | -      | 8 (columns, along x)                      | [2, 64], even                   |
// | k                      | -      | 8 (patches per column, along y)           | [1, 128]                        |
// | substrate.permittivity | -      | 3.0 (RO3003)                              | (1, 30]                         |
// | substrate.thickness    | m      | 0.127 mm                                  | (0, lambda0/10]                 |
// | substrate.loss_tangent | -      | 0.001                                     | [0, 0.1]                        |
// | substrate.density      | kg/m^3 | 2100                                      | (0, 30000]                      |
// | substrate.material     | -      | "RO3003"                                  | any name                        |
// | line_impedance         | ohm    | 50 (bare number)                          | [10, 200]                       |
// | line_width             | m      | Hammerstad-Wheeler width for line_impedance | (0, patch.width)              |
// | line_spacing           | m      | substrate thickness h                     | > 0                             |
// | lambda_g               | m      | c / (f sqrt(eps_eff(line_width)))         | > 0                             |
// | pitch                  | m      | [max(lambda0/2, W + s), lambda_g]         | L or [Lx, Ly]; Lx >= W + s, Ly >= L + s |
// | patch.width            | m      | c/(2f) sqrt(2/(er+1))          (along x)  | > line_width                    |
// | patch.length           | m      | c/(2f sqrt(eps_eff)) - 2 dL    (along y)  | > 0                             |
// | copper_thickness       | m      | 35 um                                     | (0, 1 mm]                       |
// | copper_density         | kg/m^3 | 8960                                      | (0, 30000]                      |
// | margin                 | m      | 6 h                                       | >= 0                            |
// | element.cos_q          | -      | 1 (power pattern cos^q theta)             | [0, 8]                          |
// | element.gain           | -      | 0 (linear; 0: directivity 2 (q + 1))      | >= 0                            |
// | element.efficiency     | -      | 1                                         | (0, 1]                          |
// | modulator.phase_deg    | deg    | 180 (extra phase of state 1)              | [-360, 360]                     |
// | modulator.loss_db      | dB     | [0, 0] (insertion loss, state 0 / 1)      | each in [0, 40]                 |
#include "geometry/vaa_linear_tag.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/units.h"
#include "geometry/vaa_tag.h"

namespace tagforge::geometry {
namespace {

using Vec2 = Eigen::Vector2d;

[[noreturn]] void bad(const std::string& pointer, const std::string& message) { throw InputError("", pointer, message); }

std::string mm(double v) { return std::to_string(v * 1e3) + " mm"; }

void validate(const VaaLinearTagParams& p) {
  if (p.n < 2 || p.n > 64 || p.n % 2 != 0)
    bad("/n", "n = " + std::to_string(p.n) + ": the columns pair up centrosymmetrically, n must be even and in [2, 64]");
  if (p.k < 1 || p.k > 128) bad("/k", "k = " + std::to_string(p.k) + " out of range: must be in [1, 128]");
  const double lambda0 = kSpeedOfLight / p.frequency;
  if (p.substrate_thickness > 0.1 * lambda0)
    bad("/substrate/thickness", "substrate thickness " + mm(p.substrate_thickness) + " exceeds lambda0/10 = " +
                                    mm(0.1 * lambda0) + " (the microstrip formulas need a thin substrate)");
  if (!(p.line_width < p.patch_width))
    bad("/line_width", "line width " + mm(p.line_width) + " must be below the patch width " + mm(p.patch_width));
  if (p.pitch_x < p.patch_width + p.line_spacing - 1e-12)
    bad("/pitch", "pitch_x " + mm(p.pitch_x) + " is below patch.width + line_spacing = " +
                      mm(p.patch_width + p.line_spacing));
  if (p.pitch_y < p.patch_length + p.line_spacing - 1e-12)
    bad("/pitch", "pitch_y " + mm(p.pitch_y) + " is below patch.length + line_spacing = " +
                      mm(p.patch_length + p.line_spacing) + " (the series-feed strip needs room)");
}

// Patch outline as two convex halves (counter-clockwise about +z), with vertices where the strips
// meet its -y and +y edges; each half is fanned from its (xl, ym) corner, which lies on no edge
// with such extra vertices, so no triangle is degenerate.
std::vector<std::vector<Vec3>> patchPolygons(const VaaLinearLayout& lay, int i, int j) {
  const VaaLinearTagParams& p = lay.params;
  const Vec2 c = lay.patchCentre(i, j);
  const double xl = c.x() - 0.5 * p.patch_width, xr = c.x() + 0.5 * p.patch_width;
  const double yb = c.y() - 0.5 * p.patch_length, yt = c.y() + 0.5 * p.patch_length, ym = c.y();
  const double wl = c.x() - 0.5 * p.line_width, wr = c.x() + 0.5 * p.line_width;
  std::vector<Vec3> lower{{xl, ym, 0}, {xl, yb, 0}, {wl, yb, 0}, {wr, yb, 0}, {xr, yb, 0}, {xr, ym, 0}};
  std::vector<Vec3> upper{{xl, ym, 0}, {xr, ym, 0}, {xr, yt, 0}};
  if (j + 1 < p.k) upper.insert(upper.end(), {{wr, yt, 0}, {wl, yt, 0}});
  upper.push_back({xl, yt, 0});
  return {lower, upper};
}

// Series-feed strip between patch j and j+1 of column i.
StripRect feedRect(const VaaLinearLayout& lay, int i, int j, double intoPatch) {
  const VaaLinearTagParams& p = lay.params;
  const Vec2 a = lay.patchCentre(i, j), b = lay.patchCentre(i, j + 1);
  return {{a.x() - 0.5 * p.line_width, a.y() + 0.5 * p.patch_length - intoPatch},
          {b.x() + 0.5 * p.line_width, b.y() - 0.5 * p.patch_length + intoPatch}};
}

std::string patchName(int i, int j) { return "patch/" + std::to_string(i) + "," + std::to_string(j); }

}  // namespace

VaaLinearTagParams vaaLinearCompleted(const VaaLinearTagParams& in) {
  VaaLinearTagParams p = in;
  const double f = p.frequency, er = p.permittivity, h = p.substrate_thickness;
  if (!(p.patch_width > 0.0) || !(p.patch_length > 0.0)) {
    const PatchDimensions d = patchTransmissionLine(f, er, h, p.patch_width > 0.0 ? p.patch_width : 0.0);
    if (!(p.patch_width > 0.0)) p.patch_width = d.width;
    if (!(p.patch_length > 0.0)) p.patch_length = d.length;
  }
  if (!(p.line_width > 0.0)) p.line_width = microstripWidth(p.line_impedance, er, h);
  if (!(p.lambda_g > 0.0)) p.lambda_g = guidedWavelength(f, p.line_width, er, h);
  if (!(p.line_spacing > 0.0)) p.line_spacing = h;
  if (p.margin < 0.0) p.margin = 6.0 * h;
  if (!(p.pitch_x > 0.0)) p.pitch_x = std::max(0.5 * kSpeedOfLight / f, p.patch_width + p.line_spacing);
  if (!(p.pitch_y > 0.0)) p.pitch_y = p.lambda_g;  // series feed in phase: one guided wavelength per patch
  return p;
}

VaaLinearTagParams parseVaaLinearTag(ObjectReader& r) {
  VaaLinearTagParams p;
  p.frequency = r.quantity("frequency", Quantity::Frequency, p.frequency, Bounds::closed(1e9, 300e9));
  p.n = static_cast<int>(r.integer("n", p.n, Bounds::closed(2, 64)));
  p.k = static_cast<int>(r.integer("k", p.k, Bounds::closed(1, 128)));
  if (auto s = r.objectOptional("substrate")) {
    p.permittivity = s->quantity("permittivity", Quantity::Dimensionless, p.permittivity, Bounds{1.0, 30.0, true, false});
    p.substrate_thickness = s->quantity("thickness", Quantity::Length, p.substrate_thickness, Bounds::positive());
    p.loss_tangent = s->quantity("loss_tangent", Quantity::Dimensionless, p.loss_tangent, Bounds::closed(0.0, 0.1));
    p.substrate_density = s->quantity("density", Quantity::Density, p.substrate_density, Bounds{0.0, 30000.0, true, false});
    p.substrate_material = s->string("material", p.substrate_material);
    s->finish();
  }
  p.line_impedance = r.quantity("line_impedance", Quantity::Dimensionless, p.line_impedance, Bounds::closed(10.0, 200.0));
  p.line_width = r.quantity("line_width", Quantity::Length, 0.0, Bounds::positive());
  p.line_spacing = r.quantity("line_spacing", Quantity::Length, 0.0, Bounds::positive());
  p.lambda_g = r.quantity("lambda_g", Quantity::Length, 0.0, Bounds::positive());
  parsePitchXY(r, p.pitch_x, p.pitch_y);
  if (auto pr = r.objectOptional("patch")) {
    p.patch_width = pr->quantity("width", Quantity::Length, 0.0, Bounds::positive());
    p.patch_length = pr->quantity("length", Quantity::Length, 0.0, Bounds::positive());
    pr->finish();
  }
  p.copper_thickness = r.quantity("copper_thickness", Quantity::Length, p.copper_thickness, Bounds{0.0, 1e-3, true, false});
  p.copper_density = r.quantity("copper_density", Quantity::Density, p.copper_density, Bounds{0.0, 30000.0, true, false});
  p.margin = r.quantity("margin", Quantity::Length, -1.0, Bounds::nonNegative());
  if (auto e = r.objectOptional("element")) {
    p.cos_q = e->quantity("cos_q", Quantity::Dimensionless, p.cos_q, Bounds::closed(0.0, 8.0));
    p.element_gain = e->quantity("gain", Quantity::Dimensionless, p.element_gain, Bounds::nonNegative());
    p.element_efficiency = e->quantity("efficiency", Quantity::Dimensionless, p.element_efficiency, Bounds{0.0, 1.0, true, false});
    e->finish();
  }
  if (auto m = r.objectOptional("modulator")) {
    p.modulator_phase_deg = m->quantity("phase_deg", Quantity::Dimensionless, p.modulator_phase_deg, Bounds::closed(-360.0, 360.0));
    if (const Json* loss = m->rawOptional("loss_db")) {
      if (!loss->is_array() || loss->size() != 2)
        m->fail("loss_db", "expected an array of two insertion losses in dB [state 0, state 1]");
      for (size_t s = 0; s < 2; ++s)
        p.modulator_loss_db[s] = ObjectReader::quantityValue((*loss)[s], Quantity::Dimensionless, m->file(),
                                                             jsonPointerChild(m->pointer("loss_db"), s),
                                                             Bounds::closed(0.0, 40.0));
    }
    m->finish();
  }
  r.finish();
  try {
    return vaaLinearLayout(p).params;
  } catch (const InputError& e) {
    throw InputError(r.file(), r.pointer() + e.pointer(), e.message());
  }
}

Vec2 VaaLinearLayout::patchCentre(int i, int j) const {
  return {(i - 0.5 * (params.n - 1)) * params.pitch_x, (j - 0.5 * (params.k - 1)) * params.pitch_y};
}

Vec2 VaaLinearLayout::feedPoint(int i) const {
  const Vec2 c = patchCentre(i, 0);
  return {c.x(), c.y() - 0.5 * params.patch_length};
}

VaaLinearLayout vaaLinearLayout(const VaaLinearTagParams& in) {
  VaaLinearLayout lay;
  lay.params = vaaLinearCompleted(in);
  const VaaLinearTagParams& p = lay.params;
  validate(p);
  const double w = p.line_width, s = p.line_spacing, T = w + s, lg = p.lambda_g;
  const size_t pairs = static_cast<size_t>(p.n / 2);
  // Nested U routes: the innermost pair runs closest below the feeds, every outer pair one track
  // (w + s) deeper at least, and deeper still by half its padding to reach L_min + k lambda_g.
  double prevDepth = 0.0;
  for (size_t q = 0; q < pairs; ++q) {
    const int a = lay.leftColumn(q), b = p.n - 1 - a;
    const double span = (b - a) * p.pitch_x;
    const double dMin = q == 0 ? s + 0.5 * w : prevDepth + T;
    const double routed = 2 * dMin + span;
    if (q == 0) lay.shortest = routed;
    const int extra = std::max(0, static_cast<int>(std::ceil((routed - lay.shortest) / lg - 1e-9)));
    const double len = lay.shortest + extra * lg;
    const double depth = 0.5 * (len - span);
    prevDepth = depth;
    lay.line_length.push_back(len);
    lay.extra_lambda_g.push_back(extra);
    lay.track_depth.push_back(depth);
    const Vec2 fa = lay.feedPoint(a), fb = lay.feedPoint(b);
    lay.lines.push_back({fa, {fa.x(), fa.y() - depth}, {fb.x(), fb.y() - depth}, fb});
  }
  Eigen::AlignedBox2d box;
  const Vec2 half(0.5 * p.patch_width, 0.5 * p.patch_length);
  box.extend(lay.patchCentre(0, 0) - half);
  box.extend(lay.patchCentre(p.n - 1, p.k - 1) + half);
  box.extend(Vec2(box.min().x(), lay.feedPoint(0).y() - prevDepth - 0.5 * w));
  lay.board_lo = box.min() - Vec2(p.margin, p.margin);
  lay.board_hi = box.max() + Vec2(p.margin, p.margin);
  return lay;
}

Mesh makeVaaLinearTag(const VaaLinearTagParams& params) {
  const VaaLinearLayout lay = vaaLinearLayout(params);
  const VaaLinearTagParams& p = lay.params;
  Mesh mesh;
  auto rect = [&](const StripRect& r, double z, uint32_t pid) {
    mesh.addConvexPolygon({Vec3(r.lo.x(), r.lo.y(), z), Vec3(r.hi.x(), r.lo.y(), z), Vec3(r.hi.x(), r.hi.y(), z),
                           Vec3(r.lo.x(), r.hi.y(), z)},
                          pid);
  };
  for (int i = 0; i < p.n; ++i) {
    for (int j = 0; j < p.k; ++j)
      for (const auto& poly : patchPolygons(lay, i, j)) mesh.addConvexPolygon(poly, mesh.part(patchName(i, j)));
    if (p.k > 1) {
      const uint32_t pid = mesh.part("feed/" + std::to_string(i));
      for (int j = 0; j + 1 < p.k; ++j) rect(feedRect(lay, i, j, 0.0), 0.0, pid);
    }
  }
  for (size_t q = 0; q < lay.lines.size(); ++q) {
    const uint32_t pid = mesh.part("line/" + std::to_string(q));
    for (const StripRect& r : stripRects(lay.lines[q], p.line_width)) rect(r, 0.0, pid);
  }
  // Ground: illuminated from above through the substrate, normal +z like the top copper.
  rect({lay.board_lo, lay.board_hi}, -p.substrate_thickness, mesh.part("ground"));
  mesh.weld(1e-9);
  return mesh;
}

std::vector<SolidPiece> vaaLinearPieces(const VaaLinearTagParams& params, const FabricationParams& /*fab*/) {
  const VaaLinearLayout lay = vaaLinearLayout(params);
  const VaaLinearTagParams& p = lay.params;
  const double h = p.substrate_thickness, t = p.copper_thickness;
  std::vector<SolidPiece> out;
  auto copper = [&](const Vec2& lo, const Vec2& hi, double z0, double z1, const std::string& part) {
    out.push_back({makeBox(Vec3(lo.x(), lo.y(), z0), Vec3(hi.x(), hi.y(), z1), part), "copper", p.copper_density});
  };
  addBoardPieces(out, lay.board_lo, lay.board_hi, h, t, p.substrate_material, p.substrate_density, p.copper_density);
  const Vec2 half(0.5 * p.patch_width, 0.5 * p.patch_length);
  const double intoPatch = std::min(0.5 * p.line_width, 0.5 * p.patch_length);
  for (int i = 0; i < p.n; ++i) {
    for (int j = 0; j < p.k; ++j) copper(lay.patchCentre(i, j) - half, lay.patchCentre(i, j) + half, 0.0, t, patchName(i, j));
    for (int j = 0; j + 1 < p.k; ++j) {
      const StripRect r = feedRect(lay, i, j, intoPatch);
      copper(r.lo, r.hi, 0.0, t, "feed/" + std::to_string(i));
    }
  }
  for (size_t q = 0; q < lay.lines.size(); ++q)
    for (const StripRect& r : stripPieceRects(lay.lines[q], p.line_width, intoPatch))
      copper(r.lo, r.hi, 0.0, t, "line/" + std::to_string(q));
  return out;
}

}  // namespace tagforge::geometry
