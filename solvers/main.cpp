#include <cstdio>
#include <exception>

#include "core/allocator.hpp"
#include "solvers/cli.hpp"
#include "solvers/mpi_world.hpp"

int main(int argc, char** argv) {
  fastwake::keep_freed_memory();
  try {
    fastwake::MpiWorld world(argc, argv);
    // Under mpirun, rank 0 speaks for the run (docs/mpi.md); the others print nothing.
    if (world.rank() != 0 && (!std::freopen("/dev/null", "w", stdout) || !std::freopen("/dev/null", "w", stderr)))
      return world.finish(1);
    return world.finish(fastwake::fastwake_main(argc, argv, world.share()));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fastwake: error: %s\n", e.what());
    return 2;
  }
}
