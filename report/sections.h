#pragma once
// The report's sections, one source file each (sec_*.cpp). Every section takes values (maps,
// parsed JSON, run results) and returns a Section of figures drawn with svg_plot.h; reading and
// classifying input files is report.cpp's job.
#include <optional>
#include <string>
#include <vector>

#include "core/json_reader.h"
#include "design/rules.h"
#include "em/rcs_map.h"
#include "geometry/generators.h"
#include "geometry/mesh.h"
#include "readout/fsk/fsk_scenario.h"
#include "readout/radar.h"
#include "readout/sar/sar.h"
#include "readout/slant/slant.h"
#include "report/document.h"

namespace tagforge::report {

// ---- sec_tag.cpp: the tag drawn in top (x-y) and side (x-z) views from its mesh, with the
// footprint, height, bit pitch and CR dimensions (cr may be null for other shapes).
Section tagViewsSection(const geometry::Mesh& mesh, const geometry::CrArrayParams* cr, const std::string& source);

// ---- sec_design.cpp: the chosen parameters and their reasons (design.json).
Section designSummarySection(const Json& design, const std::string& source);

// ---- sec_rcs.cpp: heat map over (theta, phi) per polarization with the colour bar in dBsm and
// the operating-range contour (window_db below the maximum), and cuts at cut_phi_deg (theta cut)
// and cut_theta_deg (phi cut); unset: phi nearest 0, theta of the maximum.
struct RcsSectionOptions {
  double window_db = 5.0;
  std::optional<double> cut_phi_deg, cut_theta_deg;
};
Section rcsMapSection(const em::RcsMap& map, const std::string& source, const std::string& heading, const std::string& id,
                      const RcsSectionOptions& opt = {});

// ---- sec_tradeoff.cpp: MilliSign Fig. 5b (RCS vs edge length) and Fig. 5d (theta_max vs
// phi_width over s1) from tradeoff.json.
Section tradeoffSection(const Json& tradeoff, const std::string& source);

// ---- sec_readability.cpp: the readability map CSV (readout/slant/readability.h): detection rate over
// (theta, phi) per range with the threshold contour, SNR vs theta per phi (MilliSign Fig. 11).
struct ReadabilityRow {
  double range_m = 0, theta_deg = 0, phi_deg = 0;
  std::string tag, expected, decoded;
  double detection_rate = 0, snr_db = 0, ber = 0;
  int frames = 0;
};
// Header must be exactly readout::kReadabilityHeader; InputError(file, "line N", ...) otherwise.
std::vector<ReadabilityRow> parseReadabilityCsv(const std::string& text, const std::string& file);
Section readabilitySection(const std::vector<ReadabilityRow>& rows, const std::string& source, double rate_threshold = 0.9,
                           std::optional<double> snr_threshold_db = std::nullopt);

// ---- sec_rules.cpp: the design-rule table. Rules computed here (fast ones) carry value and limit;
// rules only in a JUnit file (rules.xml from `tagforge check --junit`) carry its verdict and message.
struct RuleRow {
  std::string id;
  bool pass = false;
  std::string value, limit, message, origin;
};
// Parses the testcases of a JUnit XML file written by design::junitXml.
std::vector<RuleRow> parseJunitRules(const std::string& xml, const std::string& file);
// The fast rules' rows merged with the JUnit rows (JUnit verdicts win for rules it has).
std::vector<RuleRow> mergeRules(const std::vector<design::RuleResult>& computed, const std::vector<RuleRow>& junit);
Section rulesSection(const std::vector<RuleRow>& rows, const std::string& note);

// ---- sec_slant.cpp: one slant-range frame synthesised and processed in-process: the range-FFT
// profile (baseline), the Root-MUSIC roots and their DBSCAN clusters, the true bit ranges
// (MilliSign Fig. 9b); and the metrics of a `readout slant --json` file.
struct SlantProfileInput {
  readout::RadarParams radar;
  readout::Scene scene;  // tags with amplitude models set
  readout::SlantProcessing proc;
  double r = 0, theta = 0, phi = 0;  // m, rad
  uint64_t seed = 1;
  std::string cr_model;  // description for the caption
  std::string source;
};
Section slantProfileSection(const SlantProfileInput& in);
Section slantJsonSection(const Json& j, const std::string& source);

// ---- sec_fsk.cpp: an fsk scenario run in-process: error CDF, estimates vs truth.
Section fskSection(const readout::FskScenario& s, const readout::FskRunResult& r, uint64_t seed, const std::string& source);

// ---- sec_sar.cpp: a sar scenario run in-process: the matching-function image of tag 0 with the
// true and estimated positions, and the error CDF.
Section sarSection(const readout::SarScenario& s, const readout::SarRunResult& r, uint64_t seed, const std::string& source);

// Shared helpers (sec_common.cpp).
std::string fmtFixed(double v, int decimals);                 // "%.*f"
std::string fmtMm(double metres);                             // "12.3 mm"
std::string shortHash(const std::string& hex);                // first 12 hex digits
// Empirical CDF: sorted values and (i + 1) / n.
void empiricalCdf(std::vector<double> v, std::vector<double>* xs, std::vector<double>* ps);
// Sorted unique values (to 1e-9 relative) of v.
std::vector<double> uniqueSorted(std::vector<double> v);

}  // namespace tagforge::report
