#pragma once
// Case files: TOML in, a validated CaseSpec out. This is the only layer that reads input files.
// Every key, its default and its unit are documented in docs/case-file.md.
//
// Errors are InputError: the message names the file, the line (where TOML gives one), the dotted
// key and what was expected; the command line turns them into exit code 2.
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/closed_body.hpp"
#include "core/generators.hpp"
#include "core/options.hpp"
#include "core/polar.hpp"
#include "core/sections.hpp"
#include "core/surface.hpp"
#include "core/vortex.hpp"
#include "core/vortex_system.hpp"
#include "core/writers.hpp"

namespace fastwake {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A rotor: blade geometry plus the motion of its hub frame.
struct RotorSpec {
  RotorParams params;
  double omega = 0.0;        ///< rad/s (from rpm or omega), > 0
  double dpsi_deg = 10.0;    ///< azimuth step per time step
  int slow_start_steps = 0;  ///< thesis eq. 5.1
  Vec3 hub_origin = Vec3::Zero();
  Vec3 hub_orientation_deg = Vec3::Zero();  ///< 3-1-2 Euler angles [about z, x', y'']
};

/// A named frame ([[frame]]): placed in its parent frame (or the case axes) and moving rigidly in
/// it with a constant translation velocity and a constant angular velocity.
struct FrameSpec {
  std::string name;
  std::string parent;                   ///< "" : the case axes
  Vec3 origin = Vec3::Zero();           ///< at t = 0, in the parent's axes
  Vec3 orientation_deg = Vec3::Zero();  ///< 3-1-2 Euler angles [about z, x', y''], frame → parent
  Vec3 velocity = Vec3::Zero();         ///< of the origin, parent axes
  Vec3 omega = Vec3::Zero();            ///< rad/s, in the frame's own axes
  int slow_start_steps = 0;             ///< the spin's slow start, thesis eq. 5.1 (0 or 1: none)
  bool moving() const { return !velocity.isZero(0) || !omega.isZero(0); }
};

/// A surface that is the mirror image of an earlier rotor across a coordinate plane of a frame.
struct MirrorSpec {
  std::string of;            ///< the mirrored surface's name
  std::string plane = "xz";  ///< "xz", "yz" or "xy"
  std::string frame;         ///< the frame whose plane it is ("" : the case axes)
  /// The reflection across the plane, in that frame's axes.
  Mat3 reflection() const;
};

/// The airfoil section of a blade or wing (docs/case-file.md, "Section polars").
struct SectionSpec {
  std::shared_ptr<const Polar> polar;  ///< section_polar: profile drag from this polar, or null
  bool viscous_correction = false;     ///< match each strip's lattice cl to the polar (core/sections.hpp)
  int polar_line = 0;                  ///< the line of section_polar in the case file (messages)
};

struct SurfaceSpec {
  std::string name;
  std::string group;
  std::string frame;                  ///< the frame the surface sits in ("" : the case axes)
  std::optional<MirrorSpec> mirror;   ///< set for a mirror image (mirror_of)
  Generator generator = Generator::FlatPlate;
  FlatPlateParams plate;
  RotorSpec rotor;
  SectionSpec section;    ///< rotors and flat plates
  SphereParams sphere;
  FuselageParams fuselage;
  Mesh imported;          ///< generator = "mesh": the mesh read from `mesh_file` (scaled, translated, merged)
  std::string mesh_file;  ///< as resolved (relative to the case file's folder)
  /// generator = "mesh" with closed = false: the structured lifting surface of `imported`
  /// (core/lifting_mesh.hpp), its mesh in grid order; `trailing_edge` is how it was found.
  std::shared_ptr<const Surface> lifting_mesh;
  std::string trailing_edge;
  bool closed = false;    ///< a closed body (implied by the closed generators)
  bool is_rotor() const { return generator == Generator::Rotor; }
};

/// A load group that sums other groups ([[loads.sum]]).
struct GroupSum {
  std::string name;
  std::vector<std::string> groups;
};

/// [trim]: the collective of some rotors adjusted until a rotor group's averaged CT reaches a target.
struct TrimSpec {
  double target_ct = 0;
  std::string group;                ///< the rotor group whose CT is trimmed
  std::vector<size_t> surfaces;     ///< the rotor surfaces whose collective_deg moves (indices)
  double tolerance = 5e-3;          ///< |CT − target| / |target|
  int max_iterations = 8;
};

struct CaseSpec {
  std::filesystem::path file;
  std::string name;                      ///< simulation.name (default: file stem)
  SimulationType type = SimulationType::Steady;
  std::optional<int> steps;              ///< simulation.steps (unsteady)
  std::optional<double> revolutions;     ///< simulation.revolutions (rotor cases)
  std::optional<double> dt;              ///< simulation.dt (default for rotors: dpsi/Ω)
  std::optional<int> average_steps;      ///< simulation.average_steps
  std::optional<double> average_revolutions;  ///< simulation.average_revolutions
  std::optional<double> max_memory;      ///< simulation.max_memory (bytes; default: what the machine has free)

