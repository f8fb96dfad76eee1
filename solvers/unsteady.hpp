#pragma once
// Time-marching unsteady vortex-lattice solver with a force-free wake (thesis ch. 4, §5.2, §5.5;
// docs/architecture.md, "One time step").
//
// Surfaces are given in body axes and placed each step by their frame chain. Each lifting surface
// owns a structured wake strip (core/wake.hpp) shed from its trailing edge; the newest wake ring
// row takes the previous step's trailing-edge bound circulation (Kutta condition, Kelvin). All
// velocities — wake nodes and control points — go through the VelocityEvaluator interface.
#include <cmath>
#include <string_view>
#include <optional>
#include <vector>

#include "core/kinematics.hpp"
#include "core/loads.hpp"
#include "core/sections.hpp"
#include "core/surface.hpp"
#include "core/wake.hpp"
#include "fmm/evaluator.hpp"
#include "fmm/treecode.hpp"
#include "solvers/circulation_solver.hpp"
#include "solvers/influence.hpp"
#include "solvers/linear.hpp"
#include "solvers/timing.hpp"

namespace fastwake {

class Checkpoint;

struct UnsteadyOptions {
  LatticePlacement placement = LatticePlacement::QuarterChord;
  SegmentKernel kernel;
  double rc_bound = 0.0;   ///< core radius of bound segments
  double rc_wake = 0.0;    ///< core radius of wake segments as they are shed
  /// Viscous core growth of wake segments: d(rc²)/dt = 4·α·δ·ν (core_growth_rate(), core/vortex.hpp);
  /// 0 keeps every wake core at rc_wake.
  double core_growth = 0.0;
  EvaluatorKind evaluator = EvaluatorKind::Direct;
  TreecodeOptions tree;    ///< accuracy of the fast evaluators (control points, load points, probes)
  /// > 0: the wake-node velocities (wake convection) are summed at this tolerance by an evaluator
  /// of their own (tree's other settings); 0: by the one evaluator at tree.tolerance.
  double wake_tolerance = 0.0;
  Convection convection = Convection::Euler;
  double dt = 0.0;         ///< > 0
  bool free_wake = true;       ///< false: wake nodes move with the free stream only (prescribed wake)
  bool root_vortex = true;     ///< keep the trailing filaments at blade roots
  int wake_start_step = 0;     ///< first step whose trailing-edge circulation is shed
  int max_wake_rows = 0;       ///< 0: keep every row
  /// > 0: the oldest rows whose nodes are all farther than this from the surface's trailing edge
  /// (its nodes' centroid) are dropped each step (wake.max_distance); 0: off.
  double max_wake_distance = 0;
  int coarsen_after = 0;       ///< rows older than this are merged pairwise (WakeStrip::coarsen); 0: never
  /// Error watch of a fast evaluator: every verify_every steps (0: never) the wake velocities are
  /// compared with direct summation on verify_samples seeded wake nodes.
  int verify_every = 50;
  int verify_samples = 256;
  /// The wake nodes' velocities split over processes (an MPI run, docs/mpi.md): every process
  /// marches the whole state, each sums its share of the wake nodes, all get every velocity.
  TargetShare share;
  /// lu (pinned on closed surfaces) or gmres, started each step from the previous solution.
  LinearOptions linear;
  /// Lifting surfaces' loads: the pressure jump along the normals, or Kutta–Joukowski on the
  /// bound edges with the velocity at their midpoints (core/loads.hpp).
  ForceMethod force = ForceMethod::Pressure;
  /// The iteration of the viscous correction (surfaces with viscous_correction; core/sections.hpp).
  ViscousOptions viscous;
  /// Ground and symmetry planes: every segment gets its images (core/vortex_system.hpp); wake
  /// nodes convected across a plane are put back at their mirror positions.
  ImagePlanes images;
};

/// Frames from the outermost (e.g. an aircraft) to the innermost (the rotor hub) of one surface.
struct FrameChain {
  std::vector<FrameMotion> frames;
  Pose pose(int step, double dt) const;
  bool operator==(const FrameChain& o) const;
};

class UnsteadySolver {
 public:
  UnsteadySolver(std::vector<Surface> body_surfaces, std::vector<FrameChain> frames, const Vec3& freestream,
                 const UnsteadyOptions& opt, const ReferenceValues& ref);

