// tagforge readout sar: see readout/sar.h (implemented by the sar engine).
#include "cli/commands.h"

namespace tagforge::cli {

SubAction addSarSubcommand(CLI::App* readout) {
  CLI::App* sar = readout->add_subcommand("sar", "SAR positioning of UHF-RFID tags from a flying reader (not built yet)");
  return {sar, []() { return 2; }};
}

}  // namespace tagforge::cli
