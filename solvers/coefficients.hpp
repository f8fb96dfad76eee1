#pragma once
// The coefficients of a solver state, in one place: the case's body axes, the wind axes (lift,
// drag, side force), rotor thrust and torque coefficients, and their average over a window.
//   wind axes: drag along V∞ (x without a free stream), lift = normalise(drag × ŷ) (z when V∞ is
//              along y), side = lift × drag;
//   rotors:    CT = T / (ρ π Ω² R⁴), CQ = Q / (ρ π Ω² R⁵), T along the hub's z axis, Q the torque
//              the drive supplies (moments about the hub).
#include <cmath>
#include <string>
#include <vector>

#include "core/kinematics.hpp"
#include "core/loads.hpp"
#include "core/surface.hpp"
#include "core/vortex_system.hpp"
#include "core/wake.hpp"
#include "solvers/configuration.hpp"

namespace fastwake {

class Checkpoint;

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
  double CT = 0, CQ = 0;           ///< CQ: induced (and profile, with a section polar)
  double CQ_profile = 0;           ///< the profile part of CQ (rotors with a section polar; else 0)
  /// Rotors: the advance ratio μ = |V_rel − (V_rel·â)â| / ΩR and the climb inflow ratio
  /// λ_c = −V_rel·â / ΩR of the air's velocity relative to the hub, V_rel = V∞ − V_hub (â the hub
  /// axis; λ_c > 0 in climb). Constant for the constant motions of the case's frames.
  double mu = 0, lambda_c = 0;
  bool hub = false;                ///< CM_hub set (rotor groups with loads.hub_moments)
  Vec3 CM_hub = Vec3::Zero();      ///< moment about the hub centre, case axes, on q S_ref l_ref
};

/// The spanwise strips of a rotor blade (a structured surface in hub axes), root to tip: per strip
/// its inner and outer radius r0, r1 (of the strip's spanwise edges' mid-chord points, along the
/// blade's span direction in the hub plane, so that a precone β gives r cos β) and its area.
struct BladeStrip {
  double r0 = 0, r1 = 0, area = 0;
  double r() const { return 0.5 * (r0 + r1); }
  double dr() const { return std::abs(r1 - r0); }
  double chord() const { return area / dr(); }
  /// Section lift coefficient of a strip carrying `thrust`: (T/Δr) / (½ρ(Ωr)²c).
  double cl(double thrust, double rho, double omega) const {
    return thrust / dr() / (0.5 * rho * omega * omega * r() * r() * chord());
  }
};
struct BladeStrips {
  Vec3 span_axis = Vec3::UnitX();  ///< hub axes, in the hub plane
  std::vector<BladeStrip> strips;
};
BladeStrips blade_strips(const Surface& blade);

/// Figure of merit FM = CT^1.5 / (√2 CQ) of a rotor group (CP = CQ), NaN where CT or CQ is not positive.
double figure_of_merit(const GroupCoefficients& g);

Vec3 drag_direction(const Vec3& freestream);
Vec3 lift_direction(const Vec3& freestream);
AeroCoefficients wind_axes(const Coefficients& c, const Vec3& freestream);

/// What the coefficients and the writers read from a solver state, whichever solver produced it
/// (pointers into the solver, valid until its next step).
struct Snapshot {
  const std::vector<Surface>* surfaces = nullptr;
  std::vector<const Lattice*> lattices;
  std::vector<const WakeStrip*> wakes;
  std::vector<Eigen::VectorXd> G;           ///< bound, per surface
  std::vector<Eigen::VectorXd> wake_gamma;  ///< per surface
  const PanelLoads* panels = nullptr;
  std::vector<int> offset;                  ///< per surface: first bound ring in `panels`
  std::vector<Pose> poses;                  ///< per surface (identity for steady)
  const CoreRadii* cores = nullptr;         ///< unsteady cases with growing wake cores, else null
  bool empty() const { return surfaces == nullptr; }
};

/// Coefficients of one state: total, per group, and CT/CQ of rotor groups.
struct StepCoefficients {
  AeroCoefficients total;
  std::vector<GroupCoefficients> groups;
};

StepCoefficients step_coefficients(const Snapshot& st, const Configuration& cfg, const ReferenceValues& ref,
                                   const Vec3& freestream);
/// Per surface: its name and coefficients (moments about the reference point).
std::vector<std::pair<std::string, AeroCoefficients>> surface_coefficients(const Snapshot& st,
                                                                          const ReferenceValues& ref,
                                                                          const Vec3& freestream);

/// Running mean of step coefficients over the averaging window.
class CoefficientAverage {
 public:
  void add(const StepCoefficients& k);
  /// The mean of the steps added (zero before the first).
  StepCoefficients mean() const;
  int count() const { return n_; }
  /// Checkpoints (solvers/checkpoint.hpp): the sums so far, and back.
  void save(Checkpoint& c) const;
  void restore(const Checkpoint& c);

 private:
  int n_ = 0;
  StepCoefficients sum_;
};

}  // namespace fastwake
