// design/requirements: the example file, units, defaults, path-aware errors.
#include <gtest/gtest.h>

#include "design/requirements.h"
#include "support/near.h"

using namespace tagforge;
using namespace tagforge::design;

namespace {
const std::string kExample = std::string(TAGFORGE_SOURCE_DIR) + "/examples/requirements_millisign.json";

std::string pointerOf(const Json& j) {
  try {
    parseRequirements(j, "req.json");
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "req.json");
    return e.pointer();
  }
  return "(accepted)";
}

Json minimal() {
  return Json::parse(R"({"radar": {"preset": "ti-iwr1443"},
    "read_region": {"theta": [30, 65], "max_range": "10 m"}, "payload": "1010"})");
}
}  // namespace

TEST(Requirements, MilliSignExample) {
  const Requirements r = loadRequirements(kExample);
  EXPECT_EQ(r.radar.name, "ti-iwr1443");
  EXPECT_NEAR_REL(r.region.theta_min, degToRad(30), 1e-12);
  EXPECT_NEAR_REL(r.region.theta_max, degToRad(60), 1e-12);
  EXPECT_NEAR_REL(r.region.phi_min, degToRad(-10), 1e-12);
  EXPECT_NEAR_REL(r.region.phiAbsMax(), degToRad(10), 1e-12);
  EXPECT_NEAR_DB(r.link_margin, readout::fromDb(2.0), 1e-9);
  EXPECT_NEAR_REL(r.resolution_margin, 1.05, 1e-12);
  EXPECT_NEAR_DB(r.designSnr(), readout::fromDb(19.5), 1e-9);
  EXPECT_NEAR_REL(r.region.max_range, 10.0, 1e-12);
  EXPECT_NEAR_DB(r.snr_threshold, readout::fromDb(17.5), 1e-9);
  EXPECT_EQ(r.payload, "100010");
  EXPECT_NEAR_REL(r.fabrication.max_footprint_y, 0.3, 1e-12);
  EXPECT_NEAR_REL(r.fabrication.grid, 1e-4, 1e-12);
}

TEST(Requirements, MarginsDefaultToNoneAndAreBounded) {
  const Requirements r = parseRequirements(minimal(), "req.json");
  EXPECT_EQ(r.link_margin, 1.0);
  EXPECT_EQ(r.resolution_margin, 1.0);
  Json j = minimal();
  j["detection"] = {{"link_margin", "30 dB"}};
  EXPECT_EQ(pointerOf(j), "/detection/link_margin");
  j["detection"] = {{"resolution_margin", 0.9}};
  EXPECT_EQ(pointerOf(j), "/detection/resolution_margin");
  // The stored form round-trips through the design rules' reader (tested in rules_test).
  const Json back = requirementsJson(parseRequirements(Json::parse(R"({"radar": {"preset": "ti-iwr1443"},
    "read_region": {"theta": [30, 65], "max_range": "10 m"}, "payload": "1010",
    "detection": {"link_margin": "3 dB", "resolution_margin": 1.2}})"), "req.json"));
  EXPECT_NEAR(back["link_margin_db"].get<double>(), 3.0, 1e-9);
  EXPECT_NEAR(back["resolution_margin"].get<double>(), 1.2, 1e-12);
}

TEST(Requirements, DefaultsAndBareAngles) {
  const Requirements r = parseRequirements(minimal(), "req.json");
  EXPECT_NEAR_REL(r.region.theta_min, degToRad(30), 1e-12);  // bare angles are degrees
  EXPECT_EQ(r.region.phi_min, 0.0);
  EXPECT_EQ(r.region.phi_max, 0.0);
  EXPECT_NEAR_DB(r.snr_threshold, readout::fromDb(17.5), 1e-9);
  EXPECT_NEAR_REL(r.fabrication.pitch_grid, 1e-3, 1e-12);
  EXPECT_FALSE(r.tilt_free);
  EXPECT_EQ(r.tilt, 0.0);
  Json j = minimal();
  j["cr"] = {{"tilt", "free"}};
  EXPECT_TRUE(parseRequirements(j, "req.json").tilt_free);
  j["cr"] = {{"tilt", "10 deg"}};
  EXPECT_NEAR_REL(parseRequirements(j, "req.json").tilt, degToRad(10), 1e-12);
  j["cr"] = {{"tilt", "loose"}};
  EXPECT_EQ(pointerOf(j), "/cr/tilt");
}

TEST(Requirements, ErrorsNameThePointer) {
  Json j = minimal();
  j["extra"] = 1;
  EXPECT_EQ(pointerOf(j), "/extra");
  j = minimal();
  j["radar"]["tx_powr"] = "1 W";
  EXPECT_EQ(pointerOf(j), "/radar/tx_powr");
  j = minimal();
  j["read_region"]["theta"] = {65, 30};
  EXPECT_EQ(pointerOf(j), "/read_region/theta");
  j = minimal();
  j["read_region"]["theta"] = {"30 mm", 65};
  EXPECT_EQ(pointerOf(j), "/read_region/theta/0");
  j = minimal();
  j["read_region"]["theta"] = {0, 65};  // theta_min = 0 has no slant-range step between bits
  EXPECT_EQ(pointerOf(j), "/read_region/theta/0");
  j = minimal();
  j["read_region"]["max_range"] = "10 furlongs";
  EXPECT_EQ(pointerOf(j), "/read_region/max_range");
  j = minimal();
  j["payload"] = "10x1";
  EXPECT_EQ(pointerOf(j), "/payload");
  j = minimal();
  j["detection"] = {{"snr_threshold", "17.5 dB"}, {"snr", 3}};
  EXPECT_EQ(pointerOf(j), "/detection/snr");
  j = minimal();
  j["fabrication"] = {{"max_footprint", {"0.3 m"}}};
  EXPECT_EQ(pointerOf(j), "/fabrication/max_footprint");
  j = minimal();
  j.erase("radar");
  EXPECT_EQ(pointerOf(j), "/radar");
}
