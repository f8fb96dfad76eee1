#include <cstdio>
#include <exception>

#include "core/allocator.hpp"
#include "solvers/cli.hpp"
#include "solvers/mpi_world.hpp"

int main(int argc, char** argv) {
  fastwake::keep_freed_memory();
  fastwake::MpiWorld world(argc, argv);  // under mpirun, rank 0 speaks for the run (docs/mpi.md)
  if (!world.error().empty()) {
    std::fprintf(stderr, "fastwake: error: %s\n", world.error().c_str());
    return world.finish(2);
  }
  return world.finish(fastwake::fastwake_main(argc, argv, world.world()));
}
