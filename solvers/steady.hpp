#pragma once
// Steady vortex-lattice solution of fixed lifting surfaces in a uniform free stream with a flat
// prescribed wake (one ring row per trailing-edge strip, `wake_length` long along the free
// stream: the stand-in for a horseshoe wake). The wake rings carry the circulation of the bound
// trailing-edge ring they leave from, so they enter the influence matrix in that ring's column.
#include <optional>
#include <vector>

#include "core/closed_body.hpp"
#include "core/loads.hpp"
#include "core/sections.hpp"
#include "core/surface.hpp"
#include "core/wake.hpp"
#include "fmm/evaluator.hpp"
#include "fmm/treecode.hpp"
#include "solvers/influence.hpp"
#include "solvers/linear.hpp"
#include "solvers/timing.hpp"

namespace fastwake {

struct SteadyOptions {
  LatticePlacement placement = LatticePlacement::QuarterChord;
  SegmentKernel kernel;
  double core_radius = 0.0;  ///< core radius of bound and wake segments
  EvaluatorKind evaluator = EvaluatorKind::Direct;
  TreecodeOptions tree;      ///< accuracy of the treecode evaluator
  double wake_length = 0.0;  ///< > 0
  LinearOptions linear;      ///< lu (pinned on closed surfaces) or gmres
  ForceMethod force = ForceMethod::Pressure;  ///< lifting surfaces' loads (core/loads.hpp)
  ViscousOptions viscous;    ///< the viscous correction's iteration (core/sections.hpp)
  ImagePlanes images;        ///< ground and symmetry planes (core/vortex_system.hpp)
};

struct SteadySolution {
  std::vector<Surface> surfaces;
  std::vector<Lattice> lattices;
  std::vector<WakeStrip> wakes;
  VortexSystem system;
  Eigen::VectorXd G;                        ///< global ring circulations (bound, then wake)
  Points mean_velocity;                     ///< V_m at every bound control point (global bound order)
  PanelLoads panel_loads;                   ///< every bound panel (global bound order)
  std::vector<ForceMoment> surface_loads;   ///< per surface, moments about ref.point
  ForceMoment total;
  double rcond = 0.0;                       ///< reciprocal condition estimate of the influence matrix (lu; NaN for gmres)
  LinearSummary linear;                     ///< how the linear solve went
  std::vector<ClosedBlock> closed;          ///< the closed surfaces' rings (global bound order)
  /// Per closed surface: the uniform transpiration velocity that makes the singular system
  /// consistent (solvers/linear.hpp, PinnedLU); 0 for symmetric problems, O(h²) otherwise.
  Eigen::VectorXd transpiration;
  /// Exterior surface velocity and Cp of every surface (empty for lifting surfaces). Closed
  /// panels' loads are −q·Cp·A·n (acting at the control point) and their dcp holds Cp.
  std::vector<ClosedSurfaceFlow> closed_flow;
  PhaseTimes times;
  /// The viscous correction (inactive when no surface asks for it): strips, Δα, iterations.
  ViscousCorrection viscous;

  Eigen::VectorXd bound_circulation(size_t s) const {
    return G.segment(system.bound_offset[s], lattices[s].num_rings());
  }
};

SteadySolution solve_steady(std::vector<Surface> surfaces, const Vec3& freestream, const SteadyOptions& opt,
                            const ReferenceValues& ref);

}  // namespace fastwake
