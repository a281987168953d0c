// tagforge check DESIGN.json [--requirements REQ.json] [--radar PROFILE.json] [--junit FILE] [--json]
// Runs the design rules (design/rules.h) on a design.json written by `tagforge design`.
// --requirements replaces the requirements stored in the design.json (requirements JSON as
// `tagforge design` reads it). --radar replaces the requirements' radar (e.g. a profile written by
// `tagforge calibrate`). Exit codes: 0 every rule passes, 1 a rule fails, 2 bad input.
// --json prints {"pass": bool, "rules": [{"id", "pass", "value", "limit", "message"}]} on stdout;
// the table goes to stderr; --junit writes JUnit XML (one testcase per rule) atomically.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "core/output_path.h"
#include "core/progress.h"
#include "cli/json_out.h"
#include "core/atomic_file.h"
#include "core/log.h"
#include "design/rules.h"

namespace tagforge::cli {

Action registerCheck(CLI::App& app) {
  struct Opts {
    std::string design, requirements, junit, radar;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* cmd = app.add_subcommand("check", "Design-rule checks of a design.json against its requirements (exit 1 if a rule fails)");
  cmd->add_option("DESIGN", o->design, "design.json written by `tagforge design`")->required();
  cmd->add_option("--requirements", o->requirements,
                  "Requirements JSON to check against (default: the requirements stored in the design)");
  cmd->add_option("--radar", o->radar, "Radar profile JSON replacing the requirements' radar (e.g. from `tagforge calibrate`)");
  cmd->add_option("--junit", o->junit, "Write JUnit XML (one testcase per rule) to this file");
  cmd->add_flag("--json", o->json, "Print {\"pass\", \"rules\": [...]} as one JSON object on stdout");
  return [o]() {
    // Refuse a bad destination before any work (bad input: exit 2).
    if (!o->junit.empty()) checkOutputFile(o->junit, "JUnit file", {o->design, o->requirements});
    const Heartbeat heartbeat("check " + o->design);
    design::CheckInput in = design::loadDesignForCheck(o->design);
    if (!o->requirements.empty()) in.requirements = design::loadRequirements(o->requirements);
    if (!o->radar.empty()) {
      const Json rj = loadJsonFile(o->radar);
      ObjectReader rr(rj, o->radar, "");
      in.requirements.radar = readout::parseRadar(rr);
    }
    const std::vector<design::RuleResult> rules = design::checkDesign(in);
    bool pass = true;
    for (const auto& r : rules) pass = pass && r.pass;

    std::string table = "check " + o->design + ":\n";
    for (const auto& r : rules) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "  %-4s %-16s ", r.pass ? "ok" : "FAIL", r.id.c_str());
      table += buf + r.message + "\n";
    }
    size_t failed = 0;
    for (const auto& r : rules) failed += r.pass ? 0 : 1;
    table += pass ? "all " + std::to_string(rules.size()) + " rules pass"
                  : std::to_string(failed) + " of " + std::to_string(rules.size()) + " rules FAIL";
    log::info(table);

    if (!o->junit.empty()) writeFileAtomic(o->junit, design::junitXml(rules, "tagforge check " + o->design));
    if (o->json) {
      Json arr = Json::array();
      for (const auto& r : rules)
        arr.push_back({{"id", r.id}, {"pass", r.pass}, {"value", r.value}, {"limit", r.limit}, {"message", r.message}});
      printJson({{"pass", pass}, {"rules", arr}});
    }
    return pass ? 0 : 1;
  };
}

}  // namespace tagforge::cli