  /// Step 0: places the surfaces, solves without a wake, computes loads (∂G/∂t from rest).
  void initialize();
  /// Advances one step: wake velocities, convection, motion, shedding, solve, loads.
  /// Throws NumericalFault (solvers/run.hpp) when velocities or circulations become non-finite.
  void advance();
  /// Writes the state after the current step into `c` (solvers/checkpoint.hpp): the wakes, the
  /// circulations of this step and the last, the Adams–Bashforth history, the viscous
  /// correction's angles, the evaluators' state, the error watch and the phase times.
  void save(Checkpoint& c) const;
  /// Instead of initialize(): the solver of the same case as save() left it, so that advance()
  /// goes on bit for bit. The influence matrix is assembled at the step-0 positions, as the
  /// uninterrupted run did (its blocks within a rigid body are never assembled again). Throws
  /// std::runtime_error when the checkpoint does not fit the case (another wake layout).
  void restore(const Checkpoint& c);

  int step() const { return step_; }
  double time() const { return step_ * opt_.dt; }
  size_t num_surfaces() const { return surfaces_.size(); }
  /// The surfaces in body axes (as given).
  const std::vector<Surface>& surfaces() const { return surfaces_; }
  const Surface& surface(size_t s) const { return surfaces_[s]; }
  const Lattice& lattice(size_t s) const { return lattices_[s]; }  ///< inertial positions
  const WakeStrip& wake(size_t s) const { return wakes_[s]; }
  const Pose& pose(size_t s) const { return poses_[s]; }
  const FrameChain& frames(size_t s) const { return frames_[s]; }
  Eigen::VectorXd bound_circulation(size_t s) const { return G_.segment(offset_[s], lattices_[s].num_rings()); }
  const PanelLoads& panel_loads() const { return loads_; }
  int bound_offset(size_t s) const { return offset_[s]; }
  ForceMoment surface_load(size_t s) const;
  int wake_nodes() const;
  int wake_segments() const { return system_.num_wake_segments; }
  int factorizations() const { return circulation_->summary().factorizations; }
  /// GMRES statistics over all solves (lu: solves and factorisations only).
  const LinearSummary& linear_summary() const { return circulation_->summary(); }
  /// lu: the smallest reciprocal condition estimate of any factorisation so far.
  double min_rcond() const { return circulation_->min_rcond(); }
  bool rigid() const { return rigid_; }
  /// Number of rigid bodies (distinct frame chains); blocks between different bodies are
  /// recomputed every step, blocks within one body never.
  int num_bodies() const { return num_bodies_; }
  const Eigen::MatrixXd& influence_matrix() const { return A_; }
  /// Relative L2 error of the fast evaluator measured in this step (NaN when not measured).
  double last_verify_error() const { return last_verify_error_; }
  double max_verify_error() const { return max_verify_error_; }
  int verifications() const { return verifications_; }
  /// The case's evaluator (for its statistics, e.g. AutoEvaluator's choices).
  const VelocityEvaluator& evaluator() const { return *evaluator_; }
  /// The evaluator of the wake-node velocities: evaluator() unless wake_tolerance gave one of its own.
  const VelocityEvaluator& wake_evaluator() const { return wake_evaluator_ ? *wake_evaluator_ : *evaluator_; }
  const PhaseTimes& times() const { return times_; }
  PhaseTimes& times() { return times_; }
  const UnsteadyOptions& options() const { return opt_; }
  /// Core radii of the segments (bound, wake as shed, growth with age).
  const CoreRadii& cores() const { return cores_; }
  /// Total velocity (free stream + bound lattices + wakes, circulations of the last solve) at
  /// arbitrary points, through the case's evaluator (probes).
  void velocity_at(const Points& x, Points& u);
  /// The viscous correction of the surfaces that ask for it (inactive when none does).
  const ViscousCorrection& viscous() const { return viscous_; }

