// End to end: `tagforge simulate --write-capture` in every format, then `tagforge readout slant|fsk
// --capture` decodes it as the direct (simulated) run does; bad captures and configurations exit 2
// with the file and what is wrong, and write nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/json_reader.h"
#include "support/cli.h"

namespace fs = std::filesystem;
using tagforge::Json;

namespace {

using tagforge::test::RunResult;
using tagforge::test::slurp;

const std::string kExamples = std::string(TAGFORGE_SOURCE_DIR) + "/examples/";
const std::string kTag = kExamples + "millisign_8bit.json";
const std::string kFsk = kExamples + "fsk_range_angle.json";

class CaptureCli : public tagforge::test::TempDirTest {
 protected:
  CaptureCli() : TempDirTest("tagforge_capcli_") {}
  void SetUp() override {
    // Idle OpenMP workers sleep instead of spinning: the CPU is shared with the other tests (results
    // do not depend on threads).
    ::setenv("OMP_WAIT_POLICY", "passive", 0);
    TempDirTest::SetUp();
  }
  std::string p(const std::string& name) const { return (dir_ / name).string(); }
  Json runJson(const std::string& args, int code = 0) const {
    const RunResult r = run(args + " --json -q");
    EXPECT_EQ(r.code, code) << args << "\n" << r.err;
    try {
      return Json::parse(r.out);
    } catch (const std::exception&) {
      ADD_FAILURE() << "not JSON: " << r.out << "\n" << r.err;
      return Json::object();
    }
  }
  std::vector<std::string> files() const {
    std::vector<std::string> v;
    for (const auto& e : fs::directory_iterator(dir_)) v.push_back(e.path().filename().string());
    std::sort(v.begin(), v.end());
    return v;
  }
  void expectBad(const std::string& args, const std::string& file, const std::string& words, const std::vector<std::string>& before) {
    const RunResult r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("error: " + file + ": "), std::string::npos) << "stderr: " << r.err << "\nexpected file: " << file;
    EXPECT_NE(r.err.find(words), std::string::npos) << "stderr: " << r.err << "\nexpected: " << words;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(files(), before) << "an output file was written by: " << args;
  }
};

const std::string kAt = " --at 12.6,45,0 --frames 4 --seed 2";

// The capture path must agree with the direct path: same bits and detection; metrics within what
// the int16 quantization (TI) or complex64 rounding (neutral) can move them.
void expectSameReadout(const Json& direct, const Json& cap, double snrTolDb, const std::string& what) {
  EXPECT_EQ(cap.value("decoded", ""), "11000101") << what;
  EXPECT_EQ(cap["decoded"], direct["decoded"]) << what;
  EXPECT_EQ(cap["detection_rate"], direct["detection_rate"]) << what;
  EXPECT_EQ(cap["frames_decoded"], direct["frames_decoded"]) << what;
  EXPECT_EQ(cap["frames"], direct["frames"]) << what;
  EXPECT_NEAR(cap["snr_db"].get<double>(), direct["snr_db"].get<double>(), snrTolDb) << what;
  EXPECT_NEAR(cap["range_error_m"].get<double>(), direct["range_error_m"].get<double>(), 1e-6) << what;
  EXPECT_NEAR(cap["azimuth_error_deg"].get<double>(), direct["azimuth_error_deg"].get<double>(), 1e-3) << what;
  EXPECT_NEAR(cap["elevation_error_deg"].get<double>(), direct["elevation_error_deg"].get<double>(), 1e-3) << what;
}

}  // namespace

