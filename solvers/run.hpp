#pragma once
// From a validated case to results on disk (docs/cli.md): the configuration, the simulation
// (steady or unsteady behind one interface), the coefficients of every step and the outputs.
#include <filesystem>

#include "core/case.hpp"
#include "solvers/coefficients.hpp"
#include "solvers/configuration.hpp"
#include "solvers/faults.hpp"
#include "solvers/outputs.hpp"

namespace fastwake {

struct RunOptions {
  std::filesystem::path out_dir;  ///< where outputs go (created)
  bool quiet = false;
  int threads = 0;                ///< 0: OpenMP default
  /// Continue the run whose outputs and checkpoint (output.checkpoint_every) are in out_dir,
  /// from its checkpoint's step, instead of starting afresh (solvers/checkpoint.hpp).
  bool restart = false;
  /// An MPI run's process (docs/mpi.md): the wake nodes' velocities split over the processes,
  /// outputs, checkpoints and the progress line from part 0 only.
  TargetShare share;
  /// The processes of the run on this machine: they share its memory (check_memory()).
  int processes_here = 1;
};

/// Runs the case and writes its outputs in opt.out_dir. Throws NumericalFault when the simulation
/// becomes non-finite (the outputs written so far are kept, summary.json is not written).
RunReport run_case(const CaseSpec& c, const RunOptions& opt);

}  // namespace fastwake
