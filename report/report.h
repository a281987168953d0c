#pragma once
// [report] self-contained HTML reports (issue #9): `tagforge report INPUT... -o report.html`.
//
// INPUT kinds (classified by content, not by name):
//   folder with design.json   the `tagforge design` output: summary, tag views, RCS maps
//                             (tag_rcs.csv, cr_rcs.csv), trade-offs (tradeoff.json), readability.csv,
//                             design rules (fast rules computed + rules.xml verdicts), slant frame
//   design.json               summary, tag views, rules, slant frame
//   spec JSON ("type")        tag views; cr_array_tag: the slant frame (SBR CR model)
//   RCS map CSV (+ sidecar)   heat maps, contour, cuts
//   readability CSV           detection-rate map with threshold contour, SNR curves
//   slant JSON (--json of `readout slant --at`)  metrics table
//   fsk scenario JSON         run in-process: error CDF, estimates vs truth
//   sar scenario JSON         run in-process: matching-function image, error CDF
//
// | option       | unit | default                           | valid range              |
// |--------------|------|-----------------------------------|--------------------------|
// | seed         | -    | 1 (sar: the scenario's)           | any                      |
// | trials       | -    | 1 (sar: the scenario's)           | 1 .. 1000                |
// | slant_at     | m, rad | design: (max_range, mid theta, phi nearest 0); spec: (0.5 R_max, 45 deg, 0) | r > 0 |
// | slant        | -    | true                              | run the slant frame      |
// | window_db    | dB   | 5                                 | (0, 60]: operating-range contour |
// | cut_phi/theta| deg  | phi nearest 0 / theta of the max  | inside the map grid      |
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "report/document.h"
#include "report/sections.h"

namespace tagforge::report {

struct ReportOptions {
  std::optional<uint64_t> seed;
  std::optional<int> trials;
  std::optional<std::array<double, 3>> slant_at;  // r (m), theta, phi (rad)
  bool slant = true;
  // Read readability.csv and rules.xml of a design folder. `tagforge design` turns this off: its
  // report must not show what an earlier run left in the folder.
  bool folder_extras = true;
  RcsSectionOptions rcs;
};

enum class InputKind { DesignFolder, DesignJson, Spec, RcsMap, Readability, SlantJson, FskScenario, SarScenario };
const char* inputKindName(InputKind k);
// Throws InputError(path, ...) for a missing file or content it cannot classify.
InputKind classifyInput(const std::string& path);

Document buildReport(const std::vector<std::string>& inputs, const ReportOptions& opt = {});

}  // namespace tagforge::report
