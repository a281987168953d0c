// End-to-end tests of the tagforge command: exit codes, messages, --json, and that bad input
// writes no output file and leaves an earlier one intact.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <cmath>
#include <complex>
#include <fstream>
#include <map>
#include <set>
#include <random>
#include <sstream>

#include "core/json_reader.h"
#include "support/cli.h"

namespace fs = std::filesystem;
using tagforge::Json;

namespace {

using tagforge::test::RunResult;
using tagforge::test::slurp;

class Cli : public tagforge::test::TempDirTest {
 protected:
  Cli() : TempDirTest("tagforge_cli_") {}
  // Files in the test folder other than the inputs we wrote.
  std::vector<std::string> outputs(const std::vector<std::string>& inputs) const {
    std::vector<std::string> out;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      const std::string n = entry.path().filename().string();
      if (std::find(inputs.begin(), inputs.end(), n) == inputs.end()) out.push_back(n);
    }
    return out;
  }
  // Runs `mesh SPEC -o out.stl` on a spec text and checks: exit 2, the message names the file
  // and the pointer, and no file was written.
  void expectBadSpec(const std::string& spec, const std::string& pointer, const std::string& words) {
    const fs::path in = write("spec.json", spec);
    const RunResult r = run("mesh " + in.string() + " -o " + (dir_ / "out.stl").string());
    EXPECT_EQ(r.code, 2) << r.err;
    const std::string expected = "error: " + in.string() + ": " + pointer + ": ";
    EXPECT_NE(r.err.find(expected), std::string::npos) << "stderr: " << r.err << "\nexpected: " << expected;
    EXPECT_NE(r.err.find(words), std::string::npos) << "stderr: " << r.err << "\nexpected words: " << words;
    EXPECT_EQ(outputs({"spec.json"}), std::vector<std::string>{}) << "an output file was written";
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
};

const std::string kGood = R"({"type": "cr_array_tag", "bits": "101", "d_x": "75 mm", "n_y": 2, "p_y": "36 mm",
  "cr": {"a1": "23 mm", "a2": "23 mm", "a3": "69.1 mm"}, "base": {"thickness": "3 mm", "margin": "3 mm"}})";

std::string with(const std::string& from, const std::string& to) {
  std::string t = kGood;
  const size_t at = t.find(from);
  if (at == std::string::npos) throw std::logic_error("test bug: no " + from);
  t.replace(at, from.size(), to);
  return t;
}

}  // namespace

