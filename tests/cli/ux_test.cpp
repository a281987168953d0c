// [ux] What a new user trips over. Output paths are validated before any work: a folder where a file is written, a missing
// or non-folder parent, or an output that is one of the inputs is bad input (exit 2) with the path
// in the message, nothing written (no temporary file, no checkpoint) and no "internal error".
// Angle and frequency lists in any order are a valid `rcs` request. One unit vocabulary:
// --in-units for files read, --out-units for files written, the input unit in the sidecar.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "support/cli.h"

namespace fs = std::filesystem;

namespace {

using tagforge::test::RunResult;

const std::string kSrc = TAGFORGE_SOURCE_DIR;
const std::string kTri = R"({"type": "trihedral", "a1": "20 mm", "a2": "20 mm", "a3": "20 mm"})";

class OutputPaths : public tagforge::test::TempDirTest {
 protected:
  OutputPaths() : TempDirTest("tagforge_outpaths_") {}
  void SetUp() override {
    TempDirTest::SetUp();
    fs::create_directories(dir_ / "adir");
    write("afile", "not a folder\n");
    tri_ = write("tri.json", kTri).string();
    before_ = listing();
  }
  // Every path below the test folder (files and folders), recursively.
  std::set<std::string> listing() const {
    std::set<std::string> s;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) s.insert(fs::relative(e.path(), dir_).string());
    return s;
  }
  // Runs the command; expects exit 2, `path` and `words` in the error line, no internal error,
  // and nothing new in the test folder.
  void expectRefused(const std::string& args, const std::string& path, const std::string& words) {
    const RunResult r = run(args);
    SCOPED_TRACE("tagforge " + args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("error: " + path + ": "), std::string::npos) << "stderr: " << r.err << "\nexpected the path " << path;
    EXPECT_NE(r.err.find(words), std::string::npos) << "stderr: " << r.err << "\nexpected words: " << words;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    const std::set<std::string> after = listing();
    std::vector<std::string> added;
    for (const auto& p : after)
      if (!before_.count(p)) added.push_back(p);
    EXPECT_TRUE(added.empty()) << "written: " << (added.empty() ? "" : added.front()) << " (" << added.size() << " new paths)";
  }
  std::string d(const std::string& name) const { return (dir_ / name).string(); }
  std::string tri_;
  std::set<std::string> before_;
};

TEST_F(OutputPaths, CheckJunitFolderIsRefusedBeforeTheRules) {
  expectRefused("check " + kSrc + "/examples/design_pass.json --junit " + d("adir"), d("adir"), "is a folder");
}

TEST_F(OutputPaths, CheckJunitInsideAFileIsRefused) {
  expectRefused("check " + kSrc + "/examples/design_pass.json --junit " + d("afile/rules.xml"), d("afile/rules.xml"), "is not a folder");
}

TEST_F(OutputPaths, SimulateCaptureFolderIsRefused) {
  expectRefused("simulate " + kSrc + "/examples/millisign_8bit.json --at 12.6,45,0 --write-capture " + d("adir") + " --format ti",
                d("adir"), "is a folder");
}

TEST_F(OutputPaths, SarImageFolderIsRefused) {
  expectRefused("readout sar " + kSrc + "/examples/sar_fig2a.json --image " + d("adir"), d("adir"), "is a folder");
}

TEST_F(OutputPaths, SlantCloudFolderIsRefused) {
  expectRefused("readout slant " + kSrc + "/examples/millisign_8bit.json --at 12.6,45,0 --frames 1 --cloud " + d("adir"), d("adir"),
                "is a folder");
}

TEST_F(OutputPaths, SlantMapFolderLeavesNoCheckpoint) {
  expectRefused("readout slant " + kSrc + "/examples/millisign_8bit.json --range 10 --theta 45 --phi 0 -o " + d("adir"), d("adir"),
                "is a folder");
  EXPECT_FALSE(fs::exists(d("adir.ckpt")));
}

TEST_F(OutputPaths, RcsMapFolderAndMissingParentAreRefused) {
  fs::create_directories(dir_ / "m.csv");
  before_ = listing();
  expectRefused("rcs " + tri_ + " --freq 10GHz --theta 0:10:5 -o " + d("m.csv"), d("m.csv"), "is a folder");
  expectRefused("rcs " + tri_ + " --freq 10GHz --theta 0:10:5 -o " + d("nope/m.csv"), d("nope/m.csv"), "does not exist");
}

