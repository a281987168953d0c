// Mesh files through assimp: round trips for every format, units, parts, errors, atomic writes.
#include "geometry/mesh_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "support/near.h"

namespace tagforge::geometry {
namespace {

namespace fs = std::filesystem;

// Float32 rounding (round to nearest): relative error per coordinate <= 2^-24.
constexpr double kFloat32Eps = 5.9604644775390625e-08;
// assimp's 3MF writer prints 6 significant digits: relative error <= 5e-6, after float32.
constexpr double k3mfEps = 5e-6 + kFloat32Eps;

const std::vector<MeshFormat> kAllFormats = {MeshFormat::Stl, MeshFormat::Obj, MeshFormat::Ply,
                                             MeshFormat::Glb, MeshFormat::ThreeMf};

std::string extensionOf(MeshFormat f) { return std::string(".") + meshFormatName(f); }

// Every coordinate is a multiple of 1/16 m with at most 6 significant decimal digits, so it is
// exact in float32 and in the 3MF writer's 6-digit text, in metres and in millimetres: each
// format must then reproduce the area to rounding of the area sum itself.
Mesh exactMesh() {
  Mesh m;
  const uint32_t base = m.part("base");
  const double x0 = -0.25, x1 = 0.5, y0 = 0.0625, y1 = 0.3125, z0 = 0.0, z1 = 0.125;
  auto quad = [&](Vec3 a, Vec3 b, Vec3 c, Vec3 d, uint32_t p) { m.addConvexPolygon({a, b, c, d}, p); };
  // Closed box, outward normals.
  quad({x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}, base);  // bottom (-z)
  quad({x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}, base);  // top (+z)
  quad({x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}, base);  // -y
  quad({x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0}, base);  // +y
  quad({x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}, base);  // -x
  quad({x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}, base);  // +x
  // A small open reflector on top, two parts sharing an edge.
  const uint32_t f1 = m.part("bit0/row1/face1");
  const uint32_t f2 = m.part("bit0/row1/face2");
  m.addTriangle(Vec3(0.0, 0.125, z1), Vec3(0.1875, 0.125, z1), Vec3(0.0, 0.25, 0.375), f1);
  quad({0.1875, 0.125, z1}, {0.1875, 0.3125, 0.4375}, {0.0625, 0.3125, 0.5}, {0.0, 0.25, 0.375}, f2);
  m.weld();
  return m;
}

// A rotated, shifted icosahedron plus a tilted trihedral: generic coordinates that float32
// cannot hold exactly.
Mesh genericMesh() {
  Mesh m;
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
                         {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
                         {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
  const int faces[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  const Eigen::Affine3d xf = Eigen::Translation3d(0.0137, -0.0071, 0.0213) *
                             Eigen::AngleAxisd(0.7345, Vec3(0.3, -0.5, 0.8).normalized()) *
                             Eigen::Scaling(0.0123 / std::sqrt(1 + phi * phi));
  const uint32_t ico = m.part("sphere");
  std::vector<uint32_t> ids;
  for (const auto& p : v) ids.push_back(m.addVertex(xf * p));
  for (const auto& f : faces) m.addTriangle(ids[f[0]], ids[f[1]], ids[f[2]], ico);

  const Eigen::Affine3d tri = Eigen::Translation3d(-0.031, 0.017, 0.004) *
                              Eigen::AngleAxisd(0.4123, Vec3::UnitY()) *
                              Eigen::AngleAxisd(-0.2217, Vec3::UnitX());
  const Vec3 o = tri * Vec3(0, 0, 0), a = tri * Vec3(0.0231, 0, 0), b = tri * Vec3(0, 0.0197, 0),
             c = tri * Vec3(0, 0, 0.0343);
  m.addTriangle(o, b, c, m.part("cr/face1"));
  m.addTriangle(o, c, a, m.part("cr/face2"));
  m.addTriangle(o, a, b, m.part("cr/face3"));
  m.weld();
  return m;
}

double maxAbsCoordinate(const Mesh& m) {
  double r = 0;
  for (const auto& v : m.vertices) r = std::max(r, v.cwiseAbs().maxCoeff());
  return r;
}

// First-order bound on the relative area change when every coordinate moves by at most
// eps * max|coordinate|: each corner moves <= sqrt(3) d, each edge vector <= 2 sqrt(3) d, and
// |dA| <= (|de1||e2| + |e1||de2|) / 2 per triangle. Doubled for second-order terms and the
// double-precision sums.
double areaBound(const Mesh& m, double eps) {
  const double d = eps * maxAbsCoordinate(m);
  double dA = 0;
  for (size_t t = 0; t < m.numTriangles(); ++t) {
    const double e1 = (m.corner(t, 1) - m.corner(t, 0)).norm();
    const double e2 = (m.corner(t, 2) - m.corner(t, 0)).norm();
    dA += 0.5 * 2 * std::sqrt(3.0) * d * (e1 + e2);
  }
  return 2 * dA / m.area();
}

std::map<std::string, PartSummary> partsByName(const Mesh& m) {
  std::map<std::string, PartSummary> out;
  for (const auto& p : m.parts()) out[p.name] = p;
  return out;
}

class MeshIo : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    std::replace_if(name.begin(), name.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); }, '_');
    dir_ = fs::temp_directory_path() /
           ("tagforge_mesh_io_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" + name);
    fs::remove_all(dir_);
    ASSERT_TRUE(fs::create_directories(dir_));
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  // Names of everything in the folder (hidden temporary files included).
  std::set<std::string> listing() const {
    std::set<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.insert(e.path().filename().string());
    return out;
  }
  static void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out << bytes;
  }
  static std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
  }
  fs::path dir_;
};