 private:
  void place_surfaces();
  /// Step 0: the surfaces placed, every wake started on its trailing edge (no rings yet).
  void initialize_wakes();
  void rebuild_system();
  Points all_wake_nodes() const;
  /// "node 12 (row 3) of the wake of 'rotor.blade1'" for column i of all_wake_nodes().
  std::string wake_node_name(Eigen::Index i) const;
  /// Stops the run (NumericalFault) at the first wake node that is not finite or lies more than
  /// 10^6 configuration sizes from the origin: a wake that has run away.
  void check_wake_nodes(const Points& x, const char* what, bool bounded) const;
  void scatter_wake_nodes(const Points& x);
  void wake_velocity(Points& u);
  /// e's velocities, split over the processes of opt_.share (an MPI run) when there are several.
  void shared_velocity(VelocityEvaluator& e, const Segments& segments, const Points& x, Points& u);
  /// Moves the wake nodes one step by the case's scheme (solvers/convection.hpp); u: their velocity.
  void convect_wake(const Points& u);
  void solve_and_load();
  void assemble_matrix();
  void solve_circulations(const Points& v_wake, const Points& onset);
  /// GMRES's near-field preconditioner of the current geometry, made when called.
  CirculationSolver::NearFieldFactory near_field_factory();
  void verify(const Points& x, const Points& u);

  std::vector<Surface> surfaces_;
  std::vector<FrameChain> frames_;
  Vec3 freestream_;
  UnsteadyOptions opt_;
  ReferenceValues ref_;
  std::unique_ptr<VelocityEvaluator> evaluator_;
  std::unique_ptr<VelocityEvaluator> wake_evaluator_;  ///< set when wake_tolerance differs from tree.tolerance
  CoreRadii cores_;

  std::vector<Lattice> body_lattices_, lattices_;
  std::vector<WakeStrip> wakes_;
  std::vector<Pose> poses_;
  std::vector<int> offset_;
  int nb_ = 0;
  bool rigid_ = false;
  std::vector<int> body_;  ///< per surface: index of its rigid body
  std::vector<char> lifting_;  ///< per bound ring: its surface lifts (Kutta–Joukowski loads only)
  int num_bodies_ = 0;
  VortexSystem system_;
  Eigen::MatrixXd A_;
  bool assembled_ = false;  ///< A_ holds the influence matrix (blocks between bodies: of this step)
  std::unique_ptr<CirculationSolver> circulation_;  ///< LU of A_ or GMRES, shared with the steady solver
  std::vector<ClosedBlock> closed_;  ///< rings of the closed surfaces (global bound order)
  Points cps_, normals_, cp_velocity_;
  ViscousCorrection viscous_;
  Points tangents_;  ///< chordwise tangents of the corrected rings, case axes (viscous_)
  Eigen::VectorXd areas_;
  Eigen::VectorXd G_, G_prev_;
  PanelLoads loads_;
  std::vector<Points> prev_u_;  ///< Adams–Bashforth history, per wake, aligned with its nodes
  int step_ = -1;
  bool verify_now_ = false;
  double last_verify_error_ = std::nan("");
  double max_verify_error_ = 0.0;
  int verifications_ = 0;
  PhaseTimes times_;
  Segments segs_;
  mutable double wake_bound_ = 0;  ///< check_wake_nodes(): 10^6 configuration sizes
  Segments bound_segs_;  ///< the bound lattices' segments (the loads' bound-induced velocity)
};

}  // namespace fastwake
