#pragma once
// The processes of an MPI launch (`mpirun -np N fastwake run …`, docs/mpi.md), for the `fastwake`
// executable only: the library and the Python module never call MPI. A process started without
// mpirun (no launcher in its environment) is a world of one and never initialises MPI, so a build
// with MPI runs exactly as one without.
#include "fmm/evaluator.hpp"

namespace fastwake {

class MpiWorld {
 public:
  /// Initialises MPI when the process was started by an MPI launcher (MPI_THREAD_FUNNELED: only
  /// the main thread calls MPI, outside OpenMP regions). Throws std::runtime_error when this build
  /// has no MPI but the launcher started several processes.
  MpiWorld(int& argc, char**& argv);
  ~MpiWorld();
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  /// This process's share of a distributed evaluation: part = rank, parts = size, the parts' sum
  /// by MPI_Allreduce over MPI_COMM_WORLD.
  TargetShare share() const;
  /// Ends the process's part in the world and returns the exit code: MPI_Finalize after success;
  /// MPI_Abort with the code after a failure in a world of several, since the others may be
  /// waiting in a collective sum for a process that has stopped.
  int finish(int code);

 private:
  int rank_ = 0, size_ = 1;
  bool initialised_ = false;
};

}  // namespace fastwake
