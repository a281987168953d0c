#pragma once
// The slant-range set-up shared by `readout slant` and `simulate` (implemented in cmd_readout.cpp):
// the tag (spec or design), radar, processing, scene and run from the command's options.
#include <functional>
#include <optional>
#include <string>

#include "readout/slant/scene.h"
#include "readout/slant/slant.h"

namespace tagforge::cli {

struct SlantArgs {
  std::string input, at, scene, radar, processing, crMap, engine;
  int frames = 32;
  uint64_t seed = 1;
  double raysPerLambda = 10.0;
  bool directSbr = false;
  int directFrequencies = 129;
};

struct SlantSetup {
  readout::RadarParams radar;
  readout::SlantProcessing proc;
  readout::Scene scene;
  readout::SlantRun run;
  double r = 0, theta = 0, phi = 0;  // from --at (when given)
};

// The radar is the design's, --radar's or the ti-iwr1443 preset; `radarOverride`, when set, turns
// that radar into the one to use (a capture's configuration) before the processing is read.
SlantSetup setupSlant(const SlantArgs& a, const std::function<readout::RadarParams(const readout::RadarParams&)>& radarOverride = {});
// Parses --at R,THETA,PHI (m, deg, deg; units allowed) into out.r/theta/phi.
void parseAt(const std::string& at, SlantSetup& out);

}  // namespace tagforge::cli
