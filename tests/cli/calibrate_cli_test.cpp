// End to end: `tagforge calibrate` recovers a noise figure from TI captures that `tagforge simulate
// --write-capture` made with a known one, its uncertainty agrees with the analytic sensitivity of
// the angle errors (CRB scaling), the profile it writes is read by `readout slant`, `design` and
// `check` (--radar); bad tables, manifests, captures and --fit lists exit 2 with the file and the
// pointer / line:column, and write nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "core/json_reader.h"
#include "support/cli.h"

namespace fs = std::filesystem;
using tagforge::Json;

namespace {

using tagforge::test::RunResult;
using tagforge::test::runCommand;
using tagforge::test::slurp;

const std::string kExamples = std::string(TAGFORGE_SOURCE_DIR) + "/examples/";
const std::string kTag = kExamples + "millisign_8bit.json";

class CalibrateCli : public tagforge::test::TempDirTest {
 protected:
  CalibrateCli() : TempDirTest("tagforge_calcli_") {}
  void SetUp() override {
    ::setenv("OMP_WAIT_POLICY", "passive", 0);
    TempDirTest::SetUp();
  }
  std::string p(const std::string& name) const { return (dir_ / name).string(); }
  Json runJson(const std::string& args, int code = 0) const {
    const RunResult r = run(args);
    EXPECT_EQ(r.code, code) << args << "\n" << r.err;
    try {
      return Json::parse(r.out);
    } catch (const std::exception&) {
      ADD_FAILURE() << "not JSON on stdout: " << r.out << "\n" << r.err;
      return Json();
    }
  }
  // A bad input: exit 2, the message names `file` and `where`, the output is not written (an
  // earlier one stays).
  void expectBad(const std::string& args, const std::string& file, const std::string& where) const {
    std::ofstream(p("old.json")) << "earlier";
    const RunResult r = run(args + " -o " + p("old.json"));
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find("error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(file), std::string::npos) << "expected \"" << file << "\" in: " << r.err;
    EXPECT_NE(r.err.find(where), std::string::npos) << "expected \"" << where << "\" in: " << r.err;
    EXPECT_EQ(slurp(p("old.json")), "earlier");
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
};

TEST_F(CalibrateCli, RecoversTheNoiseFigureFromSimulatedTiCaptures) {
  // The captured radar: the ti-iwr1443 preset with a 21 dB noise figure (the preset says 15 dB),
  // 4 chirp loops per frame to keep the test short; 8 frames per capture, seeds unlike the model's.
  // The ideal chain (impairments none) in truth and model: the noise figure is the only unknown.
  std::ofstream(p("truth.json")) << R"({"preset": "ti-iwr1443", "impairments": "none", "noise_figure": "21 dB", "chirps": 4})";
  const char* poses[] = {"8,45,0", "12,45,0"};
  for (int i = 0; i < 2; ++i) {
    const RunResult r = run("simulate " + kTag + " --at " + poses[i] + " --radar " + p("truth.json") + " --frames 8 --seed " +
                            std::to_string(201 + i) + " --write-capture " + p("c" + std::to_string(i) + ".bin") + " -q");
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const Json manifest = {{"tag", kTag},
                         {"radar", {{"preset", "ti-iwr1443"}, {"impairments", "none"}, {"chirps", 4}}},
                         {"metrics", {"azimuth_error", "elevation_error"}},
                         {"model", {{"frames", 8}, {"seed", 1}}},
                         {"captures", {{{"file", "c0.bin"}, {"pose", {8, 45, 0}}}, {{"file", "c1.bin"}, {"pose", {12, 45, 0}}}}}};
  std::ofstream(p("m.json")) << manifest.dump(1);
  const Json j = runJson("calibrate --captures " + p("m.json") + " --fit /noise_figure=17dB:5dB:35dB -o " + p("fitted.json") + " --json");
  ASSERT_TRUE(j.is_object());
  ASSERT_TRUE(j["identifiable"].get<bool>());
  const Json& par = j["parameters"][0];
  const double nf = par["value"].get<double>(), sigma = par["sigma"].get<double>();
  // Analytic sensitivity: in the thermal-noise regime an angle error scales as the noise amplitude
  // (CRB: sigma_angle ~ 1 / sqrt(SNR)), d ln(e) / d F_dB = ln(10) / 20, so
  //   sigma_F = 1 / sqrt(sum_i (e_i ln(10) / 20 / sigma_i)^2)  from the model values e_i and sigmas.
  double info = 0;
  for (const auto& r : j["residuals"]) {
    const double e = r["predicted"].get<double>(), s = r["sigma"].get<double>();
    info += std::pow(e * std::log(10.0) / 20.0 / s, 2);
  }
  const double sigmaCrb = 1.0 / std::sqrt(info);
  std::printf("noise figure %.3f +- %.3f dB (truth 21 dB; CRB-scaling sigma %.3f dB), chi2 %.2f / %d\n", nf, sigma, sigmaCrb,
              j["chi2"].get<double>(), j["dof"].get<int>());
  EXPECT_NEAR(nf, 21.0, 3.0 * sigma);
  EXPECT_NEAR(sigma, sigmaCrb, 0.35 * sigmaCrb);
  EXPECT_LT(sigma, 2.0);
  // The written profile: the base with the fitted value, read by readout slant.
  const Json prof = tagforge::loadJsonFile(p("fitted.json"));
  EXPECT_EQ(prof["preset"], "ti-iwr1443");
  EXPECT_EQ(prof["chirps"], 4);
  EXPECT_EQ(prof["noise_figure"], par["json"]);
  const RunResult rs = run("readout slant " + kTag + " --at 10,45,0 --frames 2 --radar " + p("fitted.json"));
  EXPECT_EQ(rs.code, 0) << rs.err;
}

TEST_F(CalibrateCli, TableFitIsLeastSquaresAndTheProfileFeedsCheck) {
  // Any SNRs: the only fitted parameter, the losses, enters every SNR as -L dB, so at the optimum the
  // mean residual is zero and sigma = sigma_m / sqrt(N) (analytic least squares).
  std::ofstream(p("t.csv")) << "range,theta,phi,snr_db,snr_sigma_db\n4,45,0,36.0,0.5\n6,40,0,29.5,0.5\n8,50,0,26.0,0.5\n10,45,5,22.0,0.5\n";
  const Json j = runJson("calibrate --table " + p("t.csv") + " --tag " + kTag + " --rays-per-lambda 4 --fit /losses=0dB:0dB:40dB -o " + p("prof.json") + " --json");
  ASSERT_TRUE(j.is_object());
  double mean = 0;
  for (const auto& r : j["residuals"]) mean += r["normalized"].get<double>() / 4;
  EXPECT_NEAR(mean, 0.0, 1e-3);
  EXPECT_NEAR(j["parameters"][0]["sigma"].get<double>(), 0.5 / 2.0, 1e-3);
  EXPECT_FALSE(j["covariance_scaled"].get<bool>());
  EXPECT_EQ(j["dof"], 3);
  const double losses = j["parameters"][0]["value"].get<double>();
  std::printf("fitted losses %.3f dB\n", losses);
  // check --radar: the design's link budget now carries the fitted losses.
  const Json base = runJson("check " + kExamples + "design_pass.json --json");
  const Json cal = runJson("check " + kExamples + "design_pass.json --radar " + p("prof.json") + " --json", losses > 9.7 ? 1 : 0);
  // The rule's n_y^2-law SNR (its message: "n_y^2 law X dB") drops by the losses; its SBR branch
  // does not take the radar's losses (design/, reported in docs/calibrate.md).
  auto lawDb = [](const Json& c) -> double {
    for (const auto& r : c["rules"])
      if (r["id"] == "link-budget") {
        const std::string m = r["message"].get<std::string>();
        const size_t at = m.rfind("n_y^2 law ");
        if (at != std::string::npos) return std::stod(m.substr(at + 10));
      }
    return std::nan("");
  };
  EXPECT_NEAR(lawDb(base) - lawDb(cal), losses, 0.011);
  // A bad profile for check / design: exit 2 with the file and the pointer.
  std::ofstream(p("neg.json")) << R"({"preset": "ti-iwr1443", "losses": "-3 dB"})";
  RunResult r = run("check " + kExamples + "design_pass.json --radar " + p("neg.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("neg.json: /losses"), std::string::npos) << r.err;
  r = run("design " + kExamples + "requirements_pass.json -o " + p("d") + " --radar " + p("neg.json"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("neg.json: /losses"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(p("d")));
}

TEST_F(CalibrateCli, RecoversTheNoiseFigureFromSimulatedTinyradCaptures) {
  // The fsk engine: one ideal tag (-10 dBsm) at 4 and 8 m, the tinyrad preset with a 30 dB noise
  // figure (preset 12 dB), 6 interrogations per EVAL-TINYRAD MAT-file, written as complex IF (the
  // board's real IF cannot hold the 8 m beat of this preset; docs/readout-capture.md).
  const std::string tag = R"("tags": [{"fm": "134.2 kHz", "position": [0, 0, "5 m"], "rcs": "-10 dBsm"}])";
  for (int r : {4, 8}) {
    std::ofstream(p("truth" + std::to_string(r) + ".json"))
        << R"({"radar": {"preset": "tinyrad", "noise_figure": "30 dB"}, "tags": [{"fm": "134.2 kHz", "position": [0, 0, ")" << r
        << R"( m"], "rcs": "-10 dBsm"}]})";
    const RunResult s = run("simulate " + p("truth" + std::to_string(r) + ".json") + " --frames 6 --seed " + std::to_string(300 + r) +
                            " --write-capture " + p("f" + std::to_string(r) + ".mat") + " --complex -q");
    ASSERT_EQ(s.code, 0) << s.err;
  }
  std::ofstream(p("scenario.json")) << "{\"radar\": {\"preset\": \"tinyrad\"}, " << tag << "}";
  const Json manifest = {{"engine", "fsk"},
                         {"scenario", "scenario.json"},
                         {"metrics", {"snr_db", "range_error"}},
                         {"model", {{"frames", 8}}},
                         {"captures", {{{"file", "f4.mat"}, {"pose", {4}}}, {{"file", "f8.mat"}, {"pose", {8}}}}}};
  std::ofstream(p("m.json")) << manifest.dump(1);
  const Json j = runJson("calibrate --captures " + p("m.json") + " --fit /noise_figure=20dB:5dB:45dB -o " + p("fitted.json") + " --json");
  ASSERT_TRUE(j.is_object());
  const double nf = j["parameters"][0]["value"].get<double>(), sigma = j["parameters"][0]["sigma"].get<double>();
  // Analytic sensitivity: the comb SNR falls 1 dB per dB of noise figure (noise power per bin), so
  // the SNR rows alone give sigma_F = 1 / sqrt(sum 1 / sigma_i^2); the range errors add little.
  double info = 0;
  for (const auto& r : j["residuals"])
    if (r["kind"] == "snr_db") info += 1.0 / std::pow(r["sigma"].get<double>(), 2);
  const double sigmaSnr = 1.0 / std::sqrt(info);
  std::printf("fsk noise figure %.3f +- %.3f dB (truth 30 dB; SNR-only analytic sigma %.3f dB), chi2 %.2f / %d\n", nf, sigma, sigmaSnr,
              j["chi2"].get<double>(), j["dof"].get<int>());
  EXPECT_NEAR(nf, 30.0, 3.0 * sigma);
  EXPECT_LE(sigma, sigmaSnr * 1.02);
  EXPECT_GE(sigma, sigmaSnr * 0.7);
  // The profile is the scenario's radar with the fitted value: readout fsk reads it in a scenario.
  const Json prof = tagforge::loadJsonFile(p("fitted.json"));
  EXPECT_EQ(prof["preset"], "tinyrad");
  std::ofstream(p("use.json")) << "{\"radar\": " << prof.dump() << ", " << tag << "}";
  EXPECT_EQ(run("readout fsk " + p("use.json")).code, 0);
}

TEST_F(CalibrateCli, MonteCarloFitIsTheSameForAnyThreadCount) {
  // Common random numbers: every evaluation uses the model's seed; the frames are seeded per frame,
  // so OMP_NUM_THREADS does not change a bit of the result.
  const Json t = {{"tag", kTag},
                  {"radar", {{"preset", "ti-iwr1443"}, {"chirps", 2}}},
                  {"model", {{"frames", 4}, {"rays_per_lambda", 4}}},
                  {"measurements", {{{"pose", {8, 45, 0}}, {"frames", 32}, {"azimuth_error", 0.1}, {"elevation_error", 0.2}}}}};
  std::ofstream(p("t.json")) << t.dump();
  const std::string args = "calibrate --table " + p("t.json") + " --fit /noise_figure=20dB:5dB:40dB --max-iterations 3 --json -o ";
  const RunResult a = runCommand("OMP_NUM_THREADS=1 " + std::string(TAGFORGE_CLI), args + p("a.json"), dir_);
  const RunResult b = runCommand("OMP_NUM_THREADS=2 " + std::string(TAGFORGE_CLI), args + p("b.json"), dir_);
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  Json ja = Json::parse(a.out), jb = Json::parse(b.out);
  ja.erase("output");
  jb.erase("output");
  EXPECT_EQ(ja.dump(), jb.dump());
  EXPECT_EQ(slurp(p("a.json")), slurp(p("b.json")));
}

TEST_F(CalibrateCli, BadInputsExit2WithFileAndPlace) {
  const std::string fit = " --fit /losses=0dB:0dB:30dB";
  auto table = [&](const Json& m) {
    std::ofstream(p("t.json")) << Json{{"tag", kTag}, {"measurements", m}}.dump();
    return "calibrate --table " + p("t.json") + fit;
  };
  expectBad(table(Json::array({{{"snr_db", 30}}})), "t.json", "/measurements/0/pose");
  expectBad(table(Json::array({{{"pose", {5, 45, 0}}, {"snr_db", "x"}}})), "t.json", "/measurements/0/snr_db");
  expectBad(table(Json::array({{{"pose", {50, 45, 0}}, {"snr_db", 30}}})), "t.json", "unaliased range");
  std::ofstream(p("t.csv")) << "range,theta,phi,snr_db\n5,45,0,30\n6,4x5,0,30\n";
  expectBad("calibrate --table " + p("t.csv") + " --tag " + kTag + fit, "t.csv", "line 3, column 2");
  std::ofstream(p("ok.json")) << Json{{"tag", kTag}, {"measurements", {{{"pose", {5, 45, 0}}, {"snr_db", 30}}}}}.dump();
  expectBad("calibrate --table " + p("ok.json") + " --fit losses", "--fit", "JSON pointer");
  expectBad("calibrate --table " + p("ok.json") + " --fit /losses", "--fit", "start value");
  expectBad("calibrate --table " + p("ok.json") + " --fit /losses=-5dB", "--fit", "/losses");
  expectBad("calibrate --table " + p("ok.json") + " --captures " + p("ok.json") + fit, "--table/--captures", "exactly one");
  // Manifests and captures.
  auto manifest = [&](const Json& caps) {
    std::ofstream(p("m.json")) << Json{{"tag", kTag}, {"captures", caps}}.dump();
    return "calibrate --captures " + p("m.json") + fit;
  };
  expectBad(manifest(Json::array({{{"pose", {5, 45, 0}}}})), "m.json", "/captures/0/file");
  expectBad(manifest(Json::array({{{"file", "none.bin"}, {"pose", {5, 45, 0}}}})), "m.json", "/captures/0/file");
  std::ofstream(p("c.bin")) << "short";
  expectBad(manifest(Json::array({{{"file", "c.bin"}, {"pose", {5, 45, 0}}}})), "m.json", "/captures/0/config");
  {
    std::ofstream(p("truth.json")) << R"({"preset": "ti-iwr1443", "chirps": 2})";
    const RunResult r = run("simulate " + kTag + " --at 6,45,0 --radar " + p("truth.json") + " --frames 2 --write-capture " + p("c.bin") + " -q");
    ASSERT_EQ(r.code, 0) << r.err;
    fs::resize_file(p("c.bin"), fs::file_size(p("c.bin")) - 100);  // truncated
  }
  std::ofstream(p("m.json")) << Json{{"tag", kTag}, {"radar", {{"preset", "ti-iwr1443"}, {"chirps", 2}}},
                                     {"captures", {{{"file", "c.bin"}, {"pose", {6, 45, 0}}}}}}.dump();
  expectBad("calibrate --captures " + p("m.json") + fit, "c.bin", "");
  std::ofstream(p("m.json")) << Json{{"tag", kTag}, {"metrics", {"snr"}}, {"captures", {{{"file", "c.bin"}, {"pose", {6, 45, 0}}}}}}.dump();
  expectBad("calibrate --captures " + p("m.json") + fit, "m.json", "/metrics/0");
  // No output folder.
  const RunResult r = run("calibrate --table " + p("ok.json") + fit + " -o " + p("no/such/prof.json"));
  EXPECT_EQ(r.code, 2) << r.err;
}

}  // namespace
