// The tagforge command. Exit codes (CONVENTIONS.md): 0 success; 1 a check the user asked for
// failed; 2 bad input or usage; 3 internal error.
#include <cstdio>
#include <exception>
#include <map>

#include "cli/commands.h"
#include "core/error.h"
#include "core/log.h"
#include "tagforge/version.h"

int main(int argc, char** argv) {
  using namespace tagforge;
  CLI::App app{"tagforge: design passive radar tags and prove they work"};
  app.set_version_flag("--version", kVersion);
  app.require_subcommand(1);
  app.fallthrough();  // -q may follow the subcommand
  bool quiet = false;
  app.add_flag("-q,--quiet", quiet, "Only errors on stderr");
  std::map<std::string, cli::Action> actions;
  actions["mesh"] = cli::registerMesh(app);
  actions["info"] = cli::registerInfo(app);
  actions["rcs"] = cli::registerRcs(app);
  actions["design"] = cli::registerDesign(app);
  actions["compare"] = cli::registerCompare(app);
  actions["check"] = cli::registerCheck(app);
  actions["readout"] = cli::registerReadout(app);
  actions["report"] = cli::registerReport(app);
  actions["simulate"] = cli::registerSimulate(app);
  actions["fab"] = cli::registerFab(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0 in CLI11.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  if (quiet) log::setLevel(log::Level::Error);
  try {
    for (const auto* sub : app.get_subcommands()) return actions.at(sub->get_name())();
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const InternalError& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error: %s\n", e.what());
    return 3;
  }
}
