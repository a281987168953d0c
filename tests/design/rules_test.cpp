// Design-rule checks (design/rules.h): both examples, each rule's boundary, the loader's
// errors and the JUnit output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "core/xml.h"
#include "design/rules.h"
#include "design/steps.h"
#include "support/near.h"

namespace tagforge::design {
namespace {

std::string example(const std::string& name) { return std::string(TAGFORGE_SOURCE_DIR) + "/examples/" + name; }

CheckInput passInput() { return loadDesignForCheck(example("design_pass.json")); }

const RuleResult& byId(const std::vector<RuleResult>& rs, const std::string& id) {
  const auto it = std::find_if(rs.begin(), rs.end(), [&](const RuleResult& r) { return r.id == id; });
  if (it == rs.end()) throw std::runtime_error("no rule " + id);
  return *it;
}

bool contains(const std::string& s, const std::string& sub) { return s.find(sub) != std::string::npos; }

TEST(CheckExamples, PassingDesignPassesEveryRule) {
  const std::vector<RuleResult> rs = checkDesign(passInput());
  ASSERT_EQ(rs.size(), 10u);
  const std::vector<std::string> ids = {"cr-size", "pitch", "overlap", "operating-range", "link-budget",
                                        "readout", "framing", "footprint", "height", "solid"};
  for (size_t i = 0; i < ids.size(); ++i) {
    EXPECT_EQ(rs[i].id, ids[i]);
    EXPECT_TRUE(rs[i].pass) << rs[i].id << ": " << rs[i].message;
    EXPECT_FALSE(rs[i].message.empty());
  }
}

TEST(CheckExamples, FailingDesignFailsPitchFramingAndReadout) {
  const std::vector<RuleResult> rs = checkDesign(loadDesignForCheck(example("design_fail.json")));
  ASSERT_EQ(rs.size(), 10u);
  for (const auto& r : rs) {
    // The readout rule fails too: the first bit is a '0', so the decoder's framing is off.
    const bool expectFail = r.id == "pitch" || r.id == "framing" || r.id == "readout";
    EXPECT_EQ(r.pass, !expectFail) << r.id << ": " << r.message;
  }
  const RuleResult& p = byId(rs, "pitch");
  EXPECT_NEAR_REL(p.value, 0.05, 1e-12);
  EXPECT_NEAR_REL(p.limit, 0.0374740572500 / 0.5, 1e-9);
  EXPECT_TRUE(contains(p.message, "50.000 mm")) << p.message;
  EXPECT_TRUE(contains(p.message, "74.948 mm")) << p.message;
  const RuleResult& f = byId(rs, "framing");
  EXPECT_EQ(f.value, 1.0);
  EXPECT_EQ(f.limit, 2.0);
  EXPECT_TRUE(contains(f.message, "first '0'")) << f.message;
  EXPECT_TRUE(contains(f.message, "limit 2")) << f.message;
}

TEST(CheckLoad, MalformedInputNamesFileAndPointer) {
  std::ifstream is(example("design_pass.json"));
  const Json good = Json::parse(is);
  auto expectError = [&](Json j, const std::string& pointer) {
    try {
      parseDesignForCheck(j, "d.json");
      ADD_FAILURE() << "no error for " << pointer;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "d.json");
      EXPECT_EQ(e.pointer(), pointer) << e.what();
    }
  };
  Json j = good;
  j.erase("spec");
  expectError(j, "/spec");
  j = good;
  j["spec"]["d_x"] = "75 parsecs";
  expectError(j, "/spec/d_x");
  j = good;
  j["spec"]["bits"] = "10x1";
  expectError(j, "/spec/bits");
  j = good;
  j["requirements"]["read_region"]["max_range_m"] = "far";
  expectError(j, "/requirements/read_region/max_range_m");
  j = good;
  j["requirements"]["radar"]["antenna"].erase("peak_gain_dbi");
  expectError(j, "/requirements/radar/antenna/peak_gain_dbi");
  j = good;
  j["evidence"]["array_size"]["snr_sbr_db"] = "x";
  expectError(j, "/evidence/array_size/snr_sbr_db");
  EXPECT_THROW(loadDesignForCheck(example("no_such_design.json")), InputError);
}

TEST(CheckLoad, ReadsTheDesignsNumbers) {
  const CheckInput in = passInput();
  EXPECT_EQ(in.tag.bits, "11000101");
  EXPECT_NEAR_REL(in.tag.d_x, 0.075, 1e-12);
  EXPECT_NEAR_REL(in.requirements.radar.center_freq_hz, 79e9, 1e-12);
  EXPECT_NEAR_REL(in.requirements.radar.antenna.peak_gain, readout::fromDb(10.5), 1e-12);
  EXPECT_NEAR_REL(in.requirements.region.max_range, 4.0, 1e-12);
  EXPECT_NEAR_REL(in.requirements.snr_threshold, readout::fromDb(17.5), 1e-9);
  EXPECT_TRUE(in.evidence.sbr_checked);
}

TEST(RuleCrSize, Boundary) {
  CheckInput in = passInput();
  const double a = 4 * in.requirements.radar.wavelength();
  in.tag.a1 = in.tag.a2 = a * (1 + 1e-6);
  in.tag.a3 = 2 * a;
  EXPECT_TRUE(ruleCrSize(in).pass);
  in.tag.a2 = a * (1 - 1e-6);
  const RuleResult r = ruleCrSize(in);
  EXPECT_FALSE(r.pass);
  EXPECT_NEAR_REL(r.limit, a, 1e-12);
  EXPECT_TRUE(contains(r.message, ruleFmt("%.3f", a * 1e3) + " mm")) << r.message;
}

TEST(RulePitch, Boundary) {
  CheckInput in = passInput();
  in.requirements.region.phi_min = degToRad(-20);
  in.requirements.region.phi_max = degToRad(10);
  const double limit = kSpeedOfLight / 8e9 / (std::sin(degToRad(30)) * std::cos(degToRad(20)));
  in.tag.d_x = limit * (1 + 1e-6);
  EXPECT_TRUE(rulePitch(in).pass);
  EXPECT_NEAR_REL(rulePitch(in).limit, limit, 1e-9);
  in.tag.d_x = limit * (1 - 1e-6);
  EXPECT_FALSE(rulePitch(in).pass);
}

TEST(RuleOverlap, BoundaryAlongXAndY) {
  CheckInput in = passInput();
  const auto& t = in.tag;
  const Eigen::AlignedBox3d box = mountedCrBox(t.a1, t.a2, t.a3, t.tilt);
  const double lx = box.max().x() - box.min().x(), wy = box.max().y() - box.min().y();
  in.tag.d_x = lx + 1e-6;
  EXPECT_TRUE(ruleOverlap(in).pass);
  in.tag.d_x = lx - 1e-6;
  EXPECT_FALSE(ruleOverlap(in).pass);
  EXPECT_NEAR(ruleOverlap(in).value, -1e-6, 1e-12);
  in.tag.d_x = 0.075;
  in.tag.n_y = 2;
  in.tag.p_y = wy + 1e-6;
  EXPECT_TRUE(ruleOverlap(in).pass);
  in.tag.p_y = wy - 1e-6;
  EXPECT_FALSE(ruleOverlap(in).pass);
  in.tag.n_y = 1;  // one row: p_y does not matter
  EXPECT_TRUE(ruleOverlap(in).pass);
}

TEST(RuleOperatingRange, BoundaryAtFiveDb) {
  const CheckInput in = passInput();
  CrRcs rcs;
  rcs.peak_dbsm = -15.0;
  rcs.worst_m2 = readout::fromDb(-20.0 + 1e-6);
  EXPECT_TRUE(ruleOperatingRange(in, rcs).pass);
  rcs.worst_m2 = readout::fromDb(-20.0 - 1e-6);
  const RuleResult r = ruleOperatingRange(in, rcs);
  EXPECT_FALSE(r.pass);
  EXPECT_NEAR(r.value, -5.0, 1e-5);
  EXPECT_EQ(r.limit, -5.0);
  EXPECT_TRUE(contains(r.message, "limit -5 dB")) << r.message;
}

TEST(RuleLinkBudget, BoundaryAtThreshold) {
  CheckInput in = passInput();
  in.tag.n_y = 3;
  const Requirements& q = in.requirements;
  const double g = q.radar.antenna.peak_gain;
  const double need = readout::requiredRcs(q.radar, q.region.max_range, q.snr_threshold, g, g) / 9.0;
  CrRcs rcs;
  rcs.worst_m2 = need * (1 + 1e-6);
  EXPECT_TRUE(ruleLinkBudget(in, rcs).pass);
  rcs.worst_m2 = need * (1 - 1e-6);
  const RuleResult r = ruleLinkBudget(in, rcs);
  EXPECT_FALSE(r.pass);
  EXPECT_NEAR(r.value, 17.5, 1e-4);
  EXPECT_NEAR(r.limit, 17.5, 1e-9);
  EXPECT_TRUE(contains(r.message, "SBR")) << r.message;
}

TEST(RuleFraming, FirstAndLastBits) {
  CheckInput in = passInput();
  for (const auto& [bits, pass] : std::vector<std::pair<std::string, bool>>{
           {"11", true}, {"101", true}, {"10", false}, {"01", false}, {"1", false}, {"0110", false}}) {
    in.tag.bits = bits;
    EXPECT_EQ(ruleFraming(in).pass, pass) << bits;
  }
}

TEST(RuleFootprint, Boundary) {
  CheckInput in = passInput();
  const Eigen::AlignedBox3d fp = geometry::crArrayFootprint(in.tag);
  const double fx = fp.max().x() - fp.min().x(), fy = fp.max().y() - fp.min().y();
  in.requirements.fabrication.max_footprint_x = fx * (1 + 1e-6);
  in.requirements.fabrication.max_footprint_y = fy * (1 + 1e-6);
  EXPECT_TRUE(ruleFootprint(in).pass);
  in.requirements.fabrication.max_footprint_y = fy * (1 - 1e-6);
  EXPECT_FALSE(ruleFootprint(in).pass);
  in.requirements.fabrication.max_footprint_y = 1.0;
  in.requirements.fabrication.max_footprint_x = fx * (1 - 1e-6);
  EXPECT_FALSE(ruleFootprint(in).pass);
}

TEST(RuleHeight, Boundary) {
  CheckInput in = passInput();
  const double h = ruleHeight(in).value;
  EXPECT_NEAR_REL(h, 0.01574802307403552, 1e-9);  // design.json's height_m
  in.requirements.fabrication.max_height = h * (1 + 1e-6);
  EXPECT_TRUE(ruleHeight(in).pass);
  in.requirements.fabrication.max_height = h * (1 - 1e-6);
  EXPECT_FALSE(ruleHeight(in).pass);
}

TEST(RuleSolid, ClosedManifoldAndFailureCaught) {
  CheckInput in = passInput();
  in.tag.bits = "11";
  EXPECT_TRUE(ruleSolid(in).pass) << ruleSolid(in).message;
  in.tag.a1 = -0.01;  // no valid solid: the failure is a failed rule, not an exception
  RuleResult r;
  EXPECT_NO_THROW(r = ruleSolid(in));
  EXPECT_FALSE(r.pass);
  EXPECT_EQ(r.value, 0.0);
}

TEST(JunitXml, CountsAndEscaping) {
  std::vector<RuleResult> rs = {{"cr-size", true, 1, 0.5, "m", "ok"},
                                {"pitch", false, 0.05, 0.075, "m", "d_x <limit> & \"quoted\" 'x'"},
                                {"framing", false, 1, 2, "bits", "first '0'"}};
  const std::string x = junitXml(rs, "suite <&>");
  EXPECT_TRUE(contains(x, "<testsuite name=\"suite &lt;&amp;&gt;\" tests=\"3\" failures=\"2\"")) << x;
  size_t cases = 0, failures = 0;
  for (size_t p = x.find("<testcase "); p != std::string::npos; p = x.find("<testcase ", p + 1)) ++cases;
  for (size_t p = x.find("<failure "); p != std::string::npos; p = x.find("<failure ", p + 1)) ++failures;
  EXPECT_EQ(cases, 3u);
  EXPECT_EQ(failures, 2u);
  EXPECT_TRUE(contains(x, "message=\"d_x &lt;limit&gt; &amp; &quot;quoted&quot; &apos;x&apos;\"")) << x;
  EXPECT_FALSE(contains(x, "<limit>"));
  // [ux] Passing rules carry their value, limit, unit, time and message too; the classname has
  // no dots (CI tools split dotted classnames into packages).
  EXPECT_TRUE(contains(x, "name=\"cr-size\" time=\"")) << x;
  EXPECT_TRUE(contains(x, "<property name=\"value\" value=\"1\"/>")) << x;
  EXPECT_TRUE(contains(x, "<property name=\"limit\" value=\"0.075\"/>")) << x;
  EXPECT_TRUE(contains(x, "<system-out>ok</system-out>")) << x;
  EXPECT_TRUE(contains(x, "classname=\"suite____\"")) << x;
  // Well-formed: every opened element is closed, in order.
  std::vector<std::string> stack;
  for (size_t p = x.find('<'); p != std::string::npos; p = x.find('<', p + 1)) {
    const size_t e = x.find('>', p);
    ASSERT_NE(e, std::string::npos);
    const std::string tag = x.substr(p + 1, e - p - 1);
    if (tag[0] == '?') continue;
    const std::string name = tag.substr(tag[0] == '/' ? 1 : 0, tag.find_first_of(" />", 1) - (tag[0] == '/' ? 1 : 0));
    if (tag[0] == '/') {
      ASSERT_FALSE(stack.empty());
      EXPECT_EQ(stack.back(), name);
      stack.pop_back();
    } else if (tag.back() != '/') {
      stack.push_back(name);
    }
  }
  EXPECT_TRUE(stack.empty());
}

TEST(JunitEscape, ControlCharacters) {
  EXPECT_EQ(tagforge::xmlEscape("a\nb\x01"), "a&#10;b ");
}

}  // namespace
}  // namespace tagforge::design
