// The report's sections and inputs: content, captions, parsing errors, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "design/rules.h"
#include "geometry/generators.h"
#include "geometry/spec.h"
#include "readout/slant/readability.h"
#include "report/report.h"
#include "report/svg_plot.h"

using namespace tagforge;
using namespace tagforge::report;

namespace {

std::string allText(const Section& s) {
  std::string o = s.heading + "\n";
  for (const auto& b : s.blocks) {
    if (const auto* p = std::get_if<Paragraph>(&b)) o += p->text + "\n";
    if (const auto* f = std::get_if<Figure>(&b)) o += f->caption + "\n" + f->svg + "\n";
    if (const auto* t = std::get_if<Table>(&b)) {
      o += t->caption + "\n";
      for (const auto& r : t->rows)
        for (const auto& c : r) o += c + "|";
    }
  }
  return o;
}
size_t figures(const Section& s) {
  size_t n = 0;
  for (const auto& b : s.blocks) n += std::holds_alternative<Figure>(b) ? 1 : 0;
  return n;
}
const Table* firstTable(const Section& s) {
  for (const auto& b : s.blocks)
    if (const auto* t = std::get_if<Table>(&b)) return t;
  return nullptr;
}

// A Gaussian lobe of 1 m^2 (0 dBsm) at (45, 0) deg with 10-deg (theta) and 5-deg (phi) widths.
em::RcsMap syntheticMap() {
  em::RcsMap m;
  m.meta.method = "sbr";
  m.meta.rays_per_lambda = 10;
  m.meta.max_bounces = 10;
  m.meta.tool_version = "test";
  m.meta.input = "synthetic.json";
  m.meta.frequencies_hz = {79e9};
  for (double t = 30; t <= 60 + 1e-9; t += 2.5) m.meta.theta_deg.push_back(t);
  for (double p = -10; p <= 10 + 1e-9; p += 2.5) m.meta.phi_deg.push_back(p);
  m.meta.pols = {em::Pol::VV};
  m.allocate();
  for (size_t ti = 0; ti < m.meta.theta_deg.size(); ++ti)
    for (size_t pi = 0; pi < m.meta.phi_deg.size(); ++pi) {
      const double dt = (m.meta.theta_deg[ti] - 45) / 10, dp = m.meta.phi_deg[pi] / 5;
      m.at(0, ti, pi, 0) = std::sqrt(std::exp(-dt * dt - dp * dp));
    }
  return m;
}

}  // namespace

TEST(ReportRcs, HeatMapContourCutsAndCaptionParameters) {
  const Section s = rcsMapSection(syntheticMap(), "map.csv", "RCS", "rcs");
  EXPECT_EQ(figures(s), 3u);  // heat map, theta cut, phi cut
  const std::string t = allText(s);
  for (const char* want : {"method sbr", "10 rays per wavelength", "up to 10 bounces", "79 GHz", "RCS VV (dBsm)", "max - 5 dB",
                           "theta (deg)", "phi (deg)", "RCS (dBsm)"})
    EXPECT_NE(t.find(want), std::string::npos) << "missing \"" << want << "\"";
  const Table* tab = firstTable(s);
  ASSERT_NE(tab, nullptr);
  ASSERT_EQ(tab->rows.size(), 1u);
  EXPECT_EQ(tab->rows[0][1], "0.00");  // max dBsm
  EXPECT_EQ(tab->rows[0][2], "45");    // at theta
  EXPECT_EQ(tab->rows[0][3], "0");     // at phi
  // Within 5 dB: exp(-x) >= 10^-0.5 <=> dt^2 + dp^2 <= 1.1513; count the grid points.
  int inside = 0, total = 0;
  for (double th = 30; th <= 60 + 1e-9; th += 2.5)
    for (double ph = -10; ph <= 10 + 1e-9; ph += 2.5, ++total) inside += std::pow((th - 45) / 10, 2) + std::pow(ph / 5, 2) <= 0.5 * std::log(10.0) ? 1 : 0;
  EXPECT_EQ(tab->rows[0][5], fmtFixed(double(inside) / total, 3)) << inside << " of " << total;
}

TEST(ReportRcs, ChosenCutsAreHonoured) {
  RcsSectionOptions o;
  o.cut_phi_deg = 5.0;
  o.cut_theta_deg = 40.0;
  const std::string t = allText(rcsMapSection(syntheticMap(), "map.csv", "RCS", "rcs", o));
  EXPECT_NE(t.find("Theta cut at phi = 5 deg"), std::string::npos);
  EXPECT_NE(t.find("Phi cut at theta = 40 deg"), std::string::npos);
}

