// [hardening] Fuzz target: the HD-FMCW (fsk) scenario JSON (readout::parseFskScenario).
#include "fuzz_common.h"
#include "readout/fsk/fsk_scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tagforge;
  Json j;
  if (!fuzz::parseJson(std::string_view(reinterpret_cast<const char*>(data), size), j)) return 0;
  const std::string file = (fuzz::tempDir() / "fsk.json").string();
  fuzz::expectInputErrorOnly("fsk_scenario", [&] { (void)readout::parseFskScenario(j, file); });
  return 0;
}
