// tagforge simulate (stub)
#include "cli/commands.h"
#include "core/error.h"

namespace tagforge::cli {

Action registerSimulate(CLI::App& app) {
  app.add_subcommand("simulate", "(not yet available)");
  return []() -> int { throw InputError("", "", "tagforge simulate is not implemented yet"); };
}

}  // namespace tagforge::cli
