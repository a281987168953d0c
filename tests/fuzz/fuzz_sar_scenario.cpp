// [hardening] Fuzz target: the UHF-RFID SAR scenario JSON (readout::parseSarScenario); short
// inputs are also tried as the --grid option string.
#include <string>

#include "fuzz_common.h"
#include "readout/sar/sar.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tagforge;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (size < 80)
    fuzz::expectInputErrorOnly("sar --grid", [&] { (void)readout::parseSarGridOption(std::string(bytes)); });
  Json j;
  if (!fuzz::parseJson(bytes, j)) return 0;
  const std::string file = (fuzz::tempDir() / "sar.json").string();
  fuzz::expectInputErrorOnly("sar_scenario", [&] { (void)readout::parseSarScenario(j, file); });
  return 0;
}
