// sweepToFile (em/sweep.h): the streamed, checkpointed sweep writes the same files as
// runSweep + writeRcsMap, for any chunking and thread count, and a run interrupted after some
// chunks resumes from its checkpoint without recomputing the finished directions.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "support/cli.h"
#include "core/checkpoint.h"
#include "em/sbr.h"
#include "em/sweep.h"
#include "geometry/generators.h"

namespace fs = std::filesystem;
using namespace tagforge;
using namespace tagforge::em;

namespace {

using tagforge::test::sidecarWithoutTime;
using tagforge::test::slurp;

// Wraps a solver: counts solve() calls and throws once `failAfter` calls have been made.
class CountingSolver : public Solver {
 public:
  explicit CountingSolver(const Solver& inner) : inner_(inner) {}
  std::vector<Amplitudes> solve(const Direction& radar, const std::optional<Direction>& observer,
                                const std::vector<double>& freqs_hz, SolveStats* stats) const override {
    if (++calls > failAfter) throw std::runtime_error("simulated crash");
    return inner_.solve(radar, observer, freqs_hz, stats);
  }
  std::string method() const override { return inner_.method(); }
  mutable std::atomic<size_t> calls{0};
  size_t failAfter = static_cast<size_t>(-1);

 private:
  const Solver& inner_;
};

class SweepFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("tagforge_sweepfile_" + std::to_string(rd()) + std::to_string(::getpid()));
    fs::create_directories(dir_);
    geometry::TrihedralParams t;
    t.a1 = t.a2 = t.a3 = 0.03;
    solver_ = std::make_unique<SbrSolver>(geometry::makeTrihedral(t), SbrOptions{3.0, 10, 1});
    spec_.freqs_hz = {24e9, 60e9, 79e9};
    for (int th = 0; th <= 80; th += 10) spec_.theta.push_back(th * M_PI / 180);
    for (int ph = 0; ph <= 90; ph += 30) spec_.phi.push_back(ph * M_PI / 180);
    spec_.pols = {Pol::VV, Pol::HV};
    meta_.input = "tri.json";
    meta_.rays_per_lambda = 3;
    meta_.max_bounces = 10;
    // The reference: the in-memory sweep and writer.
    SweepResult r = runSweep(*solver_, spec_);
    r.map.meta.input = meta_.input;
    r.map.meta.rays_per_lambda = 3;
    r.map.meta.max_bounces = 10;
    r.map.meta.extra = Json{{"rays", r.stats.rays}, {"ray_bounces", r.stats.ray_bounces},
                            {"occlusion_rays", r.stats.occlusion_rays}, {"directions", r.directions}};
    writeRcsMap(r.map, (dir_ / "ref.csv").string());
  }
  void TearDown() override { fs::remove_all(dir_); }

  void expectSameAsReference(const std::string& name) const {
    EXPECT_TRUE(slurp(dir_ / (name + ".csv")) == slurp(dir_ / "ref.csv")) << name << ".csv differs from ref.csv";
    EXPECT_EQ(sidecarWithoutTime(dir_ / (name + ".json")), sidecarWithoutTime(dir_ / "ref.json"));
    EXPECT_FALSE(fs::exists(dir_ / (name + ".csv.ckpt"))) << "the checkpoint must be removed on success";
  }

  fs::path dir_;
  std::unique_ptr<SbrSolver> solver_;
  SweepSpec spec_;
  RcsMapMeta meta_;
};

TEST_F(SweepFile, EqualsInMemorySweepForAnyChunkAndThreads) {
  for (size_t chunk : {0u, 1u, 5u, 1000u})
    for (int threads : {1, 2}) {
      SCOPED_TRACE("chunk " + std::to_string(chunk) + ", threads " + std::to_string(threads));
      SweepSpec s = spec_;
      s.threads = threads;
      // Built piece by piece: GCC 12 warns falsely (-Wrestrict) on "c" + std::to_string(...).
      std::string name = std::to_string(chunk);
      name += '_';
      name += std::to_string(threads);
      const FileSweepResult r = sweepToFile(*solver_, s, meta_, {(dir_ / (name + ".csv")).string(), "fp", chunk});
      EXPECT_EQ(r.directions, 36u);
      EXPECT_EQ(r.computed, 36u);
      EXPECT_EQ(r.reused, 0u);
      expectSameAsReference(name);
    }
}

TEST_F(SweepFile, ResumesAfterCrashWithoutRecomputing) {
  const std::string out = (dir_ / "res.csv").string();
  CountingSolver crashing(*solver_);
  crashing.failAfter = 13;  // chunks of 4, one thread: chunks 0-2 (12 directions) finish, chunk 3 fails
  SweepSpec s = spec_;
  s.threads = 1;
  EXPECT_THROW(sweepToFile(crashing, s, meta_, {out, "fp", 4}), std::runtime_error);
  EXPECT_FALSE(fs::exists(out)) << "no map after a failed run";
  ASSERT_TRUE(fs::exists(out + ".ckpt"));
  // A half-written record at the end (killed mid-write) is cut off, not trusted.
  { std::ofstream(out + ".ckpt", std::ios::binary | std::ios::app) << std::string(37, 'x'); }

  CountingSolver counting(*solver_);
  const FileSweepResult r = sweepToFile(counting, s, meta_, {out, "fp", 4});
  EXPECT_EQ(r.reused, 12u);
  EXPECT_EQ(r.computed, 24u);
  EXPECT_EQ(counting.calls.load(), 24u) << "finished directions must not be recomputed";
  EXPECT_FALSE(r.restarted);
  expectSameAsReference("res");
}

TEST_F(SweepFile, OtherArgumentsStartAfresh) {
  const std::string out = (dir_ / "fresh.csv").string();
  CountingSolver crashing(*solver_);
  crashing.failAfter = 10;
  SweepSpec s = spec_;
  s.threads = 1;
  EXPECT_THROW(sweepToFile(crashing, s, meta_, {out, "fingerprint A", 4}), std::runtime_error);
  ASSERT_TRUE(fs::exists(out + ".ckpt"));
  CountingSolver counting(*solver_);
  const FileSweepResult r = sweepToFile(counting, s, meta_, {out, "fingerprint B", 4});
  EXPECT_TRUE(r.restarted);
  EXPECT_EQ(r.reused, 0u);
  EXPECT_EQ(counting.calls.load(), 36u);
  expectSameAsReference("fresh");

  // Same fingerprint but another grid: also a different checkpoint.
  crashing.calls = 0;
  EXPECT_THROW(sweepToFile(crashing, s, meta_, {out, "fingerprint B", 4}), std::runtime_error);
  SweepSpec other = s;
  other.freqs_hz = {24e9, 60e9, 78e9};
  const FileSweepResult r2 = sweepToFile(*solver_, other, meta_, {out, "fingerprint B", 4});
  EXPECT_TRUE(r2.restarted);
  EXPECT_EQ(r2.reused, 0u);
}

}  // namespace
