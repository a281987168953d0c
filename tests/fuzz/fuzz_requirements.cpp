// [hardening] Fuzz target: requirements JSON (design::parseRequirements, unit strings, bounds),
// and requirementsJson (the design evidence) of what parses.
#include "design/requirements.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tagforge;
  Json j;
  if (!fuzz::parseJson(std::string_view(reinterpret_cast<const char*>(data), size), j)) return 0;
  const std::string file = (fuzz::tempDir() / "requirements.json").string();
  fuzz::expectInputErrorOnly("requirements", [&] {
    const design::Requirements r = design::parseRequirements(j, file);
    (void)design::requirementsJson(r);  // the evidence block of what was accepted
  });
  return 0;
}
