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

const GroupSum* Configuration::sum(const std::string& group) const {
  for (const auto& g : sums)
    if (g.name == group) return &g;
  return nullptr;
}

bool Configuration::rotor_sum(const std::string& group) const {
  const GroupSum* g = sum(group);
  if (!g) return false;
  const RotorGroup* first = rotor(g->groups.front());
  for (const std::string& m : g->groups) {
    const RotorGroup* r = rotor(m);
    if (!r || !first || r->radius != first->radius || r->omega != first->omega) return false;
  }
  return true;
}

bool Configuration::in_total(const std::string& group) const {
  return !sum(group) && std::find(excluded.begin(), excluded.end(), group) == excluded.end();
}

namespace {

Surface closed_surface(const SurfaceSpec& s) {
  if (s.generator == Generator::Sphere) return make_sphere(s.sphere, s.name, s.group);
  if (s.generator == Generator::Fuselage) return make_fuselage(s.fuselage, s.name, s.group);
  return make_closed_surface(s.imported, s.name, s.group);
}

constexpr double kDeg = kPi / 180.0;

FrameMotion frame_motion(const FrameSpec& f) {
  FrameMotion m;
  m.origin = f.origin;
  m.orientation = euler312(f.orientation_deg.x() * kDeg, f.orientation_deg.y() * kDeg, f.orientation_deg.z() * kDeg);
  m.velocity = f.velocity;
  m.omega_body = f.omega;
  m.slow_start_steps = f.slow_start_steps;
  return m;
}

/// The hub frame of a rotor in its parent (its `frame`, or the case axes).
FrameMotion hub_motion(const SurfaceSpec& s) {
  const RotorSpec& r = s.rotor;
  FrameMotion hub;
  hub.origin = r.hub_origin;
  hub.orientation = euler312(r.hub_orientation_deg.x() * kDeg, r.hub_orientation_deg.y() * kDeg,
                             r.hub_orientation_deg.z() * kDeg);
  hub.omega_body = Vec3(0, 0, (r.params.counter_clockwise ? 1.0 : -1.0) * r.omega);
  hub.slow_start_steps = r.slow_start_steps;
  return hub;
}

/// The mirror image M F M of a frame, M a reflection in the axes F is placed in. A reflected
/// rotation turns the other way about the reflected axis: ω' = −M ω (in the frame's own axes).
FrameMotion mirrored(FrameMotion f, const Mat3& m) {
  f.origin = m * f.origin;
  f.orientation = m * f.orientation * m;
  f.velocity = m * f.velocity;
  f.omega_body = -(m * f.omega_body);
  return f;
}

/// Fixed frames folded into the frame below them: the same motion in fewer frames, so that a rotor
/// placed through fixed frames has the hub frame (bit for bit) of one placed by its hub keys alone.
std::vector<FrameMotion> folded(const std::vector<FrameMotion>& chain) {
  std::vector<FrameMotion> out;
  for (size_t i = 0; i < chain.size(); ++i) {
    FrameMotion f = chain[i];
    if (!out.empty() && out.back().velocity.isZero(0) && out.back().omega_body.isZero(0)) {
      const FrameMotion p = out.back();
      out.pop_back();
      f.origin = p.origin + p.orientation * f.origin;
      f.orientation = p.orientation * f.orientation;
      f.velocity = p.orientation * f.velocity;
    }
    out.push_back(f);
  }
  return out;
}

/// The frame chain of a surface, outermost first: its frame's path, then (rotors) the hub; a mirror
/// image has every frame below its mirror frame reflected, the hub as M·C·M_b with M_b the
/// reflection of the blade's y axis that turns a ccw blade into a cw one (core/generators.cpp).
std::vector<FrameMotion> surface_chain(const CaseSpec& c, const SurfaceSpec& s) {
  std::vector<FrameMotion> chain;
  size_t first_mirrored = 0;
  for (const FrameSpec* f : c.frame_path(s.frame)) {
    chain.push_back(frame_motion(*f));
    if (s.mirror && f->name == s.mirror->frame) first_mirrored = chain.size();
  }
  if (s.is_rotor()) chain.push_back(hub_motion(s));
  if (s.mirror) {
    const Mat3 m = s.mirror->reflection();
    for (size_t i = first_mirrored; i < chain.size(); ++i) {
      const FrameMotion original = chain[i];
      chain[i] = mirrored(original, m);
      if (s.is_rotor() && i + 1 == chain.size()) {
        // The hub: its blades are already the mirror images in hub axes (cw for ccw), spinning
        // the other way (hub_motion of the mirror's own rotation).
        const Mat3 blade_y = Vec3(1, -1, 1).asDiagonal();
        chain[i].orientation = m * original.orientation * blade_y;
        chain[i].omega_body = original.omega_body;
      }
    }
  }
  return folded(chain);
}

RotorGroup rotor_group(const SurfaceSpec& s, const FrameMotion& hub) {
  RotorGroup g;
  g.name = s.group;
  g.omega = s.rotor.omega;
  g.radius = s.rotor.params.radius;
  g.counter_clockwise = s.rotor.params.counter_clockwise;
  g.hub = hub;
  g.polar = s.section.polar;
  return g;
}

const SurfaceSpec* first_rotor(const CaseSpec& c) {
  for (const auto& s : c.surfaces)
    if (s.is_rotor()) return &s;
  return nullptr;
}

/// The lowest and highest signed distance from `plane` that a surface reaches at step 0: every node
/// at its place in the case axes, a rotor blade's at every azimuth of its hub (its nodes turn about
/// the hub's z axis; the frames above the hub are taken at t = 0).
std::pair<double, double> distance_range(const Surface& s, const std::vector<FrameMotion>& chain, bool spins,
                                         const ImagePlane& plane) {
  Pose p;
  for (const FrameMotion& f : chain) p = p.compose(f.pose(0, 1.0));
  const Vec3 n_hub = p.R.transpose() * plane.normal;
  const double in_plane = std::hypot(n_hub.x(), n_hub.y()), base = plane.distance(p.origin);
  double lo = INFINITY, hi = -INFINITY;
  for (Eigen::Index k = 0; k < s.mesh.nodes.cols(); ++k) {
    const Vec3 x = s.mesh.nodes.col(k);
    double a = plane.distance(p.point(x)), b = a;
    if (spins) {  // min and max over the azimuth of n_hub · Rz(ψ) x
      const double rho = std::hypot(x.x(), x.y());
      a = base + n_hub.z() * x.z() - in_plane * rho;
      b = base + n_hub.z() * x.z() + in_plane * rho;
    }
    lo = std::min(lo, a);
    hi = std::max(hi, b);
  }
  return {lo, hi};
}

/// One of the case's image planes, checked against the placed surfaces: a ground must have every surface
/// strictly on its normal's side; a symmetry plane every surface on one side (touching allowed: a
/// half wing's root), its normal turned towards them.
ImagePlane placed_image_plane(const CaseSpec::ImageSpec& image, const CaseSpec& c, const Configuration& cfg) {
  ImagePlane plane = image.plane;
  // (A table made by --set has no line of its own.)
  std::string at = c.file.string();
  if (image.line > 0) at.append(1, ':').append(std::to_string(image.line));
  at += ": key '" + image.key + "': ";
  double lo = INFINITY, hi = -INFINITY, size = 0;
  std::string lowest, highest;
  for (size_t i = 0; i < cfg.surfaces.size(); ++i) {
    const Surface& s = cfg.surfaces[i];
    // A surface whose own frame spins about its z axis (a rotor's hub) sweeps every azimuth.
    const Vec3 w = cfg.frames[i].empty() ? Vec3::Zero() : cfg.frames[i].back().omega_body;
    const bool spins = w.z() != 0 && w.x() == 0 && w.y() == 0;
    const auto [a, b] = distance_range(s, cfg.frames[i], spins, plane);
    if (a < lo) lowest = s.name;
    if (b > hi) highest = s.name;
    lo = std::min(lo, a);
    hi = std::max(hi, b);
    size = std::max(size, s.chord);
  }
  const double touch = 1e-9 * std::max(1.0, size);
  if (!plane.symmetry) {
    if (!(lo > touch))
      throw InputError(at + "surface '" + lowest + "' reaches the ground plane (its lowest point is " + std::to_string(-lo) +
                       " below it); every surface must lie above the ground, on the side its normal points to");
    return plane;
  }
  if (lo >= -touch) return plane;
  if (hi <= touch) {
    plane.normal = -plane.normal;
    return plane;
  }
  throw InputError(at + "the surfaces lie on both sides of the symmetry plane ('" + lowest + "' reaches " + std::to_string(-lo) +
                   " below it, '" + highest + "' " + std::to_string(hi) + " above); model one half of the configuration");
}

}  // namespace

