// [hardening] Crash isolation of the mesh importer (geometry/mesh_io.cpp, docs/hardening.md):
// assimp runs in a forked child; its aborts and hangs become InputErrors naming the file (exit 2,
// no output, earlier outputs intact), and a good file imports bit for bit as in-process.
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "cli_harness.h"
#include "core/error.h"
#include "geometry/mesh_io.h"

namespace tagforge::hardening {
namespace {

using geometry::Mesh;
using geometry::MeshFormat;
using geometry::MeshImportIsolation;
using geometry::Vec3;

const std::string kEarlier = "EARLIER OUTPUT, must survive a failed run\n";

// The fuzz target's selector (tests/fuzz/fuzz_mesh.cpp): first byte % 6 picks the extension.
const char* const kFuzzExt[] = {"stl", "obj", "ply", "glb", "3mf", "off"};

fs::path knownDir() { return fs::path(sourceDir()) / "tests" / "fuzz" / "known"; }

class MeshIsolation : public CliHarness {
 protected:
  // A known/ file (selector byte + file) written as io/NAME.EXT; returns its path.
  fs::path reproducer(const std::string& name) const {
    const std::string bytes = slurp(knownDir() / name);
    EXPECT_FALSE(bytes.empty()) << name;
    if (bytes.empty()) return {};
    const char* ext = kFuzzExt[static_cast<unsigned char>(bytes[0]) % 6];
    return write(name + "." + ext, bytes.substr(1));
  }
};

// A generic mesh in two parts (coordinates that are not round in any base), so that float32
// rounding, node transforms and the weld all have something to do.
Mesh genericMesh() {
  Mesh m;
  const uint32_t a = m.part("bit0/face1"), b = m.part("base");
  const double s = 0.0137;
  for (int i = 0; i < 6; ++i) {
    const double t = 0.7 + 1.1 * i, u = t + 0.9;
    const Vec3 c(0.013 * i, -0.021 * i, 0.0031 * i * i);
    m.addTriangle(c, c + s * Vec3(std::cos(t), std::sin(t), 0.37),
                  c + s * Vec3(std::cos(u), std::sin(u), -0.29), i % 2 ? a : b);
  }
  m.weld();
  return m;
}

void expectBitIdentical(const Mesh& x, const Mesh& y, const std::string& what) {
  ASSERT_EQ(x.vertices.size(), y.vertices.size()) << what;
  for (size_t v = 0; v < x.vertices.size(); ++v)
    EXPECT_EQ(std::memcmp(x.vertices[v].data(), y.vertices[v].data(), 3 * sizeof(double)), 0)
        << what << " vertex " << v << ": " << x.vertices[v].transpose() << " vs " << y.vertices[v].transpose();
  EXPECT_EQ(x.triangles, y.triangles) << what;
  EXPECT_EQ(x.triPart, y.triPart) << what;
  EXPECT_EQ(x.partNames, y.partNames) << what;
}

// Both known assimp aborts (ai_assert) through `tagforge mesh` and `tagforge rcs`: exit 2, the
// file named, nothing written, earlier outputs intact.
TEST_F(MeshIsolation, KnownAssimpAbortsExit2ThroughMeshAndRcs) {
  write("out.stl", kEarlier);
  write("out.csv", kEarlier);
  write("out.json", kEarlier);
  for (const char* name : {"assimp_3mf_zip_ai_assert_abort", "assimp_off_triangulate_ai_assert_abort"}) {
    const fs::path in = reproducer(name);
    const std::vector<std::string> pieces = {"error: " + in.string() + ": ",
                                             "the mesh importer (assimp) aborted on this file", "signal 6",
                                             "assimp: ai_assert failure in ./code/"};
    expectRefused("mesh " + in.string() + " -o " + path("out.stl").string(), pieces);
    // assimp's assert line is folded into the message: stderr is the one error line.
    const RunResult r = run("mesh " + in.string() + " -o " + path("out.stl").string());
    EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    expectRefused("rcs " + in.string() + " --freq 79GHz --theta 0 --method po -o " + path("out.csv").string(), pieces);
  }
}

// Every reproducer in tests/fuzz/known/ (assimp aborts, leaks and whatever the fuzzer's crash
// artifacts were classified into) gives exit 2 through the isolated CLI path.
TEST_F(MeshIsolation, EveryKnownReproducerExit2) {
  write("out.stl", kEarlier);
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(knownDir())) {
    const std::string name = e.path().filename().string();
    if (name.rfind("assimp_", 0) != 0) continue;  // seed_* are good files
    const fs::path in = reproducer(name);
    // Some are importer hangs (assimp_fuzz_hang_*): a short limit keeps the test fast.
    const auto before = snapshot();
    const RunResult r = run("mesh " + in.string() + " -o " + path("out.stl").string(), "TAGFORGE_MESH_IMPORT_TIMEOUT_S=3");
    EXPECT_EQ(r.code, 2) << name << "\nstderr: " << r.err;
    const std::string line = "error: " + in.string() + ": ";
    if (std::getenv("TAGFORGE_SANITIZED")) {
      // Instrumented, the child's ASan prints its own report of a crash inside assimp (passed
      // through to stderr) before it dies: the error line then follows that report.
      EXPECT_TRUE(r.err.rfind(line, 0) == 0 || r.err.find("\n" + line) != std::string::npos) << name << "\nstderr: " << r.err;
    } else {
      EXPECT_EQ(r.err.rfind(line, 0), 0u) << name << "\nstderr: " << r.err;
    }
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(snapshot(), before) << name << ": a failed run changed the folder";
    fs::remove(in);
    ++n;
  }
  EXPECT_GE(n, 3u) << "the known reproducers are missing from " << knownDir();
}

// The parent survives an abort in the child, and the error names the file.
TEST_F(MeshIsolation, AbortInTheChildIsAnInputError) {
  const fs::path in = reproducer("assimp_off_triangulate_ai_assert_abort");
  try {
    geometry::readMesh(in.string());
    ADD_FAILURE() << "no error for " << in;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), in.string());
    EXPECT_NE(e.message().find("aborted on this file"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("ai_assert failure in ./code/PostProcessing/TriangulateProcess.cpp"), std::string::npos)
        << e.message();
  }
}