TEST(ReportReadability, ParsesTheMapAndRejectsBadInput) {
  std::string csv = std::string(readout::kReadabilityHeader) + "\n";
  for (double th : {30.0, 40.0, 50.0})
    for (double ph : {-10.0, 0.0, 10.0}) {
      const double rate = th < 45 ? 1.0 : 0.25;
      csv += "10," + fmtNum(th) + "," + fmtNum(ph) + ",tag,1001,1001," + fmtNum(rate) + ",20,1e-9,0.001,0.1,0.1,8\n";
    }
  const auto rows = parseReadabilityCsv(csv, "r.csv");
  ASSERT_EQ(rows.size(), 9u);
  EXPECT_DOUBLE_EQ(rows[4].theta_deg, 40.0);
  const Section s = readabilitySection(rows, "r.csv", 0.9, 17.5);
  EXPECT_EQ(figures(s), 3u);  // rate map, rate against theta, SNR against theta
  const std::string t = allText(s);
  EXPECT_NE(t.find("6 of 9 positions read"), std::string::npos) << t.substr(0, 400);
  EXPECT_NE(t.find("rate = 0.9"), std::string::npos);
  EXPECT_NE(t.find("required SNR 17.5 dB"), std::string::npos);
  EXPECT_NE(t.find("detection rate (-)"), std::string::npos);

  EXPECT_THROW(parseReadabilityCsv("range_m,theta\n", "r.csv"), InputError);
  try {
    parseReadabilityCsv(std::string(readout::kReadabilityHeader) + "\n10,30,0,tag,1,1,1,20,0,0,0,0,8\n10,x,0,tag,1,1,1,20,0,0,0,0,8\n",
                        "r.csv");
    FAIL() << "no error for a bad number";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseReadabilityCsv(std::string(readout::kReadabilityHeader) + "\n10,30,0,tag,1,1,1.5,20,0,0,0,0,8\n", "r.csv"),
               InputError);
}

TEST(ReportRules, JunitRoundTripAndMerge) {
  design::RuleResult a{"pitch", true, 0.078, 0.0776, "m", "ok"};
  design::RuleResult b{"readout", false, 0.0, 0.9, "", "rate 0 < 0.9 & \"worse\""};
  const std::string xml = design::junitXml({a, b}, "suite");
  const auto rows = parseJunitRules(xml, "rules.xml");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].id, "pitch");
  EXPECT_TRUE(rows[0].pass);
  EXPECT_EQ(rows[1].id, "readout");
  EXPECT_FALSE(rows[1].pass);
  EXPECT_EQ(rows[1].message, b.message);
  // [ux] The rows of the slow rules (read from JUnit) carry their value, limit and message.
  EXPECT_EQ(rows[0].value, "0.078 m");
  EXPECT_EQ(rows[0].limit, "0.0776 m");
  EXPECT_EQ(rows[0].message, "ok");
  EXPECT_EQ(rows[1].limit, "0.9");
  // Computed pitch (pass) merged with the JUnit readout verdict; a disagreement shows JUnit's.
  design::RuleResult pitchFail = a;
  pitchFail.pass = false;
  const auto merged = mergeRules({pitchFail}, rows);
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_TRUE(merged[0].pass);
  EXPECT_NE(merged[0].origin.find("recomputation: FAIL"), std::string::npos) << merged[0].origin;
  EXPECT_EQ(merged[1].id, "readout");
  const Section s = rulesSection(merged, "note");
  EXPECT_NE(allText(s).find("1 of 2 rules fail"), std::string::npos);
  EXPECT_THROW(parseJunitRules("<html/>", "x.xml"), InputError);
}

TEST(ReportTag, ViewsCarryTheFootprintAndPitch) {
  geometry::CrArrayParams p;
  p.bits = "1011";
  p.d_x = 0.05;
  p.n_y = 2;
  p.p_y = 0.03;
  p.a1 = p.a2 = 0.015;
  p.a3 = 0.03;
  const geometry::Mesh m = geometry::makeCrArrayTag(p);
  const Section s = tagViewsSection(m, &p, "t.json");
  EXPECT_EQ(figures(s), 3u);
  const auto fp = geometry::crArrayFootprint(p);
  const std::string t = allText(s);
  EXPECT_NE(t.find("footprint x " + fmtMm(fp.max().x() - fp.min().x())), std::string::npos);
  EXPECT_NE(t.find("footprint y " + fmtMm(fp.max().y() - fp.min().y())), std::string::npos);
  EXPECT_NE(t.find("d_x 50.0 mm"), std::string::npos);
  EXPECT_NE(t.find("p_y 30.0 mm"), std::string::npos);
  EXPECT_NE(t.find("a3 30.0 mm"), std::string::npos);
  EXPECT_NE(t.find("x (mm)"), std::string::npos);
}

