// [hardening] Fuzz target: the RCS map reader (em::readRcsMap, CSV + JSON sidecar). The input is
// the CSV, a line "#### sidecar ####", then the sidecar JSON (no separator: CSV only, and the
// sidecar is missing). What reads must interpolate without surprises at its first grid point.
#include <cmath>
#include <string>

#include "core/units.h"
#include "em/rcs_map.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace tagforge;
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  static const std::string_view kSep = "\n#### sidecar ####\n";
  const size_t cut = bytes.find(kSep);
  const std::string csv = fuzz::writeTemp("map.csv", bytes.substr(0, cut));
  std::error_code ec;
  std::filesystem::remove(em::sidecarPath(csv), ec);
  if (cut != std::string_view::npos) fuzz::writeTemp("map.json", bytes.substr(cut + kSep.size()));
  fuzz::expectInputErrorOnly("rcs_map", [&] {
    const em::RcsMap map = em::readRcsMap(csv);
    const auto& m = map.meta;
    if (m.frequencies_hz.empty() || m.theta_deg.empty() || m.phi_deg.empty() || m.pols.empty()) {
      std::fprintf(stderr, "fuzz rcs_map: accepted a map with an empty axis\n");
      std::abort();
    }
    const double s = map.interpolateRcs(m.frequencies_hz[0], degToRad(m.theta_deg[0]), degToRad(m.phi_deg[0]),
                                        m.pols[0]);
    if (std::isnan(s)) {
      std::fprintf(stderr, "fuzz rcs_map: NaN at the first grid point\n");
      std::abort();
    }
  });
  return 0;
}