// One direct run, then the same frames through every slant format (each tagforge run pays the
// SBR of the CR unit, so the formats share the test).
TEST_F(CaptureCli, SlantCapturesOfTheMilliSignTagDecodeAsTheDirectRun) {
  const Json direct = runJson("readout slant " + kTag + kAt);
  ASSERT_EQ(direct.value("decoded", ""), "11000101");
  for (const std::string layout : {"xwr16xx", "xwr14xx"}) {
    const std::string bin = p("cap_" + layout + ".bin"), cfg = p("cap_" + layout + ".cfg");
    const Json sim = runJson("simulate " + kTag + kAt + " --write-capture " + bin + " --ti-layout " + layout);
    EXPECT_EQ(sim.value("decoded", ""), "11000101");
    EXPECT_EQ(sim.value("radar_config", ""), cfg);
    // 4 frames x 32 loops x 3 TX x 4 RX x 512 samples x (I, Q) x 2 bytes (xWR16xx: enabled RX only;
    // xWR14xx: always 4 lanes, here all enabled).
    EXPECT_EQ(fs::file_size(bin), 4u * 32 * 3 * 4 * 512 * 2 * 2) << layout;
    ASSERT_TRUE(fs::exists(cfg));
    const Json cap = runJson("readout slant " + kTag + " --at 12.6,45,0 --capture " + bin + " --radar-config " + cfg);
    // int16 with the peak at 2^13..2^14 counts: rounding noise > 85 dB under the peak, far below the
    // thermal noise, so the metrics move in their 5th digit.
    expectSameReadout(direct, cap, 0.01, layout);
  }
  runJson("simulate " + kTag + kAt + " --write-capture " + p("c.npy"));
  ASSERT_TRUE(fs::exists(p("c.json")));
  const Json side = Json::parse(slurp(p("c.json")));
  EXPECT_EQ(side["shape"], Json::array({4, 32, 12, 512}));
  EXPECT_EQ(side["virtual_array"].size(), 12u);
  const Json cap = runJson("readout slant " + kTag + " --at 12.6,45,0 --capture " + p("c.npy"));
  // complex64 rounding only.
  expectSameReadout(direct, cap, 1e-4, "neutral");
}

TEST_F(CaptureCli, FskCapturesLocalizeAsTheDirectRun) {
  const Json direct = runJson("readout fsk " + kFsk + " --seed 3");
  ASSERT_EQ(direct["detected"], 2);
  for (const std::string name : {"f.mat", "f.npy"}) {
    // Complex I/Q: the example's tags at 6.7 and 8.2 m beat beyond what the board's real IF holds
    // around their f_m (tests/readout/capture covers real captures).
    const std::string cx = name == "f.mat" ? " --complex" : "";
    const Json sim = runJson("simulate " + kFsk + " --seed 3 --write-capture " + p(name) + cx);
    // Deterministic: the same seed writes the same bytes.
    runJson("simulate " + kFsk + " --seed 3 --write-capture " + p("again_" + name) + cx);
    EXPECT_EQ(slurp(p(name)), slurp(p("again_" + name))) << name;
    EXPECT_EQ(sim["detected"], 2);
    const Json cap = runJson("readout fsk " + kFsk + " --capture " + p(name));
    EXPECT_EQ(cap["detected"], direct["detected"]) << name;
    EXPECT_EQ(cap.value("capture", ""), p(name));
    EXPECT_EQ(cap["trials"], 1) << "one interrogation in the file";
    ASSERT_EQ(cap["tags"].size(), direct["tags"].size());
    for (size_t i = 0; i < cap["tags"].size(); ++i)
      for (size_t k = 0; k < 2; ++k)
        // complex64 storage of the IF: sub-micrometre changes of the estimates.
        EXPECT_NEAR(cap["tags"][i]["estimate_m"][k].get<double>(), direct["tags"][i]["estimate_m"][k].get<double>(), 1e-6)
            << name << " tag " << i << " coordinate " << k;
  }
}

