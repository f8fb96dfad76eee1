#pragma once
// FastWake's C++ API: one header for programs built against an installed FastWake
// (find_package(FastWake) gives the targets FastWake::solvers, FastWake::fmm and FastWake::core;
// docs/library.md). Everything is in namespace fastwake.
//
// Run a case, as `fastwake run` does:
//   CaseSpec c = read_case("case.toml", {"solver.evaluator=\"fmm\""});  // core/case.hpp; throws InputError
//   RunOptions o;                                                    // solvers/run.hpp
//   o.out_dir = "results/case";
//   RunReport r = run_case(c, o);    // writes the outputs; throws NumericalFault (exit code 3's cause)
//   r.total.CL, r.groups_average[i].CT, r.groups_average[i].CQ …    // solvers/outputs.hpp
//
// Call a velocity evaluator on segments and targets directly (fmm/evaluator.hpp):
//   Segments s;  s.resize(n);  s.set(i, a, b, gamma, core_radius);  // core/vortex.hpp
//   Points x(3, m);                                                  // targets, one per column
//   Points u;
//   DirectEvaluator(kernel).induced_velocity(s, x, u);               // exact
//   FmmEvaluator(kernel, options).induced_velocity(s, x, u);         // fmm/fmm.hpp, to options.tolerance
//   TreecodeEvaluator(kernel, options).induced_velocity(s, x, u);    // fmm/treecode.hpp
//   AutoEvaluator(kernel, options).induced_velocity(s, x, u);        // direct or FMM by size
//
// The headers below are the supported API; the others installed beside them are what they need.
#include "core/case.hpp"
#include "core/vortex.hpp"
#include "fmm/evaluator.hpp"
#include "fmm/fmm.hpp"
#include "fmm/treecode.hpp"
#include "solvers/outputs.hpp"
#include "solvers/run.hpp"

namespace fastwake {
/// The version of the installed library, as `fastwake --version` prints it.
inline constexpr const char* kLibraryVersion = FASTWAKE_LIBRARY_VERSION;
}  // namespace fastwake