class MeshIoFormat : public MeshIo, public ::testing::WithParamInterface<MeshFormat> {};

std::string formatTestName(const ::testing::TestParamInfo<MeshFormat>& info) {
  return std::string("f") + meshFormatName(info.param);
}

TEST_P(MeshIoFormat, ExactCoordinatesRoundTrip) {
  const Mesh src = exactMesh();
  const std::string path = file("tag" + extensionOf(GetParam()));
  writeMesh(src, path);
  EXPECT_EQ(listing(), std::set<std::string>{"tag" + extensionOf(GetParam())});
  const Mesh back = readMesh(path);
  back.validate();
  EXPECT_EQ(back.numTriangles(), src.numTriangles());
  EXPECT_EQ(back.numVertices(), src.numVertices());  // welded as the source
  EXPECT_NEAR_REL(back.area(), src.area(), 1e-9);
  EXPECT_NEAR_REL(back.signedVolume(), src.signedVolume(), 1e-9);  // orientation kept
  const auto a = src.bbox(), b = back.bbox();
  EXPECT_EQ((a.min() - b.min()).norm(), 0.0);
  EXPECT_EQ((a.max() - b.max()).norm(), 0.0);
}

TEST_P(MeshIoFormat, GenericCoordinatesWithinFloat32Precision) {
  const Mesh src = genericMesh();
  const std::string path = file("ico" + extensionOf(GetParam()));
  writeMesh(src, path);
  const Mesh back = readMesh(path);
  EXPECT_EQ(back.numTriangles(), src.numTriangles());
  EXPECT_EQ(back.numVertices(), src.numVertices());
  // Tolerance from the coordinate precision of the format (float32 everywhere; 6 digits 3MF).
  const double eps = GetParam() == MeshFormat::ThreeMf ? k3mfEps : kFloat32Eps;
  const double tol = areaBound(src, eps);
  EXPECT_LT(tol, GetParam() == MeshFormat::ThreeMf ? 1e-3 : 2e-5);  // the bound is meaningful
  EXPECT_NEAR_REL(back.area(), src.area(), tol);
  const auto a = src.bbox(), b = back.bbox();
  const double d = eps * maxAbsCoordinate(src);
  EXPECT_LE((a.min() - b.min()).cwiseAbs().maxCoeff(), d);
  EXPECT_LE((a.max() - b.max()).cwiseAbs().maxCoeff(), d);
}