// A good file of each format imports bit for bit as in-process (metres and millimetres).
TEST_F(MeshIsolation, ChildImportIsBitIdenticalToInProcess) {
  const Mesh m = genericMesh();
  for (MeshFormat f : {MeshFormat::Stl, MeshFormat::Obj, MeshFormat::Ply, MeshFormat::Glb, MeshFormat::ThreeMf}) {
    const std::string p = path(std::string("good.") + geometry::meshFormatName(f)).string();
    geometry::writeMesh(m, p);
    for (double unit : {1.0, 1e-3}) {
      const Mesh child = geometry::readMesh(p, unit, MeshImportIsolation::Child);
      const Mesh here = geometry::readMesh(p, unit, MeshImportIsolation::InProcess);
      EXPECT_GT(child.numTriangles(), 0u) << p;
      expectBitIdentical(child, here, p + " unit " + std::to_string(unit));
    }
  }
}

// assimp's own error text (a DeadlyImportError inside ReadFile) reaches the parent unchanged.
TEST_F(MeshIsolation, ImporterMessagesAreKept) {
  // Binary STL header claiming 1000 triangles, with none of them in the file.
  std::string stl(80, 'x');
  const uint32_t count = 1000;
  stl.append(reinterpret_cast<const char*>(&count), 4);
  const std::string p = write("short.stl", stl).string();
  std::string child, here;
  try {
    geometry::readMesh(p, 1.0, MeshImportIsolation::Child);
  } catch (const InputError& e) {
    child = e.message();
  }
  try {
    geometry::readMesh(p, 1.0, MeshImportIsolation::InProcess);
  } catch (const InputError& e) {
    here = e.message();
  }
  EXPECT_NE(here.find("cannot read mesh: "), std::string::npos) << here;
  EXPECT_GT(here.size(), std::string("cannot read mesh: ").size() + 5) << here;
  EXPECT_EQ(child, here);
}

// A hang in the importer (test hook: the child sleeps) is stopped at the limit: exit 2 naming
// the limit, quickly, nothing written.
TEST_F(MeshIsolation, HangingImporterIsStoppedAtTheLimit) {
  const Mesh m = genericMesh();
  const std::string in = path("good.stl").string();
  geometry::writeMesh(m, in);
  write("out.stl", kEarlier);
  const auto before = snapshot();
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult r = run("mesh " + in + " -o " + path("out.stl").string(),
                          "TAGFORGE_TEST_MESH_IMPORT_SLEEP_S=60 TAGFORGE_MESH_IMPORT_TIMEOUT_S=0.5");
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("error: " + in + ": "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did not finish within 0.5 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("TAGFORGE_MESH_IMPORT_TIMEOUT_S"), std::string::npos) << r.err;
  EXPECT_LT(secs, 20.0) << "the child was not stopped at the 0.5 s limit";
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(snapshot(), before);
}

// The same in this process: the killed child is reaped (no zombie left), and a bad limit value
// is an InputError.
TEST_F(MeshIsolation, TimeoutReapsTheChildAndBadLimitIsRefused) {
  const std::string in = path("good.obj").string();
  geometry::writeMesh(genericMesh(), in);
  ::setenv("TAGFORGE_TEST_MESH_IMPORT_SLEEP_S", "30", 1);
  ::setenv("TAGFORGE_MESH_IMPORT_TIMEOUT_S", "0.2", 1);
  std::string msg;
  try {
    geometry::readMesh(in);
  } catch (const InputError& e) {
    msg = e.message();
  }
  ::unsetenv("TAGFORGE_TEST_MESH_IMPORT_SLEEP_S");
  EXPECT_NE(msg.find("did not finish within 0.2 s"), std::string::npos) << msg;
  errno = 0;
  EXPECT_EQ(::waitpid(-1, nullptr, WNOHANG), -1) << "a child process is left over";
  EXPECT_EQ(errno, ECHILD);

  ::setenv("TAGFORGE_MESH_IMPORT_TIMEOUT_S", "soon", 1);
  EXPECT_THROW(geometry::readMesh(in), InputError);
  ::unsetenv("TAGFORGE_MESH_IMPORT_TIMEOUT_S");
  EXPECT_GT(geometry::readMesh(in).numTriangles(), 0u);
}

}  // namespace
}  // namespace tagforge::hardening
