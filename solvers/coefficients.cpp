#include "solvers/coefficients.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/geometry.hpp"
#include "core/sections.hpp"
#include "solvers/checkpoint.hpp"

namespace fastwake {

BladeStrips blade_strips(const Surface& blade) {
  const StructuredGrid g = *blade.grid;
  const Points& x = blade.mesh.nodes;
  const Eigen::VectorXd areas = panel_geometry(x, blade.mesh.panels).areas;
  BladeStrips out;
  const Vec3 root = x.col(g.node(0, 0)), tip = x.col(g.node(0, g.spanwise));
  out.span_axis = Vec3(tip.x() - root.x(), tip.y() - root.y(), 0.0).normalized();
  auto radius = [&](int j) { return (0.5 * (x.col(g.node(0, j)) + x.col(g.node(g.chordwise, j)))).dot(out.span_axis); };
  for (int j = 0; j < g.spanwise; ++j) {
    BladeStrip s{radius(j), radius(j + 1), 0.0};
    for (int i = 0; i < g.chordwise; ++i) s.area += areas(g.panel(i, j));
    out.strips.push_back(s);
  }
  return out;
}

double figure_of_merit(const GroupCoefficients& g) {
  if (!(g.CT > 0) || !(g.CQ > 0)) return std::nan("");
  return std::pow(g.CT, 1.5) / (std::sqrt(2.0) * g.CQ);
}

Vec3 drag_direction(const Vec3& freestream) {
  return freestream.norm() > 0 ? Vec3(freestream.normalized()) : Vec3::UnitX();
}

Vec3 lift_direction(const Vec3& freestream) {
  const Vec3 l = drag_direction(freestream).cross(Vec3::UnitY());
  return l.norm() > 1e-12 ? Vec3(l.normalized()) : Vec3::UnitZ();
}

AeroCoefficients wind_axes(const Coefficients& c, const Vec3& freestream) {
  AeroCoefficients a;
  a.body = c;
  const Vec3 d = drag_direction(freestream), l = lift_direction(freestream);
  a.CD = c.CF.dot(d);
  a.CL = c.CF.dot(l);
  a.CY = c.CF.dot(l.cross(d));
  return a;
}

namespace {

/// Thrust and torque coefficients of a rotor group from its load about the hub.
void rotor_coefficients(const RotorGroup& rotor, const ForceMoment& about_hub, const Vec3& axis,
                        const ReferenceValues& ref, GroupCoefficients& gc) {
  gc.rotor = true;
  const double W = rotor.omega, R = rotor.radius;
  const double thrust = about_hub.force.dot(axis);
  // Torque the drive must supply: the aerodynamic moment about the spin axis, against the rotation.
  const double torque = -about_hub.moment.dot(axis) * (rotor.counter_clockwise ? 1.0 : -1.0);
  gc.CT = thrust / (ref.density * kPi * W * W * std::pow(R, 4));
  gc.CQ = torque / (ref.density * kPi * W * W * std::pow(R, 5));
}

/// Profile drag of one blade (a surface of `rotor` with a structured grid) from its section polar:
/// per spanwise strip the lattice's section lift coefficient cl = (T/Δr)/(½ρ(Ωr)²c), cd at that
/// cl from the polar, and the drag ½ρ(Ωr)²c·cd per unit radius against the blade's motion,
/// integrated exactly over the strip in r (so a uniform cd gives ∫½ρ(Ωr)²c·cd·r dr to rounding).
/// Returns the force and its moments about the reference point and the hub (case axes).
struct ProfileLoad {
  ForceMoment about_ref, about_hub;
};
ProfileLoad blade_profile_drag(const Snapshot& st, size_t s, const RotorGroup& rotor, const ReferenceValues& ref) {
  ProfileLoad out;
  const Surface& surf = (*st.surfaces)[s];
  const StructuredGrid g = *surf.grid;
  const Pose& pose = st.poses[s];
  const Vec3 axis = pose.R * Vec3::UnitZ();
  const double sense = rotor.counter_clockwise ? 1.0 : -1.0, W = rotor.omega, rho = ref.density;
  const BladeStrips blade = blade_strips(surf);
  const Vec3 e_r = blade.span_axis;  // hub axes
  const Vec3 motion = sense * Vec3::UnitZ().cross(e_r);
  for (int j = 0; j < g.spanwise; ++j) {
    const BladeStrip& strip = blade.strips[static_cast<size_t>(j)];
    double thrust = 0;
    for (int i = 0; i < g.chordwise; ++i) thrust += Vec3(st.panels->force.col(st.offset[s] + g.panel(i, j))).dot(axis);
    const double cd = rotor.polar->cd_at_cl(strip.cl(thrust, rho, W), surf.reynolds(W * strip.r(), strip.chord()));
    const double k = 0.5 * rho * W * W * strip.chord() * cd, r0 = strip.r0, r1 = strip.r1;
    const double drag = k * std::abs(r1 * r1 * r1 - r0 * r0 * r0) / 3.0;             // ∫ k r² dr
    const double torque = k * std::abs(r1 * r1 * r1 * r1 - r0 * r0 * r0 * r0) / 4.0;  // ∫ k r³ dr
    if (!(drag > 0)) continue;
    const Vec3 f = -drag * (pose.R * motion);
    const Vec3 at = pose.point((torque / drag) * e_r);  // where the force gives the strip's torque
    out.about_ref.force += f;
    out.about_ref.moment += (at - ref.point).cross(f);
    out.about_hub.force += f;
    out.about_hub.moment += (at - pose.origin).cross(f);
  }
  return out;
}

/// Profile drag of a wing (a structured surface with a section polar, not a rotor blade): per strip
/// the section lift coefficient from its circulation (strip_cl: Γ of the trailing-edge ring, the
/// onset speed V in the section plane), cd at that cl from the polar, and the drag ½ρV²·S·cd along
/// the in-plane onset at the strip's quarter chord. Moments about the reference point.
ForceMoment wing_profile_drag(const Snapshot& st, size_t s, const ReferenceValues& ref, const Vec3& freestream) {
  ForceMoment out;
  const Surface& surf = (*st.surfaces)[s];
  const StructuredGrid g = *surf.grid;
  const Pose& pose = st.poses[s];
  const std::vector<StripGeometry> strips = strip_geometry(surf);
  for (int j = 0; j < g.spanwise; ++j) {
    const StripGeometry& sg = strips[static_cast<size_t>(j)];
    const Vec3 at = pose.point(sg.quarter_chord), span = pose.R * sg.span;
    Vec3 onset = freestream - pose.point_velocity(at);
    onset -= onset.dot(span) * span;
    const double V = onset.norm();
    if (!(V > 0)) continue;
    const double cl = strip_cl(sg, st.G[s](g.panel(g.chordwise - 1, j)), V);
    const Vec3 f = 0.5 * ref.density * V * V * sg.area * surf.polar->cd_at_cl(cl, surf.reynolds(V, sg.chord)) * (onset / V);
    out.force += f;
    out.moment += (at - ref.point).cross(f);
  }
  return out;
}

/// The load of the mirror image (in `plane`) of the loads `fm` (moments about `ref`): forces
/// L F, moments −L M + (M ref − ref) × L F (L the reflection's linear part, det L = −1).
ForceMoment mirrored(const ForceMoment& fm, const ImagePlane& plane, const Vec3& ref) {
  const Mat3 L = plane.linear();
  ForceMoment out;
  out.force = L * fm.force;
  out.moment = -(L * fm.moment) + (plane.reflect(ref) - ref).cross(out.force);
  return out;
}

}  // namespace

StepCoefficients step_coefficients(const Snapshot& st, const Configuration& cfg, const ReferenceValues& ref,
                                   const Vec3& freestream) {
  StepCoefficients out;
  ForceMoment total;
  std::vector<ForceMoment> loads;  // per group of cfg.groups
  for (const std::string& g : cfg.groups) {
    const RotorGroup* rotor = cfg.rotor(g);
    ForceMoment fm, about_hub;
    double profile_torque = 0;
    if (const GroupSum* sum = cfg.sum(g))
      for (const std::string& member : sum->groups)
        fm += loads[static_cast<size_t>(std::find(cfg.groups.begin(), cfg.groups.end(), member) - cfg.groups.begin())];
    Vec3 hub = Vec3::Zero(), axis = Vec3::UnitZ(), hub_velocity = Vec3::Zero();
    for (size_t s = 0; s < st.surfaces->size(); ++s) {
      if ((*st.surfaces)[s].group != g) continue;
      const int n = st.lattices[s]->num_rings();
      fm += integrate_loads(*st.panels, st.offset[s], n, ref.point);
      if (rotor) {
        hub = st.poses[s].origin;
        axis = st.poses[s].R * Vec3::UnitZ();
        hub_velocity = st.poses[s].velocity;
        about_hub += integrate_loads(*st.panels, st.offset[s], n, hub);
        if (rotor->polar && (*st.surfaces)[s].grid) {
          const ProfileLoad p = blade_profile_drag(st, s, *rotor, ref);
          fm += p.about_ref;
          about_hub += p.about_hub;
          profile_torque += -p.about_hub.moment.dot(axis) * (rotor->counter_clockwise ? 1.0 : -1.0);
        }
      } else if ((*st.surfaces)[s].polar && (*st.surfaces)[s].grid) {
        fm += wing_profile_drag(st, s, ref, freestream);
      }
    }
    loads.push_back(fm);
    if (cfg.in_total(g)) total += fm;
    GroupCoefficients gc;
    gc.name = g;
    // With a symmetry plane a wing group is the whole wing (its half and the mirror half); a rotor's
    // image is another rotor, its mirror twin, so rotor groups (and sums) stay the modelled ones.
    const ImagePlane* symmetry = cfg.images.symmetry();
    const bool whole = symmetry && !rotor && !cfg.sum(g);
    ForceMoment shown = fm;
    if (whole) shown += mirrored(fm, *symmetry, ref.point);
    gc.c = wind_axes(to_coefficients(shown, ref), freestream);
    if (cfg.rotor_sum(g)) {
      gc.rotor = true;
      for (const std::string& member : cfg.sum(g)->groups)
        for (const GroupCoefficients& m : out.groups)
          if (m.name == member) {
            gc.CT += m.CT;
            gc.CQ += m.CQ;
            gc.CQ_profile += m.CQ_profile;
          }
    }
    if (rotor) {
      rotor_coefficients(*rotor, about_hub, axis, ref, gc);
      const Vec3 v = freestream - hub_velocity;
      const double tip = rotor->omega * rotor->radius;
      gc.lambda_c = -v.dot(axis) / tip;
      gc.mu = (v - v.dot(axis) * axis).norm() / tip;
      gc.CQ_profile = profile_torque / (ref.density * kPi * rotor->omega * rotor->omega * std::pow(rotor->radius, 5));
    }
    if (rotor && cfg.hub_moments) {
      gc.hub = true;
      gc.CM_hub = to_coefficients(about_hub, ref).CM;
    }
    out.groups.push_back(gc);
  }
  if (const ImagePlane* symmetry = cfg.images.symmetry()) total += mirrored(total, *symmetry, ref.point);
  out.total = wind_axes(to_coefficients(total, ref), freestream);
  return out;
}

std::vector<std::pair<std::string, AeroCoefficients>> surface_coefficients(const Snapshot& st,
                                                                          const ReferenceValues& ref,
                                                                          const Vec3& freestream) {
  std::vector<std::pair<std::string, AeroCoefficients>> out;
  for (size_t s = 0; s < st.surfaces->size(); ++s) {
    const ForceMoment fm = integrate_loads(*st.panels, st.offset[s], st.lattices[s]->num_rings(), ref.point);
    out.emplace_back((*st.surfaces)[s].name, wind_axes(to_coefficients(fm, ref), freestream));
  }
  return out;
}

namespace {

void accumulate(AeroCoefficients& a, const AeroCoefficients& b) {
  a.body.CF += b.body.CF;
  a.body.CM += b.body.CM;
  a.CL += b.CL;
  a.CD += b.CD;
  a.CY += b.CY;
}

AeroCoefficients scaled(AeroCoefficients a, double f) {
  a.body.CF *= f;
  a.body.CM *= f;
  a.CL *= f;
  a.CD *= f;
  a.CY *= f;
  return a;
}

}  // namespace

void CoefficientAverage::add(const StepCoefficients& k) {
  if (n_ == 0) {
    sum_.total = {};
    sum_.groups = k.groups;
    for (auto& g : sum_.groups) g.c = {}, g.CT = g.CQ = g.CQ_profile = 0, g.CM_hub.setZero();
  }
  ++n_;
  accumulate(sum_.total, k.total);
  for (size_t i = 0; i < sum_.groups.size(); ++i) {
    accumulate(sum_.groups[i].c, k.groups[i].c);
    sum_.groups[i].CT += k.groups[i].CT;
    sum_.groups[i].CQ += k.groups[i].CQ;
    sum_.groups[i].CM_hub += k.groups[i].CM_hub;
    sum_.groups[i].CQ_profile += k.groups[i].CQ_profile;
  }
}

StepCoefficients CoefficientAverage::mean() const {
  if (n_ == 0) return sum_;
  const double f = 1.0 / n_;
  StepCoefficients m;
  m.total = scaled(sum_.total, f);
  m.groups = sum_.groups;
  for (auto& g : m.groups) {
    g.c = scaled(g.c, f);
    g.CT *= f;
    g.CQ *= f;
    g.CM_hub *= f;
    g.CQ_profile *= f;
  }
  return m;
}

namespace {

void put_coefficients(std::vector<double>& v, const AeroCoefficients& a) {
  for (int i = 0; i < 3; ++i) v.push_back(a.body.CF(i));
  for (int i = 0; i < 3; ++i) v.push_back(a.body.CM(i));
  v.insert(v.end(), {a.CL, a.CD, a.CY});
}

const double* get_coefficients(const double* p, AeroCoefficients& a) {
  for (int i = 0; i < 3; ++i) a.body.CF(i) = *p++;
  for (int i = 0; i < 3; ++i) a.body.CM(i) = *p++;
  a.CL = *p++;
  a.CD = *p++;
  a.CY = *p++;
  return p;
}

}  // namespace

void CoefficientAverage::save(Checkpoint& c) const {
  std::vector<double> v;
  put_coefficients(v, sum_.total);
  std::vector<std::string> names;
  std::vector<long> flags;
  for (const GroupCoefficients& g : sum_.groups) {
    put_coefficients(v, g.c);
    v.insert(v.end(), {g.CT, g.CQ, g.CQ_profile, g.mu, g.lambda_c, g.CM_hub.x(), g.CM_hub.y(), g.CM_hub.z()});
    names.push_back(g.name);
    flags.push_back((g.rotor ? 1 : 0) + (g.hub ? 2 : 0));
  }
  c.put_int("average.count", n_);
  c.put("average.sums", v);
  c.put_strings("average.groups", names);
  c.put_ints("average.flags", flags);
}

void CoefficientAverage::restore(const Checkpoint& c) {
  n_ = static_cast<int>(c.integer("average.count"));
  const std::vector<double>& v = c.doubles("average.sums");
  const std::vector<long>& flags = c.ints("average.flags");
  const std::vector<std::string> names = c.strings("average.groups");
  if (names.size() != flags.size() || v.size() != 9 + 17 * flags.size())
    throw std::runtime_error("checkpoint: the averaging window's sums are inconsistent");
  sum_ = {};
  const double* p = get_coefficients(v.data(), sum_.total);
  for (size_t i = 0; i < flags.size(); ++i) {
    GroupCoefficients g;
    g.name = names[i];
    g.rotor = flags[i] & 1;
    g.hub = flags[i] & 2;
    p = get_coefficients(p, g.c);
    g.CT = *p++;
    g.CQ = *p++;
    g.CQ_profile = *p++;
    g.mu = *p++;
    g.lambda_c = *p++;
    g.CM_hub = Vec3(p[0], p[1], p[2]);
    p += 3;
    sum_.groups.push_back(g);
  }
}

}  // namespace fastwake
