#include "solvers/configuration.hpp"

#include <algorithm>
#include <cmath>

#include "fmm/fmm.hpp"

namespace fastwake {

const RotorGroup* Configuration::rotor(const std::string& group) const {
  const RotorGroup* found = nullptr;
  for (const auto& r : rotors)
    if (r.name == group) found = &r;
  return found;
}

namespace {

Surface closed_surface(const SurfaceSpec& s) {
  if (s.generator == Generator::Sphere) return make_sphere(s.sphere, s.name, s.group);
  if (s.generator == Generator::Fuselage) return make_fuselage(s.fuselage, s.name, s.group);
  return make_closed_surface(s.imported, s.name, s.group);
}

RotorGroup rotor_group(const SurfaceSpec& s) {
  const double deg = kPi / 180.0;
  const RotorSpec& r = s.rotor;
  RotorGroup g;
  g.name = s.group;
  g.omega = r.omega;
  g.radius = r.params.radius;
  g.counter_clockwise = r.params.counter_clockwise;
  g.hub.origin = r.hub_origin;
  g.hub.orientation = euler312(r.hub_orientation_deg.x() * deg, r.hub_orientation_deg.y() * deg,
                               r.hub_orientation_deg.z() * deg);
  g.hub.omega_body = Vec3(0, 0, (r.params.counter_clockwise ? 1.0 : -1.0) * r.omega);
  g.hub.slow_start_steps = r.slow_start_steps;
  return g;
}

const SurfaceSpec* first_rotor(const CaseSpec& c) {
  for (const auto& s : c.surfaces)
    if (s.is_rotor()) return &s;
  return nullptr;
}

}  // namespace

Configuration build_configuration(const CaseSpec& c) {
  Configuration cfg;
  for (const SurfaceSpec& s : c.surfaces) {
    if (std::find(cfg.groups.begin(), cfg.groups.end(), s.group) == cfg.groups.end()) cfg.groups.push_back(s.group);
    if (!s.is_rotor()) {
      cfg.surfaces.push_back(s.closed ? closed_surface(s) : make_flat_plate(s.plate, s.name, s.group));
      cfg.frames.emplace_back();
      continue;
    }
    const RotorGroup g = rotor_group(s);
    for (Surface& b : make_rotor(s.rotor.params, s.name, s.group)) {
      cfg.surfaces.push_back(std::move(b));
      cfg.frames.push_back({g.hub});
    }
    cfg.rotors.push_back(g);
  }
  return cfg;
}

ReferenceValues resolve_reference(const CaseSpec& c, const std::vector<Surface>& surfaces) {
  ReferenceValues ref;
  ref.density = c.density;
  ref.point = c.ref_point;
  if (const SurfaceSpec* rotor = first_rotor(c)) {
    const double R = rotor->rotor.params.radius;
    ref.velocity = c.ref_velocity.value_or(rotor->rotor.omega * R);
    ref.area = c.ref_area.value_or(kPi * R * R);
    ref.length = c.ref_length.value_or(R);
    return ref;
  }
  ref.velocity = c.ref_velocity.value_or(c.freestream.norm());
  if (c.ref_area) {
    ref.area = *c.ref_area;
  } else {
    double a = 0;
    for (const Surface& s : surfaces) a += panel_geometry(s.mesh.nodes, s.mesh.panels).areas.sum();
    ref.area = a;
  }
  ref.length = c.ref_length.value_or(surfaces.empty() ? 1.0 : surfaces.front().chord);
  return ref;
}

TimeSettings resolve_time(const CaseSpec& c) {
  TimeSettings t;
  if (c.type == SimulationType::Steady) return t;
  if (const SurfaceSpec* rotor = first_rotor(c)) {
    t.steps_per_rev = 360.0 / rotor->rotor.dpsi_deg;
    t.dt = c.dt.value_or(rotor->rotor.dpsi_deg * kPi / 180.0 / rotor->rotor.omega);
    // With an explicit dt the azimuth step follows from it.
    if (c.dt) t.steps_per_rev = 2.0 * kPi / (rotor->rotor.omega * *c.dt);
    t.steps = c.steps ? *c.steps : static_cast<int>(std::lround(*c.revolutions * t.steps_per_rev));
    const double avg_rev = c.average_revolutions.value_or(2.0);
    t.window = c.average_steps ? *c.average_steps : static_cast<int>(std::lround(avg_rev * t.steps_per_rev));
  } else {
    t.dt = *c.dt;
    t.steps = *c.steps;
    t.window = c.average_steps ? *c.average_steps : std::max(1, (t.steps + 1) / 10);
  }
  t.window = std::clamp(t.window, 1, t.steps + 1);
  return t;
}

double resolve_wake_length(const CaseSpec& c, const std::vector<Surface>& surfaces, const ReferenceValues& ref) {
  if (c.wake_length) return *c.wake_length;
  // 30 chords, or 30 times the configuration's size if that is larger: a wake short compared
  // with the span is no stand-in for a horseshoe wake.
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const Surface& s : surfaces) {
    lo = lo.cwiseMin(s.mesh.nodes.rowwise().minCoeff());
    hi = hi.cwiseMax(s.mesh.nodes.rowwise().maxCoeff());
  }
  const double extent = surfaces.empty() ? 0.0 : (hi - lo).norm();
  return 30.0 * std::max(ref.length, extent);
}

