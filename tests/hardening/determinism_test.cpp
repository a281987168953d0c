// [hardening] Determinism, CLI level: the same inputs and seed give byte-identical output files
// (and --json objects) across runs and with OMP_NUM_THREADS=1 and 2, for rcs, design and each
// readout. Wall-clock fields ("seconds", "wall_time_s") are the only bytes allowed to differ;
// they are masked before comparing.
#include <regex>

#include "cli_harness.h"

namespace tagforge::hardening {
namespace {

// Wall-clock fields ("seconds", "synthesis_seconds", "wall_time_s") and the run's own folder
// (paths of outputs in the JSON) are the only parts allowed to differ.
std::string mask(std::string s, const std::string& folder) {
  static const std::regex clock(R"re("(\w*seconds|wall_time_s)"\s*:\s*[-+0-9.eE]+)re");
  for (size_t at; (at = s.find(folder)) != std::string::npos;) s.replace(at, folder.size(), "OUT");
  return std::regex_replace(s, clock, "\"$1\": T");
}

class Determinism : public CliHarness {
 protected:
  // Runs args (with OUT replaced by a fresh folder per run) with 2 threads twice and 1 thread
  // once; every file written and stdout must agree byte for byte (clock fields masked).
  void expectIdentical(const std::string& args, int runs = 3) {
    std::vector<std::map<std::string, std::string>> results;
    std::vector<std::string> outs;
    const char* threads[] = {"OMP_NUM_THREADS=2", "OMP_NUM_THREADS=1", "OMP_NUM_THREADS=2"};
    for (int i = 0; i < runs; ++i) {
      const fs::path folder = path("run" + std::to_string(i));
      fs::create_directories(folder);
      std::string a = args;
      for (size_t at; (at = a.find("OUT")) != std::string::npos;) a.replace(at, 3, folder.string());
      const RunResult r = run(a, threads[i]);
      ASSERT_EQ(r.code, 0) << threads[i] << " tagforge " << a << "\n" << r.err;
      std::map<std::string, std::string> files;
      for (const auto& e : fs::recursive_directory_iterator(folder))
        if (e.is_regular_file()) files[fs::relative(e.path(), folder).string()] = mask(slurp(e.path()), folder.string());
      results.push_back(files);
      outs.push_back(mask(r.out, folder.string()));
    }
    ASSERT_FALSE(results[0].empty() && outs[0].empty()) << "nothing to compare";
    for (int i = 1; i < runs; ++i) {
      EXPECT_TRUE(outs[i] == outs[0]) << threads[i] << ": stdout differs\n" << outs[0].substr(0, 400) << "\nvs\n"
                                      << outs[i].substr(0, 400);
      ASSERT_EQ(results[i].size(), results[0].size()) << threads[i];
      for (const auto& [name, bytes] : results[0]) {
        const auto it = results[i].find(name);
        ASSERT_TRUE(it != results[i].end()) << name << " missing with " << threads[i];
        EXPECT_TRUE(it->second == bytes) << name << " differs with " << threads[i] << " (" << bytes.size() << " vs "
                                         << it->second.size() << " bytes)";
      }
    }
  }
};

TEST_F(Determinism, RcsSbrMultiBounce) {
  const auto in = write("tri.json", R"({"type": "trihedral", "a1": "23 mm", "a2": "23 mm", "a3": "69 mm"})");
  // The sidecar records the input path; the input is the same file in every run.
  expectIdentical("-q rcs " + in.string() +
                  " --freq 77GHz,79GHz --theta 30:60:15 --phi 0:90:45 --rays-per-lambda 4 -o OUT/map.csv --json");
}

TEST_F(Determinism, RcsPo) {
  const auto in = write("dih.json", R"({"type": "dihedral", "a": "30 mm", "b": "60 mm"})");
  expectIdentical("-q rcs " + in.string() + " --freq 79GHz --theta 0:90:15 --phi 0,30 --method po -o OUT/map.csv");
}

TEST_F(Determinism, Design) {
  // The full design (SBR sweeps, CGAL solid, tradeoff): two runs, 2 threads and 1 thread.
  // Under ASan/UBSan (scripts/sanitize.sh) the CGAL union and the SBR sweeps take minutes: the
  // normal stage covers it (docs/hardening.md).
  if (std::getenv("TAGFORGE_SANITIZED")) GTEST_SKIP() << "TAGFORGE_SANITIZED: design determinism runs in the normal build";
  // A small read region and payload keep it to seconds.
  std::string req = slurp(sourceDir() + "/examples/requirements_pass.json");
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"\"30 deg\", \"65 deg\"", "\"40 deg\", \"50 deg\""}, {"\"100010\"", "\"10\""}}) {
    const size_t at = req.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    req.replace(at, from.size(), to);
  }
  expectIdentical("-q design " + write("req.json", req).string() + " -o OUT/d --json", 2);
}

TEST_F(Determinism, ReadoutSlantMap) {
  expectIdentical("-q readout slant " + sourceDir() +
                  "/examples/millisign_8bit.json --range 10 --theta 45 --phi -5:5:10 --frames 1 --seed 3 -o OUT/map.csv");
}

TEST_F(Determinism, ReadoutFskJson) {
  expectIdentical("-q readout fsk " + sourceDir() + "/examples/fsk_moving_tag.json --seed 5 --json");
}

TEST_F(Determinism, ReadoutSarJsonAndImage) {
  expectIdentical("-q readout sar " + sourceDir() + "/examples/sar_fig2a_errors.json --seed 4 --image OUT/c.csv --json");
}

}  // namespace
}  // namespace tagforge::hardening
