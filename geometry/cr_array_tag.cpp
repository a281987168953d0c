// Corner-reflector array tag (MilliSign): one column of n_y trihedral CRs per '1' bit, a flat
// metal base plate under all bits (a '0' bit is flat metal).
//
// | key                | unit | default            | valid range                       |
// |--------------------|------|--------------------|-----------------------------------|
// | bits               | -    | required           | 1..1024 characters of '0'/'1'     | bit 0 first
// | d_x                | m    | required           | (0, 10 m], >= CR footprint along x | bit pitch, bit n at x = -n d_x
// | n_y                | -    | 1                  | 1 .. 1000                         | CRs per '1' bit along y
// | p_y                | m    | CR width along y   | (0, 10 m], >= CR footprint along y | row pitch, rows centred on y = 0
// | cr.a1, cr.a2       | m    | required (a2 = a1) | (0, 1 m]                          | short edges, +-45 deg from vertical
// | cr.a3              | m    | required (or s1)   | (0, 1 m]                          | long edge, along +x in the tag plane
// | cr.s1              | -    | -                  | (0, 20]                           | a3 = s1 a1 (instead of a3)
// | cr.tilt            | rad  | 0                  | [0, 45 deg]                       | rotation about y raising the a3 edge
// | cr.faces           | -    | "triangular"       | "triangular", "square"            |
// | base.thickness     | m    | 3 mm               | (0, 0.1 m]                        | below z = 0 (fabrication solid)
// | base.margin        | m    | 3 mm               | [0, 1 m]                          | base beyond the CR footprints
//
// Frame (CONVENTIONS.md): origin at bit 0's reference point on the base top (z = 0), bits along
// -x, rows along y, normal +z. Each CR's corner sits at (-n d_x, y_row, 0); its long edge a3
// points along +x; a1 and a2 lie in the plane x = const at +-45 deg from vertical (a1 toward
// +y, a2 toward -y). With s1 = 1 the peak is near theta = 35 deg, with s1 = 3 near 65 deg.
// Part labels: "bit<n>/row<k>/face<f>" and "base".
#include <cmath>

#include "geometry/generators.h"