TEST_F(OutputPaths, MeshOverTheInputIsRefused) {
  const std::string stl = write("in.stl", "").string();
  fs::remove(stl);
  ASSERT_EQ(run("mesh " + tri_ + " -o " + stl).code, 0);
  before_ = listing();
  expectRefused("mesh " + stl + " -o " + stl, stl, "would overwrite the input");
}

TEST_F(OutputPaths, ReportFolderAndDesignFolderOverAFileAreRefused) {
  expectRefused("report " + kSrc + "/examples/design_pass.json -o " + d("adir"), d("adir"), "is a folder");
  expectRefused("design " + kSrc + "/examples/requirements_millisign.json -o " + d("afile"), d("afile"), "is not a folder");
  expectRefused("fab " + tri_ + " -o " + d("afile"), d("afile"), "is not a folder");
}

// An angle list out of order is computed and written in ascending order (today: exit 3 after
// the sweep); a monotonic decreasing list keeps its order.
TEST_F(OutputPaths, RcsAnglesInAnyOrder) {
  const RunResult r = run("rcs " + tri_ + " --freq 10GHz --theta 54.7356,40,70,40 --phi 45 --method po -o " + d("m.csv") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("ascending order"), std::string::npos) << r.err;
  const tagforge::Json side = tagforge::Json::parse(tagforge::test::slurp(d("m.json")));
  const std::vector<double> theta = side.at("theta_deg").get<std::vector<double>>();
  ASSERT_EQ(theta.size(), 3u) << side.dump();
  EXPECT_NEAR(theta[0], 40.0, 1e-9);
  EXPECT_NEAR(theta[1], 54.7356, 1e-9);
  EXPECT_NEAR(theta[2], 70.0, 1e-9);

  const RunResult dn = run("rcs " + tri_ + " --freq 10GHz --theta 70,55,40 --phi 45 --method po -o " + d("n.csv"));
  ASSERT_EQ(dn.code, 0) << dn.err;
  const tagforge::Json side2 = tagforge::Json::parse(tagforge::test::slurp(d("n.json")));
  const std::vector<double> t2 = side2.at("theta_deg").get<std::vector<double>>();
  ASSERT_EQ(t2.size(), 3u);
  EXPECT_NEAR(t2[0], 70.0, 1e-9);
  EXPECT_NEAR(t2[2], 40.0, 1e-9);
}

// `mesh cube_mm.stl --units mm` used to write a 1000x larger mesh silently: --units in `mesh` is
// the unit written. It now warns (deprecated, names --in-units); `info` warns on a millimetre file
// read as metres; the RCS sidecar records the unit the mesh was read in.
TEST_F(OutputPaths, OneUnitVocabulary) {
  const std::string mm = d("tri_mm.stl");
  ASSERT_EQ(run("mesh " + tri_ + " --out-units mm -o " + mm).code, 0);

  const RunResult legacy = run("mesh " + mm + " --units mm -o " + d("conv.stl"));
  ASSERT_EQ(legacy.code, 0) << legacy.err;
  EXPECT_NE(legacy.err.find("deprecated"), std::string::npos) << legacy.err;
  EXPECT_NE(legacy.err.find("--in-units"), std::string::npos) << legacy.err;

  const RunResult asMetres = run("info " + mm + " --json");
  ASSERT_EQ(asMetres.code, 0) << asMetres.err;
  EXPECT_NE(asMetres.err.find("implausibly large"), std::string::npos) << asMetres.err;
  EXPECT_NE(asMetres.err.find("--in-units mm"), std::string::npos) << asMetres.err;

  const RunResult asMm = run("info " + mm + " --in-units mm --json");
  ASSERT_EQ(asMm.code, 0) << asMm.err;
  EXPECT_EQ(asMm.err.find("implausibly"), std::string::npos) << asMm.err;
  const tagforge::Json info = tagforge::Json::parse(asMm.out);
  EXPECT_EQ(info.at("input_units"), "mm") << info.dump();

  // Read in mm: a trihedral of 20 mm edges has three right-triangle faces of 200 mm^2 each.
  EXPECT_NEAR(info.at("area_m2").get<double>(), 3 * 0.5 * 0.02 * 0.02, 1e-9) << info.dump();
  // --in-units mm and --out-units mm round-trip the area (to float32 STL precision).
  const RunResult rt = run("mesh " + mm + " --in-units mm --out-units mm -o " + d("rt.stl") + " --json");
  ASSERT_EQ(rt.code, 0) << rt.err;
  const RunResult rtInfo = run("info " + d("rt.stl") + " --in-units mm --json");
  ASSERT_EQ(rtInfo.code, 0) << rtInfo.err;
  EXPECT_NEAR(tagforge::Json::parse(rtInfo.out).at("area_m2").get<double>(), 6e-4, 1e-9) << rtInfo.out;

  const RunResult r = run("rcs " + mm + " --in-units mm --freq 10GHz --theta 0 --method po -o " + d("m.csv"));
  ASSERT_EQ(r.code, 0) << r.err;
  const tagforge::Json side = tagforge::Json::parse(tagforge::test::slurp(d("m.json")));
  EXPECT_EQ(side.value("input_units", std::string("(absent)")), "mm") << side.dump();
}