TEST_P(MeshIoFormat, MillimetreFileReadsBackInMetres) {
  const Mesh src = exactMesh();
  const std::string path = file("tag_mm" + extensionOf(GetParam()));
  writeMesh(src, path, 1e-3);
  const Mesh metres = readMesh(path, 1e-3);
  EXPECT_EQ(metres.numTriangles(), src.numTriangles());
  EXPECT_NEAR_REL(metres.area(), src.area(), 1e-9);
  EXPECT_NEAR_REL(metres.bbox().diagonal().norm(), src.bbox().diagonal().norm(), 1e-9);
  // The file really holds millimetres.
  const Mesh raw = readMesh(path);
  EXPECT_NEAR_REL(raw.area(), src.area() * 1e6, 1e-9);
  EXPECT_NEAR_REL(raw.bbox().max().x(), src.bbox().max().x() * 1e3, 1e-9);
}

TEST_P(MeshIoFormat, RewriteReplacesFileAndLeavesNoTemporaries) {
  const std::string name = "twice" + extensionOf(GetParam());
  writeMesh(genericMesh(), file(name));
  writeMesh(exactMesh(), file(name));
  EXPECT_EQ(listing(), std::set<std::string>{name});
  EXPECT_EQ(readMesh(file(name)).numTriangles(), exactMesh().numTriangles());
}

