#pragma once
// One interface over the steady solution and the unsteady time march, so that the run loop
// (solvers/run.cpp) is the same for both: advance(n) for n = 0 … last_step(), a Snapshot of the
// state after each, and what summary.json reports about the solver at the end.
#include <memory>

#include <nlohmann/json_fwd.hpp>

#include "solvers/coefficients.hpp"
#include "solvers/configuration.hpp"
#include "solvers/timing.hpp"

namespace fastwake {

class Checkpoint;

class Simulation {
 public:
  virtual ~Simulation() = default;
  /// The last step: 0 for a steady case (one state), the number of time steps otherwise.
  virtual int last_step() const = 0;
  /// Step n: the steady solution or the initial state (n = 0), else one more time step. Throws
  /// NumericalFault (solvers/faults.hpp) when the state becomes non-finite.
  virtual void advance(int n) = 0;
  /// The step the state belongs to (the step that failed, after a NumericalFault).
  virtual int step() const = 0;
  virtual double time() const = 0;
  /// The current state (empty when there is none yet, e.g. a steady solve that failed).
  virtual Snapshot snapshot() const = 0;
  /// Relative L2 error of the fast evaluator measured in the last step (NaN when not measured).
  virtual double verify_error() const;
  virtual int wake_nodes() const = 0;
  /// Total velocity (free stream and all vorticity) at arbitrary points (probes).
  virtual void velocity_at(const Points& x, Points& u) = 0;
  virtual PhaseTimes& times() = 0;
  /// Entries of summary.json about the solver (merged at its top level); `warn`: print to stderr
  /// what the user should know (GMRES that missed its tolerance).
  virtual nlohmann::json summary(bool warn) const = 0;
  /// Entries of summary.json's "evaluator" block measured during the run (error watch, auto's choices).
  virtual nlohmann::json evaluator_summary() const = 0;
  /// Checkpoints (solvers/checkpoint.hpp; unsteady cases only, read_case refuses the others): the
  /// state after the current step into `c`, and a simulation continued from it instead of step 0.
  virtual void save(Checkpoint& c) const;
  virtual void restore(const Checkpoint& c);
};

/// The simulation of a case: steady or unsteady by c.type. `share`: the wake nodes' velocities of
/// a time march split over processes (TargetShare, docs/mpi.md); a steady case runs whole.
std::unique_ptr<Simulation> make_simulation(const CaseSpec& c, const Configuration& cfg, const ReferenceValues& ref,
                                            const TimeSettings& time, const TargetShare& share = {});

}  // namespace fastwake
