// The tag drawn from its mesh: top view (x-y, seen from +z) and side view (x-z, seen from -y),
// painter's order (far triangles first), grey level from the facet normal, with dimensions.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "report/sections.h"
#include "report/svg_plot.h"

namespace tagforge::report {

using geometry::Vec3;

namespace {

// axis a, b: the drawn coordinates; depth: the viewing axis (sign: +1 seen from +depth).
void drawView(Plot& p, const geometry::Mesh& m, int a, int b, int depth, double sign) {
  std::vector<size_t> order(m.numTriangles());
  std::iota(order.begin(), order.end(), size_t(0));
  std::vector<double> key(order.size());
  for (size_t t = 0; t < order.size(); ++t) key[t] = sign * m.triangleCentroid(t)[depth];
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return key[x] < key[y]; });
  for (size_t t : order) {
    const Vec3 n = m.triangleNormal(t);
    if (n.squaredNorm() == 0) continue;
    const double shade = 0.45 + 0.5 * std::abs(n[depth]);
    const bool base = m.partOf(t).find("base") != std::string::npos;
    const int g = static_cast<int>(std::lround(255 * std::min(1.0, shade)));
    const Rgb fill = base ? Rgb{g * 200 / 255, g * 210 / 255, g} : Rgb{g, g * 230 / 255, g * 190 / 255};
    std::vector<double> xs, ys;
    for (int k = 0; k < 3; ++k) {
      const Vec3 c = m.corner(t, k);
      xs.push_back(c[a] * 1e3);
      ys.push_back(c[b] * 1e3);
    }
    // The base plate's triangulation is not a feature: no edges drawn there.
    p.polygon(xs, ys, fill.hex(), base ? fill.hex() : "#555555");
  }
}

}  // namespace

Section tagViewsSection(const geometry::Mesh& mesh, const geometry::CrArrayParams* cr, const std::string& source) {
  Section s{"tag", "Tag geometry", {}};
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const auto& v : mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  if (mesh.vertices.empty()) lo = hi = Vec3::Zero();
  const Vec3 ext = hi - lo;
  s.add(Paragraph{"EM surface mesh of " + source + ": " + std::to_string(mesh.numTriangles()) + " triangles, bounding box " +
                  fmtMm(ext.x()) + " x " + fmtMm(ext.y()) + " x " + fmtMm(ext.z()) + " (x, y, z)."});

  Plot top("x (mm)", "y (mm)", 900, 420);
  top.equalAspect().title("Top view (from +z)");
  drawView(top, mesh, 0, 1, 2, +1.0);
  Plot side("x (mm)", "z (mm)", 900, 260);
  side.equalAspect().title("Side view (from -y)");
  drawView(side, mesh, 0, 2, 1, -1.0);
  std::string what, detailSvg;
  if (cr) {
    const Eigen::AlignedBox3d fp = geometry::crArrayFootprint(*cr);
    const double x0 = fp.min().x() * 1e3, x1 = fp.max().x() * 1e3, y0 = fp.min().y() * 1e3, y1 = fp.max().y() * 1e3;
    top.dimension(x0, y0, x1, y0, "footprint x " + fmtMm(fp.max().x() - fp.min().x()), 22);
    top.dimension(x0, y1, x0, y0, "footprint y " + fmtMm(fp.max().y() - fp.min().y()), 22);
    if (cr->bits.size() > 1)
      top.dimension(0, y1, -cr->d_x * 1e3, y1, "d_x " + fmtMm(cr->d_x), 16);
    if (cr->n_y > 1)
      top.dimension(x1, geometry::rowOffset(*cr, 0) * 1e3, x1, geometry::rowOffset(*cr, 1) * 1e3, "p_y " + fmtMm(cr->p_y), 16);
    const double zlo = std::min(lo.z(), -cr->base_thickness) * 1e3, zhi = hi.z() * 1e3;
    side.dimension(x0, zlo, x1, zlo, "length " + fmtMm(fp.max().x() - fp.min().x()), 18);
    // Bit 0 enlarged: the CR's profile with its height and a3.
    Plot detail("x (mm)", "z (mm)", 900, 380);
    detail.equalAspect().title("Side view of bit 0 (from -y)");
    const double dx0 = -0.35 * std::max(cr->d_x, cr->a3) * 1e3, dx1 = x1 + 0.25 * cr->a3 * 1e3;
    detail.xRange(dx0, dx1).yRange(zlo - 0.6 * (zhi - zlo), zhi + 0.6 * (zhi - zlo));
    drawView(detail, mesh, 0, 2, 1, -1.0);
    detail.dimension(x1, zlo, x1, zhi, "height " + fmtMm((zhi - zlo) * 1e-3), 18);
    detail.dimension(0, zhi, cr->a3 * 1e3, zhi, "a3 " + fmtMm(cr->a3), -16);
    detailSvg = detail.svg();
    what = "cr_array_tag: bits \"" + cr->bits + "\", d_x " + fmtMm(cr->d_x) + ", n_y " + std::to_string(cr->n_y) + ", p_y " +
           fmtMm(cr->p_y) + ", CR a1 " + fmtMm(cr->a1) + ", a2 " + fmtMm(cr->a2) + ", a3 " + fmtMm(cr->a3) + ", tilt " +
           fmtFixed(cr->tilt * 180 / 3.14159265358979323846, 1) + " deg; base " + fmtMm(cr->base_thickness) +
           " thick (fabrication solid only), margin " + fmtMm(cr->margin) + ". Bit 0 at x = 0, bits along -x.";
  } else {
    top.dimension(lo.x() * 1e3, lo.y() * 1e3, hi.x() * 1e3, lo.y() * 1e3, "x " + fmtMm(ext.x()), 22);
    top.dimension(lo.x() * 1e3, hi.y() * 1e3, lo.x() * 1e3, lo.y() * 1e3, "y " + fmtMm(ext.y()), 22);
    side.dimension(hi.x() * 1e3, lo.z() * 1e3, hi.x() * 1e3, hi.z() * 1e3, "z " + fmtMm(ext.z()), -16);
    what = "mesh bounding box dimensions";
  }
  s.add(Figure{top.svg(), "Top view of the EM surface (tag frame, mm), facets shaded by |n_z|; " + what});
  s.add(Figure{side.svg(), "Side view of the EM surface (tag frame, mm), facets shaded by |n_y|; the radar side is +x."});
  if (!detailSvg.empty())
    s.add(Figure{detailSvg, "Bit 0 seen from -y, enlarged (same scale on both axes, mm): CR height above the base bottom (the "
                            "fabrication base of " + fmtMm(cr->base_thickness) + " included) and the long edge a3 along +x."});
  return s;
}

}  // namespace tagforge::report
