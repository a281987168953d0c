// The tagforge command. Exit codes (CONVENTIONS.md): 0 success; 1 a check the user asked for
// failed; 2 bad input or usage; 3 internal error.
#include <cstdio>
#include <exception>
#include <map>

#include "cli/commands.h"
#include "core/error.h"
#include "core/log.h"
#include "geometry/solid.h"
#include "tagforge/version.h"

#include <unistd.h>

#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  using namespace tagforge;
  // The fabrication solid's union runs in a fresh copy of this executable (geometry/solid.h:
  // CGAL's result depends on the heap layout); this is that copy's entry point.
  if (argc >= 2 && std::string(argv[1]) == geometry::kSolidHelperArg) {
    if (argc >= 3) log::setLevel(static_cast<log::Level>(std::atoi(argv[2])));
    return geometry::solidHelperMain();
  }
  {
    char self[4096];
    const ssize_t n = ::readlink("/proc/self/exe", self, sizeof self - 1);
    if (n > 0) geometry::setSolidHelperExecutable(std::string(self, static_cast<size_t>(n)));
  }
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
  actions["calibrate"] = cli::registerCalibrate(app);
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
