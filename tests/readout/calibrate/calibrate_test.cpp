// tagforge calibrate, the library (readout/calibrate/): parameters by JSON pointer, the link-budget
// forward model against the radar equation, recovery of known values from tables with their
// reported uncertainty (analytic sigma / sqrt(N), and the spread over repeated noise), the
// degenerate pair (losses, noise figure) reported as such, bad tables with file and pointer / line.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/generators.h"
#include "readout/calibrate/calibrate.h"
#include "support/cli.h"
#include "support/near.h"

namespace tagforge::readout::calibrate {
namespace {

const std::string kTag = std::string(TAGFORGE_SOURCE_DIR) + "/examples/millisign_8bit.json";

class CalibrateTest : public test::TempDirTest {};

// The radar.h link budget of one bit by hand is not needed: the forward model's dependence on the
// profile's keys is the radar equation's, exactly (dB for dB).
TEST_F(CalibrateTest, LinkBudgetFollowsTheRadarEquation) {
  Dataset d;
  d.tag_spec = loadJsonFile(kTag);
  d.tag_file = kTag;
  d.model.rays_per_lambda = 4;
  const RadarParams base = parseSlantProfile(Json{{"preset", "ti-iwr1443"}});
  const SlantTagContext ctx = makeSlantContext(d, base);
  const Pose pose{12.6, degToRad(45), 0.0};
  const double s0 = linkBudgetSnrDb(base, ctx.scene, pose);
  auto with = [&](const Json& extra) {
    Json p = {{"preset", "ti-iwr1443"}};
    p.update(extra);
    return linkBudgetSnrDb(parseSlantProfile(p), ctx.scene, pose);
  };
  EXPECT_NEAR(with({{"losses", "6 dB"}}) - s0, -6.0, 1e-9);
  EXPECT_NEAR(with({{"noise_figure", "18 dB"}}) - s0, -3.0, 1e-9);
  EXPECT_NEAR(with({{"tx_power", "15 dBm"}}) - s0, 3.0, 1e-9);
  EXPECT_NEAR(with({{"antenna", {{"peak_gain", "12.5 dBi"}}}}) - s0, 4.0, 1e-9);  // two-way: 2 x 2 dB
  // A boresight turned 14 deg in azimuth (beamwidth_h 56 deg): each way -12 (14/56)^2 = -0.75 dB.
  Pose off = pose;
  off.offset_h = degToRad(14);
  EXPECT_NEAR(linkBudgetSnrDb(base, ctx.scene, off) - s0, -1.5, 0.05);
  // Range: r^-4 (Eq. 1) times the coherence of the n_y rows, which the far-field budget
  // (n_y^2 sigma_CR, design/) assumes: the array is 8 x 36 mm = 0.29 m tall, its Fraunhofer distance
  // 2 D^2 / lambda = 33 m, so at 8 m the rows' two-way path differences y^2 / R (Fresnel) take
  // their sum out of phase. Expected from the Fresnel sum F(R) = |sum_i exp(-j k y_i^2 / R)|^2 with
  // the rows' y_i from the tag geometry, independent of the model's exact paths.
  auto fresnel = [&](double r) {
    cd s = 0;
    const double k = 2 * kPi / base.wavelength();
    for (int row = 0; row < ctx.tag.n_y; ++row) {
      const double y = geometry::tagFromCr(ctx.tag, 0, row).translation().y();
      s += std::polar(1.0, -k * y * y / r);
    }
    return std::norm(s);
  };
  for (double r : {8.0, 16.0, 50.0}) {
    const Pose a{r, degToRad(45), 0.0}, far{400.0, degToRad(45), 0.0};
    const double expected = -40 * std::log10(r / 400.0) + toDb(fresnel(r) / fresnel(400.0));
    EXPECT_NEAR(linkBudgetSnrDb(base, ctx.scene, a) - linkBudgetSnrDb(base, ctx.scene, far), expected, 0.3) << "r = " << r << " m";
  }
  std::printf("row coherence at 8 m: %.2f dB below the far field (n_y^2)\n", toDb(fresnel(8.0) / 64.0));
}

TEST(CalibrateParams, FitListSyntax) {
  const Json prof = {{"preset", "ti-iwr1443"}, {"noise_figure", "16 dB"}, {"antenna", {{"peak_gain", 11.2}}}};
  auto ps = parseFitList("/losses=3dB:0dB:30dB, /noise_figure ,/antenna/peak_gain", prof);
  ASSERT_EQ(ps.size(), 3u);
  EXPECT_EQ(ps[0].unit, "dB");
  EXPECT_EQ(ps[0].initial, 3.0);
  EXPECT_EQ(ps[0].lo, 0.0);
  EXPECT_EQ(ps[0].hi, 30.0);
  EXPECT_NEAR(ps[0].step, 0.3, 1e-12);
  EXPECT_EQ(ps[1].initial, 16.0);  // from the profile's "16 dB"
  EXPECT_EQ(ps[1].unit, "dB");
  EXPECT_EQ(ps[2].initial, 11.2);  // a bare number stays bare (linear gain)
  EXPECT_EQ(ps[2].unit, "");
  const Json applied = applyParameters(prof, ps, {6.0, 15.5, 20.0});
  EXPECT_EQ(applied["losses"], "6 dB");
  EXPECT_EQ(applied["antenna"]["peak_gain"], 20.0);
  const RadarParams r = parseSlantProfile(applied);
  EXPECT_NEAR(r.losses, std::pow(10.0, 0.6), 1e-12);
  EXPECT_NEAR(r.noise_figure, std::pow(10.0, 1.55), 1e-9);
  for (const char* bad : {"losses", "/losses", "/losses=3dB:0dB", "/losses=3dB:0dBm:20dB", "/losses=40dB:0dB:30dB",
                          "/losses=x", "/noise_figure/x", "/losses=1dB,/losses=2dB", ""}) {
    try {
      parseFitList(bad, prof);
      ADD_FAILURE() << "accepted \"" << bad << "\"";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--fit"), std::string::npos) << e.what();
    }
  }
}

// A table of link-budget SNRs made with losses 6 dB, Gaussian noise of sigma_m = 0.5 dB.
std::string snrTable(const std::vector<Pose>& poses, const std::vector<double>& snr, double sigma, bool withSigma) {
  Json rows = Json::array();
  for (size_t i = 0; i < poses.size(); ++i) {
    Json m = {{"pose", {poses[i].r_m, radToDeg(poses[i].theta), radToDeg(poses[i].phi)}}, {"snr_db", snr[i]}};
    if (poses[i].offset_h != 0) m["boresight_offset"] = {0.0, radToDeg(poses[i].offset_h)};
    if (withSigma) m["snr_sigma_db"] = sigma;
    rows.push_back(m);
  }
  return Json{{"tag", kTag}, {"model", {{"rays_per_lambda", 4}}}, {"measurements", rows}}.dump(1);
}

struct Truth {
  std::vector<Pose> poses;
  std::vector<double> snr;
};

Truth truthSnr(const Json& profile, const std::vector<Pose>& poses) {
  Dataset d;
  d.tag_spec = loadJsonFile(kTag);
  d.tag_file = kTag;
  d.model.rays_per_lambda = 4;
  const RadarParams radar = parseSlantProfile(profile);
  const SlantTagContext ctx = makeSlantContext(d, radar);
  Truth t{poses, {}};
  for (const auto& p : poses) t.snr.push_back(linkBudgetSnrDb(radar, ctx.scene, p));
  return t;
}

std::vector<Pose> sixPoses() {
  return {{5.0, degToRad(40), 0.0}, {7.0, degToRad(45), 0.0}, {9.0, degToRad(50), 0.0},
          {11.0, degToRad(45), degToRad(5)}, {13.0, degToRad(42), 0.0}, {15.0, degToRad(48), 0.0}};
}

TEST_F(CalibrateTest, RecoversLossesFromAnSnrTableWithTheAnalyticUncertainty) {
  const Json truthProfile = {{"preset", "ti-iwr1443"}, {"losses", "6 dB"}};
  const Truth t = truthSnr(truthProfile, sixPoses());
  const double sm = 0.5;
  const double expectSigma = sm / std::sqrt(6.0);  // d SNR_dB / d L_dB = -1 at every pose
  std::mt19937_64 rng(42);
  std::normal_distribution<double> g(0.0, sm);
  const Json base = {{"preset", "ti-iwr1443"}};
  std::vector<double> fits;
  // One data set and model (the CR's SBR per look is cached in it); each repetition replaces the
  // measured values with a new noise draw.
  const auto path = write("t.json", snrTable(t.poses, t.snr, sm, true));
  Dataset d = loadTable(path.string(), {});
  const auto params = parseFitList("/losses=0dB:0dB:30dB", base);
  const auto model = makeModel(d, base);
  for (int rep = 0; rep < 16; ++rep) {
    std::vector<double> noisy = t.snr;
    for (double& v : noisy) v += g(rng);
    for (size_t i = 0; i < noisy.size(); ++i) d.rows[i].obs[0].value = noisy[i];
    const FitResult r = fit(d, *model, base, params);
    ASSERT_TRUE(r.identifiable);
    EXPECT_FALSE(r.covariance_scaled);
    EXPECT_NEAR(r.params[0].sigma, expectSigma, 0.01 * expectSigma) << "reported vs sigma_m / sqrt(N)";
    EXPECT_NEAR(r.params[0].value, 6.0, 3.5 * expectSigma) << "rep " << rep;
    // chi^2 at the optimum = sum of the noise's squared deviations from its own mean (analytic LS).
    double mean = 0;
    for (size_t i = 0; i < noisy.size(); ++i) mean += (noisy[i] - t.snr[i]) / 6.0;
    double chi2 = 0;
    for (size_t i = 0; i < noisy.size(); ++i) chi2 += std::pow((noisy[i] - t.snr[i] - mean) / sm, 2);
    EXPECT_NEAR(r.chi2, chi2, 1e-4 * std::max(chi2, 1.0));
    EXPECT_EQ(r.dof, 5);
    fits.push_back(r.params[0].value);
  }
  // The spread over the repeated noise agrees with the reported sigma (16 samples: within +-40 %,
  // about the chi-square 99 % band of a 16-sample standard deviation).
  double m = 0, s = 0;
  for (double f : fits) m += f / double(fits.size());
  for (double f : fits) s += (f - m) * (f - m) / double(fits.size() - 1);
  s = std::sqrt(s);
  std::printf("losses: mean fit %.4f dB (truth 6), spread %.4f dB, reported sigma %.4f dB\n", m, s, expectSigma);
  EXPECT_NEAR(s, expectSigma, 0.4 * expectSigma);
  EXPECT_NEAR(m, 6.0, 3.0 * expectSigma / std::sqrt(double(fits.size())));
}

TEST_F(CalibrateTest, UnknownSigmasScaleTheCovarianceByTheResidualVariance) {
  const Json base = {{"preset", "ti-iwr1443"}};
  const Truth t = truthSnr({{"preset", "ti-iwr1443"}, {"losses", "4 dB"}}, sixPoses());
  std::vector<double> noisy = t.snr;
  const double dev[] = {0.3, -0.5, 0.2, 0.6, -0.1, -0.4};
  for (size_t i = 0; i < 6; ++i) noisy[i] += dev[i];
  const Dataset d = loadTable(write("t.json", snrTable(t.poses, noisy, 0, false)).string(), {});
  const auto model = makeModel(d, base);
  const FitResult r = fit(d, *model, base, parseFitList("/losses=0dB:0dB:30dB", base));
  ASSERT_TRUE(r.covariance_scaled);
  // LS by hand: L = 4 + mean(-dev)... the residual standard deviation s over 5 dof, sigma = s / sqrt(6).
  double mean = 0;
  for (double v : dev) mean += v / 6;
  double ss = 0;
  for (double v : dev) ss += (v - mean) * (v - mean);
  EXPECT_NEAR(r.params[0].value, 4.0 - mean, 1e-4);
  EXPECT_NEAR(r.params[0].sigma, std::sqrt(ss / 5.0) / std::sqrt(6.0), 1e-4);
}

TEST_F(CalibrateTest, LossesAndNoiseFigureFromSnrAloneAreReportedAsNotIdentifiable) {
  const Json base = {{"preset", "ti-iwr1443"}};
  const Truth t = truthSnr({{"preset", "ti-iwr1443"}, {"losses", "3 dB"}}, sixPoses());
  const Dataset d = loadTable(write("t.json", snrTable(t.poses, t.snr, 0.5, true)).string(), {});
  const auto model = makeModel(d, base);
  const FitResult r = fit(d, *model, base, parseFitList("/losses=0dB:0dB:30dB,/noise_figure=15dB:5dB:30dB", base));
  EXPECT_FALSE(r.identifiable);
  ASSERT_EQ(r.null_direction.size(), 2u);
  // SNR depends on L_dB + F_dB only: the free combination is (1, -1) / sqrt(2).
  EXPECT_NEAR(std::abs(r.null_direction[0]), 1 / std::sqrt(2.0), 1e-3);
  EXPECT_NEAR(r.null_direction[0] + r.null_direction[1], 0.0, 1e-3);
  EXPECT_TRUE(std::isnan(r.params[0].sigma));
  // The sum is still fitted: L + F = 3 + 15.
  EXPECT_NEAR(r.params[0].value + r.params[1].value, 18.0, 1e-3);
}

TEST_F(CalibrateTest, LossesAndAzimuthBeamwidthFromBoresightOffsets) {
  // Turning the boresight in azimuth separates the beamwidth (the pattern, radar.h) from the losses.
  const Json base = {{"preset", "ti-iwr1443"}};
  const Json truthProfile = {{"preset", "ti-iwr1443"}, {"losses", "5 dB"}, {"antenna", {{"beamwidth_h", "40 deg"}}}};
  std::vector<Pose> poses;
  for (double h : {-20.0, -10.0, 0.0, 10.0, 20.0})
    for (double r : {6.0, 10.0}) poses.push_back({r, degToRad(45), 0.0, 0.0, degToRad(h)});
  const Truth t = truthSnr(truthProfile, poses);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 0.3);
  std::vector<double> noisy = t.snr;
  for (double& v : noisy) v += g(rng);
  const Dataset d = loadTable(write("t.json", snrTable(poses, noisy, 0.3, true)).string(), {});
  const auto model = makeModel(d, base);
  const FitResult r = fit(d, *model, base, parseFitList("/losses=0dB:0dB:30dB,/antenna/beamwidth_h=56deg:10deg:120deg", base));
  ASSERT_TRUE(r.identifiable);
  std::printf("losses %.3f +- %.3f dB (truth 5), beamwidth_h %.3f +- %.3f deg (truth 40), chi2 %.2f / %d\n", r.params[0].value,
              r.params[0].sigma, r.params[1].value, r.params[1].sigma, r.chi2, r.dof);
  EXPECT_NEAR(r.params[0].value, 5.0, 3.5 * r.params[0].sigma);
  EXPECT_NEAR(r.params[1].value, 40.0, 3.5 * r.params[1].sigma);
  // Analytic sensitivity: d SNR_dB / d bw = 2 * 2.4 * 10 ... the Fisher information of the pattern
  // term, 48 (h / bw)^2 / bw per degree, summed over the poses, with the losses' column.
  Eigen::MatrixXd J(poses.size(), 2);
  for (size_t i = 0; i < poses.size(); ++i) {
    const double h = radToDeg(poses[i].offset_h), bw = r.params[1].value;
    J(Eigen::Index(i), 0) = -1.0 / 0.3;
    J(Eigen::Index(i), 1) = 2.0 * 24.0 * h * h / (bw * bw * bw) / 0.3;  // two-way -24 (h/bw)^2 dB
  }
  const Eigen::Matrix2d C = (J.transpose() * J).inverse();
  EXPECT_NEAR(r.params[0].sigma, std::sqrt(C(0, 0)), 0.1 * std::sqrt(C(0, 0)));
  EXPECT_NEAR(r.params[1].sigma, std::sqrt(C(1, 1)), 0.1 * std::sqrt(C(1, 1)));
}

TEST_F(CalibrateTest, CsvTableEqualsTheJsonTable) {
  const Json base = {{"preset", "ti-iwr1443"}};
  const Truth t = truthSnr({{"preset", "ti-iwr1443"}, {"losses", "6 dB"}}, sixPoses());
  std::string csv = "# a comment\nrange,theta,phi,snr_db,snr_sigma_db\n";
  for (size_t i = 0; i < t.poses.size(); ++i)
    csv += std::to_string(t.poses[i].r_m) + "," + std::to_string(radToDeg(t.poses[i].theta)) + "," +
           std::to_string(radToDeg(t.poses[i].phi)) + "," + std::to_string(t.snr[i]) + ",0.5\n";
  TableOptions o;
  o.tag = kTag;
  Dataset d = loadTable(write("t.csv", csv).string(), o);
  ASSERT_EQ(d.rows.size(), 6u);
  d.model.rays_per_lambda = 4;
  const auto model = makeModel(d, base);
  const FitResult r = fit(d, *model, base, parseFitList("/losses=0dB:0dB:30dB", base));
  EXPECT_NEAR(r.params[0].value, 6.0, 1e-4);  // noise-free: exact up to the CSV's 6 decimals
}

TEST_F(CalibrateTest, FskTableRecoversTheNoiseFigureFromTheCombSnr) {
  // The "measurements": the fsk engine itself with a 26 dB noise figure and other noise (seed 9),
  // rounded; the fit runs with the model's seed 1. The comb SNR falls 1 dB per dB of noise figure,
  // so sigma_F = 0.3 / sqrt(3) for three rows of sigma 0.3 dB.
  write("scenario.json", R"({"radar": {"preset": "tinyrad"}, "tags": [{"fm": "134.2 kHz", "position": [0, 0, 5], "rcs": "-10 dBsm"}]})");
  const Json truthProfile = {{"preset", "tinyrad"}, {"noise_figure", "26 dB"}};
  Json rows = Json::array();
  for (double r : {3.0, 6.0, 9.0}) rows.push_back({{"pose", {r}}, {"snr_db", 0.0}, {"snr_sigma_db", 0.3}});
  write("t.json", Json{{"engine", "fsk"}, {"scenario", "scenario.json"}, {"model", {{"frames", 6}, {"seed", 9}}}, {"measurements", rows}}.dump());
  Dataset truth = loadTable((dir_ / "t.json").string(), {});
  const auto tm = makeModel(truth, truthProfile);
  for (size_t i = 0; i < rows.size(); ++i) rows[i]["snr_db"] = std::round(tm->predict(truthProfile, truth.rows[i])[0] * 100) / 100;
  write("t.json", Json{{"engine", "fsk"}, {"scenario", "scenario.json"}, {"model", {{"frames", 6}}}, {"measurements", rows}}.dump());
  const Dataset d = loadTable((dir_ / "t.json").string(), {});
  ASSERT_TRUE(d.radar.has_value());
  const Json base = *d.radar;
  const auto model = makeModel(d, base);
  const FitResult r = fit(d, *model, base, parseFitList("/noise_figure=12dB:5dB:45dB", base, kMonteCarloStepFraction));
  std::printf("fsk table: noise figure %.3f +- %.3f dB (truth 26), chi2 %.2f / %d\n", r.params[0].value, r.params[0].sigma, r.chi2, r.dof);
  EXPECT_NEAR(r.params[0].sigma, 0.3 / std::sqrt(3.0), 0.05 * 0.3 / std::sqrt(3.0));
  EXPECT_NEAR(r.params[0].value, 26.0, 3.0 * r.params[0].sigma);
  // Angle errors are not an fsk observable here.
  rows[0]["azimuth_error"] = 0.1;
  write("t.json", Json{{"engine", "fsk"}, {"scenario", "scenario.json"}, {"measurements", rows}}.dump());
  EXPECT_THROW(loadTable((dir_ / "t.json").string(), {}), InputError);
}

void expectBad(const std::string& path, const TableOptions& o, const std::string& where) {
  try {
    loadTable(path, o);
    ADD_FAILURE() << "accepted " << path;
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find(path), std::string::npos) << w;
    EXPECT_NE(w.find(where), std::string::npos) << "expected \"" << where << "\" in: " << w;
  }
}

