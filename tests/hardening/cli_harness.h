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

namespace tagforge::hardening {

namespace fs = std::filesystem;

struct RunResult {
  int code = -1;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::string sourceDir() { return TAGFORGE_SOURCE_DIR; }

class CliHarness : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("tagforge_hard_" + std::to_string(rd()) + "_" + std::to_string(::getpid()));
    fs::create_directories(dir_ / "io");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // env: prefix such as "OMP_NUM_THREADS=1". stdout and stderr go outside the watched folder.
  RunResult run(const std::string& args, const std::string& env = "") const {
    const fs::path o = dir_ / "stdout.txt", e = dir_ / "stderr.txt";
    const std::string cmd = (env.empty() ? "" : env + " ") + std::string(TAGFORGE_CLI) + " " + args + " >" + o.string() +
                            " 2>" + e.string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    RunResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(o);
    r.err = slurp(e);
    return r;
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

  fs::path dir_;
};

}  // namespace tagforge::hardening
