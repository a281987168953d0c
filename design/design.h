#pragma once
// designTag: requirements -> a CR-array tag, chaining the steps of design/steps.h
// (MilliSign Sec. 5, Fig. 5e):
//   1. CR size a (cr_size.cpp)           a1 = a2 = a >= 4 lambda on the fabrication grid
//   2. side ratio s1 (side_ratio.cpp)    a3 = s1 a, covers the required theta range, widest phi
//   3. pitch d_x (pitch.cpp)             R_res / (sin theta_min cos phi_max), >= CR length
//   4. row pitch p_y                     CR width along y rounded up to the pitch grid
//   5. n_y (array_size.cpp)              Eq. 12 + SBR check at the weakest look direction
//   6. framing (framing.cpp)             "1" + payload + "1"
// Every parameter carries a reason string with the numbers behind it.
//
// | option      | unit | default                          |
// |-------------|------|----------------------------------|
// | cr_size     | -    | CrSizeOptions (4 lambda, 0.1 mm grid overridden by the requirements' grid) |
// | side_ratio  | -    | (design run) s1 1..4 step 0.25, 1-deg theta/phi cuts |
// | array_size  | -    | (design run) 2.5-deg region grid |
// | tilt_values | rad  | 0, 10, 20 deg when the requirements leave the tilt free |
// | sbr         | -    | rays_per_lambda 10, max_bounces 10, threads 0 (applied to every step) |
#include <map>
#include <string>

#include "design/requirements.h"
#include "design/steps.h"
#include "geometry/generators.h"

namespace tagforge::design {

struct DesignOptions {
  CrSizeOptions cr_size;
  SideRatioOptions side_ratio = finerSideRatio();
  ArraySizeOptions array_size = finerArraySize();
  CrEdgeOptions cr_edge;
  em::SbrOptions sbr{10.0, 10, 0};
  // Tilts searched when the requirements leave the tilt free (rad): 0, 10, 20 deg.
  std::vector<double> tilt_values = {0.0, 10.0 * 3.14159265358979323846 / 180.0, 20.0 * 3.14159265358979323846 / 180.0};
  // The design run's grids (finer than the step defaults, which the unit tests use):
  // s1 = 1, 1.25, ..., 4; 1-degree theta and phi cuts; 2.5-degree region grid.
  static SideRatioOptions finerSideRatio() {
    SideRatioOptions o;
    o.s1_values.clear();
    for (int i = 0; i <= 12; ++i) o.s1_values.push_back(1.0 + 0.25 * i);
    o.theta_step = o.phi_step = 3.14159265358979323846 / 180.0;
    o.region_step = 5.0 * 3.14159265358979323846 / 180.0;  // the corners decide; the n_y step re-checks at 2.5 deg
    return o;
  }
  static ArraySizeOptions finerArraySize() {
    ArraySizeOptions o;
    o.theta_step = o.phi_step = 2.5 * 3.14159265358979323846 / 180.0;
    return o;
  }
};

struct Design {
  Requirements requirements;
  double lambda_m = 0;
  double a1 = 0, a2 = 0, a3 = 0, s1 = 0, tilt = 0;  // m, -, rad
  double d_x = 0, p_y = 0;                          // m
  int n_y = 0;
  std::string bits;
  double footprint_x = 0, footprint_y = 0, height = 0;  // m (base plate extent; base bottom to CR top)
  double predicted_range_m = 0;  // from the SBR check when run, else the n_y^2 law
  std::map<std::string, std::string> reasons;  // by parameter name ("a1_m", "s1", ...)
  std::vector<std::string> warnings;           // limits not met
  CrSizeResult cr_size;
  SideRatioResult side_ratio;
  CrEdgeResult cr_edge;
  PitchResult pitch;
  ArraySizeResult array_size;
  FramingResult framing;
  geometry::CrArrayParams tag;  // the chosen tag (spec type cr_array_tag)
  double seconds = 0;
};

Design designTag(const Requirements& req, const DesignOptions& opt = {});

// {"a1_m", "a2_m", "a3_m", "s1", "tilt_deg", "d_x_m", "n_y", "p_y_m", "bits", "footprint_m",
//  "height_m", "predicted_range_m", "reasons": {...}, "evidence": {...}, "warnings": [...],
//  "spec": designSpecJson(d), "requirements": ...}
Json designJson(const Design& d);
// The chosen tag as a spec JSON object of type cr_array_tag (geometry::parseSpec accepts it).
Json designSpecJson(const Design& d);
// The trade-off data: CR size curve (Fig. 5b) and s1 curve (Fig. 5d) with the cuts.
Json tradeoffJson(const Design& d);

}  // namespace tagforge::design