TEST_F(CalibrateTest, BadTablesNameTheFileAndThePlace) {
  TableOptions none;
  auto j = [&](const Json& measurements) {
    return write("bad.json", Json{{"tag", kTag}, {"measurements", measurements}}.dump()).string();
  };
  expectBad(j(Json::array({{{"snr_db", 3}}})), none, "/measurements/0/pose");
  expectBad(j(Json::array({{{"pose", {5, 45}}, {"snr_db", 3}}})), none, "/measurements/0/pose");
  expectBad(j(Json::array({{{"pose", {5, 45, 0}}, {"detection_rate", 1.5}, {"frames", 10}}})), none, "/measurements/0/detection_rate");
  expectBad(j(Json::array({{{"pose", {5, 45, 0}}, {"detection_rate", 0.5}}})), none, "/measurements/0/detection_rate");
  expectBad(j(Json::array({{{"pose", {5, 45, 0}}, {"snr_db", 3}, {"snr_sigma_db", -1}}})), none, "/measurements/0/snr_sigma_db");
  expectBad(j(Json::array({{{"pose", {5, 45, 0}}, {"snr_db", 3}, {"snr", 1}}})), none, "/measurements/0/snr");
  expectBad(j(Json::array({{{"pose", {"5 parsecs", 45, 0}}, {"snr_db", 3}}})), none, "/measurements/0/pose/0");
  expectBad(j(Json::array({{{"pose", {5, 45, 0}}, {"range_error", "3 mm"}}})), none, "/measurements/0/range_error");
  expectBad(write("bad.json", Json{{"tag", kTag}, {"measurements", Json::array()}}.dump()).string(), none, "/measurements");
  expectBad(write("bad.json", Json{{"measurements", Json::array({{{"pose", {5, 45, 0}}, {"snr_db", 3}}})}}.dump()).string(), none, "/tag");
  expectBad(write("bad.json", Json{{"tag", kTag}, {"engine", "sar"}, {"measurements", Json::array()}}.dump()).string(), none, "/engine");
  expectBad(write("bad.json", Json{{"tag", kTag}, {"engine", "fsk"}, {"measurements", Json::array()}}.dump()).string(), none, "/scenario");
  TableOptions o;
  o.tag = kTag;
  expectBad(write("bad.csv", "range,theta,phi,snr\n5,45,0,3\n").string(), o, "line 1, column 4");
  expectBad(write("bad.csv", "range,theta,phi,snr_db\n5,45,0,3\n6,45,zero,3\n").string(), o, "line 3, column 3");
  expectBad(write("bad.csv", "range,theta,phi,snr_db\n5,45,0\n").string(), o, "line 2, column 4");
  expectBad(write("bad.csv", "range,theta,snr_db\n5,45,3\n").string(), o, "line 1");
  expectBad(write("bad.csv", "range,theta,phi,detection_rate\n5,45,0,0.5\n").string(), o, "line 2, column 4");
  expectBad(write("bad.csv", "range,theta,phi,snr_db\n").string(), o, "no measurements");
  try {
    loadTable(write("bad.csv", "range,theta,phi,snr_db\n5,45,0,3\n").string(), none);
    ADD_FAILURE() << "a CSV without --tag was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--tag"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tagforge::readout::calibrate
