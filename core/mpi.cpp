// MPI wrapper (mpi.h): the only file that includes <mpi.h>.
#include "core/mpi.h"

#include <climits>
#include <cstdlib>
#include <cstring>

#include "core/error.h"
#include "core/log.h"

#if TAGFORGE_HAVE_MPI
#include <mpi.h>
#endif

namespace tagforge::mpi {
namespace {

int g_rank = 0, g_size = 1;
bool g_initialised = false;

[[maybe_unused]] bool launchedByMpi() {
  if (const char* v = std::getenv("TAGFORGE_MPI")) return std::strcmp(v, "0") != 0;
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(var)) return true;
  return false;
}

}  // namespace

Session::Session() {
#if TAGFORGE_HAVE_MPI
  if (g_initialised || !launchedByMpi()) return;
  int already = 0;
  MPI_Initialized(&already);
  if (already) return;
  int provided = 0;
  if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    throw InternalError("MPI_Init_thread failed");
  owner_ = g_initialised = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  if (g_rank != 0 && log::level() < log::Level::Warn) log::setLevel(log::Level::Warn);
  if (g_size == 1)
    if (const char* n = std::getenv("SLURM_NTASKS"); n && std::atoi(n) > 1)
      log::warn("MPI started with 1 rank although SLURM_NTASKS=" + std::string(n) +
                ": every task runs the whole sweep (srun needs --mpi=pmix for Open MPI)");
#endif
}

Session::~Session() {
#if TAGFORGE_HAVE_MPI
  if (!owner_) return;
  MPI_Finalize();
  g_initialised = false;
  g_rank = 0;
  g_size = 1;
#endif
}

bool compiledIn() { return TAGFORGE_HAVE_MPI != 0; }
bool active() { return g_initialised && g_size > 1; }
int rank() { return g_rank; }
int size() { return g_size; }

bool allTrue(bool mine) {
#if TAGFORGE_HAVE_MPI
  if (active()) {
    int in = mine ? 1 : 0, out = 0;
    MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
    return out != 0;
  }
#endif
  return mine;
}

uint64_t broadcast(uint64_t fromRoot) {
#if TAGFORGE_HAVE_MPI
  if (active()) {
    unsigned long long v = fromRoot;
    MPI_Bcast(&v, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
    return v;
  }
#endif
  return fromRoot;
}

std::string broadcast(const std::string& fromRoot) {
#if TAGFORGE_HAVE_MPI
  if (active()) {
    const uint64_t n = broadcast(static_cast<uint64_t>(fromRoot.size()));
    TF_CHECK_LT(n, static_cast<uint64_t>(INT_MAX));
    std::string s = g_rank == 0 ? fromRoot : std::string(n, '\0');
    MPI_Bcast(s.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
    return s;
  }
#endif
  return fromRoot;
}

std::vector<std::string> gather(const std::string& mine) {
#if TAGFORGE_HAVE_MPI
  if (active()) {
    TF_CHECK_LT(mine.size(), static_cast<size_t>(INT_MAX));
    int n = static_cast<int>(mine.size());
    std::vector<int> counts(g_rank == 0 ? g_size : 0), offsets;
    MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
    std::string all;
    if (g_rank == 0) {
      long long total = 0;
      for (int c : counts) {
        offsets.push_back(static_cast<int>(total));
        total += c;
      }
      TF_CHECK_LT(total, static_cast<long long>(INT_MAX));
      all.resize(static_cast<size_t>(total));
    }
    MPI_Gatherv(mine.data(), n, MPI_CHAR, all.data(), counts.data(), offsets.data(), MPI_CHAR, 0, MPI_COMM_WORLD);
    std::vector<std::string> out;
    if (g_rank == 0)
      for (int r = 0; r < g_size; ++r) out.push_back(all.substr(static_cast<size_t>(offsets[r]), static_cast<size_t>(counts[r])));
    return out;
  }
#endif
  return {mine};
}

}  // namespace tagforge::mpi
