// [hardening] Fuzz target: spec JSON (geometry::parseSpec, every generator's parameters with unit
// strings) and building the EM surface of what parses; plus the unit parser on the raw bytes.
#include <string>
#include <variant>

#include "core/units.h"
#include "fuzz_common.h"
#include "geometry/spec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tagforge;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  if (size < 64) {  // short inputs double as quantity / list strings ("23 mm", "76GHz:81GHz:1GHz")
    for (Quantity q : {Quantity::Length, Quantity::Frequency, Quantity::Time, Quantity::Angle, Quantity::Power,
                       Quantity::Gain, Quantity::Rcs, Quantity::Density, Quantity::Dimensionless})
      fuzz::expectInputErrorOnly("quantity", [&] {
        // std::invalid_argument is the documented error here (the caller adds file and pointer).
        try {
          (void)parseQuantity(bytes, q);
        } catch (const std::invalid_argument&) {
        }
        try {
          (void)parseValueList(bytes, q);
        } catch (const std::invalid_argument&) {
        }
      });
  }
  Json j;
  if (!fuzz::parseJson(bytes, j)) return 0;
  const std::string file = (fuzz::tempDir() / "spec.json").string();
  fuzz::expectInputErrorOnly("spec", [&] {
    const geometry::Spec spec = geometry::parseSpec(j, file);
    if (std::holds_alternative<geometry::MeshFileParams>(spec.shape)) return;  // the mesh target covers files
    const geometry::Mesh m = geometry::buildSurface(spec);
    for (const auto& v : m.vertices)
      if (!v.allFinite()) {
        std::fprintf(stderr, "fuzz spec: non-finite vertex\n");
        std::abort();
      }
  });
  return 0;
}
