// The MilliSign CR-array tag: bit positions, CR counts, mounting, bbox, pitch validation.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "geometry/spec.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::geometry;

namespace {
Spec millisign() { return loadSpec(std::string(TAGFORGE_SOURCE_DIR) + "/examples/millisign_8bit.json"); }
const CrArrayParams& cr(const Spec& s) { return std::get<CrArrayParams>(s.shape); }

Spec parse(const std::string& text) { return parseSpec(Json::parse(text), "test.json"); }

std::string inputErrorPointer(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.pointer() + " | " + e.what();
  }
  return "no error";
}

const char* kBase = R"({"type": "cr_array_tag", "bits": "101", "d_x": "75 mm", "n_y": 2, "p_y": "36 mm",
                       "cr": {"a1": "23 mm", "a3": "69.1 mm"}})";
}  // namespace

TEST(CrArrayTag, MilliSignExampleParameters) {
  const Spec s = millisign();
  const CrArrayParams& p = cr(s);
  EXPECT_EQ(p.bits, "11000101");
  EXPECT_NEAR_REL(p.a1, 23.0e-3, 1e-15);
  EXPECT_NEAR_REL(p.a2, 23.0e-3, 1e-15);
  EXPECT_NEAR_REL(p.a3, 69.1e-3, 1e-15);
  EXPECT_NEAR_REL(p.d_x, 75e-3, 1e-15);
  EXPECT_EQ(p.n_y, 8);
  EXPECT_EQ(crCount(p), 4 * 8);
}

TEST(CrArrayTag, CrCountsAndPartsPerBit) {
  const Spec s = millisign();
  const Mesh m = buildSurface(s);
  const CrArrayParams& p = cr(s);
  // 32 CRs x 3 faces + base.
  EXPECT_EQ(m.parts().size(), 32u * 3u + 1u);
  for (int n = 0; n < 8; ++n) {
    int faces = 0;
    for (const auto& part : m.parts())
      if (part.name.rfind("bit" + std::to_string(n) + "/", 0) == 0) ++faces;
    EXPECT_EQ(faces, p.bits[n] == '1' ? 3 * p.n_y : 0) << "bit " << n;
  }
  // Triangular faces: each CR contributes a1*a2/2 + a2*a3/2 + a3*a1/2.
  const double crArea = 0.5 * (p.a1 * p.a2 + p.a2 * p.a3 + p.a3 * p.a1);
  double crTotal = 0;
  for (const auto& part : m.parts())
    if (part.name != "base") crTotal += part.area_m2;
  EXPECT_NEAR_REL(crTotal, 32 * crArea, 1e-12);
  const auto fp = crArrayFootprint(p);
  EXPECT_NEAR_REL(m.parts().front().area_m2, fp.sizes().x() * fp.sizes().y(), 1e-12);
}

TEST(CrArrayTag, BitPositionsAndRowsFollowTheTagFrame) {
  const Spec s = millisign();
  const CrArrayParams& p = cr(s);
  for (int n = 0; n < 8; ++n)
    for (int k = 0; k < p.n_y; ++k) {
      const Eigen::Affine3d xf = tagFromCr(p, n, k);
      const Vec3 corner = xf * Vec3::Zero();
      EXPECT_NEAR(corner.x(), -n * p.d_x, 1e-15);
      EXPECT_NEAR(corner.y(), (k - 3.5) * p.p_y, 1e-15);
      EXPECT_NEAR(corner.z(), 0.0, 1e-15);
    }
}

