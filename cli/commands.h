#pragma once
// Subcommand registration. cli/ is the only place that knows about files, flags and exit codes.
#include <functional>

#include <CLI/CLI.hpp>

namespace tagforge::cli {

// Each register function adds its subcommand and returns the action to run when it is chosen;
// the action returns the exit code.
using Action = std::function<int()>;
Action registerMesh(CLI::App& app);
Action registerInfo(CLI::App& app);
Action registerRcs(CLI::App& app);
Action registerDesign(CLI::App& app);
Action registerCompare(CLI::App& app);
Action registerCheck(CLI::App& app);
Action registerReadout(CLI::App& app);
Action registerReport(CLI::App& app);
Action registerSimulate(CLI::App& app);
Action registerFab(CLI::App& app);
Action registerCalibrate(CLI::App& app);
// A sub-subcommand of `readout` and its action (run when parsed).
struct SubAction {
  CLI::App* app = nullptr;
  Action run;
};
SubAction addSarSubcommand(CLI::App* readout);

}  // namespace tagforge::cli
