#pragma once
// Design-rule checks (issue 5, `tagforge check`): a design.json (the `tagforge design` output)
// against its requirements. One source file per rule in design/rules/, each opening with the
// rule's id, what it checks, the formula and the limit; docs/design.md lists them all.
//
// | id              | value                                  | limit                                |
// |-----------------|----------------------------------------|--------------------------------------|
// | cr-size         | min(a1, a2, a3) (m)                    | 4 lambda                             |
// | pitch           | d_x (m)                                | R_res / (sin theta_min cos phi_max)  |
// | overlap         | smallest clearance between CR boxes (m)| 0                                    |
// | operating-range | min over the region of sigma_cr - peak (dB) | -5 dB                           |
// | link-budget     | SNR at max_range, sigma = n_y^2 sigma_cr,worst (dB) | SNR threshold (dB)      |
// | framing         | framing bits that are '1' (first, last) | 2                                   |
// | footprint       | max(footprint_x / max_x, footprint_y / max_y) | 1                             |
// | height          | base + CR top + wall (m)               | max_height                           |
// | solid           | 1 if the union is closed, manifold, not self-intersecting | 1                 |
// The readout-verification rule needs the [slant] engine, which does not exist yet.
#include <optional>
#include <string>
#include <vector>

#include "design/requirements.h"
#include "geometry/generators.h"

namespace tagforge::design {

struct RuleResult {
  std::string id;
  bool pass = false;
  double value = 0.0;
  double limit = 0.0;
  std::string unit;
  std::string message;  // names the value and the limit
  double time_s = 0.0;  // wall time of the rule (checkDesign; shared EM work counted once, in operating-range)
};

// The numbers of the design's "evidence" block the rules report (all optional in the file).
struct DesignEvidence {
  bool has_array_size = false;
  double theta_worst = 0, phi_worst = 0;  // rad
  double sigma_cr_m2 = 0;
  bool sbr_checked = false;
  double snr_sbr_db = 0, range_sbr_m = 0;
};

struct CheckOptions {
  bool run_em = true;      // operating-range and link-budget recompute the CR's RCS (SBR)
  bool run_solid = true;   // the solid rule builds the fabrication solid (CGAL)
  double theta_step = 1.0 * 3.14159265358979323846 / 180.0;   // rad, operatingRange cuts
  double region_step = 2.5 * 3.14159265358979323846 / 180.0;  // rad, region grid (ends included)
  double window_db = 5.0;  // operating range: within this of the triple-bounce maximum
  double min_edge_lambdas = 4.0;
  double rays_per_lambda = 10.0;
  int max_bounces = 10;
  bool run_readout = true;        // the readout rule simulates the slant-range readout
  int readout_frames = 16;  // 0.9 needs >= 10 frames to be resolvable (15 of 16 pass, 14 of 16 fail)
  double readout_min_rate = 0.9;  // MilliSign Fig. 11d's boundary
  double readout_step = 5.0 * 3.14159265358979323846 / 180.0;  // rad, readout rule grid
};

struct CheckInput {
  std::string file;  // the design.json (for messages)
  geometry::CrArrayParams tag;
  geometry::FabricationParams fabrication;
  Requirements requirements;
  DesignEvidence evidence;
  CheckOptions options;
};

// The RCS of the design's mounted CR, computed once for operating-range and link-budget.
struct CrRcs {
  double peak_dbsm = 0;                      // triple-bounce maximum on the phi = 0 cut (operatingRange)
  double theta_min = 0, theta_max = 0;       // operatingRange's theta range at phi = 0 (rad)
  double phi_min = 0, phi_max = 0;           // operatingRange's phi range at the peak (rad)
  double worst_m2 = 0;                       // weakest RCS over the required region grid
  double theta_worst = 0, phi_worst = 0;     // rad
};
CrRcs computeCrRcs(const CheckInput& in);

RuleResult ruleCrSize(const CheckInput& in);
RuleResult rulePitch(const CheckInput& in);
RuleResult ruleOverlap(const CheckInput& in);
RuleResult ruleOperatingRange(const CheckInput& in, const CrRcs& rcs);
RuleResult ruleLinkBudget(const CheckInput& in, const CrRcs& rcs);
RuleResult ruleFraming(const CheckInput& in);
RuleResult ruleFootprint(const CheckInput& in);
RuleResult ruleHeight(const CheckInput& in);
RuleResult ruleSolid(const CheckInput& in);
RuleResult ruleReadout(const CheckInput& in);  // readout.cpp: slant-range decode over the read region

// All rules in the order of the table above (operating-range and link-budget are skipped,
// i.e. not listed, when options.run_em is false; solid likewise with run_solid).
std::vector<RuleResult> checkDesign(const CheckInput& in);

// Reads a design.json: "spec" (a cr_array_tag spec), "requirements" (requirementsJson format)
// and "evidence". Malformed input: InputError naming the file and the JSON pointer.
CheckInput parseDesignForCheck(const Json& j, const std::string& file);
CheckInput loadDesignForCheck(const std::string& path);

// JUnit XML: <testsuites><testsuite name tests failures> with one <testcase> per rule and a
// <failure message=...> for each failed one (XML-escaped).
std::string junitXml(const std::vector<RuleResult>& results, const std::string& suiteName);

// "%.*g"-style formatting helper shared by the rule messages.
std::string ruleFmt(const char* format, double v);

}  // namespace tagforge::design