TEST_F(Cli, GoodSpecWritesStlAndJsonSummary) {
  const fs::path in = write("spec.json", kGood);
  const fs::path out = dir_ / "tag.stl";
  const RunResult r = run("mesh " + in.string() + " -o " + out.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
  const Json j = Json::parse(r.out);  // stdout is exactly one JSON object
  for (const char* key : {"triangles", "area_m2", "bbox_min_m", "bbox_max_m", "closed", "volume_m3", "mass_kg", "parts"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["closed"], false);
  EXPECT_TRUE(j["volume_m3"].is_null());
  EXPECT_TRUE(j["mass_kg"].is_null());
  EXPECT_EQ(j["parts"].size(), 2u * 2u * 3u + 1u);
  EXPECT_EQ(outputs({"spec.json"}), std::vector<std::string>{"tag.stl"});  // no temporary left
}

TEST_F(Cli, SolidHasVolumeAndMass) {
  const fs::path in = write("spec.json", kGood);
  const RunResult r = run("info " + in.string() + " --solid --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_EQ(j["closed"], true);
  ASSERT_TRUE(j["volume_m3"].is_number());
  EXPECT_NEAR(j["mass_kg"].get<double>(), 2700.0 * j["volume_m3"].get<double>(), 1e-9);
}

TEST_F(Cli, InfoOnMeshFileHonoursUnits) {
  const fs::path in = write("plate.json", R"({"type": "plate", "width": "100 mm", "height": "50 mm"})");
  ASSERT_EQ(run("mesh " + in.string() + " -o " + (dir_ / "plate.obj").string() + " --units mm").code, 0);
  const RunResult r = run("info " + (dir_ / "plate.obj").string() + " --units mm --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  EXPECT_NEAR(j["area_m2"].get<double>(), 0.005, 1e-12);
  EXPECT_EQ(j["triangles"], 2);
}

TEST_F(Cli, HelpOnEveryCommand) {
  for (const char* cmd : {"", "mesh ", "info "}) {
    const RunResult r = run(std::string(cmd) + "--help");
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << cmd << r.out;
  }
}

TEST_F(Cli, UsageErrorsExit2) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  EXPECT_EQ(run("mesh").code, 2);
}

TEST_F(Cli, BadUnknownKey) { expectBadSpec(with("\"n_y\": 2", "\"n_y\": 2, \"nY\": 3"), "/nY", "unknown key"); }
TEST_F(Cli, BadUnknownNestedKey) { expectBadSpec(with("\"a1\": \"23 mm\"", "\"a1\": \"23 mm\", \"size\": 1"), "/cr/size", "unknown key"); }
TEST_F(Cli, BadWrongType) { expectBadSpec(with("\"n_y\": 2", "\"n_y\": \"two\""), "/n_y", "expected an integer"); }
TEST_F(Cli, BadWrongTypeObject) { expectBadSpec(with("\"cr\": {", "\"cr\": 5, \"x\": {"), "/cr", "expected an object"); }
TEST_F(Cli, BadMissingField) { expectBadSpec(with("\"d_x\": \"75 mm\", ", ""), "/d_x", "missing required field"); }
TEST_F(Cli, BadMissingType) { expectBadSpec(R"({"width": 1})", "/type", "missing required field"); }
TEST_F(Cli, BadZeroLength) { expectBadSpec(with("\"a1\": \"23 mm\"", "\"a1\": 0"), "/cr/a1", "out of range"); }
TEST_F(Cli, BadNegativeLength) { expectBadSpec(with("\"d_x\": \"75 mm\"", "\"d_x\": \"-75 mm\""), "/d_x", "out of range"); }
TEST_F(Cli, BadNaNLength) { expectBadSpec(with("\"a3\": \"69.1 mm\"", "\"a3\": \"NaN mm\""), "/cr/a3", "number"); }
TEST_F(Cli, BadUnknownUnit) { expectBadSpec(with("\"p_y\": \"36 mm\"", "\"p_y\": \"36 mil\""), "/p_y", "unknown length unit 'mil'"); }
TEST_F(Cli, BadBits) { expectBadSpec(with("\"101\"", "\"10x1\""), "/bits", "must be '0' or '1'"); }
TEST_F(Cli, BadOverlappingCrsAlongX) { expectBadSpec(with("\"75 mm\"", "\"50 mm\""), "/d_x", "overlap"); }
TEST_F(Cli, BadOverlappingCrsAlongY) { expectBadSpec(with("\"36 mm\"", "\"20 mm\""), "/p_y", "overlap"); }
TEST_F(Cli, BadUnknownType) { expectBadSpec(R"({"type": "horn"})", "/type", "unknown spec type"); }
TEST_F(Cli, BadPlateTransform) {
  expectBadSpec(R"({"type": "plate", "width": 1, "height": 1, "transform": {"rotate_deg": [0, 0]}})", "/transform/rotate_deg", "3 angles");
}

TEST_F(Cli, BadJsonSyntax) {
  const fs::path in = write("spec.json", "{\"type\": \"plate\", ");
  const RunResult r = run("mesh " + in.string() + " -o " + (dir_ / "out.stl").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: " + in.string() + ": invalid JSON"), std::string::npos) << r.err;
  EXPECT_EQ(outputs({"spec.json"}), std::vector<std::string>{});
}

TEST_F(Cli, BadUnreadableMeshFile) {
  const fs::path missing = dir_ / "nope.stl";
  const RunResult r = run("info " + missing.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: " + missing.string() + ": "), std::string::npos) << r.err;
  const RunResult m = run("mesh " + missing.string() + " -o " + (dir_ / "out.obj").string());
  EXPECT_EQ(m.code, 2);
  EXPECT_EQ(outputs({}), std::vector<std::string>{});
}

TEST_F(Cli, BadEmptyMeshFile) {
  const fs::path empty = write("empty.stl", "");
  const RunResult r = run("mesh " + empty.string() + " -o " + (dir_ / "out.obj").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: " + empty.string() + ": "), std::string::npos) << r.err;
  EXPECT_EQ(outputs({"empty.stl"}), std::vector<std::string>{});
}

TEST_F(Cli, BadMeshReferencedFromSpec) {
  const fs::path in = write("spec.json", R"({"type": "mesh", "file": "missing.stl", "units": "mm"})");
  const RunResult r = run("info " + in.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("missing.stl"), std::string::npos) << r.err;
}

TEST_F(Cli, BadUnitsFlagAndFormat) {
  const fs::path in = write("spec.json", kGood);
  RunResult r = run("mesh " + in.string() + " -o " + (dir_ / "out.stl").string() + " --out-units furlong");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("error: --out-units: unknown length unit 'furlong'"), std::string::npos) << r.err;
  r = run("mesh " + in.string() + " -o " + (dir_ / "out.xyz").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("unknown mesh format"), std::string::npos) << r.err;
  EXPECT_EQ(outputs({"spec.json"}), std::vector<std::string>{});
}

TEST_F(Cli, FailedRunLeavesEarlierOutputIntact) {
  const fs::path out = write("out.stl", "earlier result");
  const fs::path in = write("spec.json", with("\"101\"", "\"102\""));
  const RunResult r = run("mesh " + in.string() + " -o " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(slurp(out), "earlier result");
  EXPECT_EQ(outputs({"spec.json", "out.stl"}), std::vector<std::string>{});
}

// ---- rcs

TEST_F(Cli, RcsTrihedralMatchesClosedFormAndWritesMapAndSidecar) {
  const fs::path in = write("tri.json", R"({"type": "trihedral", "a1": "23 mm", "a2": "23 mm", "a3": "23 mm"})");
  const fs::path out = dir_ / "map.csv";
  const RunResult r = run("rcs " + in.string() + " --freq 79GHz --theta 54.7356 --phi 45 --pol VV,HH -o " + out.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  ASSERT_EQ(j["samples"].size(), 2u);
  for (const char* key : {"freq_hz", "theta_deg", "phi_deg", "pol", "rcs_m2", "rcs_dbsm", "s_re", "s_im"})
    EXPECT_TRUE(j["samples"][0].contains(key)) << key;
  for (const char* key : {"directions", "rays", "seconds"}) EXPECT_TRUE(j.contains(key)) << key;
  const double lambda = 299792458.0 / 79e9, a = 0.023;
  const double ref = 4 * 3.14159265358979323846 * std::pow(a, 4) / (3 * lambda * lambda);
  EXPECT_NEAR(j["samples"][0]["rcs_dbsm"].get<double>(), 10 * std::log10(ref), 0.5);
  const std::string csv = slurp(out);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "freq_hz,theta_deg,phi_deg,pol,rcs_m2,rcs_dbsm,s_re,s_im");
  const Json side = Json::parse(slurp(dir_ / "map.json"));
  for (const char* key : {"tool_version", "input", "input_sha256", "method", "rays_per_lambda", "max_bounces",
                          "frequencies_hz", "theta_deg", "phi_deg", "polarizations", "wall_time_s"})
    EXPECT_TRUE(side.contains(key)) << key;
  EXPECT_EQ(side["method"], "sbr");
  EXPECT_EQ(outputs({"tri.json"}).size(), 2u);
}

TEST_F(Cli, RcsBadFlagsExit2WithoutOutput) {
  const fs::path in = write("tri.json", R"({"type": "trihedral", "a1": "23 mm", "a2": "23 mm", "a3": "23 mm"})");
  const std::string base = "rcs " + in.string() + " -o " + (dir_ / "m.csv").string();
  struct Case {
    std::string flags, words;
  } cases[] = {{"--freq 79furlong --theta 0", "error: --freq: unknown frequency unit 'furlong'"},
               {"--freq 79GHz --theta 200", "error: --theta: theta must lie in [0, 180] deg"},
               {"--freq 79GHz --theta 30:20:5", "error: --theta: "},
               {"--freq 79GHz --theta 0 --pol XY", "error: --pol: unknown polarization 'XY'"},
               {"--freq 79GHz --theta 0 --bistatic-theta 10", "error: --bistatic-theta: give both"},
               {"--freq 79GHz --theta 0 --method fdtd", "error: "},
               {"--freq 79GHz --theta 0 --rays-per-lambda 0", "error: "},
               {"--freq 79000GHz --theta 0:10:5 --rays-per-lambda 100", "error: the ray grid of"}};
  for (const auto& c : cases) {
    const RunResult r = run(base + " " + c.flags);
    EXPECT_EQ(r.code, 2) << c.flags << "\n" << r.err;
    EXPECT_NE(r.err.find(c.words), std::string::npos) << c.flags << "\nstderr: " << r.err;
    EXPECT_EQ(outputs({"tri.json"}), std::vector<std::string>{}) << c.flags;
  }
  const RunResult r = run("rcs " + in.string() + " -o " + (dir_ / "tri.csv").string() + " --freq 79GHz --theta 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("would overwrite the input"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(in).substr(0, 9), "{\"type\": ");
}

TEST_F(Cli, BadSelfIntersectingMeshForSolid) {
  // Two unit cubes overlapping by half, written as one mesh: closed, but not a valid solid.
  std::string obj;
  for (double o : {0.0, 0.5})
    for (int k = 0; k < 8; ++k)
      obj += "v " + std::to_string(o + (k & 1)) + " " + std::to_string(o + ((k >> 1) & 1)) + " " +
             std::to_string(o + ((k >> 2) & 1)) + "\n";
  const int faces[12][3] = {{1, 3, 2}, {2, 3, 4}, {5, 6, 7}, {6, 8, 7}, {1, 2, 5}, {2, 6, 5},
                            {2, 4, 6}, {4, 8, 6}, {4, 3, 8}, {3, 7, 8}, {3, 1, 7}, {1, 5, 7}};
  for (int b = 0; b < 2; ++b)
    for (const auto& f : faces)
      obj += "f " + std::to_string(f[0] + 8 * b) + " " + std::to_string(f[1] + 8 * b) + " " + std::to_string(f[2] + 8 * b) + "\n";
  const fs::path in = write("two.obj", obj);
  const RunResult info = run("info " + in.string() + " --json");
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_EQ(Json::parse(info.out)["closed"], true);
  const RunResult r = run("mesh " + in.string() + " --solid -o " + (dir_ / "out.stl").string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("error: " + in.string() + ": mesh intersects itself"), std::string::npos) << r.err;
  EXPECT_EQ(outputs({"two.obj"}), std::vector<std::string>{});
}

TEST_F(Cli, RcsOnVaaTagUsesTheVanAttaModelAndModulatorFlipsIt) {
  const std::string spec = std::string(TAGFORGE_SOURCE_DIR) + "/examples/hawkeye_vaa_4x4.json";
  auto hh = [&](const std::string& extra, const std::string& name) {
    const RunResult r = run("rcs " + spec + " --freq 24.125GHz --theta 30 --phi 0 --pol HH --no-structural -o " +
                            (dir_ / name).string() + " --json " + extra);
    EXPECT_EQ(r.code, 0) << r.err;
    const Json j = Json::parse(r.out);
    EXPECT_EQ(j["method"], "vaa");
    return std::complex<double>(j["samples"][0]["s_re"].get<double>(), j["samples"][0]["s_im"].get<double>());
  };
  const auto s0 = hh("", "m0.csv"), s1 = hh("--modulator-state 1", "m1.csv");
  EXPECT_GT(std::norm(s0), 0.0);
  // State 1 is Hawkeye's 180-degree switch (no insertion loss by default): s1 = -s0.
  EXPECT_NEAR(std::abs(s1 + s0), 0.0, 1e-9 * std::abs(s0)) << s0 << " vs " << s1;
  const RunResult bad = run("rcs " + write("tri.json", R"({"type": "trihedral", "a1": 0.02, "a2": 0.02, "a3": 0.02})").string() +
                            " --freq 79GHz --theta 0 --method vaa -o " + (dir_ / "x.csv").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("method vaa needs a vaa_tag spec"), std::string::npos) << bad.err;
}

// --modulator-state modulated: (s0 - s1)/2 of the full solutions (SBR structural mode in both
// states, which cancels), recorded in the sidecar; refused without the Van Atta model.
TEST_F(Cli, RcsModulatedReturnIsHalfTheStateDifference) {
  const std::string spec = std::string(TAGFORGE_SOURCE_DIR) + "/examples/hawkeye_vaa_4x4.json";
  auto map = [&](const std::string& extra, const std::string& name) {
    const RunResult r = run("rcs " + spec + " --freq 24GHz,24.125GHz --theta 0:40:20 --phi 0,90 --rays-per-lambda 4 -o " +
                            (dir_ / name).string() + " --json " + extra);
    EXPECT_EQ(r.code, 0) << r.err;
    std::vector<std::complex<double>> s;
    const Json j = Json::parse(r.out);
    for (const auto& x : j["samples"]) s.emplace_back(x["s_re"].get<double>(), x["s_im"].get<double>());
    return s;
  };
  const auto m0 = map("", "s0.csv"), m1 = map("--modulator-state 1", "s1.csv"), mm = map("--modulator-state modulated", "mod.csv");
  const Json side = Json::parse(slurp(dir_ / "mod.json")), side1 = Json::parse(slurp(dir_ / "s1.json"));
  EXPECT_EQ(side["extra"]["modulator_state"], "modulated") << side.dump();
  EXPECT_EQ(side1["extra"]["modulator_state"], 1) << side1.dump();
  ASSERT_EQ(mm.size(), 2u * 3u * 2u * 4u);
  ASSERT_EQ(m0.size(), mm.size());
  ASSERT_EQ(m1.size(), mm.size());
  double largest = 0;
  for (size_t i = 0; i < mm.size(); ++i) {
    largest = std::max(largest, std::abs(mm[i]));
    EXPECT_LE(std::abs(mm[i] - 0.5 * (m0[i] - m1[i])), 1e-9 * (std::abs(m0[i]) + std::abs(m1[i])) + 1e-15)
        << "sample " << i << ": modulated " << mm[i] << ", states " << m0[i] << " / " << m1[i];
  }
  EXPECT_GT(largest, 0.05);  // -11.7 dBsm antenna mode at broadside
  const RunResult bad = run("rcs " + write("tri.json", R"({"type": "trihedral", "a1": 0.02, "a2": 0.02, "a3": 0.02})").string() +
                            " --freq 79GHz --theta 0 --modulator-state modulated -o " + (dir_ / "x.csv").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("modulated needs the Van Atta model"), std::string::npos) << bad.err;
  const RunResult bad2 = run("rcs " + spec + " --freq 24GHz --theta 0 --modulator-state 2 -o " + (dir_ / "y.csv").string());
  EXPECT_EQ(bad2.code, 2) << bad2.err;
  const RunResult bad3 = run("rcs " + spec + " --freq 24GHz --theta 0 --method sbr --modulator-state 1 -o " + (dir_ / "z.csv").string());
  EXPECT_EQ(bad3.code, 2) << bad3.err;
  EXPECT_NE(bad3.err.find("a modulator state needs the Van Atta model"), std::string::npos) << bad3.err;
  for (const char* f : {"x.csv", "y.csv", "z.csv"}) EXPECT_FALSE(fs::exists(dir_ / f)) << f;
}

// ---- design

TEST_F(Cli, DesignWritesTheFolderAndPrintsTheChosenParameters) {
  // The bundled MilliSign requirements are designed in tests/design (Design.MilliSignExample);
  // here the faster phi = 0 variant exercises the command and its files.
  const std::string req = std::string(TAGFORGE_SOURCE_DIR) + "/examples/requirements_pass.json";
  const fs::path out = dir_ / "design";
  const RunResult r = run("design " + req + " -o " + out.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  for (const char* k : {"a1_m", "a2_m", "a3_m", "s1", "tilt_deg", "d_x_m", "n_y", "p_y_m", "bits", "footprint_m",
                        "height_m", "predicted_range_m"})
    EXPECT_TRUE(j.contains(k)) << k;
  // [ux] The summary prints the digits the numbers deserve ("s1 = 1.750000", "11.391971 m" before).
  const size_t line = r.err.find("design: a1 = a2 = ");
  ASSERT_NE(line, std::string::npos) << r.err;
  const std::string summary = r.err.substr(line, r.err.find('\n', line) - line);
  EXPECT_EQ(summary.find("0000"), std::string::npos) << summary;
  EXPECT_NE(summary.find(" mm, a3 = "), std::string::npos) << summary;
  // a >= 4 lambda at 79 GHz on the 0.1 mm grid; framing bits; the pitch formula's floor.
  EXPECT_GE(j["a1_m"].get<double>(), 4 * 299792458.0 / 79e9);
  const std::string bits = j["bits"];
  EXPECT_EQ(bits.front(), '1');
  EXPECT_EQ(bits.back(), '1');
  EXPECT_GE(j["d_x_m"].get<double>(), 0.075 - 1e-12);
  for (const char* f : {"design.json", "tag.json", "tradeoff.json", "tag_surface.stl", "tag_solid_mm.stl", "tag_rcs.csv",
                        "tag_rcs.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // The side-ratio step's maps, three per candidate, each readable as an RCS map.
  size_t maps = 0;
  for (const auto& e : fs::directory_iterator(out / "s1_sweep")) maps += e.path().extension() == ".csv";
  EXPECT_EQ(maps, 3u * Json::parse(std::ifstream(out / "tradeoff.json"))["side_ratio"]["curve"].size());
  EXPECT_TRUE(fs::exists(out / "s1_sweep" / "s1_1.00_tilt_0_theta.json"));
  // The written spec builds the same tag with the mesh command.
  const RunResult m = run("info " + (out / "tag.json").string() + " --json");
  ASSERT_EQ(m.code, 0) << m.err;
  // [data] workshop files: the layout drawings and the BOM of the chosen tag.
  for (const char* f : {"layout.svg", "layout.dxf", "bom.json"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  const Json bom = Json::parse(slurp(out / "bom.json"));
  EXPECT_EQ(bom["cr_count"].get<int>(), j["n_y"].get<int>() * static_cast<int>(std::count(bits.begin(), bits.end(), '1')));
  EXPECT_EQ(bom["part_count"].get<int>(), 1 + 3 * bom["cr_count"].get<int>());
}

TEST_F(Cli, DesignBadRequirementsExit2WithoutOutput) {
  std::string req;
  {
    std::ifstream in(std::string(TAGFORGE_SOURCE_DIR) + "/examples/requirements_millisign.json");
    std::stringstream ss;
    ss << in.rdbuf();
    req = ss.str();
  }
  const Json j = Json::parse(req);
  Json bad = j;
  bad["colour"] = "red";
  const fs::path in = write("req.json", bad.dump());
  const RunResult r = run("design " + in.string() + " -o " + (dir_ / "out").string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("error: " + in.string() + ": /colour: unknown key"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

// ---- compare

TEST_F(Cli, CompareReportsThreeTargetsAndWritesMaps) {
  const fs::path out = dir_ / "cmp";
  const RunResult r = run("compare --theta-step 5 --phi-step 5 -o " + out.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  ASSERT_EQ(j["targets"].size(), 3u);
  std::map<std::string, Json> by;
  for (const auto& t : j["targets"]) by[t["name"]] = t;
  ASSERT_TRUE(by.count("cr-millisign") && by.count("cr-conventional") && by.count("vaa-linear"));
  // MilliSign Fig. 3: the elongated CR reaches larger theta; the Van Atta array is narrowest in phi.
  EXPECT_GT(by["cr-millisign"]["theta_range_deg"][1].get<double>(), by["cr-conventional"]["theta_range_deg"][1].get<double>());
  const auto phiWidth = [](const Json& t) { return t["phi_range_deg"][1].get<double>() - t["phi_range_deg"][0].get<double>(); };
  EXPECT_LT(phiWidth(by["vaa-linear"]), phiWidth(by["cr-millisign"]));
  EXPECT_FALSE(fs::is_empty(out));
  const RunResult bad = run("compare --area 5furlong2");
  EXPECT_EQ(bad.code, 2) << bad.err;
}

// ---- check

TEST_F(Cli, CheckPassingAndFailingDesignsExitCodesJsonAndJunit) {
  const std::string src = TAGFORGE_SOURCE_DIR;
  const fs::path junit = dir_ / "rules.xml";
  RunResult r = run("check " + src + "/examples/design_pass.json --json --junit " + junit.string());
  ASSERT_EQ(r.code, 0) << r.err;
  Json j = Json::parse(r.out);
  EXPECT_EQ(j["pass"], true);
  ASSERT_GE(j["rules"].size(), 8u);
  for (const auto& rule : j["rules"])
    for (const char* k : {"id", "pass", "value", "limit", "message"}) EXPECT_TRUE(rule.contains(k)) << k;
  const std::string xml = slurp(junit);
  EXPECT_NE(xml.find("<testsuite"), std::string::npos);
  EXPECT_NE(xml.find("failures=\"0\""), std::string::npos) << xml.substr(0, 300);

  r = run("check " + src + "/examples/design_fail.json --json");
  EXPECT_EQ(r.code, 1) << r.err;
  j = Json::parse(r.out);
  EXPECT_EQ(j["pass"], false);
  std::set<std::string> failed;
  for (const auto& rule : j["rules"])
    if (!rule["pass"].get<bool>()) failed.insert(rule["id"].get<std::string>());
  EXPECT_TRUE(failed.count("pitch")) << r.err;
  EXPECT_TRUE(failed.count("framing")) << r.err;

  r = run("check " + (dir_ / "missing.json").string());
  EXPECT_EQ(r.code, 2);
  r = run("check " + src + "/examples/design_pass.json --junit " + (dir_ / "no" / "such" / "r.xml").string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("the folder for the JUnit file does not exist"), std::string::npos) << r.err;
}

// ---- readout slant
TEST_F(Cli, ReadoutSlantAtDecodesAndPrintsTheIssueKeys) {
  const std::string spec = std::string(TAGFORGE_SOURCE_DIR) + "/examples/millisign_8bit.json";
  const RunResult r = run("readout slant " + spec + " --at 12.6,45,0 --frames 4 --seed 2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  for (const char* key : {"decoded", "expected", "detection_rate", "snr_db", "ber", "range_error_m", "azimuth_error_deg",
                          "elevation_error_deg", "frames"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["decoded"], "11000101");
  EXPECT_EQ(j["expected"], "11000101");
  EXPECT_EQ(j["frames"], 4);
  EXPECT_LT(j["range_error_m"].get<double>(), 0.01);
  // Same seed, same numbers.
  const RunResult again = run("readout slant " + spec + " --at 12.6,45,0 --frames 4 --seed 2 --json");
  EXPECT_EQ(Json::parse(again.out)["snr_db"], j["snr_db"]);
}

TEST_F(Cli, ReadoutSlantFftBaselineFailsTheDecodeCheck) {
  const std::string spec = std::string(TAGFORGE_SOURCE_DIR) + "/examples/millisign_8bit.json";
  const RunResult r = run("readout slant " + spec + " --at 12.6,45,0 --frames 2 --engine fft --json");
  EXPECT_EQ(r.code, 1) << "exit 1: the decode the user asked for failed\n" << r.err;
  EXPECT_NE(Json::parse(r.out)["decoded"], "11000101");
}

TEST_F(Cli, ReadoutSlantMapWritesCsvAndIsThreadCountIndependent) {
  const std::string spec = std::string(TAGFORGE_SOURCE_DIR) + "/examples/millisign_8bit.json";
  const fs::path a = dir_ / "map1.csv", b = dir_ / "map2.csv";
  const std::string args = "readout slant " + spec + " --range 10 --theta 40:50:10 --phi -5:5:10 --frames 2 -o ";
  ASSERT_EQ(run(args + a.string()).code, 0);
  const RunResult r2 = run("-q " + args + b.string());
  ASSERT_EQ(r2.code, 0) << r2.err;
  const std::string csv = slurp(a);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "range_m,theta_deg,phi_deg,tag,expected,decoded,detection_rate,snr_db,ber,range_error_m,azimuth_error_deg,"
            "elevation_error_deg,frames");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 4);
  // OMP_NUM_THREADS=1 gives the same bytes.
  const fs::path c = dir_ / "map3.csv";
  const std::string cmd = "OMP_NUM_THREADS=1 " + std::string(TAGFORGE_CLI) + " -q " + args + c.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(slurp(c), csv);
  EXPECT_EQ(slurp(b), csv);
}

TEST_F(Cli, ReadoutSlantBadInputExits2WithoutOutput) {
  const std::string spec = std::string(TAGFORGE_SOURCE_DIR) + "/examples/millisign_8bit.json";
  const fs::path scene = write("scene.json", R"({"points": [{"position": [0, 0, 1], "rcs": "10 dBsm", "colour": 1}]})");
  const fs::path map = dir_ / "map.csv";
  RunResult r = run("readout slant " + spec + " --range 10 --theta 45 --phi 0 --scene " + scene.string() + " -o " + map.string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find(scene.string() + ": /points/0/colour"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(map));
  const fs::path proc = write("proc.json", R"({"rootmusic": {"order": 600}})");
  r = run("readout slant " + spec + " --at 10,45,0 --processing " + proc.string());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("/rootmusic/order"), std::string::npos) << r.err;
  r = run("readout slant " + spec + " --at 10,45");
  EXPECT_EQ(r.code, 2) << r.err;
  const fs::path plate = write("plate.json", R"({"type": "plate", "width": "100 mm", "height": "50 mm"})");
  r = run("readout slant " + plate.string() + " --at 10,45,0");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("cr_array_tag"), std::string::npos) << r.err;
  EXPECT_EQ(run("readout slant --help").code, 0);
}

// ---- readout fsk
TEST_F(Cli, ReadoutFskPrintsTheIssueKeys) {
  const std::string sc = std::string(TAGFORGE_SOURCE_DIR) + "/examples/fsk_moving_tag.json";
  const RunResult r = run("readout fsk " + sc + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  for (const char* key : {"tags", "detected", "total", "median_error_m", "p90_error_m", "seconds"}) EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"id", "fm_hz", "estimate_m", "truth_m", "error_m"}) EXPECT_TRUE(j["tags"][0].contains(key)) << key;
  EXPECT_EQ(j["detected"], 2);
  const fs::path bad = write("bad.json", R"({"tags": [{"fm": "50 kHz", "position": [0, 0, 5], "rcs": "loud"}]})");
  const RunResult b = run("readout fsk " + bad.string());
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("/tags/0/rcs"), std::string::npos) << b.err;
}

// ---- readout sar
TEST_F(Cli, ReadoutSarPrintsTheIssueKeysAndWritesTheImage) {
  const std::string sc = std::string(TAGFORGE_SOURCE_DIR) + "/examples/sar_fig2a.json";
  const fs::path img = dir_ / "c.csv";
  const RunResult r = run("readout sar " + sc + " --image " + img.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const Json j = Json::parse(r.out);
  for (const char* key : {"tags", "mean_error_m", "std_error_m", "max_error_m", "seconds"}) EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"estimate_m", "truth_m", "error_m", "peak", "w_maj_m", "w_min_m", "w_x_m", "w_y_m", "sidelobe", "pslr"})
    EXPECT_TRUE(j["tags"][0].contains(key)) << key;
  EXPECT_LT(j["tags"][0]["error_m"].get<double>(), 0.01);
  EXPECT_EQ(slurp(img).substr(0, 11), "x_m,y_m,c\n-");
  const RunResult b = run("readout sar " + sc + " --grid 1:0:0.1 --image " + (dir_ / "d.csv").string());
  EXPECT_EQ(b.code, 2) << b.err;
  EXPECT_FALSE(fs::exists(dir_ / "d.csv"));
}