TEST(ReportTradeoff, ChosenIsAnIndexIntoTheCurve) {
  Json t = {{"cr_size",
             {{"freq_hz", 79e9},
              {"lambda_m", 0.0038},
              {"curve",
               {{{"a_over_lambda", 1.0}, {"rcs_sbr_dbsm", -46.0}, {"rcs_closed_form_dbsm", -42.0}},
                {{"a_over_lambda", 4.0}, {"rcs_sbr_dbsm", -18.0}, {"rcs_closed_form_dbsm", -18.1}}}}}},
            {"side_ratio",
             {{"chosen", 1},
              {"theta_grid_deg", {0.0, 45.0, 90.0}},
              {"phi_grid_deg", {0.0}},
              {"curve",
               {{{"s1", 1.0}, {"phi_width_deg", 80.0}, {"theta_max_deg", 55.0}, {"theta_min_deg", 10.0}, {"theta_cut_dbsm", {-20, -15, -30}}},
                {{"s1", 1.5}, {"phi_width_deg", 60.0}, {"theta_max_deg", 64.0}, {"theta_min_deg", 15.0}, {"theta_cut_dbsm", {-22, -14, -25}}}}}}}};
  const Section s = tradeoffSection(t, "tradeoff.json");
  EXPECT_EQ(figures(s), 3u);
  const std::string txt = allText(s);
  EXPECT_NE(txt.find("chosen s1 = 1.5"), std::string::npos);
  EXPECT_NE(txt.find("phi_width (deg)"), std::string::npos);
  EXPECT_NE(txt.find("edge length a / lambda (-)"), std::string::npos);
  t["side_ratio"]["chosen"] = 5;
  EXPECT_THROW(tradeoffSection(t, "tradeoff.json"), InputError);
  t["side_ratio"]["chosen"] = 1;
  t["cr_size"]["curve"][1].erase("rcs_sbr_dbsm");
  try {
    tradeoffSection(t, "tradeoff.json");
    FAIL() << "no error for a missing key";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/cr_size/curve/1/rcs_sbr_dbsm"), std::string::npos) << e.what();
  }
}

TEST(ReportDocument, HtmlIsEscapedSelfContainedAndNumbered) {
  Document d;
  d.title = "T <1>";
  d.inputs = {"a&b"};
  d.tool_version = "0";
  Section s{"x", "Heading <h>", {}};
  s.add(Paragraph{"p & q"});
  Plot p("x (m)", "y (m)");
  p.line({0, 1}, {0, 1}, "");
  s.add(Figure{p.svg(), "cap"});
  s.add(Figure{p.svg(), "cap2"});
  d.sections.push_back(s);
  const std::string h = renderHtml(d);
  EXPECT_NE(h.find("<title>T &lt;1&gt;</title>"), std::string::npos);
  EXPECT_NE(h.find("<h2>Heading &lt;h&gt;</h2>"), std::string::npos);
  EXPECT_NE(h.find("p &amp; q"), std::string::npos);
  EXPECT_NE(h.find("Figure 2."), std::string::npos);
  for (const char* bad : {"http:", "https:", "<script", "@import", "src="}) EXPECT_EQ(h.find(bad), std::string::npos) << bad;
  EXPECT_EQ(figureCount(d), 2u);
}

TEST(ReportInputs, ClassificationAndErrors) {
  const std::string src = TAGFORGE_SOURCE_DIR;
  EXPECT_EQ(classifyInput(src + "/examples/millisign_8bit.json"), InputKind::Spec);
  EXPECT_EQ(classifyInput(src + "/examples/sar_fig2a.json"), InputKind::SarScenario);
  EXPECT_EQ(classifyInput(src + "/examples/fsk_1d_ranging.json"), InputKind::FskScenario);
  EXPECT_EQ(classifyInput(src + "/examples/fsk_3d_100_tags.json"), InputKind::FskScenario);
  EXPECT_THROW(classifyInput(src + "/no/such/file.json"), InputError);
  EXPECT_THROW(classifyInput(src + "/examples"), InputError);  // a folder without design.json
  const auto dir = std::filesystem::temp_directory_path() / "tagforge_report_test";
  std::filesystem::create_directories(dir);
  const auto csv = (dir / "x.csv").string();
  std::ofstream(csv) << "a,b,c\n1,2,3\n";
  EXPECT_THROW(classifyInput(csv), InputError);
  const auto js = (dir / "x.json").string();
  std::ofstream(js) << "{\"hello\": 1}\n";
  EXPECT_THROW(classifyInput(js), InputError);
  EXPECT_THROW(buildReport({src + "/examples/sar_fig2a.json", js}), InputError);  // every input checked first
}