namespace tagforge::geometry {

namespace {
const Bounds kCrEdge{0.0, 1.0, true, false};

TrihedralParams trihedralOf(const CrArrayParams& p) {
  return TrihedralParams{p.a1, p.a2, p.a3, p.faces};
}

// Extent of one CR (bit 0, row at y = 0) in the tag frame.
Eigen::AlignedBox3d crBox(const CrArrayParams& p) { return makeMountedCr(p.a1, p.a2, p.a3, p.tilt, p.faces).bbox(); }
}  // namespace

Mesh makeMountedCr(double a1, double a2, double a3, double tilt, TrihedralFaces faces) {
  CrArrayParams q;
  q.n_y = 1;
  q.tilt = tilt;
  return makeTrihedral(TrihedralParams{a1, a2, a3, faces}).transformed(tagFromCr(q, 0, 0));
}

Eigen::Affine3d tagFromCr(const CrArrayParams& p, int bit, int row) {
  // Columns: images of the canonical edges x (a1), y (a2), z (a3). det = +1 (a rotation).
  Eigen::Matrix3d mount;
  const double s = std::sqrt(0.5);
  mount.col(0) = Vec3(0, s, s);
  mount.col(1) = Vec3(0, -s, s);
  mount.col(2) = Vec3(1, 0, 0);
  // Rotation about +y by -tilt maps +x to (cos t, 0, sin t): raises the a3 edge.
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(-p.tilt, Vec3::UnitY()).toRotationMatrix();
  Eigen::Affine3d xf = Eigen::Affine3d::Identity();
  xf.linear() = tilt * mount;
  xf.translation() = Vec3(-bit * p.d_x, rowOffset(p, row), 0.0);
  return xf;
}

double rowOffset(const CrArrayParams& p, int row) { return (row - 0.5 * (p.n_y - 1)) * p.p_y; }

int crCount(const CrArrayParams& p) {
  int ones = 0;
  for (char c : p.bits) ones += c == '1';
  return ones * p.n_y;
}

Eigen::AlignedBox3d crArrayFootprint(const CrArrayParams& p) {
  const Eigen::AlignedBox3d cr = crBox(p);
  const int nb = static_cast<int>(p.bits.size());
  const Vec3 lo(-(nb - 1) * p.d_x + cr.min().x() - p.margin, rowOffset(p, 0) + cr.min().y() - p.margin,
                -p.base_thickness);
  const Vec3 hi(cr.max().x() + p.margin, rowOffset(p, p.n_y - 1) + cr.max().y() + p.margin, 0.0);
  return Eigen::AlignedBox3d(lo, hi);
}

CrArrayParams parseCrArray(ObjectReader& r) {
  CrArrayParams p;
  p.bits = r.string("bits");
  if (p.bits.empty() || p.bits.size() > 1024)
    r.fail("bits", "needs 1 to 1024 bits, got " + std::to_string(p.bits.size()));
  for (size_t i = 0; i < p.bits.size(); ++i)
    if (p.bits[i] != '0' && p.bits[i] != '1')
      r.fail("bits", std::string("bit ") + std::to_string(i) + " is '" + p.bits[i] + "'; bits must be '0' or '1'");
  p.d_x = r.quantity("d_x", Quantity::Length, Bounds{0.0, 10.0, true, false});
  p.n_y = static_cast<int>(r.integer("n_y", 1, Bounds::closed(1, 1000)));

  ObjectReader cr = r.object("cr");
  p.a1 = cr.quantity("a1", Quantity::Length, kCrEdge);
  p.a2 = cr.quantity("a2", Quantity::Length, p.a1, kCrEdge);
  const bool hasA3 = cr.has("a3"), hasS1 = cr.has("s1");
  if (hasA3 && hasS1) cr.fail("s1", "give either a3 or s1 (a3 = s1 * a1), not both");
  if (hasS1) {
    p.a3 = p.a1 * cr.quantity("s1", Quantity::Dimensionless, Bounds{0.0, 20.0, true, false});
    if (!kCrEdge.contains(p.a3)) cr.fail("s1", "a3 = s1 * a1 must be in (0, 1 m]");
  } else {
    p.a3 = cr.quantity("a3", Quantity::Length, kCrEdge);
  }
  p.tilt = cr.quantity("tilt", Quantity::Angle, 0.0, Bounds::closed(0.0, degToRad(45.0)));
  const std::string faces = cr.string("faces", "triangular");
  if (faces == "triangular") p.faces = TrihedralFaces::Triangular;
  else if (faces == "square") p.faces = TrihedralFaces::Square;
  else cr.fail("faces", "unknown face shape '" + faces + "'; allowed: \"triangular\", \"square\"");
  cr.finish();

  if (auto base = r.objectOptional("base")) {
    p.base_thickness = base->quantity("thickness", Quantity::Length, p.base_thickness, Bounds{0.0, 0.1, true, false});
    p.margin = base->quantity("margin", Quantity::Length, p.margin, Bounds::closed(0.0, 1.0));
    base->finish();
  }

  const Eigen::AlignedBox3d box = crBox(p);
  const double widthY = box.max().y() - box.min().y(), lengthX = box.max().x() - box.min().x();
  p.p_y = r.quantity("p_y", Quantity::Length, widthY, Bounds{0.0, 10.0, true, false});
  auto mm = [](double v) { return formatQuantity(v, Quantity::Length); };
  if (lengthX > p.d_x * (1 + 1e-12))
    r.fail("d_x", "bit pitch " + mm(p.d_x) + " is smaller than the CR's footprint along x (" + mm(lengthX) +
                      "): neighbouring CRs would overlap");
  if (p.n_y > 1 && widthY > p.p_y * (1 + 1e-12))
    r.fail("p_y", "row pitch " + mm(p.p_y) + " is smaller than the CR's footprint along y (" + mm(widthY) +
                      "): neighbouring CRs would overlap");
  r.finish();
  return p;
}

Mesh makeCrArrayTag(const CrArrayParams& p) {
  Mesh m;
  const Eigen::AlignedBox3d fp = crArrayFootprint(p);
  const Vec3 lo = fp.min(), hi = fp.max();
  m.addConvexPolygon({{lo.x(), lo.y(), 0}, {hi.x(), lo.y(), 0}, {hi.x(), hi.y(), 0}, {lo.x(), hi.y(), 0}},
                     m.part("base"));
  const TrihedralParams tri = trihedralOf(p);
  for (int n = 0; n < static_cast<int>(p.bits.size()); ++n) {
    if (p.bits[n] != '1') continue;
    for (int k = 0; k < p.n_y; ++k) {
      const std::string prefix = "bit" + std::to_string(n) + "/row" + std::to_string(k) + "/";
      m.merge(makeTrihedral(tri, prefix).transformed(tagFromCr(p, n, k)));
    }
  }
  // Only each CR's own faces share edges; CRs never touch each other (pitch checked on parse).
  m.weld(1e-9 * std::max(p.a3, p.a1));
  return m;
}

std::vector<SolidPiece> crArrayPieces(const CrArrayParams& p, const FabricationParams& fab) {
  const Eigen::AlignedBox3d fp = crArrayFootprint(p);
  std::vector<SolidPiece> out;
  out.push_back({makeBox(fp.min(), fp.max(), "base"), fab.material, fab.density});
  const TrihedralParams tri = trihedralOf(p);
  double zMin = 0.0;
  for (int n = 0; n < static_cast<int>(p.bits.size()); ++n) {
    if (p.bits[n] != '1') continue;
    for (int k = 0; k < p.n_y; ++k) {
      const std::string prefix = "bit" + std::to_string(n) + "/row" + std::to_string(k) + "/";
      for (auto& piece : trihedralPieces(tri, fab, prefix)) {
        piece.mesh.transform(tagFromCr(p, n, k));
        zMin = std::min(zMin, piece.mesh.bbox().min().z());
        out.push_back(std::move(piece));
      }
    }
  }
  // The CR walls reach below the tag plane by up to sqrt(2) * wall; the base must contain them.
  if (zMin < -p.base_thickness * (1 + 1e-12))
    throw InputError("", "/base/thickness",
                     "base plate " + formatQuantity(p.base_thickness, Quantity::Length) +
                         " is thinner than the CR walls reach below the tag plane (" +
                         formatQuantity(-zMin, Quantity::Length) + " for wall_thickness " +
                         formatQuantity(fab.wall_thickness, Quantity::Length) + ")");
  return out;
}

}  // namespace tagforge::geometry