// Long runs are not silent in a CI log: with stderr not a terminal, `rcs` prints progress lines
// with the elapsed time and an estimate (none before [ux]); --quiet silences them.
TEST_F(OutputPaths, ProgressLinesOnANonTerminal) {
  const std::string args = "rcs " + tri_ + " --freq 10GHz --theta 0:90:1 --phi 0:10:5 --method po -o " + d("p.csv");
  const RunResult r = run(args);
  ASSERT_EQ(r.code, 0) << r.err;
  size_t lines = 0;
  for (size_t at = r.err.find("rcs: "); at != std::string::npos; at = r.err.find("rcs: ", at + 1))
    if (r.err.find(" directions (", at) != std::string::npos) ++lines;
  EXPECT_GE(lines, 1u) << r.err;
  EXPECT_NE(r.err.find("273/273 directions (100 %)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("elapsed"), std::string::npos) << r.err;
  const RunResult q = run("--quiet " + args);
  ASSERT_EQ(q.code, 0) << q.err;
  EXPECT_EQ(q.err.find("directions ("), std::string::npos) << q.err;
}

// Traps that became errors or warnings that say what to do.
TEST_F(OutputPaths, TrapsSayWhatToDo) {
  // `--freq 79` ran at 79 Hz without a word.
  expectRefused("rcs " + tri_ + " --freq 79 --theta 0 -o " + d("m.csv"), "--freq", "a bare number is Hz");
  // A duplicate key was accepted (last wins) though unknown keys are errors.
  const std::string dup = write("dup.json", R"({"type": "trihedral", "a1": "20 mm", "a2": "20 mm", "a3": "20 mm", "a1": "30 mm"})").string();
  before_ = listing();
  expectRefused("mesh " + dup + " -o " + d("dup.stl"), dup, "duplicate key 'a1'");
  const RunResult r = run("mesh " + dup + " -o " + d("dup.stl"));
  EXPECT_NE(r.err.find(dup + ": /a1: "), std::string::npos) << r.err;
  // Nested: the pointer names the object holding the duplicate.
  const std::string dup2 = write("dup2.json", R"({"type": "cr_array_tag", "bits": "101", "d_x": "75 mm", "n_y": 2, "p_y": "36 mm",
    "cr": {"a1": "23 mm", "a2": "23 mm", "a3": "69.1 mm", "a2": "24 mm"}, "base": {"thickness": "3 mm", "margin": "3 mm"}})").string();
  before_ = listing();
  expectRefused("mesh " + dup2 + " -o " + d("dup.stl"), dup2, "/cr/a2: duplicate key");
  // A requirements theta in radians without the unit: the error names the file and the field
  // (before: an SBR ray-limit error about --rays-per-lambda, a flag `design` does not have).
  std::string req = tagforge::test::slurp(kSrc + "/examples/requirements_millisign.json");
  const std::string from = R"("theta": ["30 deg", "60 deg"])";
  ASSERT_NE(req.find(from), std::string::npos);
  req.replace(req.find(from), from.size(), R"("theta": [0.5, 1.0])");
  const std::string reqPath = write("req_rad.json", req).string();
  before_ = listing();
  expectRefused("design " + reqPath + " -o " + d("design_out"), reqPath, "/read_region/theta: ");
  const RunResult rr = run("design " + reqPath + " -o " + d("design_out"));
  EXPECT_NE(rr.err.find("bare numbers are degrees"), std::string::npos) << rr.err;
  // PO on a corner reflector says it is single bounce.
  const RunResult po = run("rcs " + tri_ + " --freq 10GHz --theta 54.7356 --phi 45 --method po -o " + d("po.csv"));
  ASSERT_EQ(po.code, 0) << po.err;
  EXPECT_NE(po.err.find("single bounce"), std::string::npos) << po.err;
}

}  // namespace
