#pragma once
// From a validated case to results on disk: builds the surfaces, resolves reference values,
// runs the solver and writes the outputs of DESIGN.md's contract (loads.csv, summary.json,
// spanwise.csv, vtk/).
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/case.hpp"
#include "core/kinematics.hpp"
#include "core/loads.hpp"
#include "solvers/faults.hpp"
#include "solvers/linear.hpp"

namespace fastwake {

struct RunOptions {
  std::filesystem::path out_dir;  ///< where outputs go (created)
  bool quiet = false;
  int threads = 0;                ///< 0: OpenMP default
};

/// Coefficients in the case's axes plus wind-axis lift, drag and side force.
struct AeroCoefficients {
  Coefficients body;
  double CL = 0, CD = 0, CY = 0;
};

/// Coefficients of one group (final step, or averaged over the window).
struct GroupCoefficients {
  std::string name;
  AeroCoefficients c;
  bool rotor = false;
  double CT = 0, CQ = 0;
};

struct RunReport {
  AeroCoefficients total;                 ///< final step
  std::vector<GroupCoefficients> groups;  ///< final step, in first-appearance order
  std::vector<GroupCoefficients> groups_average;  ///< averaged over the window
  AeroCoefficients total_average;
  int steps = 0;
  int window_steps = 0;
  double wall_time_s = 0;
  int bound_panels = 0;
  int wake_nodes = 0;
};

/// A rotor group: the hub frame its blades share and the reference values of its coefficients.
struct RotorGroup {
  std::string name;
  double omega = 0;   ///< final rotor speed, rad/s
  double radius = 1;
  bool counter_clockwise = true;
  FrameMotion hub;
};

/// Surfaces in body axes, each with its frame chain, and the rotor groups they form.
struct Configuration {
  std::vector<Surface> surfaces;
  std::vector<std::vector<FrameMotion>> frames;  ///< per surface, outermost first
  std::vector<RotorGroup> rotors;
  std::vector<std::string> groups;  ///< first-appearance order
};

Configuration build_configuration(const CaseSpec& c);
std::vector<Surface> build_surfaces(const CaseSpec& c);
ReferenceValues resolve_reference(const CaseSpec& c, const std::vector<Surface>& surfaces);
double resolve_wake_length(const CaseSpec& c, const std::vector<Surface>& surfaces, const ReferenceValues& ref);

/// Wind-axis directions: drag along V∞ (x without a free stream), lift = normalise(drag × ŷ)
/// (z when V∞ is along y).
Vec3 drag_direction(const Vec3& freestream);
Vec3 lift_direction(const Vec3& freestream);

/// Wind axes: drag along V∞, lift ⟂ V∞ in the plane of V∞ and z (lift = normalise(V∞ × ŷ)), side = lift × drag.
AeroCoefficients wind_axes(const Coefficients& c, const Vec3& freestream);

/// The linear-solver options of a case (solver.linear, [solver.gmres] with defaults resolved).
LinearOptions resolved_linear(const CaseSpec& c);
GmresOptions resolved_gmres(const CaseSpec& c);

/// A text description of what the case would run (for `fastwake check`).
std::string describe_case(const CaseSpec& c);

/// Time step, number of steps and averaging window of an unsteady case.
struct TimeSettings {
  double dt = 0;
  int steps = 0;
  int window = 1;          ///< steps averaged for summary.json (the last ones)
  double steps_per_rev = 0;  ///< rotor cases
};
TimeSettings resolve_time(const CaseSpec& c);

RunReport run_case(const CaseSpec& c, const RunOptions& opt);

}  // namespace fastwake
