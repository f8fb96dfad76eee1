#pragma once
// The viscous correction of a vortex lattice: each spanwise strip of a blade or wing is matched to
// its airfoil section polar by an angle-of-attack correction of its boundary condition (the
// "non-linear vortex lattice" or α-correction method: Tseng & Lan, NASA TP-2828, 1988; van Dam,
// Prog. Aerosp. Sci. 38, 2002; docs/theory.md, "Viscous correction").
//
// Strip j (the chordwise column j of a structured surface) carries the bound circulation Γ_j of
// its trailing-edge ring. With V_j its kinematic onset speed in the section plane (free stream
// minus the motion of its control points, spanwise component removed; no induced part) and c_j its
// chord, the lattice's section lift coefficient is cl_L = 2Γ_j/(V_j c_j) (positive along the
// panels' normals). A strip at correction Δα_j sees the onset through normals turned nose-up by
// Δα_j, n' = n + Δα_j t (t the chordwise tangent from leading to trailing edge), so its boundary
// condition gains −Δα_j (V_kin·t) on the right-hand side. Its effective angle of attack is the one
// a thin section on the lattice's own lift slope 2π would need for cl_L, less the correction:
//   α_j = cl_L/(2π) + α_L0 − Δα_j          (α_L0: the mean line's thin-airfoil zero-lift angle),
// and one update sets Δα_j += ω (cl_polar(α_j) − cl_L)/(2π). At the fixed point every strip's
// lattice cl is the polar's cl at the strip's effective angle (induced angle included).
// A thin-airfoil polar (cl = 2π(α − α_L0)) leaves Δα = 0 and the lattice's bits.
#include <memory>
#include <vector>

#include "core/polar.hpp"
#include "core/surface.hpp"

