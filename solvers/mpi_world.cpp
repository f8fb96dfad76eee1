#include "solvers/mpi_world.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <string>
#include <thread>

#include "fmm/p2p.hpp"

#ifdef FASTWAKE_HAVE_MPI
#include <mpi.h>
#endif

namespace fastwake {

namespace {

// The world size an MPI launcher gave this process, from its environment (OpenMPI's mpirun,
// PMI and PMIx launchers such as Slurm's srun); 0 when no launcher started it.
int launcher_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name)) return std::max(1, std::atoi(v));
  return 0;
}

}  // namespace

MpiWorld::MpiWorld(int& argc, char**& argv) {
  const int launched = launcher_size();
  launched_ = launched > 0;
#ifdef FASTWAKE_HAVE_MPI
  if (!launched_) return;
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  initialised_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &local);
  MPI_Comm_size(local, &local_size_);
  MPI_Comm_free(&local);
  if (rank_ != 0) {
    std::fflush(stdout);
    std::fflush(stderr);
    if (std::FILE* null = std::fopen("/dev/null", "w")) dup2(fileno(null), STDOUT_FILENO), std::fclose(null);
    held_ = std::tmpfile();
    saved_stderr_ = dup(STDERR_FILENO);
    if (held_) dup2(fileno(held_), STDERR_FILENO);
  }
  if (size_ != launched) {
    error_ = "the launcher started " + std::to_string(launched) + " processes but MPI sees a world of " + std::to_string(size_) +
             " (an mpirun or srun of another MPI than the one this fastwake was built with?)";
    return;
  }
  if (provided < MPI_THREAD_FUNNELED) {
    error_ = "the MPI library does not provide MPI_THREAD_FUNNELED (OpenMP threads beside MPI)";
    return;
  }
  // The same P2P kernel in every process, or the processes' sums would differ in their last bits
  // and their replicated states drift apart.
  int isa[2] = {static_cast<int>(p2p_isa()), -static_cast<int>(p2p_isa())};
  MPI_Allreduce(MPI_IN_PLACE, isa, 2, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (isa[0] != -isa[1])
    error_ = "the processes run different P2P kernels (their machines differ in instruction sets): set FASTWAKE_P2P_ISA to "
             "the narrowest (avx2 or portable) for every process, docs/mpi.md";
#else
  (void)argc;
  (void)argv;
  if (launched > 1)
    error_ = "this fastwake was built without MPI (FASTWAKE_MPI, libopenmpi-dev) but started as one of " + std::to_string(launched) +
             " processes: each would run the whole case into the same folder";
#endif
}

MpiWorld::~MpiWorld() {
#ifdef FASTWAKE_HAVE_MPI
  if (initialised_) {
    int done = 0;
    MPI_Finalized(&done);
    if (!done) MPI_Finalize();
  }
#endif
  if (held_) std::fclose(held_);
  if (saved_stderr_ >= 0) close(saved_stderr_);
}

ProcessWorld MpiWorld::world() const {
  ProcessWorld w;
  w.launched = launched_;
  w.on_this_machine = local_size_;
  w.share.part = rank_;
  w.share.parts = size_;
#ifdef FASTWAKE_HAVE_MPI
  if (size_ > 1)
    w.share.sum_over_parts = [](double* data, size_t n) {
      for (size_t done = 0; done < n;) {  // MPI counts are int
        const size_t chunk = std::min<size_t>(n - done, INT_MAX);
        MPI_Allreduce(MPI_IN_PLACE, data + done, static_cast<int>(chunk), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
        done += chunk;
      }
    };
#endif
  return w;
}

int MpiWorld::finish(int code) {
#ifdef FASTWAKE_HAVE_MPI
  if (!initialised_) return code;
  if (code != 0 && size_ > 1) {
    MPI_Request all;
    MPI_Ibarrier(MPI_COMM_WORLD, &all);
    int arrived = 0;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!arrived && std::chrono::steady_clock::now() < until) {
      MPI_Test(&all, &arrived, MPI_STATUS_IGNORE);
      if (!arrived) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!arrived) {
      if (held_ && saved_stderr_ >= 0) {  // this rank alone failed: its messages are the only account
        std::fflush(stderr);
        std::rewind(held_);
        char line[4096];
        const std::string prefix = "fastwake: rank " + std::to_string(rank_) + ": ";
        while (std::fgets(line, sizeof line, held_)) {
          const std::string text = prefix + line;
          if (write(saved_stderr_, text.data(), text.size()) < 0) break;
        }
      }
      MPI_Abort(MPI_COMM_WORLD, code);
    }
  }
  MPI_Finalize();
  initialised_ = false;
#endif
  return code;
}

}  // namespace fastwake
