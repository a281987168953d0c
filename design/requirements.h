#pragma once
// Design requirements (examples/requirements_millisign.json): what the tag must achieve, parsed
// with units into SI; unknown keys are rejected with their JSON pointer (InputError).
//
// | key                          | unit | default            | valid range                     |
// |------------------------------|------|--------------------|---------------------------------|
// | radar                        | -    | required           | readout/radar.h table ("preset" + overrides) |
// | read_region.theta            | rad  | required           | [min, max], 0 < min < max <= 89 deg  |
// | read_region.phi              | rad  | [0, 0]             | [min, max], -89 deg <= min <= max <= 89 deg |
// | read_region.max_range        | m    | required           | (0, 1000 m]                     | maximum slant range
// | detection.snr_threshold      | -    | 17.5 dB            | [0 dB, 60 dB]                   | MilliSign Sec. 7.3
// | detection.link_margin        | -    | 0 dB               | [0 dB, 20 dB]                   | the design sizes for threshold + margin; the rules check the threshold
// | detection.resolution_margin  | -    | 1                  | [1, 2]                          | d_x >= margin R_res / (sin theta_min cos phi_max)
// | payload                      | -    | required           | 0..1022 bits of '0'/'1'         | bits between the framing '1's
// | fabrication.max_footprint    | m    | [1 m, 1 m]         | [x, y], each (0, 10 m]          | base plate extent along x, y
// | fabrication.max_height       | m    | 0.2 m              | (0, 1 m]                        | above the base bottom
// | fabrication.wall_thickness   | m    | 2 mm               | (0, 20 mm]                      |
// | fabrication.material         | -    | "aluminium"        | any name                        |
// | fabrication.density          | kg/m^3 | 2700             | (0, 30000]                      |
// | fabrication.grid             | m    | 0.1 mm             | (0, 10 mm]                      | CR edges rounded up to it
// | fabrication.pitch_grid       | m    | 1 mm               | (0, 10 mm]                      | d_x, p_y rounded up to it
// | fabrication.base_thickness   | m    | 3 mm               | (0, 0.1 m]                      |
// | fabrication.margin           | m    | 3 mm               | [0, 1 m]                        |
// | cr.tilt                      | rad  | 0 (MilliSign)      | [0, 45 deg] or "free"           | fixed, or "free": searched with s1
//
// Angles: bare numbers are degrees (CONVENTIONS.md). theta and phi are look directions in the
// tag frame (the radar's position), theta from the tag normal, phi from +x.
#include <string>

#include "core/json_reader.h"
#include "readout/radar.h"

namespace tagforge::design {

struct ReadRegion {
  double theta_min = 0.0, theta_max = 0.0;  // rad
  double phi_min = 0.0, phi_max = 0.0;      // rad
  double max_range = 0.0;                   // m, slant range
  double phiAbsMax() const;                 // max(|phi_min|, |phi_max|)
};

struct FabricationLimits {
  double max_footprint_x = 1.0, max_footprint_y = 1.0;  // m
  double max_height = 0.2;                              // m
  double wall_thickness = 2e-3;                         // m
  std::string material = "aluminium";
  double density = 2700.0;    // kg/m^3
  double grid = 1e-4;         // m, CR edge grid
  double pitch_grid = 1e-3;   // m, d_x / p_y grid
  double base_thickness = 3e-3;  // m
  double margin = 3e-3;          // m
};

struct Requirements {
  std::string file;  // where it came from (for messages)
  readout::RadarParams radar;
  ReadRegion region;
  double snr_threshold = 0.0;  // linear (17.5 dB = 56.2)
  double link_margin = 1.0;    // linear; the design sizes the tag for snr_threshold * link_margin
  double resolution_margin = 1.0;  // d_x >= resolution_margin * R_res / (sin theta_min cos phi_max)
  double designSnr() const { return snr_threshold * link_margin; }
  std::string payload;         // '0'/'1'
  FabricationLimits fabrication;
  double tilt = 0.0;           // rad, when !tilt_free
  bool tilt_free = false;      // "free": the side-ratio step searches the tilt
};

Requirements parseRequirements(const Json& j, const std::string& file);
Requirements loadRequirements(const std::string& path);
Json requirementsJson(const Requirements& r);

}  // namespace tagforge::design
