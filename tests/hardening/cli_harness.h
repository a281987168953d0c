#pragma once
// [hardening] Running the real `tagforge` binary (TAGFORGE_CLI) in a private folder: exit code,
// stdout, stderr, and snapshots of the folder to prove a failed run wrote nothing and left
// earlier outputs byte for byte intact.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>

#include "support/cli.h"

namespace tagforge::hardening {

namespace fs = std::filesystem;

using test::RunResult;
using test::slurp;

inline std::string sourceDir() { return TAGFORGE_SOURCE_DIR; }

class CliHarness : public test::TempDirTest {
 protected:
  CliHarness() : TempDirTest("tagforge_hard_") {}
  void SetUp() override {
    TempDirTest::SetUp();
    fs::create_directories(dir_ / "io");
  }
  // env: prefix such as "OMP_NUM_THREADS=1". stdout and stderr go outside the watched folder.
  RunResult run(const std::string& args, const std::string& env = "") const {
    return test::runCommand((env.empty() ? "" : env + " ") + std::string(TAGFORGE_CLI), args, dir_);
  }
  // Files live in dir_/io: the inputs, the earlier outputs and whatever a run writes.
  fs::path path(const std::string& name) const { return dir_ / "io" / name; }
  fs::path write(const std::string& name, const std::string& bytes) const {
    const fs::path p = path(name);
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  std::map<std::string, std::string> snapshot() const {
    std::map<std::string, std::string> s;
    for (const auto& e : fs::recursive_directory_iterator(dir_ / "io"))
      if (e.is_regular_file()) s[fs::relative(e.path(), dir_ / "io").string()] = slurp(e.path());
    return s;
  }
  // The bad-input contract: exit 2, "error: " + every expected piece on stderr, nothing on
  // stdout, and the folder unchanged (no new or temporary file, earlier outputs intact).
  void expectRefused(const std::string& args, const std::vector<std::string>& pieces) const {
    const auto before = snapshot();
    const RunResult r = run(args);
    EXPECT_EQ(r.code, 2) << "tagforge " << args << "\nstderr: " << r.err;
    EXPECT_NE(r.err.find("error: "), std::string::npos) << r.err;
    for (const auto& p : pieces) EXPECT_NE(r.err.find(p), std::string::npos) << "stderr: " << r.err << "\nexpected: " << p;
    EXPECT_TRUE(r.out.empty()) << r.out;
    const auto after = snapshot();
    for (const auto& [name, bytes] : after) {
      const auto it = before.find(name);
      EXPECT_TRUE(it != before.end()) << "a failed run wrote " << name;
      if (it != before.end()) {
        EXPECT_TRUE(it->second == bytes) << "a failed run changed " << name;
      }
    }
    EXPECT_EQ(before.size(), after.size()) << "a failed run removed a file";
  }
};

}  // namespace tagforge::hardening