LinearOptions resolved_linear(const CaseSpec& c) {
  LinearOptions l;
  l.kind = c.linear;
  l.gmres.matvec = c.gmres_matvec;
  // The fast product is only as accurate as the evaluator: ask no more of GMRES than that.
  l.gmres.tolerance = c.gmres_tolerance.value_or(
      l.gmres.matvec == GmresMatvec::Fast && c.evaluator != EvaluatorKind::Direct ? std::max(1e-8, c.fmm_tolerance)
                                                                                  : 1e-8);
  l.gmres.restart = c.gmres_restart;
  l.gmres.max_iterations = c.gmres_max_iterations;
  l.gmres.preconditioner = c.gmres_preconditioner;
  l.gmres.near_radius = c.gmres_near_radius;
  return l;
}

GmresOptions resolved_gmres(const CaseSpec& c) { return resolved_linear(c).gmres; }

TreecodeOptions tree_options(const CaseSpec& c) {
  TreecodeOptions t;
  t.tolerance = c.fmm_tolerance;
  if (c.fmm_order) t.order = *c.fmm_order;
  if (c.fmm_theta) t.theta = *c.fmm_theta;
  if (c.fmm_leaf_size) t.leaf_size = *c.fmm_leaf_size;
  if (c.fmm_core_fraction) t.core_fraction = *c.fmm_core_fraction;
  if (c.fmm_segment_split) t.segment_split = *c.fmm_segment_split;
  return t;
}

ResolvedTree resolved_tree(EvaluatorKind kind, const TreecodeOptions& o) {
  if (kind == EvaluatorKind::Treecode) {
    const TreecodeParameters p = treecode_parameters(o);
    return {p.order, p.theta, p.leaf_size, p.core_epsilon};
  }
  const FmmParameters p = fmm_parameters(o);
  return {p.order, p.theta, p.leaf_size, p.core_epsilon};
}

UnsteadyOptions unsteady_options(const CaseSpec& c, const TimeSettings& ts) {
  UnsteadyOptions o;
  o.placement = c.lattice;
  o.kernel = c.kernel;
  o.rc_bound = c.core_radius;
  o.rc_wake = c.wake_core_radius.value_or(c.core_radius);
  o.core_growth = c.wake_core_growth_rate();
  o.evaluator = c.evaluator;
  o.tree = tree_options(c);
  o.wake_tolerance = c.fmm_wake_tolerance.value_or(0.0);
  o.verify_every = c.fmm_verify_every;
  o.convection = c.convection;
  o.dt = ts.dt;
  o.root_vortex = c.root_vortex;
  o.wake_start_step = c.wake_start_step;
  o.max_wake_rows = c.wake_max_rows;
  o.coarsen_after = c.wake_coarsen_after;
  o.linear = resolved_linear(c);
  return o;
}

std::vector<FrameChain> frame_chains(const Configuration& cfg) {
  std::vector<FrameChain> out;
  for (const auto& f : cfg.frames) out.push_back(FrameChain{f});
  return out;
}

SteadyOptions steady_options(const CaseSpec& c, const Configuration& cfg, const ReferenceValues& ref) {
  SteadyOptions o;
  o.placement = c.lattice;
  o.kernel = c.kernel;
  o.core_radius = c.core_radius;
  o.evaluator = c.evaluator;
  o.tree = tree_options(c);
  o.wake_length = resolve_wake_length(c, cfg.surfaces, ref);
  o.linear = resolved_linear(c);
  return o;
}

}  // namespace fastwake
