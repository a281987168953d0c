// tagforge report (stub)
#include "cli/commands.h"
#include "core/error.h"

namespace tagforge::cli {

Action registerReport(CLI::App& app) {
  app.add_subcommand("report", "(not yet available)");
  return []() -> int { throw InputError("", "", "tagforge report is not implemented yet"); };
}

}  // namespace tagforge::cli
