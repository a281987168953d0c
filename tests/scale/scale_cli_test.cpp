// The scale features through the command: a sweep killed partway resumes from its checkpoint
// and ends with the uninterrupted run's files; 2 MPI ranks write the single-process files; the
// peak memory of a sweep does not grow with its number of directions.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "support/cli.h"

extern char** environ;

namespace fs = std::filesystem;

namespace {

using tagforge::test::sidecarWithoutTime;
using tagforge::test::slurp;

// Checkpoint records after the header line (each: index, length, payload, check).
size_t checkpointBytes(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : static_cast<size_t>(n);
}

struct Proc {
  pid_t pid = -1;
  fs::path out, err;
};

struct Done {
  int code = -1;
  long maxrss_kib = 0;
  std::string out, err;
};

class Scale : public tagforge::test::TempDirTest {
 protected:
  Scale() : TempDirTest("tagforge_scale_") {}

  Proc start(std::vector<std::string> args, bool mpi = false) {
    if (mpi) {
#ifdef TAGFORGE_MPIEXEC
      args.insert(args.begin(), {TAGFORGE_MPIEXEC, "-np", "2", "--oversubscribe", "--allow-run-as-root", TAGFORGE_CLI});
#endif
    } else {
      args.insert(args.begin(), TAGFORGE_CLI);
    }
    Proc p;
    const std::string tag = std::to_string(counter_++);
    p.out = dir_ / ("out" + tag + ".txt");
    p.err = dir_ / ("err" + tag + ".txt");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, p.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, p.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const int rc = posix_spawn(&p.pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    EXPECT_EQ(rc, 0) << "cannot start " << args[0];
    return p;
  }
  Done wait(const Proc& p) {
    Done d;
    int status = 0;
    rusage ru{};
    ::wait4(p.pid, &status, 0, &ru);
    d.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    d.maxrss_kib = ru.ru_maxrss;
    d.out = slurp(p.out);
    d.err = slurp(p.err);
    return d;
  }
  Done run(std::vector<std::string> args, bool mpi = false) { return wait(start(std::move(args), mpi)); }

  // Starts the command, waits until its checkpoint holds more than `bytes` bytes, SIGKILLs it.
  // False when the run finished first.
  bool killPartway(std::vector<std::string> args, const fs::path& ckpt, size_t bytes) {
    const Proc p = start(std::move(args));
    const auto t0 = std::chrono::steady_clock::now();
    while (checkpointBytes(ckpt) <= bytes) {
      int status = 0;
      if (::waitpid(p.pid, &status, WNOHANG) == p.pid) return false;
      if (std::chrono::steady_clock::now() - t0 > std::chrono::seconds(60)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ::kill(p.pid, SIGKILL);
    const Done d = wait(p);
    return d.code == -1;
  }

  int counter_ = 0;
};

const char* kTri = R"({"type": "trihedral", "a1": 0.05, "a2": 0.05, "a3": 0.05})";

TEST_F(Scale, KilledSweepResumesAndEqualsUninterruptedRun) {
  const std::string in = write("tri.json", kTri).string();
  const std::string ref = (dir_ / "ref.csv").string(), out = (dir_ / "out.csv").string();
  auto args = [&](const std::string& o, const std::string& rays) {
    return std::vector<std::string>{"rcs", in, "--freq", "24GHz,79GHz", "--theta", "0:88:8", "--phi", "0:90:15",
                                    "--rays-per-lambda", rays, "--checkpoint-chunk", "2", "-o", o, "--json"};
  };
  const Done r0 = run(args(ref, "8"));
  ASSERT_EQ(r0.code, 0) << r0.err;

  const fs::path ckpt = out + ".ckpt";
  const size_t header = 120;  // the header line is ~110 bytes; a record of 2 x 4 pols is 184
  ASSERT_TRUE(killPartway(args(out, "8"), ckpt, header + 3 * 184)) << "the sweep finished before it was killed";
  EXPECT_FALSE(fs::exists(out)) << "a killed sweep leaves no map";
  ASSERT_TRUE(fs::exists(ckpt));
  const std::string other = (dir_ / "other.csv").string();
  fs::copy_file(ckpt, other + ".ckpt");

  const Done r1 = run(args(out, "8"));
  ASSERT_EQ(r1.code, 0) << r1.err;
  const auto j = nlohmann::json::parse(r1.out);
  const size_t total = j["directions"], reused = j["directions_reused"], computed = j["directions_computed"];
  std::printf("resume: %zu of %zu directions reused, %zu computed\n", reused, total, computed);
  EXPECT_EQ(total, 12u * 7u);
  EXPECT_GE(reused, 3u);
  EXPECT_LT(reused, total);
  EXPECT_EQ(reused + computed, total);
  EXPECT_NE(r1.err.find(std::to_string(reused) + " of " + std::to_string(total) + " directions reused"), std::string::npos)
      << r1.err;
  EXPECT_TRUE(slurp(out) == slurp(ref)) << "resumed map differs from the uninterrupted one";
  EXPECT_EQ(sidecarWithoutTime(dir_ / "out.json"), sidecarWithoutTime(dir_ / "ref.json"));
  EXPECT_EQ(nlohmann::json::parse(r1.out)["samples"], nlohmann::json::parse(r0.out)["samples"]);
  EXPECT_FALSE(fs::exists(ckpt)) << "the checkpoint is removed on success";

  // A checkpoint of other arguments (the killed run's, rerun with 7 rays per wavelength): a
  // warning, and everything is recomputed.
  const Done r2 = run(args(other, "7"));
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_NE(r2.err.find("starting afresh"), std::string::npos) << r2.err;
  const auto j2 = nlohmann::json::parse(r2.out);
  EXPECT_EQ(j2["directions_reused"], 0);
  EXPECT_EQ(j2["directions_computed"], 12 * 7);
  EXPECT_FALSE(fs::exists(other + ".ckpt"));
}

TEST_F(Scale, KilledReadabilityMapResumes) {
  const std::string spec = std::string(TAGFORGE_SOURCE_DIR) + "/examples/millisign_8bit.json";
  const std::string ref = (dir_ / "ref.csv").string(), out = (dir_ / "map.csv").string();
  auto args = [&](const std::string& o) {
    return std::vector<std::string>{"readout", "slant", spec, "--range", "4,8", "--theta", "30:60:10", "--phi", "0",
                                    "--frames", "1", "--rays-per-lambda", "4", "--checkpoint-chunk", "1",
                                    "-o", o, "--json"};
  };
  const Done r0 = run(args(ref));
  ASSERT_EQ(r0.code, 0) << r0.err;
  ASSERT_TRUE(killPartway(args(out), out + ".ckpt", 200)) << "the map finished before it was killed";
  EXPECT_FALSE(fs::exists(out));
  const Done r1 = run(args(out));
  ASSERT_EQ(r1.code, 0) << r1.err;
  const auto j = nlohmann::json::parse(r1.out);
  std::printf("readability resume: %d of 8 positions reused\n", j["positions_reused"].get<int>());
  EXPECT_GE(j["positions_reused"].get<int>(), 1);
  EXPECT_EQ(j["positions_reused"].get<int>() + j["positions_computed"].get<int>(), 8);
  EXPECT_TRUE(slurp(out) == slurp(ref)) << "resumed map:\n" << slurp(out) << "\nuninterrupted:\n" << slurp(ref);
  EXPECT_EQ(j["rows"], nlohmann::json::parse(r0.out)["rows"]);
  EXPECT_FALSE(fs::exists(out + ".ckpt"));
}

// Peak RSS of a sweep of 124 and of 3038 directions (25 frequencies x 4 polarizations: the
// in-memory map of 3038 directions alone would be 4.9 MB, its CSV 30 MB). Fixed chunks of 64
// directions: the automatic chunks grow with the run's speed up to a fixed 4 MiB of results.
TEST_F(Scale, SweepMemoryDoesNotGrowWithDirections) {
  const std::string in = write("plate.json", R"({"type": "plate", "width": 0.01, "height": 0.01})").string();
  auto sweep = [&](const std::string& theta, const std::string& name) {
    const Done d = run({"rcs", in, "--method", "po", "--freq", "1GHz:1.96GHz:0.04GHz", "--theta", theta, "--phi",
                        "0:90:3", "--checkpoint-chunk", "64", "-o", (dir_ / name).string()});
    EXPECT_EQ(d.code, 0) << d.err;
    return d.maxrss_kib;
  };
  const long small = sweep("0:9:3", "small.csv");      // 4 x 31 = 124 directions
  const long large = sweep("0:87.9:0.9", "large.csv");  // 98 x 31 = 3038 directions
  std::printf("peak RSS: %ld KiB for 124 directions, %ld KiB for 3038 directions\n", small, large);
  EXPECT_EQ(std::count(std::istreambuf_iterator<char>(*std::make_unique<std::ifstream>(dir_ / "large.csv")),
                       std::istreambuf_iterator<char>(), '\n'),
            1 + 3038 * 25 * 4);
  EXPECT_LT(large - small, 2 * 1024) << "peak RSS grew by " << (large - small) << " KiB";
}

#ifdef TAGFORGE_MPIEXEC
TEST_F(Scale, MpiTwoRanksWriteTheSingleProcessFiles) {
  const std::string in = write("tri.json", kTri).string();
  const std::string one = (dir_ / "one.csv").string(), two = (dir_ / "two.csv").string();
  auto args = [&](const std::string& o) {
    return std::vector<std::string>{"rcs", in, "--freq", "24GHz,79GHz", "--theta", "0:90:5", "--phi", "0:90:15",
                                    "--pol", "VV,HH,HV", "--rays-per-lambda", "3", "-o", o, "--json"};
  };
  const Done a = run(args(one));
  ASSERT_EQ(a.code, 0) << a.err;
  const Done b = run(args(two), true);
  ASSERT_EQ(b.code, 0) << b.err;
  const auto jb = nlohmann::json::parse(b.out);  // one JSON object: only rank 0 prints
  EXPECT_EQ(jb["mpi_ranks"], 2) << "mpirun did not give the command 2 ranks";
  EXPECT_TRUE(slurp(one) == slurp(two)) << "2-rank map differs from the single-process map";
  EXPECT_EQ(sidecarWithoutTime(dir_ / "one.json"), sidecarWithoutTime(dir_ / "two.json"));
  EXPECT_FALSE(fs::exists(two + ".ckpt"));

  // A single-process run killed partway, resumed on 2 ranks: the checkpoint does not depend on
  // the rank count.
  const std::string three = (dir_ / "three.csv").string();
  std::vector<std::string> slow = args(three);
  slow.insert(slow.end() - 1, {"--checkpoint-chunk", "2"});
  ASSERT_TRUE(killPartway(slow, three + ".ckpt", 120 + 2 * 120)) << "the sweep finished before it was killed";
  const Done e = run(slow, true);
  ASSERT_EQ(e.code, 0) << e.err;
  const auto je = nlohmann::json::parse(e.out);
  EXPECT_GE(je["directions_reused"].get<int>(), 2);
  EXPECT_EQ(je["directions_reused"].get<int>() + je["directions_computed"].get<int>(), 19 * 7);
  EXPECT_TRUE(slurp(one) == slurp(three)) << "map resumed on 2 ranks differs from the single-process map";
  EXPECT_EQ(sidecarWithoutTime(dir_ / "one.json"), sidecarWithoutTime(dir_ / "three.json"));

  const std::string spec = std::string(TAGFORGE_SOURCE_DIR) + "/examples/millisign_8bit.json";
  auto map = [&](const std::string& o) {
    return std::vector<std::string>{"readout", "slant", spec, "--range", "4,8", "--theta", "30:60:15", "--phi", "0",
                                    "--frames", "1", "--rays-per-lambda", "4", "-o", o};
  };
  const Done c = run(map((dir_ / "map1.csv").string()));
  ASSERT_EQ(c.code, 0) << c.err;
  const Done d = run(map((dir_ / "map2.csv").string()), true);
  ASSERT_EQ(d.code, 0) << d.err;
  EXPECT_EQ(slurp(dir_ / "map1.csv"), slurp(dir_ / "map2.csv"));
  EXPECT_EQ(std::count(c.err.begin(), c.err.end(), '\n'), std::count(d.err.begin(), d.err.end(), '\n'))
      << "rank 1 logged too:\n" << d.err;
}
#endif

}  // namespace
