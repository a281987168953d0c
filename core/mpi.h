#pragma once
// MPI for sweeps split across ranks (`mpirun -np N tagforge rcs ...`, Slurm `srun`). This header
// has no MPI types: core/mpi.cpp is the only translation unit that includes <mpi.h>. Built
// without MPI (TAGFORGE_WITH_MPI off or MPI not found), or started without an MPI launcher, the
// process is rank 0 of 1 and every collective is the identity.
//
// Parameters (environment):
//   TAGFORGE_MPI   "0": never initialise MPI; "1": always (even without a launcher); unset: initialise
//                  only when a launcher set OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_RANK/PMI_SIZE.
#include <cstdint>
#include <string>
#include <vector>

namespace tagforge::mpi {

// RAII: MPI_Init_thread (funneled: only the calling thread talks MPI; OpenMP threads never do) on
// construction when MPI should run, MPI_Finalize on destruction. Nested sessions are no-ops. On
// ranks other than 0 the logger drops info messages (one summary, not N).
class Session {
 public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

 private:
  bool owner_ = false;
};

bool compiledIn();  // built with MPI
bool active();      // MPI initialised and more than one rank
int rank();         // 0 without MPI
int size();         // 1 without MPI
inline bool isRoot() { return rank() == 0; }

// Collectives (every rank must call them in the same order). Identity with one rank.
bool allTrue(bool mine);                                 // logical AND over ranks
uint64_t broadcast(uint64_t fromRoot);                   // root's value on every rank
std::string broadcast(const std::string& fromRoot);      // root's string on every rank
std::vector<std::string> gather(const std::string& mine);  // root: one string per rank; others: {}

}  // namespace tagforge::mpi
