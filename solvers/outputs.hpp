#pragma once
// The outputs of a run (docs/cli.md): loads.csv, vtk/, probes.csv, spanwise.csv and summary.json,
// one writer each, all behind one interface and registered in one list (make_outputs()). The run
// loop calls step() after every step, fault() when the simulation stops with a NumericalFault,
// and finish() once at the end, in list order; summary.json comes last, so its presence means the
// run completed.
//
// Adding an output: a class derived from Output in outputs.cpp, one line in make_outputs(), its
// file in output_files(), a section in docs/cli.md, a test in tests/cli_test.cpp.
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "solvers/coefficients.hpp"
#include "solvers/configuration.hpp"

namespace fastwake {

class Checkpoint;

class Simulation;

/// What a run returns (and the command line prints).
struct RunReport {
  AeroCoefficients total;                         ///< final step
  std::vector<GroupCoefficients> groups;          ///< final step, in first-appearance order
  std::vector<GroupCoefficients> groups_average;  ///< averaged over the window
  AeroCoefficients total_average;
  int steps = 0;
  int window_steps = 0;
  double wall_time_s = 0;
  int bound_panels = 0;
  int wake_nodes = 0;
};

/// What every writer may read: the case, its configuration and resolved settings, the folder.
struct RunContext {
  const CaseSpec& c;
  const Configuration& cfg;
  const ReferenceValues& ref;
  const TimeSettings& time;
  std::filesystem::path dir;
  int threads = 1;
  bool quiet = false;
  std::chrono::steady_clock::time_point start;
  /// A restarted run: the step of its checkpoint (loads.csv keeps its rows up to it); −1 otherwise.
  int restart_step = -1;
  /// The processes of an MPI run (docs/mpi.md); 1 otherwise.
  int processes = 1;
};

/// One step's state and coefficients.
struct StepRecord {
  int step = 0;
  double time = 0;
  const Snapshot& state;
  const StepCoefficients& coefficients;
  double verify_error = 0;  ///< NaN when the error watch did not measure in this step
  bool last = false;        ///< the final step
  bool in_window = false;   ///< inside the averaging window
  Simulation* simulation = nullptr;  ///< the run's simulation (velocities at arbitrary points)
};

class Output {
 public:
  virtual ~Output() = default;
  virtual void step(const StepRecord&) {}
  virtual void fault(int /*step*/, double /*time*/, const Snapshot&) {}
  virtual void finish(Simulation&, const RunReport&) {}
  /// Checkpoints: what the output has gathered over the run so far (window sums, rows kept for
  /// the end), and back in a restarted run, whose folder holds the files written before.
  virtual void save(Checkpoint&) const {}
  virtual void restore(const Checkpoint&) {}
};

/// The outputs of a case, in the order they are called.
std::vector<std::unique_ptr<Output>> make_outputs(const RunContext& ctx);

/// Every file and folder a run writes in its output folder.
std::vector<std::string> output_files();

}  // namespace fastwake