TEST_P(MeshIoFormat, EmptyAndGarbageFilesAreInputErrors) {
  const std::string empty = file("empty" + extensionOf(GetParam()));
  writeBytes(empty, "");
  const std::string garbage = file("garbage" + extensionOf(GetParam()));
  std::string bytes;
  for (int i = 0; i < 4000; ++i) bytes.push_back(static_cast<char>((i * 7919 + 13) % 251));
  writeBytes(garbage, bytes);
  const std::string text = file("text" + extensionOf(GetParam()));
  writeBytes(text, "this is not a mesh\nat all\n");
  for (const std::string& path : {empty, garbage, text}) {
    SCOPED_TRACE(path);
    try {
      readMesh(path);
      ADD_FAILURE() << "no error for " << path;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), path);
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

TEST_P(MeshIoFormat, FailedWriteKeepsExistingFile) {
  const std::string path = file("keep" + extensionOf(GetParam()));
  writeMesh(exactMesh(), path);
  const std::string before = readBytes(path);
  Mesh bad = exactMesh();
  bad.vertices[3].x() = std::nan("");
  EXPECT_THROW(writeMesh(bad, path), InputError);
  Mesh huge = exactMesh();
  huge.vertices[0].y() = 1e30;
  EXPECT_THROW(writeMesh(huge, path, 1e-10), InputError);  // beyond float32 in file units
  EXPECT_THROW(writeMesh(Mesh{}, path), InputError);
  EXPECT_EQ(readBytes(path), before);
  EXPECT_EQ(listing(), std::set<std::string>{"keep" + extensionOf(GetParam())});
}

TEST_P(MeshIoFormat, WriteIntoMissingFolderFailsAndLeavesNothing) {
  const std::string path = file("missing/sub/tag" + extensionOf(GetParam()));
  try {
    writeMesh(exactMesh(), path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_TRUE(listing().empty());
}

INSTANTIATE_TEST_SUITE_P(MeshIo, MeshIoFormat, ::testing::ValuesIn(kAllFormats), formatTestName);

TEST_F(MeshIo, PartNamesSurviveGlbAndObj) {
  const Mesh src = exactMesh();
  const auto want = partsByName(src);
  for (MeshFormat f : {MeshFormat::Glb, MeshFormat::Obj}) {
    SCOPED_TRACE(meshFormatName(f));
    const std::string path = file("parts" + extensionOf(f));
    writeMesh(src, path);
    const Mesh back = readMesh(path);
    const auto got = partsByName(back);
    ASSERT_EQ(got.size(), want.size());
    for (const auto& [name, part] : want) {
      ASSERT_TRUE(got.count(name)) << name;
      EXPECT_EQ(got.at(name).triangles, part.triangles) << name;
      EXPECT_NEAR_REL(got.at(name).area_m2, part.area_m2, 1e-9);
    }
  }
}

TEST_F(MeshIo, FormatsWithoutNamesGiveOnePartPerFileMesh) {
  // STL and PLY have no place for names; assimp's 3MF writer stores none either. Whatever
  // labels come back, every triangle belongs to a part and none carries a source label.
  const Mesh src = exactMesh();
  for (MeshFormat f : {MeshFormat::Stl, MeshFormat::Ply, MeshFormat::ThreeMf}) {
    SCOPED_TRACE(meshFormatName(f));
    const std::string p = file("noname" + extensionOf(f));
    writeMesh(src, p);
    const Mesh back = readMesh(p);
    back.validate();
    size_t total = 0;
    for (const auto& part : back.parts()) {
      total += part.triangles;
      EXPECT_FALSE(part.name.empty());
      EXPECT_EQ(partsByName(src).count(part.name), 0u) << part.name;
    }
    EXPECT_EQ(total, src.numTriangles());
  }
}

TEST_F(MeshIo, FormatFromPath) {
  EXPECT_EQ(meshFormatFromPath("a/b/tag.stl"), MeshFormat::Stl);
  EXPECT_EQ(meshFormatFromPath("TAG.STL"), MeshFormat::Stl);
  EXPECT_EQ(meshFormatFromPath("x.Obj"), MeshFormat::Obj);
  EXPECT_EQ(meshFormatFromPath("x.ply"), MeshFormat::Ply);
  EXPECT_EQ(meshFormatFromPath("x.GLB"), MeshFormat::Glb);
  EXPECT_EQ(meshFormatFromPath("dir.v2/x.3MF"), MeshFormat::ThreeMf);
  try {
    meshFormatFromPath("dir/tag.xyz");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "dir/tag.xyz");
    EXPECT_EQ(e.message(), "unknown mesh format '.xyz'; allowed: .stl, .obj, .ply, .glb, .3mf");
    EXPECT_NE(std::string(e.what()).find("dir/tag.xyz"), std::string::npos);
  }
  EXPECT_THROW(meshFormatFromPath("noextension"), InputError);
  EXPECT_THROW(meshFormatFromPath("tag.stl.gz"), InputError);
}

TEST_F(MeshIo, UnknownExtensionWritesNothing) {
  const std::string path = file("tag.xyz");
  try {
    writeMesh(exactMesh(), path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
    EXPECT_NE(e.message().find("'.xyz'"), std::string::npos);
  }
  EXPECT_TRUE(listing().empty());
}

void expectReadError(const std::string& path, const std::string& messageStart) {
  SCOPED_TRACE(path);
  try {
    readMesh(path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_EQ(e.message().rfind(messageStart, 0), 0u) << e.message();
  }
}

TEST_F(MeshIo, MissingFileAndFolderAreInputErrors) {
  expectReadError(file("does_not_exist.stl"), "cannot read mesh: no such file");
  fs::create_directories(dir_ / "folder.stl");
  expectReadError(file("folder.stl"), "cannot read mesh: ");
}

// A file that exists and opens but whose bytes cannot be read, made without permissions (the
// documented set-up runs as root, which reads any file): a link to /proc/self/mem, whose
// offset 0 is not mapped, so every read fails with EIO.
TEST_F(MeshIo, UnreadableFileIsInputError) {
  const std::string locked = file("locked.stl");
  fs::create_symlink("/proc/self/mem", locked);
  ASSERT_TRUE(fs::exists(locked));
  expectReadError(locked, "cannot read mesh: ");
}

TEST_F(MeshIo, GarbageTextIsNoTriangles) {
  const std::string path = file("words.obj");
  writeBytes(path, "this is not a mesh\nat all\n");
  expectReadError(path, "mesh file holds no triangles");
}

TEST_F(MeshIo, ObjWithoutTrianglesIsInputError) {
  // Parses fine (points and a line only) but holds no surface.
  const std::string path = file("lines.obj");
  writeBytes(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\np 3\n");
  try {
    readMesh(path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_NE(e.message().find("no triangles"), std::string::npos) << e.message();
  }
}

TEST_F(MeshIo, LargePartKeepsTriangleCount) {
  // One part with more than 65535 vertices: GLB must switch to 32-bit indices, PLY/3MF must
  // keep every face. Coordinates are multiples of 1/16 below 100 (exact in every format).
  Mesh m;
  const uint32_t p = m.part("grid");
  const int n = 260;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) m.addVertex(Vec3(i / 16.0, j / 16.0, ((i * j) % 7) / 16.0));
  for (int i = 0; i + 1 < n; ++i)
    for (int j = 0; j + 1 < n; ++j) {
      const auto a = static_cast<uint32_t>(i * n + j), b = a + static_cast<uint32_t>(n);
      m.addTriangle(a, b, b + 1, p);
      m.addTriangle(a, b + 1, a + 1, p);
    }
  ASSERT_GT(m.numVertices(), 65536u);
  for (MeshFormat f : {MeshFormat::Glb, MeshFormat::Ply, MeshFormat::ThreeMf}) {
    SCOPED_TRACE(meshFormatName(f));
    const std::string path = file("grid" + extensionOf(f));
    writeMesh(m, path);
    const Mesh back = readMesh(path);
    EXPECT_EQ(back.numTriangles(), m.numTriangles());
    EXPECT_EQ(back.numVertices(), m.numVertices());
    EXPECT_NEAR_REL(back.area(), m.area(), 1e-9);
  }
}

TEST_F(MeshIo, ReadsForeignFilesAndAppliesNodeTransforms) {
  // Hand-written OBJ with a quad (triangulated on import) and unnamed geometry.
  const std::string obj = file("quad.obj");
  writeBytes(obj, "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nf 1 2 3 4\n");
  const Mesh q = readMesh(obj, 0.5);
  EXPECT_EQ(q.numTriangles(), 2u);
  EXPECT_EQ(q.numVertices(), 4u);
  EXPECT_NEAR_REL(q.area(), 0.5, 1e-12);
  EXPECT_NEAR_REL(q.triangleNormal(0).z(), 1.0, 1e-12);

  // Hand-written glTF (embedded buffer) with a node translation and a mirror scale: the
  // transform applies and the mirrored winding is flipped so the normal stays physical.
  const std::string gltf = file("node.gltf");
  // 3 float32 positions (0,0,0) (1,0,0) (0,1,0), base64.
  writeBytes(gltf, R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
    "nodes":[{"mesh":0,"translation":[10,0,0],"scale":[-1,1,1]}],
    "meshes":[{"name":"plate","primitives":[{"attributes":{"POSITION":0}}]}],
    "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
    "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36}],
    "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}]})");
  const Mesh g = readMesh(gltf);
  ASSERT_EQ(g.numTriangles(), 1u);
  EXPECT_EQ(g.partOf(0), "plate");
  EXPECT_NEAR_REL(g.bbox().min().x(), 9.0, 1e-12);
  EXPECT_NEAR_REL(g.bbox().max().x(), 10.0, 1e-12);
  EXPECT_NEAR_REL(g.triangleNormal(0).z(), 1.0, 1e-12);
}

}  // namespace
}  // namespace tagforge::geometry