TEST(CrArrayTag, MountingLongEdgeAlongXShortEdgesAt45Degrees) {
  CrArrayParams p = cr(millisign());
  const Eigen::Affine3d xf = tagFromCr(p, 0, 0);
  const Vec3 e1 = xf.linear() * Vec3::UnitX(), e2 = xf.linear() * Vec3::UnitY(), e3 = xf.linear() * Vec3::UnitZ();
  EXPECT_NEAR((e3 - Vec3::UnitX()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(e1.x(), 0.0, 1e-15);
  EXPECT_NEAR(e2.x(), 0.0, 1e-15);
  EXPECT_NEAR(radToDeg(std::acos(e1.z())), 45.0, 1e-12);
  EXPECT_NEAR(radToDeg(std::acos(e2.z())), 45.0, 1e-12);
  EXPECT_NEAR(e1.y(), -e2.y(), 1e-15);  // mirror images across the xz-plane
  EXPECT_NEAR(xf.linear().determinant(), 1.0, 1e-14);
  // The balanced-projection direction (a1, a2, a3) in edge coordinates: s1 = 1 -> 35.26 deg,
  // s1 = 3 -> about 65 deg, both at phi = 0 (CONVENTIONS.md).
  // Expected by hand: a1 and a2 at +-45 deg from vertical project (a/sqrt2 + a/sqrt2) = sqrt2 a
  // on z and a3 on x, so tan(theta) = a3 / (sqrt2 a1) = s1 / sqrt2:
  // s1 = 1 -> 35.2644 deg, s1 = 3 -> 64.7606 deg, s1 = 69.1 / 23 -> 64.7926 deg.
  const std::pair<double, double> cases[] = {{1.0, 35.2644}, {3.0, 64.7606}, {69.1 / 23.0, 64.7926}};
  for (auto [s1, expected] : cases) {
    p.a3 = s1 * p.a1;
    const Vec3 d = (xf.linear() * Vec3(p.a1, p.a2, p.a3)).normalized();
    const double theta = radToDeg(std::acos(d.z()));
    EXPECT_NEAR(theta, expected, 1e-4) << "s1 = " << s1;
    EXPECT_NEAR(d.y(), 0.0, 1e-15);
  }
}

TEST(CrArrayTag, MountedFacesMutuallyPerpendicularAndOpenUpward) {
  const Mesh m = buildSurface(millisign());
  for (int k = 0; k < 8; ++k) {
    Vec3 n[3];
    for (int f = 0; f < 3; ++f) {
      const std::string name = "bit0/row" + std::to_string(k) + "/face" + std::to_string(f + 1);
      for (size_t t = 0; t < m.numTriangles(); ++t)
        if (m.partOf(t) == name) n[f] = m.triangleNormal(t);
    }
    EXPECT_NEAR(n[0].dot(n[1]), 0.0, 1e-14);
    EXPECT_NEAR(n[1].dot(n[2]), 0.0, 1e-14);
    EXPECT_NEAR(n[2].dot(n[0]), 0.0, 1e-14);
    for (auto& v : n) EXPECT_GE(v.z(), -1e-15);  // no reflecting face looks down
  }
}

TEST(CrArrayTag, MilliSignBboxAgainstPaperOutline) {
  const Spec s = millisign();
  const CrArrayParams& p = cr(s);
  const Mesh m = buildSurface(s);
  const auto box = m.bbox();
  // x: 7 pitches + the CR's a3 + two margins; y: 7 row pitches + CR width (a1+a2)/sqrt2 + margins;
  // height: CR tip a1/sqrt2 above the base top, plus the base thickness.
  const double x = 7 * p.d_x + p.a3 + 2 * p.margin;
  const double y = 7 * p.p_y + (p.a1 + p.a2) / std::sqrt(2.0) + 2 * p.margin;
  const double h = p.a1 / std::sqrt(2.0);
  EXPECT_NEAR_REL(box.sizes().x(), x, 1e-12);
  EXPECT_NEAR_REL(box.sizes().y(), y, 1e-12);
  EXPECT_NEAR_REL(box.max().z(), h, 1e-12);
  EXPECT_NEAR(box.min().z(), 0.0, 1e-15);
  EXPECT_NEAR_REL(box.max().x(), p.a3 + p.margin, 1e-12);
  // Against the paper's 292 x 600 x 19 mm (docs/geometry.md explains the residual).
  EXPECT_NEAR(box.sizes().x() * 1e3, 600.0, 1.0);
  EXPECT_NEAR(box.sizes().y() * 1e3, 292.0, 2.0);
  EXPECT_NEAR((h + p.base_thickness) * 1e3, 19.0, 0.5);
}

TEST(CrArrayTag, TiltRaisesTheLongEdge) {
  Spec s = parse(R"({"type": "cr_array_tag", "bits": "1", "d_x": "80 mm", "cr": {"a1": "23 mm", "a3": "69.1 mm", "tilt": "20 deg"}})");
  const CrArrayParams& p = cr(s);
  const Vec3 tip = tagFromCr(p, 0, 0) * Vec3(0, 0, p.a3);
  EXPECT_NEAR(tip.z(), p.a3 * std::sin(degToRad(20)), 1e-15);
  EXPECT_NEAR(tip.x(), p.a3 * std::cos(degToRad(20)), 1e-15);
}

TEST(CrArrayTag, SideRatioAlternativeToA3) {
  const Spec s = parse(R"({"type": "cr_array_tag", "bits": "1", "d_x": "75 mm", "cr": {"a1": "23 mm", "s1": 3.0}})");
  EXPECT_NEAR_REL(cr(s).a3, 69e-3, 1e-14);
  EXPECT_NE(inputErrorPointer(R"({"type": "cr_array_tag", "bits": "1", "d_x": "75 mm", "cr": {"a1": "23 mm", "s1": 3, "a3": "69 mm"}})").find("/cr/s1"), std::string::npos);
}

TEST(CrArrayTag, RejectsOverlapBadBitsAndUnknownKeys) {
  EXPECT_EQ(inputErrorPointer(kBase), "no error");
  auto with = [](const std::string& from, const std::string& to) {
    std::string t = kBase;
    t.replace(t.find(from), from.size(), to);
    return t;
  };
  EXPECT_NE(inputErrorPointer(with("\"75 mm\"", "\"60 mm\"")).find("/d_x | "), std::string::npos);
  EXPECT_NE(inputErrorPointer(with("\"75 mm\"", "\"60 mm\"")).find("overlap"), std::string::npos);
  EXPECT_NE(inputErrorPointer(with("\"36 mm\"", "\"30 mm\"")).find("/p_y | "), std::string::npos);
  EXPECT_NE(inputErrorPointer(with("\"101\"", "\"1021\"")).find("/bits | "), std::string::npos);
  EXPECT_NE(inputErrorPointer(with("\"101\"", "\"\"")).find("/bits | "), std::string::npos);
  EXPECT_NE(inputErrorPointer(with("\"a1\"", "\"a_1\"")).find("/cr/a1 | "), std::string::npos);
  EXPECT_NE(inputErrorPointer(with("\"n_y\": 2", "\"n_y\": 2, \"colour\": 1")).find("/colour | "), std::string::npos);
  EXPECT_NE(inputErrorPointer(with("\"23 mm\"", "\"-23 mm\"")).find("/cr/a1 | "), std::string::npos);
  EXPECT_NE(inputErrorPointer(with("\"23 mm\"", "\"nan mm\"")).find("/cr/a1 | "), std::string::npos);
  EXPECT_NE(inputErrorPointer(with("\"23 mm\"", "\"23 furlong\"")).find("/cr/a1 | "), std::string::npos);
  EXPECT_NE(inputErrorPointer(with("\"n_y\": 2", "\"n_y\": 0")).find("/n_y | "), std::string::npos);
  EXPECT_NE(inputErrorPointer(with("\"n_y\": 2", "\"n_y\": \"2\"")).find("/n_y | "), std::string::npos);
}

TEST(CrArrayTag, ThinBaseUnderThickWallsIsRejected) {
  Spec s = parse(R"({"type": "cr_array_tag", "bits": "1", "d_x": "75 mm", "cr": {"a1": "23 mm", "a3": "69.1 mm"},
                    "base": {"thickness": "1 mm"}, "fabrication": {"wall_thickness": "2 mm"}})");
  try {
    buildPieces(s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.pointer(), "/base/thickness");
    EXPECT_EQ(e.file(), "test.json");
  }
}
