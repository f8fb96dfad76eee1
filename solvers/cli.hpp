#pragma once
// The `fastwake` command line (the contract of docs/cli.md). Returns the process exit code:
// 0 success, 2 bad input, 3 non-finite/diverged simulation, 1 anything else.
// `world`: this process's part of an MPI launch (solvers/mpi_world.hpp, docs/mpi.md); only `run`
// is distributed, every other command is refused in a world of several processes.
#include "fmm/evaluator.hpp"

namespace fastwake {
/// This process's place in an MPI launch (solvers/mpi_world.hpp); the default: one process.
struct ProcessWorld {
  TargetShare share;        ///< part = rank, parts = processes
  bool launched = false;    ///< started by an MPI launcher (even as a world of one)
  int on_this_machine = 1;  ///< the processes sharing this machine's memory
};
int fastwake_main(int argc, char** argv, const ProcessWorld& world = {});
}
