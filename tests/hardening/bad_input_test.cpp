// [hardening] The bad-input corpus, CLI level (docs/hardening.md): every case must exit 2 with an
// `error: FILE: /pointer: message` (or naming the flag), print nothing on stdout, write no file
// and leave the earlier outputs in the folder byte for byte intact.
#include <array>
#include <cstring>
#include <vector>

#include "cli_harness.h"

namespace tagforge::hardening {
namespace {

const std::string kEarlier = "EARLIER OUTPUT, must survive a failed run\n";

// Binary STL from triangles of 9 floats (x0 y0 z0 x1 ... z2), normals left zero.
std::string stl(const std::vector<std::array<float, 9>>& tris) {
  std::string s(80, ' ');
  const auto n = static_cast<uint32_t>(tris.size());
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    const float normal[3] = {0, 0, 0};
    s.append(reinterpret_cast<const char*>(normal), 12);
    s.append(reinterpret_cast<const char*>(t.data()), 36);
    s.append(2, '\0');
  }
  return s;
}

class BadInput : public CliHarness {
 protected:
  void SetUp() override {
    CliHarness::SetUp();
    out_ = write("out.csv", kEarlier);  // an earlier map and its sidecar
    write("out.json", kEarlier);
  }
  // `rcs INPUT ... -o out.csv` refused.
  void expectRcsRefused(const fs::path& input, const std::string& flags, const std::vector<std::string>& pieces) {
    expectRefused("rcs " + input.string() + " " + flags + " -o " + out_.string(), pieces);
  }
  fs::path spec(const std::string& json) { return write("spec.json", json); }
  fs::path out_;
};

const char* kRcs = "--freq 79GHz --theta 0:30:10 --method po";

TEST_F(BadInput, MalformedJson) {
  const auto in = spec(R"({"type": "plate", "width": 0.1, )");
  expectRcsRefused(in, kRcs, {"error: " + in.string() + ": ", "invalid JSON at byte"});
}

TEST_F(BadInput, UnknownKey) {
  const auto in = spec(R"({"type": "plate", "width": 0.1, "height": 0.1, "colour": "red"})");
  expectRcsRefused(in, kRcs, {in.string() + ": /colour: ", "unknown key"});
}

TEST_F(BadInput, UnknownUnitParsecs) {
  const auto in = spec(R"({"type": "plate", "width": "23 parsecs", "height": 0.1})");
  expectRcsRefused(in, kRcs, {in.string() + ": /width: ", "parsecs"});
}

TEST_F(BadInput, NaNInSpec) {
  const auto in = spec(R"({"type": "plate", "width": "NaN mm", "height": 0.1})");
  expectRcsRefused(in, kRcs, {in.string() + ": /width: "});
}

TEST_F(BadInput, InfinityInSpec) {
  const auto in = spec(R"({"type": "plate", "width": 0.1, "height": "inf mm"})");
  expectRcsRefused(in, kRcs, {in.string() + ": /height: "});
}

TEST_F(BadInput, JsonNumberOverflowToInfinity) {
  // 1e999 parses to infinity in nlohmann::json; the range check must still refuse it.
  const auto in = spec(R"({"type": "plate", "width": 0.1, "height": 1e999})");
  expectRcsRefused(in, kRcs, {in.string() + ": ", "invalid JSON", "overflow"});
}

TEST_F(BadInput, NaNAndInfinityInFlags) {
  const auto in = spec(R"({"type": "plate", "width": 0.1, "height": 0.1})");
  expectRcsRefused(in, "--freq nanGHz --theta 0", {"--freq"});
  expectRcsRefused(in, "--freq 79GHz --theta inf", {"--theta"});
  expectRcsRefused(in, "--freq 79GHz --theta 0 --phi 0:inf:1", {"--phi"});
}

TEST_F(BadInput, AbsurdRaysPerDirection) {
  // 1.5 m plate at 79 GHz, 100 rays per wavelength: 39500^2 = 1.6e9 rays for one direction.
  const auto in = spec(R"({"type": "plate", "width": "1.5 m", "height": "1.5 m"})");
  expectRcsRefused(in, "--freq 79GHz --theta 0 --rays-per-lambda 100 --method sbr",
                   {"rays for one direction", "limit", "--max-rays"});
}

TEST_F(BadInput, AbsurdDirectionCount) {
  // 9001 x 1197 = 1.08e7 directions.
  const auto in = spec(R"({"type": "plate", "width": 0.1, "height": 0.1})");
  expectRcsRefused(in, "--freq 79GHz --theta 0:90:0.01 --phi 0:359:0.3 --method po",
                   {"directions", "limit", "--max-directions"});
}

TEST_F(BadInput, AbsurdGridValueCount) {
  const auto in = spec(R"({"type": "plate", "width": 0.1, "height": 0.1})");
  expectRcsRefused(in, "--freq 79GHz --theta 0:180:0.000001", {"--theta", "10^7"});
}

TEST_F(BadInput, EmptyMesh) {
  const auto in = write("empty.stl", stl({}));
  expectRcsRefused(in, kRcs, {in.string() + ": ", "cannot read mesh"});
  const auto obj = write("empty.obj", "");
  expectRcsRefused(obj, kRcs, {obj.string() + ": "});
}

TEST_F(BadInput, OnlyDegenerateTriangles) {
  // Collinear corners and a repeated corner: zero area everywhere.
  const auto in = write("flat.stl", stl({{0, 0, 0, 1, 0, 0, 2, 0, 0}, {0, 0, 0, 0, 0, 0, 0, 1, 0}}));
  expectRcsRefused(in, kRcs, {in.string() + ": ", "degenerate"});
}

TEST_F(BadInput, NonManifoldMeshForSolid) {
  // Three fins on one edge: fine for the EM surface, not for a fabrication solid.
  const auto in = write("fins.stl", stl({{0, 0, 0, 0, 1, 0, 1, 0, 0}, {0, 0, 0, 0, 1, 0, 0, 0, 1}, {0, 0, 0, 0, 1, 0, -1, 0, 0}}));
  write("out.stl", kEarlier);
  expectRefused("mesh " + in.string() + " --solid -o " + path("out.stl").string(), {in.string() + ": ", "not a closed surface"});
}

TEST_F(BadInput, MillimetreMeshReadAsMetres) {
  // A 300 mm x 300 mm plate written in millimetres, read with the default --units m: 300 m across
  // at 79 GHz. Warned about (the hint names --units mm) and refused by the ray limit.
  const auto in = write("plate_mm.stl", stl({{0, 0, 0, 300, 0, 0, 300, 300, 0}, {0, 0, 0, 300, 300, 0, 0, 300, 0}}));
  expectRcsRefused(in, "--freq 79GHz --theta 0", {"--units mm", "--max-rays"});
}

// ---- RCS map files (readout slant --cr-map)

class BadMap : public BadInput {
 protected:
  void SetUp() override {
    BadInput::SetUp();
    const auto tri = write("tri.json", R"({"type": "trihedral", "a1": "23 mm", "a2": "23 mm", "a3": "69 mm"})");
    const RunResult r = run("-q rcs " + tri.string() + " --freq 79GHz --theta 30:60:15 --phi -10:10:10 --method po -o " +
                            path("cr.csv").string());
    ASSERT_EQ(r.code, 0) << r.err;
    csv_ = slurp(path("cr.csv"));
    sidecar_ = slurp(path("cr.json"));
    write("map_out.csv", kEarlier);
  }
  void expectMapRefused(const std::string& csv, const std::string& sidecar, const std::vector<std::string>& pieces) {
    const auto m = write("bad.csv", csv);
    if (!sidecar.empty()) write("bad.json", sidecar);
    std::vector<std::string> all = pieces;
    all.push_back("bad.");  // the message names the map or its sidecar
    expectRefused("readout slant " + sourceDir() + "/examples/millisign_8bit.json --range 10 --theta 45 --phi 0 --frames 1 " +
                      "--cr-map " + m.string() + " -o " + path("map_out.csv").string(),
                  all);
  }
  std::string csv_, sidecar_;
};

TEST_F(BadMap, TruncatedMidRow) {
  expectMapRefused(csv_.substr(0, csv_.size() / 2 + 7), sidecar_, {});
}

TEST_F(BadMap, TruncatedHeader) { expectMapRefused(csv_.substr(0, 20), sidecar_, {}); }

TEST_F(BadMap, MissingSidecar) { expectMapRefused(csv_, "", {}); }

TEST_F(BadMap, SidecarGridMismatch) {
  std::string s = sidecar_;
  const size_t at = s.find("45.0");
  ASSERT_NE(at, std::string::npos) << s;
  s.replace(at, 4, "46.0");
  expectMapRefused(csv_, s, {});
}

TEST_F(BadMap, SidecarTruncated) { expectMapRefused(csv_, sidecar_.substr(0, sidecar_.size() / 2), {}); }

// ---- design and the readout scenario files

TEST_F(BadInput, DesignUnknownUnitKeepsEarlierFolder) {
  std::string req = slurp(sourceDir() + "/examples/requirements_pass.json");
  const size_t at = req.find("\"4 m\"");
  ASSERT_NE(at, std::string::npos);
  req.replace(at, 5, "\"4 parsecs\"");
  const auto in = write("req.json", req);
  write("design/design.json", kEarlier);
  expectRefused("design " + in.string() + " -o " + path("design").string(), {in.string() + ": /read_region/max_range: ", "parsecs"});
}

TEST_F(BadInput, FskScenarioNaN) {
  const auto in = write("fsk.json", R"({"tags": [{"fm": "50 kHz", "position": [0, 0, 5], "rcs": "NaN dBsm"}]})");
  expectRefused("readout fsk " + in.string() + " --json", {in.string() + ": /tags/0/rcs: "});
}

TEST_F(BadInput, SarScenarioUnknownKeyKeepsEarlierImage) {
  std::string sc = slurp(sourceDir() + "/examples/sar_fig2a.json");
  const size_t brace = sc.find('{');
  sc.insert(brace + 1, "\"colour\": \"red\", ");
  const auto in = write("sar.json", sc);
  write("image.csv", kEarlier);
  expectRefused("readout sar " + in.string() + " --image " + path("image.csv").string() + " --json", {in.string() + ": /colour: ", "unknown key"});
}

TEST_F(BadInput, SlantSceneUnknownUnit) {
  const auto in = write("scene.json", R"({"points": [{"position": [0, 0, 1], "rcs": "10 dBparsec"}]})");
  write("map_out.csv", kEarlier);
  expectRefused("readout slant " + sourceDir() + "/examples/millisign_8bit.json --range 10 --theta 45 --phi 0 --scene " + in.string() +
                    " -o " + path("map_out.csv").string(),
                {in.string() + ": /points/0/rcs: "});
}

}  // namespace
}  // namespace tagforge::hardening
