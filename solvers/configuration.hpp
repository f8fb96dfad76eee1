#pragma once
// From a validated case (core/case.hpp) to what the solvers run: the surfaces in body axes with
// their frame chains and rotor groups, the reference values of the coefficients, the time settings,
// and the typed options of the solvers and evaluators, every default resolved. Nothing here reads
// files; nothing after it sees the case file's spelling of a choice.
#include <optional>
#include <string>
#include <vector>

#include "core/case.hpp"
#include "core/kinematics.hpp"
#include "core/loads.hpp"
#include "fmm/treecode.hpp"
#include "solvers/linear.hpp"
#include "solvers/steady.hpp"
#include "solvers/unsteady.hpp"

namespace fastwake {

/// A rotor group: the hub frame its blades share and the reference values of its coefficients.
struct RotorGroup {
  std::string name;
  double omega = 0;   ///< final rotor speed, rad/s
  double radius = 1;
  bool counter_clockwise = true;
  FrameMotion hub;
  std::shared_ptr<const Polar> polar;  ///< the blades' section polar (profile drag), or null
};

/// Surfaces in body axes, each with its frame chain, and the rotor groups they form.
struct Configuration {
  std::vector<Surface> surfaces;
  std::vector<std::vector<FrameMotion>> frames;  ///< per surface, outermost first
  std::vector<RotorGroup> rotors;
  std::vector<std::string> groups;  ///< first-appearance order, then the sums of [[loads.sum]]
  std::vector<GroupSum> sums;       ///< groups made of other groups (loads.sum)
  std::vector<std::string> excluded;  ///< groups the totals leave out (loads.exclude_from_total)
  bool hub_moments = false;           ///< rotor groups' moments about their hub centres too (loads.hub_moments)
  /// The case's ground and symmetry planes, their normals towards the surfaces (build_configuration
  /// checks that they are on one side of each).
  ImagePlanes images;

  /// The sum group named `group`, or null.
  const GroupSum* sum(const std::string& group) const;
  /// True for a sum group of rotors of one radius and speed: its CT, CQ and FM are the sums of
  /// its rotors' (a coaxial or multi-rotor system on one rotor's disc, as Harrington's).
  bool rotor_sum(const std::string& group) const;
  bool in_total(const std::string& group) const;

  /// The rotor group named `group`, or null.
  const RotorGroup* rotor(const std::string& group) const;
};

Configuration build_configuration(const CaseSpec& c);

/// Reference values: rotor cases take the first rotor's tip speed, disc area and radius; others
/// |V∞|, the lifting surfaces' area and the first surface's chord; reference.* overrides each.
ReferenceValues resolve_reference(const CaseSpec& c, const std::vector<Surface>& surfaces);
/// The steady flat wake's length: wake.length, else 30 × max(reference length, configuration size).
double resolve_wake_length(const CaseSpec& c, const std::vector<Surface>& surfaces, const ReferenceValues& ref);

/// Time step, number of steps and averaging window of an unsteady case (steady: one state).
struct TimeSettings {
  double dt = 0;
  int steps = 0;
  int window = 1;            ///< steps averaged for summary.json (the last ones)
  double steps_per_rev = 0;  ///< rotor cases
};
TimeSettings resolve_time(const CaseSpec& c);

/// The linear-solver options of a case (solver.linear, [solver.gmres] with defaults resolved).
LinearOptions resolved_linear(const CaseSpec& c);
GmresOptions resolved_gmres(const CaseSpec& c);
/// The fast evaluators' accuracy options ([solver.fmm]).
TreecodeOptions tree_options(const CaseSpec& c);

/// Every surface's frame chain (Configuration::frames) for the unsteady solver.
std::vector<FrameChain> frame_chains(const Configuration& cfg);

/// The solvers' options of a case, every default resolved.
SteadyOptions steady_options(const CaseSpec& c, const Configuration& cfg, const ReferenceValues& ref);
/// With `cfg`, its image planes too (else the case's, as read).
UnsteadyOptions unsteady_options(const CaseSpec& c, const TimeSettings& time, const Configuration* cfg = nullptr);

/// What the fast evaluator `kind` derives from `o` (order, θ, leaf size, core ε).
struct ResolvedTree {
  int order = 0;
  double theta = 0;
  int leaf_size = 0;
  double core_epsilon = 0;
};
ResolvedTree resolved_tree(EvaluatorKind kind, const TreecodeOptions& o);

/// A text description of what the case would run (for `fastwake check`).
std::string describe_case(const CaseSpec& c);

}  // namespace fastwake
