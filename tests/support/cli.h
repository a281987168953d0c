#pragma once
// Shared by the tests that run files and the `tagforge` command: a fresh temporary folder per
// test, reading and writing files, and running the CLI with its exit code, stdout and stderr.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

namespace tagforge::test {

namespace fs = std::filesystem;

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// An RCS map sidecar without its wall_time_s line (the only field that may differ between runs).
inline std::string sidecarWithoutTime(const fs::path& p) {
  std::stringstream in(slurp(p));
  std::string line, out;
  while (std::getline(in, line))
    if (line.find("\"wall_time_s\"") == std::string::npos) out += line + "\n";
  return out;
}

struct RunResult {
  int code = -1;
  std::string out, err;
};

// Runs `program args` through the shell with stdin from /dev/null; stdout and stderr go through
// files in `dir`.
inline RunResult runCommand(const std::string& program, const std::string& args, const fs::path& dir) {
  const fs::path o = dir / "stdout.txt", e = dir / "stderr.txt";
  const std::string cmd = program + " " + args + " >" + o.string() + " 2>" + e.string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  fs::remove(o);
  fs::remove(e);
  return r;
}

// A test with its own temporary folder dir_ (removed afterwards).
class TempDirTest : public ::testing::Test {
 protected:
  explicit TempDirTest(std::string prefix = "tagforge_test_") : prefix_(std::move(prefix)) {}
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / (prefix_ + std::to_string(rd()) + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
#ifdef TAGFORGE_CLI
  RunResult run(const std::string& args) const { return runCommand(TAGFORGE_CLI, args, dir_); }
#endif
  std::string prefix_;
  fs::path dir_;
};

}  // namespace tagforge::test