TEST_F(CaptureCli, BadTiCapturesAndConfigurations) {
  runJson("simulate " + kTag + " --at 12.6,45,0 --frames 1 --write-capture " + p("a.bin"));
  const std::string cfg = slurp(p("a.cfg"));
  // Wrong size: one byte pair short.
  fs::copy_file(p("a.bin"), p("short.bin"));
  fs::resize_file(p("short.bin"), fs::file_size(p("a.bin")) - 2);
  auto before = files();
  const std::string cloud = " --cloud " + p("cloud.csv");
  expectBad("readout slant " + kTag + " --at 12.6,45,0 --capture " + p("short.bin") + " --radar-config " + p("a.cfg") + cloud,
            p("short.bin"), "size 786430 bytes does not match the configuration: 1 frames x 32 loops x 3 chirps x 4 RX x 512 samples x 2 (I, Q) x 2 bytes = 786432 bytes", before);
  // A bad cfg line.
  std::string bad = cfg;
  bad.replace(bad.find("adcCfg 2 1"), 10, "adcCfg 2 x");
  std::ofstream(p("bad.cfg")) << bad;
  before = files();
  expectBad("readout slant " + kTag + " --at 12.6,45,0 --capture " + p("a.bin") + " --radar-config " + p("bad.cfg") + cloud, p("bad.cfg"),
            "adcCfg: adcOutputFmt must be an integer, got \"x\"", before);
  // A missing command.
  std::string missing = cfg;
  missing.erase(missing.find("profileCfg"), missing.find('\n', missing.find("profileCfg")) - missing.find("profileCfg") + 1);
  std::ofstream(p("missing.cfg")) << missing;
  before = files();
  expectBad("readout slant " + kTag + " --at 12.6,45,0 --capture " + p("a.bin") + " --radar-config " + p("missing.cfg") + cloud,
            p("missing.cfg"), "missing profileCfg line", before);
  // No --radar-config for a TI capture, and no --at.
  EXPECT_EQ(run("readout slant " + kTag + " --at 12.6,45,0 --capture " + p("a.bin")).code, 2);
  EXPECT_EQ(run("readout slant " + kTag + " --range 10 --theta 45 --phi 0 -o " + p("m.csv") + " --capture " + p("a.bin")).code, 2);
}

TEST_F(CaptureCli, BadNeutralAndTinyradCaptures) {
  runJson("simulate " + kTag + " --at 12.6,45,0 --frames 1 --write-capture " + p("n.npy"));
  // A sidecar key missing.
  Json side = Json::parse(slurp(p("n.json")));
  side.erase("if_sign");
  std::ofstream(p("n.json")) << side.dump();
  auto before = files();
  expectBad("readout slant " + kTag + " --at 12.6,45,0 --capture " + p("n.npy"), p("n.json"), "/if_sign", before);
  // Truncated cube.
  fs::copy_file(p("n.npy"), p("t.npy"));
  fs::copy_file(p("n.json"), p("t.json"));
  fs::resize_file(p("t.npy"), fs::file_size(p("t.npy")) - 8);
  before = files();
  expectBad("readout slant " + kTag + " --at 12.6,45,0 --capture " + p("t.npy"), p("t.npy"), "does not match the header", before);
  // A TinyRad capture read with a radar of another chirp count.
  runJson("simulate " + kFsk + " --write-capture " + p("f.mat"));
  Json sc = Json::parse(slurp(kFsk));
  sc["radar"]["chirps"] = 1024;
  std::ofstream(p("other.json")) << sc.dump();
  before = files();
  expectBad("readout fsk " + p("other.json") + " --capture " + p("f.mat"), p("f.mat"), "4100 columns but the radar needs a multiple of 4 RX x 1024 chirps", before);
}

TEST_F(CaptureCli, SimulateRefusesBadRequestsWithoutWriting) {
  const auto before = files();
  expectBad("simulate " + kTag + " --at 12.6,45,0 --write-capture " + p("x.mat"), "--format", "the tinyrad format holds fsk interrogations", before);
  expectBad("simulate " + kTag + " --at 12.6,45,0 --write-capture " + p("x.dat"), "--format", "give --format ti|tinyrad|neutral", before);
  expectBad("simulate " + kTag + " --write-capture " + p("x.bin"), "--at", "needs the radar position", before);
  expectBad("simulate " + kFsk + " --write-capture " + p("x.bin"), "--format", "use tinyrad or neutral for an fsk scenario", before);
  expectBad("simulate " + kTag + " --at 12.6,45,0 --write-capture " + p("x.npy") + " --real", "--real", "applies to the ti and tinyrad", before);
  expectBad("simulate " + kTag + " --at 12.6,45,0 --write-capture " + p("nofolder/x.bin"), p("nofolder/x.bin"), "folder", before);
  EXPECT_EQ(run("simulate --help").code, 0);
}
