#pragma once
// The processes of an MPI launch (`mpirun -np N fastwake run …`, docs/mpi.md), for the `fastwake`
// executable only: the library and the Python module never call MPI. A process started without
// mpirun (no launcher in its environment) is a world of one and never initialises MPI, so a build
// with MPI runs exactly as one without.
#include <cstdio>
#include <string>

#include "solvers/cli.hpp"

namespace fastwake {

class MpiWorld {
 public:
  /// Initialises MPI when the process was started by an MPI launcher (MPI_THREAD_FUNNELED: only
  /// the main thread calls MPI, outside OpenMP regions). Ranks other than 0 then print nothing:
  /// their stdout goes nowhere and their stderr is kept aside, shown only if that rank alone fails.
  /// What keeps the processes from running together is in error(): this build has no MPI but the
  /// launcher started several processes; the MPI library sees another world than the launcher
  /// (a launcher of another MPI); the processes run different P2P kernels (the bits would differ).
  MpiWorld(int& argc, char**& argv);
  ~MpiWorld();
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;

  /// Empty, or why the processes cannot run as one world (exit code 2).
  const std::string& error() const { return error_; }
  /// This process's place: the share (part = rank, parts = size, the parts' sum by MPI_Allreduce
  /// over MPI_COMM_WORLD), whether a launcher started it, and the processes on this machine.
  ProcessWorld world() const;
  /// Ends the process's part in the world and returns its exit code. After a failure in a world
  /// of several, the processes wait up to a minute for each other (a fault or bad input stops them
  /// all at the same step, and rank 0 may still be writing what the fault leaves); if all arrive
  /// they end normally with the code, otherwise this process shows its own messages and calls
  /// MPI_Abort, since the others may be waiting in a collective sum for it.
  int finish(int code);

 private:
  int rank_ = 0, size_ = 1, local_size_ = 1;
  bool initialised_ = false, launched_ = false;
  std::string error_;
  int saved_stderr_ = -1;        ///< ranks ≠ 0: the real stderr
  std::FILE* held_ = nullptr;    ///< ranks ≠ 0: where their stderr goes meanwhile
};

}  // namespace fastwake