  Vec3 freestream = Vec3(1, 0, 0);       ///< freestream.velocity (default [1,0,0]; [0,0,0] with rotors)
  bool freestream_given = false;
  bool freestream_from_ratios = false;   ///< from freestream.advance_ratio / climb_ratio (the first rotor's ΩR)
  double density = 1.0;                  ///< freestream.density
  std::optional<double> kinematic_viscosity;  ///< freestream.kinematic_viscosity (needed by core growth)

  std::optional<double> ref_velocity;    ///< default |freestream.velocity|
  std::optional<double> ref_area;        ///< default: total area of the surfaces (rotors: the disc)
  std::optional<double> ref_length;      ///< default: chord of the first surface
  Vec3 ref_point = Vec3::Zero();

  LatticePlacement lattice = LatticePlacement::QuarterChord;
  EvaluatorKind evaluator = EvaluatorKind::Auto;  ///< solver.evaluator
  double fmm_tolerance = 1e-6;           ///< solver.fmm.tolerance (relative L2 vs direct)
  std::optional<double> fmm_wake_tolerance;  ///< solver.fmm.wake_tolerance (default: fmm_tolerance)
  std::optional<int> fmm_order;          ///< solver.fmm.order (default: from the tolerance)
  std::optional<double> fmm_theta;       ///< solver.fmm.theta
  std::optional<int> fmm_leaf_size;      ///< solver.fmm.leaf_size
  std::optional<double> fmm_core_fraction;  ///< solver.fmm.core_fraction
  std::optional<double> fmm_segment_split;  ///< solver.fmm.segment_split
  int fmm_verify_every = 50;             ///< solver.fmm.verify_every (0: never)
  LinearSolverKind linear = LinearSolverKind::Lu;  ///< solver.linear
  std::optional<double> gmres_tolerance; ///< solver.gmres.tolerance (default 1e-8; fmm matvec: max(1e-8, fmm tolerance))
  int gmres_restart = 60;                ///< solver.gmres.restart
  int gmres_max_iterations = 1000;       ///< solver.gmres.max_iterations
  GmresMatvec gmres_matvec = GmresMatvec::Dense;  ///< solver.gmres.matvec
  GmresPreconditioner gmres_preconditioner = GmresPreconditioner::NearField;  ///< solver.gmres.preconditioner
  double gmres_near_radius = 3.0;        ///< solver.gmres.near_radius (mean panel sizes)
  ViscousOptions viscous;                ///< [solver.viscous] (surfaces with viscous_correction)
  /// [ground] and [symmetry]: the image planes, the ground first (for [symmetry] the normal's side
  /// is set from the surfaces by build_configuration), each with the line of its table and the key
  /// its errors name.
  struct ImageSpec {
    ImagePlane plane;
    int line = 0;
    std::string key;
  };
  std::vector<ImageSpec> images;
  SegmentKernel kernel;                  ///< solver.core_model, solver.vatistas_n
  double core_radius = 0.0;              ///< solver.core_radius (length)
  std::optional<double> wake_core_radius;  ///< solver.wake_core_radius (default core_radius)
  CoreGrowth core_growth = CoreGrowth::None;  ///< solver.core_growth (wake cores, unsteady)
  double core_growth_factor = 1.0;       ///< solver.core_growth_factor: eddy-viscosity factor δ
  Convection convection = Convection::PredictorCorrector;  ///< solver.convection

