// [hardening] Fuzz target: the slant-range scene JSON (readout::parseScene: tags with inline
// specs, transforms, clutter points and plates, ground, weather).
#include "fuzz_common.h"
#include "readout/slant/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tagforge;
  Json j;
  if (!fuzz::parseJson(std::string_view(reinterpret_cast<const char*>(data), size), j)) return 0;
  // Relative tag spec paths resolve inside the private folder, where nothing else lives.
  const std::string file = (fuzz::tempDir() / "scene.json").string();
  fuzz::expectInputErrorOnly("slant_scene", [&] { (void)readout::parseScene(j, file); });
  return 0;
}