TEST(ReportInputs, SarScenarioReportIsDeterministic) {
  const std::string src = TAGFORGE_SOURCE_DIR;
  const Document a = buildReport({src + "/examples/sar_fig2a.json"});
  const Document b = buildReport({src + "/examples/sar_fig2a.json"});
  ASSERT_EQ(a.sections.size(), 1u);
  EXPECT_EQ(a.sections[0].id, "sar");
  EXPECT_EQ(figures(a.sections[0]), 2u);  // matching-function image, error CDF
  const std::string t = allText(a.sections[0]);
  EXPECT_NE(t.find("C_AP (-)"), std::string::npos);
  EXPECT_NE(t.find("true position"), std::string::npos);
  EXPECT_NE(t.find("seed 1"), std::string::npos);
  EXPECT_EQ(renderHtml(a), renderHtml(b));
}

TEST(ReportSlant, ProfileShowsBaselineRootsClustersAndTruth) {
  const geometry::Spec spec = geometry::loadSpec(std::string(TAGFORGE_SOURCE_DIR) + "/examples/millisign_8bit.json");
  const auto* cr = std::get_if<geometry::CrArrayParams>(&spec.shape);
  ASSERT_NE(cr, nullptr);
  SlantProfileInput in;
  in.radar = readout::radarPreset("ti-iwr1443");
  in.proc.max_range_m = in.radar.maxUnaliasedRange();
  readout::SceneTag t;
  t.name = "tag";
  t.cr = *cr;
  t.model = readout::sbrCrModel(*cr, 10.0);
  in.scene.tags.push_back(t);
  in.r = 6.0, in.theta = 45 * M_PI / 180, in.phi = 0;
  in.seed = 3;
  in.cr_model = "SBR";
  in.source = "millisign_8bit.json";
  const Section s = slantProfileSection(in);
  EXPECT_EQ(figures(s), 1u);
  const std::string txt = allText(s);
  for (const char* want : {"range FFT (baseline)", "Root-MUSIC roots, cluster 0", "FFT peaks", "true ranges of the &apos;1&apos; bits",
                           "slant range (m)", "power (dBm)", "seed 3"})
    EXPECT_NE(txt.find(want), std::string::npos) << "missing \"" << want << "\"";
  const Table* tab = firstTable(s);
  ASSERT_NE(tab, nullptr);
  ASSERT_EQ(tab->rows.size(), 2u);
  // At 6 m, 45 deg the MilliSign tag reads cleanly (MilliSign Sec. 7.2.1 reads it at 12.6 m).
  EXPECT_EQ(tab->rows[0][3], "\"" + cr->bits + "\"") << "Root-MUSIC decoded " << tab->rows[0][3];
}

TEST(ReportFsk, ScenarioSectionHasTheCdfAndTheTable) {
  const std::string path = std::string(TAGFORGE_SOURCE_DIR) + "/examples/fsk_1d_ranging.json";
  const readout::FskScenario sc = readout::loadFskScenario(path);
  const readout::FskRunResult r = readout::runFskScenario(sc, 1, 7);
  const Section s = fskSection(sc, r, 7, path);
  EXPECT_EQ(figures(s), 2u);  // CDF, range error against range (1-D)
  const std::string txt = allText(s);
  for (const char* want : {"localization error (mm)", "CDF (-)", "HD-FMCW (", "seed 7", "true range (m)", "range error (mm)"})
    EXPECT_NE(txt.find(want), std::string::npos) << "missing \"" << want << "\"";
  const Table* tab = nullptr;
  for (const auto& b : s.blocks)
    if (const auto* t = std::get_if<Table>(&b)) tab = t;
  ASSERT_NE(tab, nullptr);
  EXPECT_EQ(tab->rows.size(), std::min<size_t>(r.tags.size(), 40));
  // The error column is the run's RMS error in mm.
  ASSERT_FALSE(r.tags.empty());
  EXPECT_EQ(tab->rows[0][4], fmtFixed(r.tags[0].error_m * 1e3, 3));
}