  std::optional<double> wake_length;     ///< wake.length (steady prescribed wake)
  bool root_vortex = true;               ///< wake.root_vortex
  int wake_start_step = 0;               ///< wake.start_step
  int wake_max_rows = 0;                 ///< wake.max_rows (0: keep all)
  double wake_max_distance = 0;          ///< wake.max_distance (0: off)
  int wake_coarsen_after = 0;            ///< wake.coarsen_after (0: never)

  bool vtk = true;                       ///< output.vtk
  int vtk_every = 1;                     ///< output.every
  VtkEncoding vtk_encoding = VtkEncoding::Binary;  ///< output.vtk_format
  bool tecplot = false;                  ///< output.tecplot
  bool hdf5 = false;                     ///< output.hdf5 (results.h5)
  int checkpoint_every = 0;              ///< output.checkpoint_every (steps; 0: none)
  /// The case file's tables with the --set overrides applied, as TOML text: what a checkpoint
  /// records of its case, so that a restart against a changed case is refused (case_differences).
  std::string effective_toml;
  Points probes;                         ///< output.probes, resolved to points (3×M; empty: none)
  bool probes_average = false;           ///< output.probes_average: probes.csv holds the window's mean

  std::optional<TrimSpec> trim;          ///< [trim]
  std::vector<std::string> total_excludes;  ///< loads.exclude_from_total: groups the totals leave out
  std::vector<GroupSum> group_sums;      ///< [[loads.sum]], after the surfaces' groups
  ForceMethod force_method = ForceMethod::Pressure;  ///< loads.force
  bool hub_moments = false;              ///< loads.hub_moments: rotor groups' moments about their hubs too
  std::vector<FrameSpec> frames;         ///< [[frame]], each after its parent
  std::vector<SurfaceSpec> surfaces;

  /// The frame named `name`, or null.
  const FrameSpec* frame(const std::string& name) const;
  /// The frames from the outermost down to `name` ("" : none).
  std::vector<const FrameSpec*> frame_path(const std::string& name) const;

  /// The tolerance of the wake-node velocities (wake convection): wake_tolerance, else tolerance.
  double wake_tolerance() const { return fmm_wake_tolerance.value_or(fmm_tolerance); }
  /// d(rc²)/dt of the wake cores (core_growth_rate() of ν and δ with "diffusion", else 0).
  double wake_core_growth_rate() const {
    return core_growth == CoreGrowth::Diffusion && kinematic_viscosity ? core_growth_rate(*kinematic_viscosity, core_growth_factor)
                                                              : 0.0;
  }

  bool has_rotor() const {
    for (const auto& s : surfaces)
      if (s.is_rotor()) return true;
    return false;
  }
};

/// The keys whose values differ between two effective_toml texts, each as "key (was A, now B)"
/// ("not given" for a key only one has), in key order.
std::vector<std::string> case_differences(const std::string& before, const std::string& now);

/// Reads and validates a case. `overrides` are "dotted.key=value" strings from --set, applied to
/// the parsed TOML before validation (value parsed as TOML, else taken as a string).
CaseSpec read_case(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});

/// Levenshtein distance, used for "did you mean" suggestions.
size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace fastwake
