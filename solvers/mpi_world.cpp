#include "solvers/mpi_world.hpp"

#include <climits>
#include <cstdlib>
#include <stdexcept>
#include <string>

#ifdef FASTWAKE_HAVE_MPI
#include <mpi.h>
#endif

namespace fastwake {

namespace {

// The world size an MPI launcher gave this process, from its environment (OpenMPI's mpirun,
// PMI and PMIx launchers such as Slurm's srun); 0 when no launcher started it.
int launcher_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(name)) return std::atoi(v);
  return 0;
}

}  // namespace

MpiWorld::MpiWorld(int& argc, char**& argv) {
  const int launched = launcher_size();
#ifdef FASTWAKE_HAVE_MPI
  if (launched > 0) {
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    initialised_ = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
#else
  (void)argc;
  (void)argv;
  if (launched > 1)
    throw std::runtime_error("this fastwake was built without MPI (FASTWAKE_MPI, libopenmpi-dev) but started as one of " +
                             std::to_string(launched) + " processes: each would run the whole case into the same folder");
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
}

TargetShare MpiWorld::share() const {
  TargetShare s;
  s.part = rank_;
  s.parts = size_;
#ifdef FASTWAKE_HAVE_MPI
  if (size_ > 1)
    s.sum_over_parts = [](double* data, size_t n) {
      for (size_t done = 0; done < n;) {  // MPI counts are int
        const size_t chunk = std::min<size_t>(n - done, INT_MAX);
        MPI_Allreduce(MPI_IN_PLACE, data + done, static_cast<int>(chunk), MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
        done += chunk;
      }
    };
#endif
  return s;
}

int MpiWorld::finish(int code) {
#ifdef FASTWAKE_HAVE_MPI
  if (initialised_) {
    if (code != 0 && size_ > 1) MPI_Abort(MPI_COMM_WORLD, code);
    MPI_Finalize();
    initialised_ = false;
  }
#endif
  return code;
}

}  // namespace fastwake