namespace fastwake {

/// The iteration of the correction per circulation solve (case keys solver.viscous_*).
struct ViscousOptions {
  double tolerance = 1e-4;  ///< largest |cl_polar − cl_L| over the strips accepted as converged
  int max_iterations = 50;  ///< corrections per solve (steady: in all; unsteady: per time step)
  double relaxation = 1.0;  ///< ω of the update
};

/// Where a correction is limited: |Δα| ≤ 0.35 rad (20°), so that a strip stalled beyond the
/// polar's table cannot run away (reported in summary.json as the largest |Δα|).
inline constexpr double kMaxDeltaAlpha = 0.35;

/// The geometry of the spanwise strips of a structured lifting surface, in its mesh's axes: strip
/// j is the chordwise column j of panels.
struct StripGeometry {
  double chord = 0;      ///< leading edge to trailing edge, mid-strip
  double area = 0;       ///< of its panels
  double lift_sign = 1;  ///< +1 when a positive bound circulation lifts along the panels' normals
  Vec3 quarter_chord = Vec3::Zero();  ///< the mid-strip quarter-chord point
  Vec3 span = Vec3::UnitY();          ///< unit vector along the strip's leading edge (j → j + 1)
};
/// The strips of a surface with a structured grid (empty without one).
std::vector<StripGeometry> strip_geometry(const Surface& s);
/// A strip's section lift coefficient cl = lift_sign·2Γ/(V c), Γ its trailing-edge ring's
/// circulation and V the onset speed in the section plane (0 when V is 0).
double strip_cl(const StripGeometry& g, double gamma, double V);

/// One strip of a corrected surface.
struct SectionStrip {
  int surface = 0;       ///< index into the surfaces
  int first_ring = 0;    ///< global bound index of the strip's leading-edge ring
  int stride = 0;        ///< global index of chordwise ring i: first_ring + i·stride
  int rings = 0;         ///< chordwise rings
  StripGeometry geometry;  ///< in the surface's own axes
  double delta_alpha = 0;  ///< rad
  double alpha = 0, cl_lattice = 0, cl_polar = 0;  ///< of the last update (α in rad)
  double reynolds = 0;   ///< V c / ν of the last update (0 without a viscosity)
};

/// What the correction did over a run (summary.json "viscous_correction").
struct ViscousStats {
  long solves = 0;          ///< circulation solves with the correction
  long iterations = 0;      ///< corrections in all
  int last_iterations = 0;  ///< corrections of the last solve
  long unconverged = 0;     ///< solves that ended at max_iterations
  double residual = 0;      ///< largest |cl_polar − cl_L| after the last solve
  double max_delta_alpha = 0;  ///< largest |Δα| of the last solve, rad
};

class ViscousCorrection {
 public:
  ViscousCorrection() = default;
  /// The strips of every lifting surface with viscous_correction and a structured grid;
  /// `lattices` in the surfaces' own (body) axes, `offsets` the global bound index of each
  /// surface's first ring. Throws std::invalid_argument for a corrected surface without a grid or polar.
  ViscousCorrection(const std::vector<Surface>& surfaces, const std::vector<Lattice>& lattices,
                    const std::vector<int>& offsets, const ViscousOptions& options);
  bool active() const { return !strips_.empty(); }
  const ViscousOptions& options() const { return opt_; }
  /// Chordwise unit tangents (leading → trailing edge, normal to the panel) of every bound ring, in
  /// the lattices' axes (zero for rings of uncorrected surfaces); rotate them as the normals.
  const Points& tangents() const { return tangents_; }
  /// rhs(i) −= Δα(strip of ring i) · (onset_i · t_i): onset = V∞ − V_cp at the control points and
  /// t the tangents, both in the case axes.
  void correct_rhs(const Points& onset, const Points& tangents, Eigen::VectorXd& rhs) const;
  /// Computes every strip's cl_L, α and cl_polar from the bound circulations G (global bound
  /// order, at least up to the last corrected ring), the onset, tangents and normals (case
  /// axes). Returns the largest |cl_polar − cl_L|. If it is above the tolerance, updates Δα.
  double update(const Eigen::VectorXd& G, const Points& onset, const Points& tangents, const Points& normals);
  const std::vector<SectionStrip>& strips() const { return strips_; }
  /// Records one solve of `iterations` corrections ending at `residual` (for stats()).
  void record(int iterations, double residual);
  const ViscousStats& stats() const { return stats_; }
  /// Every strip's Δα, α, cl_L, cl_polar and Re, strip after strip (a checkpoint's state).
  std::vector<double> state() const;
  /// Restores state() and the stats; throws std::invalid_argument for another number of strips.
  void set_state(const std::vector<double>& strips, const ViscousStats& stats);

 private:
  std::vector<SectionStrip> strips_;
  std::vector<const Polar*> polar_;  ///< per strip
  std::vector<double> zero_lift_;    ///< per strip, rad
  std::vector<double> viscosity_;    ///< per strip: the surface's kinematic viscosity (Reynolds number)
  Points tangents_;
  ViscousOptions opt_;
  ViscousStats stats_;
};

/// Solves, corrects and solves again until the strips are on their polars: `solve(rhs)` solves the
/// circulations for a right-hand side and `state()` returns (G, onset, tangents, normals) of the
/// current solution's geometry; `rhs` is the uncorrected right-hand side. Records the solve.
template <class Solve, class Refresh>
void solve_with_correction(ViscousCorrection& vc, const Eigen::VectorXd& rhs, const Points& onset,
                           const Points& tangents, const Points& normals, Solve&& solve, Refresh&& circulations) {
  Eigen::VectorXd corrected = rhs;
  vc.correct_rhs(onset, tangents, corrected);
  solve(corrected);
  if (!vc.active()) return;
  int it = 0;
  double r = vc.update(circulations(), onset, tangents, normals);
  while (r > vc.options().tolerance && it < vc.options().max_iterations) {
    ++it;
    corrected = rhs;
    vc.correct_rhs(onset, tangents, corrected);
    solve(corrected);
    r = vc.update(circulations(), onset, tangents, normals);
  }
  vc.record(it, r);
}

}  // namespace fastwake