Configuration build_configuration(const CaseSpec& c) {
  Configuration cfg;
  for (const SurfaceSpec& s : c.surfaces) {
    if (std::find(cfg.groups.begin(), cfg.groups.end(), s.group) == cfg.groups.end()) cfg.groups.push_back(s.group);
    std::vector<FrameMotion> chain = surface_chain(c, s);
    if (!s.is_rotor()) {
      cfg.surfaces.push_back(s.closed         ? closed_surface(s)
                             : s.lifting_mesh ? *s.lifting_mesh
                                              : make_flat_plate(s.plate, s.name, s.group));
      cfg.surfaces.back().polar = s.section.polar;
      cfg.surfaces.back().viscous_correction = s.section.viscous_correction;
      cfg.surfaces.back().kinematic_viscosity = c.kinematic_viscosity.value_or(0.0);
      if (c.type == SimulationType::Steady && !chain.empty()) {
        // Steady cases have fixed frames only (read_case): the surface is placed once.
        Pose p;
        for (const FrameMotion& f : chain) p = p.compose(f.pose(0, 1.0));
        Points& x = cfg.surfaces.back().mesh.nodes;
        x = (p.R * x).colwise() + p.origin;
        chain.clear();
      }
      cfg.frames.push_back(chain);
      continue;
    }
    const RotorGroup g = rotor_group(s, chain.back());
    for (Surface& b : make_rotor(s.rotor.params, s.name, s.group)) {
      b.polar = s.section.polar;
      b.viscous_correction = s.section.viscous_correction;
      b.kinematic_viscosity = c.kinematic_viscosity.value_or(0.0);
      cfg.surfaces.push_back(std::move(b));
      cfg.frames.push_back(chain);
    }
    cfg.rotors.push_back(g);
  }
  cfg.sums = c.group_sums;
  for (const GroupSum& g : c.group_sums) cfg.groups.push_back(g.name);
  cfg.excluded = c.total_excludes;
  cfg.hub_moments = c.hub_moments;
  for (const CaseSpec::ImageSpec& image : c.images) cfg.images.planes.push_back(placed_image_plane(image, c, cfg));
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
    // Every rotor turns at most its own dpsi_deg per step: dt = min over rotors of dpsi/Ω.
    // Revolutions and steps per revolution count the first rotor's turns.
    double dt_rotors = rotor->rotor.dpsi_deg * kPi / 180.0 / rotor->rotor.omega;
    for (const SurfaceSpec& s : c.surfaces)
      if (s.is_rotor()) dt_rotors = std::min(dt_rotors, s.rotor.dpsi_deg * kPi / 180.0 / s.rotor.omega);
    t.steps_per_rev = 2.0 * kPi / (rotor->rotor.omega * dt_rotors);
    if (dt_rotors == rotor->rotor.dpsi_deg * kPi / 180.0 / rotor->rotor.omega) t.steps_per_rev = 360.0 / rotor->rotor.dpsi_deg;
    t.dt = c.dt.value_or(dt_rotors);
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

UnsteadyOptions unsteady_options(const CaseSpec& c, const TimeSettings& ts, const Configuration* cfg) {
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
  o.max_wake_distance = c.wake_max_distance;
  o.coarsen_after = c.wake_coarsen_after;
  o.linear = resolved_linear(c);
  o.force = c.force_method;
  o.viscous = c.viscous;
  if (cfg) o.images = cfg->images;
  else
    for (const CaseSpec::ImageSpec& image : c.images) o.images.planes.push_back(image.plane);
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
  o.force = c.force_method;
  o.viscous = c.viscous;
  o.images = cfg.images;
  return o;
}

}  // namespace fastwake
