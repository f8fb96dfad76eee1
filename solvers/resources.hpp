#pragma once
// What a case will need before any of it is built: the memory of its influence matrix, its wake
// at the last step and the program, against what the machine has (or simulation.max_memory);
// and the generated panels checked for degenerate geometry. `check` and `run` refuse a case that
// cannot fit, or whose panels are degenerate, with exit code 2 (docs/reliability.md).
#include <string>

#include "core/case.hpp"
#include "solvers/configuration.hpp"

namespace fastwake {

struct ResourceEstimate {
  long bound_panels = 0;
  long wake_segments = 0;   ///< at the last step
  double matrix_bytes = 0;  ///< the dense influence matrix and its LU factors (none with GMRES through the FMM)
  double wake_bytes = 0;    ///< the wake and the fast evaluator's trees over it
  double base_bytes = 0;    ///< the program and the surfaces
  double total() const { return matrix_bytes + wake_bytes + base_bytes; }
  /// "about 1.2 GiB: influence matrix 1.1 GiB (12,000 bound panels, dense LU), wake 96 MiB (50,000 segments at the last step), program and surfaces 80 MiB"
  std::string describe() const;
};

/// The estimate from the case's keys alone (panel counts, steps, wake.max_rows, the linear solver).
ResourceEstimate estimate_resources(const CaseSpec& c);

/// The memory a run may use: simulation.max_memory, else what the machine has available
/// (MemAvailable of /proc/meminfo, lowered to the cgroup's memory.max). `source` says which.
double memory_limit(const CaseSpec& c, std::string& source);

/// "1.2 GiB", "96 MiB", "3.4e+07 TiB".
std::string format_bytes(double bytes);

/// Refuses (InputError) a case whose estimate exceeds the limit, saying what to change; then
/// generates the surfaces and refuses non-finite nodes and degenerate panels, naming the surface
/// and the panel.
void check_case_limits(const CaseSpec& c);
/// The two halves of check_case_limits(): the memory estimate against the limit (before anything
/// is built), and the generated surfaces' nodes and panels (run_case checks the configuration it runs).
void check_memory(const CaseSpec& c, int processes_here = 1);
void check_geometry(const CaseSpec& c, const Configuration& cfg);

}  // namespace fastwake
