#include "solvers/run.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <cmath>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/writers.hpp"
#include "fmm/fmm.hpp"
#include "solvers/steady.hpp"
#include "solvers/unsteady.hpp"

#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace fastwake {

Configuration build_configuration(const CaseSpec& c) {
  Configuration cfg;
  const double deg = kPi / 180.0;
  auto add_group = [&cfg](const std::string& g) {
    if (std::find(cfg.groups.begin(), cfg.groups.end(), g) == cfg.groups.end()) cfg.groups.push_back(g);
  };
  for (const SurfaceSpec& s : c.surfaces) {
    add_group(s.group);
    if (s.closed) {
      cfg.surfaces.push_back(s.generator == "sphere"     ? make_sphere(s.sphere, s.name, s.group)
                             : s.generator == "fuselage" ? make_fuselage(s.fuselage, s.name, s.group)
                                                         : make_closed_surface(s.imported, s.name, s.group));
      cfg.frames.emplace_back();
      continue;
    }
    if (!s.is_rotor()) {
      cfg.surfaces.push_back(make_flat_plate(s.plate, s.name, s.group));
      cfg.frames.emplace_back();
      continue;
    }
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
    for (Surface& b : make_rotor(r.params, s.name, s.group)) {
      cfg.surfaces.push_back(std::move(b));
      cfg.frames.push_back({g.hub});
    }
    cfg.rotors.push_back(g);
  }
  return cfg;
}

std::vector<Surface> build_surfaces(const CaseSpec& c) { return build_configuration(c).surfaces; }

ReferenceValues resolve_reference(const CaseSpec& c, const std::vector<Surface>& surfaces) {
  ReferenceValues ref;
  ref.density = c.density;
  const SurfaceSpec* rotor = nullptr;
  for (const auto& s : c.surfaces)
    if (s.is_rotor() && !rotor) rotor = &s;
  if (rotor) {
    // Rotor cases: tip speed, disc area and radius of the first rotor.
    const double R = rotor->rotor.params.radius;
    ref.velocity = c.ref_velocity.value_or(rotor->rotor.omega * R);
    ref.area = c.ref_area.value_or(kPi * R * R);
    ref.length = c.ref_length.value_or(R);
    ref.point = c.ref_point;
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
  ref.point = c.ref_point;
  return ref;
}

TimeSettings resolve_time(const CaseSpec& c) {
  TimeSettings t;
  if (c.type == SimulationType::Steady) return t;
  const SurfaceSpec* rotor = nullptr;
  for (const auto& s : c.surfaces)
    if (s.is_rotor() && !rotor) rotor = &s;
  if (rotor) {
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

LinearOptions resolved_linear(const CaseSpec& c) {
  LinearOptions l;
  l.kind = c.linear == "gmres" ? LinearSolverKind::Gmres : LinearSolverKind::Lu;
  l.gmres.matvec = c.gmres_matvec == "fmm" ? GmresMatvec::Fast : GmresMatvec::Dense;
  // The fast product is only as accurate as the evaluator: ask no more of GMRES than that.
  l.gmres.tolerance = c.gmres_tolerance.value_or(
      l.gmres.matvec == GmresMatvec::Fast && c.evaluator != "direct" ? std::max(1e-8, c.fmm_tolerance) : 1e-8);
  l.gmres.restart = c.gmres_restart;
  l.gmres.max_iterations = c.gmres_max_iterations;
  l.gmres.preconditioner = c.gmres_preconditioner == "none" ? GmresPreconditioner::None : GmresPreconditioner::NearField;
  l.gmres.near_radius = c.gmres_near_radius;
  return l;
}

GmresOptions resolved_gmres(const CaseSpec& c) { return resolved_linear(c).gmres; }

// The summary.json block of the GMRES settings and its preconditioner's set-up, shared by steady
// and unsteady runs (each adds its own iteration counts).
nlohmann::json gmres_json(const GmresOptions& g, const LinearSummary& L) {
  nlohmann::json j = {{"tolerance", g.tolerance}, {"restart", g.restart}, {"max_iterations", g.max_iterations},
                      {"matvec", std::string(to_string(g.matvec))},
                      {"preconditioner", std::string(to_string(g.preconditioner))}};
  if (g.preconditioner == GmresPreconditioner::NearField) {
    j["near_radius"] = g.near_radius;
    j["near_field_nonzeros"] = L.near_field_nonzeros;
    j["near_field_setup_s"] = L.setup_seconds;
  }
  return j;
}

std::string describe_case(const CaseSpec& c) {
  const Configuration cfg = build_configuration(c);
  const ReferenceValues ref = resolve_reference(c, cfg.surfaces);
  std::ostringstream os;
  const bool unsteady = c.type == SimulationType::Unsteady;
  os << "case '" << c.name << "' (" << c.file.string() << "): "
     << (unsteady ? "unsteady free-wake vortex-lattice simulation" : "steady vortex-lattice solution") << "\n";
  os << "  free stream " << c.freestream.transpose() << ", density " << c.density << "\n";
  os << "  reference: V " << ref.velocity << ", area " << ref.area << ", length " << ref.length << ", point "
     << ref.point.transpose() << "\n";
  os << "  lattice " << to_string(c.lattice) << ", evaluator " << c.evaluator << ", linear " << c.linear
     << ", core " << to_string(c.kernel.model) << " (n = " << c.kernel.vatistas_n << ", rc = " << c.core_radius
     << ", wake rc = " << c.wake_core_radius.value_or(c.core_radius) << ")\n";
  if (unsteady && c.core_growth == "diffusion")
    os << "  wake cores grow by diffusion: rc² = rc_wake² + 4·α·δ·ν·age with ν = " << *c.kinematic_viscosity
       << ", δ = " << c.core_growth_factor << " (d(rc²)/dt = " << c.wake_core_growth_rate() << ")\n";
  if (unsteady) {
    const TimeSettings t = resolve_time(c);
    os << "  " << t.steps << " steps of dt = " << t.dt;
    if (t.steps_per_rev > 0) os << " (" << t.steps_per_rev << " steps per revolution, " << t.steps / t.steps_per_rev << " revolutions)";
    os << ", convection " << c.convection << ", averaging the last " << t.window << " steps\n";
    os << "  wake: free, root vortex " << (c.root_vortex ? "on" : "off") << ", shedding from step " << c.wake_start_step
       << ", " << (c.wake_max_rows > 0 ? "at most " + std::to_string(c.wake_max_rows) + " rows" : std::string("all rows kept"))
       << "\n";
  } else if (std::any_of(cfg.surfaces.begin(), cfg.surfaces.end(), [](const Surface& s) { return s.lifting; })) {
    os << "  wake: flat, " << resolve_wake_length(c, cfg.surfaces, ref) << " long along the free stream\n";
  } else {
    os << "  wake: none (closed bodies only)\n";
  }
  int panels = 0;
  for (const Surface& s : cfg.surfaces) panels += s.mesh.num_panels();
  for (const SurfaceSpec& s : c.surfaces) {
    if (s.is_rotor()) {
      const RotorParams& p = s.rotor.params;
      os << "  rotor '" << s.name << "' (group '" << s.group << "'): " << p.blades << " blades, R " << p.radius
         << ", c " << p.chord << ", collective " << p.collective_deg << " deg, twist " << p.twist_deg << " deg, precone "
         << p.precone_deg << " deg, " << s.rotor.omega << " rad/s " << (p.counter_clockwise ? "ccw" : "cw") << ", "
         << p.chordwise_panels << " x " << p.spanwise_panels << " panels per blade\n";
    } else if (s.generator == "sphere") {
      const SphereParams& p = s.sphere;
      os << "  closed surface '" << s.name << "' (group '" << s.group << "'): sphere, radius " << p.radius << ", center "
         << p.center.transpose() << ", "
         << (p.mesh == SphereMesh::LatLong
                 ? "lat-long " + std::to_string(p.latitude_panels) + " x " + std::to_string(p.longitude_panels)
                 : "cube sphere 6 x " + std::to_string(p.cube_divisions) + "^2")
         << ", " << p.num_panels() << " panels, no wake\n";
    } else if (s.generator == "fuselage") {
      const FuselageParams& p = s.fuselage;
      static const char* ends[] = {"elliptic", "ogive", "cone"};
      os << "  closed surface '" << s.name << "' (group '" << s.group << "'): fuselage, length " << p.length
         << ", max diameter " << p.max_diameter << ", nose " << ends[static_cast<int>(p.nose)] << " " << p.nose_length
         << ", tail " << ends[static_cast<int>(p.tail)] << " " << p.tail_length << ", height ratio " << p.height_ratio
         << ", " << p.axial_panels << " x " << p.circumferential_panels << " panels, no wake\n";
    } else if (s.generator == "mesh") {
      os << "  closed surface '" << s.name << "' (group '" << s.group << "'): mesh " << s.mesh_file << ", "
         << s.imported.num_nodes() << " nodes, " << s.imported.num_panels() << " panels, no wake\n";
    } else {
      os << "  surface '" << s.name << "' (group '" << s.group << "'): " << s.generator << ", span " << s.plate.span
         << ", chord " << s.plate.chord << ", alpha " << s.plate.alpha_deg << " deg, " << s.plate.chordwise_panels
         << " x " << s.plate.spanwise_panels << " panels (" << to_string(s.plate.chordwise_spacing) << " x "
         << to_string(s.plate.spanwise_spacing) << ")\n";
    }
  }
  os << "  " << panels << " bound panels in all\n";
  if (c.linear == "gmres") {
    os << "  gmres: tolerance " << resolved_gmres(c).tolerance << ", restart " << c.gmres_restart << ", at most "
       << c.gmres_max_iterations << " products, matvec " << c.gmres_matvec << ", preconditioner " << c.gmres_preconditioner;
    if (c.gmres_preconditioner == "near-field") os << " (radius " << c.gmres_near_radius << " panel sizes)";
    os << "\n";
  }
  if (c.probes.cols() > 0) os << "  " << c.probes.cols() << " velocity probes (probes.csv)\n";
  return os.str();
}

namespace {

nlohmann::json coeff_json(const AeroCoefficients& a) {
  return {{"CFx", a.body.CF.x()}, {"CFy", a.body.CF.y()}, {"CFz", a.body.CF.z()},
          {"CMx", a.body.CM.x()}, {"CMy", a.body.CM.y()}, {"CMz", a.body.CM.z()},
          {"CL", a.CL},           {"CD", a.CD},           {"CY", a.CY}};
}

nlohmann::json group_json(const GroupCoefficients& g) {
  nlohmann::json j = coeff_json(g.c);
  if (g.rotor) {
    j["CT"] = g.CT;
    j["CQ"] = g.CQ;
  }
  return j;
}

/// probes.csv: x,y,z,u,v,w, one row per probe (DESIGN.md contract).
std::string probes_csv(const Points& x, const Points& u) {
  std::string out = "x,y,z,u,v,w\n";
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    for (int k = 0; k < 3; ++k) out += csv_number(x(k, i)) + ",";
    for (int k = 0; k < 3; ++k) out += csv_number(u(k, i)) + (k < 2 ? "," : "\n");
  }
  return out;
}

/// Removes the outputs of an earlier run so that nothing stale passes for a result of this one.
void clear_outputs(const std::filesystem::path& dir) {
  for (const char* f : {"loads.csv", "summary.json", "spanwise.csv", "probes.csv"}) std::filesystem::remove(dir / f);
  std::filesystem::remove_all(dir / "vtk");
}

/// Everything the output layer needs from a solver state, whichever solver produced it.
struct State {
  const std::vector<Surface>* surfaces = nullptr;
  std::vector<const Lattice*> lattices;
  std::vector<const WakeStrip*> wakes;
  std::vector<Eigen::VectorXd> G;            ///< bound, per surface
  std::vector<Eigen::VectorXd> wake_gamma;   ///< per surface
  const PanelLoads* panels = nullptr;
  std::vector<int> offset;
  std::vector<Pose> poses;                   ///< per surface (identity for steady)
  const CoreRadii* cores = nullptr;          ///< unsteady cases with growing wake cores, else null
};

/// Coefficients of one state: total, per group, and CT/CQ of rotor groups.
struct StepCoefficients {
  AeroCoefficients total;
  std::vector<GroupCoefficients> groups;
};

StepCoefficients step_coefficients(const State& st, const Configuration& cfg, const ReferenceValues& ref,
                                   const Vec3& freestream) {
  StepCoefficients out;
  ForceMoment total;
  for (const std::string& g : cfg.groups) {
    ForceMoment fm;
    const RotorGroup* rotor = nullptr;
    for (const auto& r : cfg.rotors)
      if (r.name == g) rotor = &r;
    ForceMoment about_hub;
    Vec3 hub = Vec3::Zero(), axis = Vec3::UnitZ();
    for (size_t s = 0; s < st.surfaces->size(); ++s) {
      if ((*st.surfaces)[s].group != g) continue;
      const int n = st.lattices[s]->num_rings();
      fm += integrate_loads(*st.panels, st.offset[s], n, ref.point);
      if (rotor) {
        hub = st.poses[s].origin;
        axis = st.poses[s].R * Vec3::UnitZ();
        about_hub += integrate_loads(*st.panels, st.offset[s], n, hub);
      }
    }
    total += fm;
    GroupCoefficients gc;
    gc.name = g;
    gc.c = wind_axes(to_coefficients(fm, ref), freestream);
    if (rotor) {
      gc.rotor = true;
      const double W = rotor->omega, R = rotor->radius;
      const double thrust = about_hub.force.dot(axis);
      // Torque the drive must supply: the aerodynamic moment about the spin axis, against the rotation.
      const double torque = -about_hub.moment.dot(axis) * (rotor->counter_clockwise ? 1.0 : -1.0);
      gc.CT = thrust / (ref.density * kPi * W * W * std::pow(R, 4));
      gc.CQ = torque / (ref.density * kPi * W * W * std::pow(R, 5));
    }
    out.groups.push_back(gc);
  }
  out.total = wind_axes(to_coefficients(total, ref), freestream);
  return out;
}

/// Per-strip forces of structured surfaces (3 × spanwise strips).
Points strip_forces(const State& st, size_t s) {
  const Surface& surf = (*st.surfaces)[s];
  const StructuredGrid g = *surf.grid;
  Points f = Points::Zero(3, g.spanwise);
  for (int j = 0; j < g.spanwise; ++j)
    for (int i = 0; i < g.chordwise; ++i) f.col(j) += st.panels->force.col(st.offset[s] + g.panel(i, j));
  return f;
}

/// spanwise.csv from strip forces averaged over the window (force columns in inertial axes, but
/// blades are evaluated in their own frame so averaging them over a revolution is meaningful).
std::string spanwise_csv(const std::vector<Surface>& surfaces, const std::vector<Points>& strip_force_body,
                         const Configuration& cfg, const ReferenceValues& ref, const Vec3& freestream) {
  CsvTable t({"surface", "r_over_R", "cl", "dCT_dr"});
  const Vec3 lift = lift_direction(freestream);
  for (size_t s = 0; s < surfaces.size(); ++s) {
    const Surface& surf = surfaces[s];
    if (!surf.grid || strip_force_body[s].cols() == 0) continue;
    const StructuredGrid g = *surf.grid;
    const RotorGroup* rotor = nullptr;
    for (const auto& r : cfg.rotors)
      if (r.name == surf.group) rotor = &r;
    const Eigen::VectorXd areas = panel_geometry(surf.mesh.nodes, surf.mesh.panels).areas;
    if (rotor) {
      // Blade in hub axes: radius of a node = distance from the hub axis z; thrust along +z.
      const double W = rotor->omega, R = rotor->radius;
      for (int j = 0; j < g.spanwise; ++j) {
        // Radius along the blade's span axis (in the hub plane), so the chordwise offset of the
        // strip's points from the pitch axis does not count.
        const Vec3 root = surf.mesh.nodes.col(g.node(0, 0)), tip = surf.mesh.nodes.col(g.node(0, g.spanwise));
        const Vec3 span_axis = Vec3(tip.x() - root.x(), tip.y() - root.y(), 0.0).normalized();
        auto radius = [&](int jj) {
          const Vec3 a = surf.mesh.nodes.col(g.node(0, jj)), b = surf.mesh.nodes.col(g.node(g.chordwise, jj));
          return (0.5 * (a + b)).dot(span_axis);
        };
        const double r0 = radius(j), r1 = radius(j + 1), r = 0.5 * (r0 + r1), dr = std::abs(r1 - r0);
        double area = 0;
        for (int i = 0; i < g.chordwise; ++i) area += areas(g.panel(i, j));
        const double chord = area / dr;
        const double thrust = strip_force_body[s](2, j);
        const double cl = thrust / dr / (0.5 * ref.density * W * W * r * r * chord);
        const double dct = thrust / (ref.density * kPi * W * W * std::pow(R, 4)) / (dr / R);
        t.add_row(surf.name, {r / R, cl, dct});
      }
      continue;
    }
    // Wing: spanwise station from the arc length along the leading edge, mapped to [−1, 1].
    std::vector<double> arc(static_cast<size_t>(g.spanwise + 1), 0.0);
    for (int j = 1; j <= g.spanwise; ++j)
      arc[static_cast<size_t>(j)] = arc[static_cast<size_t>(j - 1)] +
                                    (surf.mesh.nodes.col(g.node(0, j)) - surf.mesh.nodes.col(g.node(0, j - 1))).norm();
    const double total = arc.back();
    for (int j = 0; j < g.spanwise; ++j) {
      double a = 0;
      for (int i = 0; i < g.chordwise; ++i) a += areas(g.panel(i, j));
      const double eta = (arc[static_cast<size_t>(j)] + arc[static_cast<size_t>(j + 1)]) / total - 1.0;
      t.add_row(surf.name, {eta, strip_force_body[s].col(j).dot(lift) / (ref.dynamic_pressure() * a), std::nan("")});
    }
  }
  return t.str();
}

/// loads.csv (appended and flushed every step, so a stopped run keeps its history) and vtk/.
class Outputs {
 public:
  Outputs(const std::filesystem::path& dir, const CaseSpec& c, const Configuration& cfg, bool verify_column)
      : dir_(dir), c_(c), verify_column_(verify_column) {
    std::vector<std::string> header{"step", "time", "CFx", "CFy", "CFz", "CMx", "CMy", "CMz"};
    for (const auto& g : cfg.groups) {
      for (const char* k : {"CFx", "CFy", "CFz", "CMx", "CMy", "CMz"}) header.push_back(g + "." + k);
      for (const auto& r : cfg.rotors)
        if (r.name == g) {
          header.push_back(g + ".CT");
          header.push_back(g + ".CQ");
        }
    }
    if (verify_column_) header.push_back("verify_rel_l2");
    loads_.open(dir / "loads.csv", std::ios::trunc);
    if (!loads_) throw std::runtime_error("cannot write " + (dir / "loads.csv").string());
    for (size_t i = 0; i < header.size(); ++i) loads_ << (i ? "," : "") << header[i];
    loads_ << "\n";
    pvd_name_ = c.file.stem().string() + ".pvd";
  }

  void row(int step, double time, const StepCoefficients& k, double verify = std::nan("")) {
    auto put = [&](double v) { loads_ << ',' << csv_number(v); };
    loads_ << step;
    put(time);
    auto six = [&](const Coefficients& c) {
      for (int i = 0; i < 3; ++i) put(c.CF(i));
      for (int i = 0; i < 3; ++i) put(c.CM(i));
    };
    six(k.total.body);
    for (const auto& g : k.groups) {
      six(g.c.body);
      if (g.rotor) {
        put(g.CT);
        put(g.CQ);
      }
    }
    if (verify_column_) {
      if (std::isnan(verify)) loads_ << ",";
      else put(verify);
    }
    loads_ << "\n";
    loads_.flush();
  }

  void vtk(int step, double time, const State& st) {
    if (!c_.vtk || step == last_vtk_step_) return;
    last_vtk_step_ = step;
    const std::filesystem::path dir = dir_ / "vtk";
    std::filesystem::create_directories(dir);
    char tag[16];
    std::snprintf(tag, sizeof tag, "%06d", step);
    int part = 0;
    for (size_t s = 0; s < st.surfaces->size(); ++s) {
      const Lattice& L = *st.lattices[s];
      const std::string base = (*st.surfaces)[s].name;
      const Eigen::MatrixXd G = st.G[s].transpose();
      const Eigen::MatrixXd dcp = st.panels->dcp.segment(st.offset[s], L.num_rings()).transpose();
      const std::string sf = base + "_surface_" + tag + ".vtp";
      write_file_atomic(dir / sf, vtp_polydata(L.nodes, L.rings, {{"dCp", dcp}, {"G", G}, {"normal", L.normals}}));
      entries_.push_back({time, part++, sf});
      const WakeStrip& w = *st.wakes[s];
      if (w.num_rings() > 0) {
        const std::string wf = base + "_wake_" + tag + ".vtp";
        std::vector<CellField> fields{{"G", st.wake_gamma[s].transpose()}};
        if (st.cores) {
          // Ring (r, k) spans rows r and r + 1: its core radius is that of its trailing sides' age r + 1/2.
          Eigen::MatrixXd rc(1, w.num_rings());
          for (int r = 0; r < w.rows(); ++r)
            for (int k = 0; k + 1 < w.width; ++k) rc(0, w.ring(r, k)) = st.cores->wake_at(r + 0.5);
          fields.push_back({"rc", rc});
        }
        write_file_atomic(dir / wf, vtp_polydata(w.nodes, w.rings(), fields));
        entries_.push_back({time, part++, wf});
      }
    }
    write_file_atomic(dir / pvd_name_, pvd_collection(entries_));
  }

 private:
  std::filesystem::path dir_;
  const CaseSpec& c_;
  std::ofstream loads_;
  std::string pvd_name_;
  std::vector<PvdEntry> entries_;
  int last_vtk_step_ = -1;
  bool verify_column_ = false;
};

/// Running sums of coefficients over the averaging window.
struct Average {
  int n = 0;
  AeroCoefficients total;
  std::vector<GroupCoefficients> groups;
  void add(const StepCoefficients& k) {
    if (n == 0) {
      total = {};
      groups = k.groups;
      for (auto& g : groups) g.c = {}, g.CT = g.CQ = 0;
    }
    ++n;
    auto acc = [](AeroCoefficients& a, const AeroCoefficients& b) {
      a.body.CF += b.body.CF;
      a.body.CM += b.body.CM;
      a.CL += b.CL;
      a.CD += b.CD;
      a.CY += b.CY;
    };
    acc(total, k.total);
    for (size_t i = 0; i < groups.size(); ++i) {
      acc(groups[i].c, k.groups[i].c);
      groups[i].CT += k.groups[i].CT;
      groups[i].CQ += k.groups[i].CQ;
    }
  }
  static AeroCoefficients scaled(AeroCoefficients a, double f) {
    a.body.CF *= f;
    a.body.CM *= f;
    a.CL *= f;
    a.CD *= f;
    a.CY *= f;
    return a;
  }
  void finish() {
    if (n == 0) return;
    const double f = 1.0 / n;
    total = scaled(total, f);
    for (auto& g : groups) {
      g.c = scaled(g.c, f);
      g.CT *= f;
      g.CQ *= f;
    }
  }
};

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

// What the fast evaluator `evaluator` ("treecode"; "fmm" or "auto") derives from `o`.
struct ResolvedTree {
  int order;
  double theta;
  int leaf_size;
  double core_epsilon;
};
ResolvedTree resolved_tree(const std::string& evaluator, const TreecodeOptions& o) {
  if (evaluator == "treecode") {
    const TreecodeParameters p = treecode_parameters(o);
    return {p.order, p.theta, p.leaf_size, p.core_epsilon};
  }
  const FmmParameters p = fmm_parameters(o);
  return {p.order, p.theta, p.leaf_size, p.core_epsilon};
}

std::string fmt_eta(double s) {
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.0f s", s);
  return buf;
}

}  // namespace

RunReport run_case(const CaseSpec& c, const RunOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
#ifdef _OPENMP
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  const int threads = omp_get_max_threads();
#else
  const int threads = 1;
#endif
  Configuration cfg = build_configuration(c);
  const ReferenceValues ref = resolve_reference(c, cfg.surfaces);
  const bool unsteady = c.type == SimulationType::Unsteady;
  const TimeSettings ts = resolve_time(c);

  std::filesystem::create_directories(opt.out_dir);
  clear_outputs(opt.out_dir);
  const bool verify = unsteady && c.evaluator != "direct" && c.fmm_verify_every > 0;
  Outputs out(opt.out_dir, c, cfg, verify);

  RunReport report;
  for (const Surface& s : cfg.surfaces) report.bound_panels += s.mesh.num_panels();
  Average avg;
  std::vector<Points> strip_sum(cfg.surfaces.size());
  auto accumulate_strips = [&](const State& st) {
    for (size_t s = 0; s < cfg.surfaces.size(); ++s) {
      if (!cfg.surfaces[s].grid) continue;
      // Into the surface's own (body) axes, so rotating blades average consistently.
      const Points f = st.poses[s].R.transpose() * strip_forces(st, s);
      if (strip_sum[s].cols() == 0) strip_sum[s] = Points::Zero(3, f.cols());
      strip_sum[s] += f;
    }
  };
  PhaseTimes times;
  nlohmann::json extra;
  nlohmann::json extra_verify = nlohmann::json::object();
  std::vector<std::pair<std::string, AeroCoefficients>> surface_final;
  auto record_surfaces = [&](const State& st) {
    surface_final.clear();
    for (size_t s = 0; s < st.surfaces->size(); ++s)
      surface_final.emplace_back((*st.surfaces)[s].name,
                                 wind_axes(to_coefficients(integrate_loads(*st.panels, st.offset[s],
                                                                           st.lattices[s]->num_rings(), ref.point),
                                                           ref),
                                           c.freestream));
  };

  if (!unsteady) {
    SteadyOptions so;
    so.placement = c.lattice;
    so.kernel = c.kernel;
    so.core_radius = c.core_radius;
    so.evaluator = *evaluator_kind_from_string(c.evaluator);
    so.tree = tree_options(c);
    so.wake_length = resolve_wake_length(c, cfg.surfaces, ref);
    so.linear = resolved_linear(c);
    SteadySolution sol = solve_steady(cfg.surfaces, c.freestream, so, ref);
    State st;
    st.surfaces = &sol.surfaces;
    st.panels = &sol.panel_loads;
    for (size_t s = 0; s < sol.surfaces.size(); ++s) {
      st.lattices.push_back(&sol.lattices[s]);
      st.wakes.push_back(&sol.wakes[s]);
      st.G.push_back(sol.bound_circulation(s));
      st.wake_gamma.push_back(sol.G.segment(sol.system.wake_offset[s], sol.wakes[s].num_rings()));
      st.offset.push_back(sol.system.bound_offset[s]);
      st.poses.emplace_back();
    }
    const StepCoefficients k = step_coefficients(st, cfg, ref, c.freestream);
    {
      ScopedTimer t(sol.times, "output");
      out.row(0, 0.0, k);
      out.vtk(0, 0.0, st);
    }
    if (!sol.G.allFinite()) throw NumericalFault(0, "ring circulations are not finite (singular influence matrix?)");
    if (c.linear == "lu" && !(sol.rcond > 1e-12))
      throw NumericalFault(0, "the influence matrix is singular to working precision (rcond estimate " +
                                  std::to_string(sol.rcond) + "): coincident or overlapping surfaces?");
    if (!sol.total.force.allFinite()) throw NumericalFault(0, "loads are not finite");
    avg.add(k);
    accumulate_strips(st);
    record_surfaces(st);
    report.total = k.total;
    report.groups = k.groups;
    times = sol.times;
    report.wake_nodes = sol.system.num_wake_nodes;
    extra["wake_segments"] = sol.system.num_wake_segments;
    extra["bound_segments"] = static_cast<int>(sol.system.segments.size()) - sol.system.num_wake_segments;
    extra["wake_length"] = so.wake_length;
    extra["solver"] = {{"lattice", std::string(to_string(c.lattice))}, {"linear", c.linear}};
    if (c.linear == "lu") extra["solver"]["rcond"] = sol.rcond;
    if (!sol.closed.empty()) {
      if (c.linear == "lu") extra["solver"]["pinned_rings"] = static_cast<int>(sol.closed.size());
      nlohmann::json tr = nlohmann::json::array();
      for (Eigen::Index k = 0; k < sol.transpiration.size(); ++k) tr.push_back(sol.transpiration(k));
      extra["solver"]["closed_transpiration"] = tr;
    }
    if (c.linear == "gmres") {
      const GmresOptions g = resolved_gmres(c);
      const LinearSummary& L = sol.linear;
      nlohmann::json& j = extra["solver"]["gmres"] = gmres_json(g, L);
      j["iterations"] = L.last_iterations;
      j["residual"] = L.last_residual;
      j["converged"] = L.converged;
      if (!L.converged && !opt.quiet)
        std::fprintf(stderr, "fastwake: warning: GMRES stopped after %d products at relative residual %.3e, above its tolerance %.1e\n",
                     L.last_iterations, L.last_residual, g.tolerance);
    }
    if (c.probes.cols() > 0) {
      ScopedTimer t(times, "output");
      Segments segs;
      sol.system.fill_segments(sol.G, {so.core_radius, so.core_radius}, segs);
      Points u;
      make_evaluator(so.evaluator, so.kernel, &so.tree)->induced_velocity(segs, c.probes, u);
      u.colwise() += c.freestream;
      write_file_atomic(opt.out_dir / "probes.csv", probes_csv(c.probes, u));
    }
  } else {
    UnsteadyOptions uo;
    uo.placement = c.lattice;
    uo.kernel = c.kernel;
    uo.rc_bound = c.core_radius;
    uo.rc_wake = c.wake_core_radius.value_or(c.core_radius);
    uo.core_growth = c.wake_core_growth_rate();
    uo.evaluator = *evaluator_kind_from_string(c.evaluator);
    uo.tree = tree_options(c);
    uo.wake_tolerance = c.fmm_wake_tolerance.value_or(0.0);
    uo.verify_every = c.fmm_verify_every;
    uo.convection = c.convection == "euler"                 ? Convection::Euler
                    : c.convection == "predictor-corrector" ? Convection::PredictorCorrector
                                                            : Convection::AdamsBashforth2;
    uo.dt = ts.dt;
    uo.root_vortex = c.root_vortex;
    uo.wake_start_step = c.wake_start_step;
    uo.max_wake_rows = c.wake_max_rows;
    uo.linear = resolved_linear(c);
    std::vector<FrameChain> chains;
    for (const auto& f : cfg.frames) chains.push_back(FrameChain{f});
    UnsteadySolver solver(cfg.surfaces, chains, c.freestream, uo, ref);
    auto state = [&]() {
      State st;
      st.surfaces = &cfg.surfaces;
      st.panels = &solver.panel_loads();
      for (size_t s = 0; s < solver.num_surfaces(); ++s) {
        st.lattices.push_back(&solver.lattice(s));
        st.wakes.push_back(&solver.wake(s));
        st.G.push_back(solver.bound_circulation(s));
        st.wake_gamma.push_back(solver.wake(s).gamma);
        st.offset.push_back(solver.bound_offset(s));
        st.poses.push_back(solver.pose(s));
      }
      if (solver.cores().growth > 0) st.cores = &solver.cores();
      return st;
    };
    const bool tty = isatty(STDERR_FILENO);
    auto last_print = std::chrono::steady_clock::now() - std::chrono::hours(1);
    int next_percent = 0;
    try {
      for (int n = 0; n <= ts.steps; ++n) {
        if (n == 0) solver.initialize();
        else solver.advance();
        const State st = state();
        const StepCoefficients k = step_coefficients(st, cfg, ref, c.freestream);
        {
          ScopedTimer t(solver.times(), "output");
          out.row(n, solver.time(), k, solver.last_verify_error());
          if (n % c.vtk_every == 0 || n == ts.steps) out.vtk(n, solver.time(), st);
        }
        if (n > ts.steps - ts.window) {
          avg.add(k);
          accumulate_strips(st);
        }
        report.total = k.total;
        report.groups = k.groups;
        if (n == ts.steps) record_surfaces(st);
        if (!std::isnan(solver.last_verify_error()) && solver.last_verify_error() > 10 * c.wake_tolerance())
          std::fprintf(stderr, "fastwake: warning: step %d: the %s evaluator's measured error %.2e is above 10x its tolerance %.1e\n",
                       n, c.evaluator.c_str(), solver.last_verify_error(), c.wake_tolerance());
        if (!opt.quiet) {
          const auto now = std::chrono::steady_clock::now();
          const double el = std::chrono::duration<double>(now - start).count();
          const int percent = ts.steps > 0 ? 100 * n / ts.steps : 100;
          const bool due = tty ? (now - last_print > std::chrono::milliseconds(250) || n == ts.steps) : percent >= next_percent;
          if (due) {
            last_print = now;
            next_percent = percent + 10;
            const double eta = n > 0 ? el / n * (ts.steps - n) : 0.0;
            std::string line = "step " + std::to_string(n) + "/" + std::to_string(ts.steps);
            char buf[160];
            std::snprintf(buf, sizeof buf, "  t %.4g", solver.time());
            line += buf;
            if (ts.steps_per_rev > 0) {
              std::snprintf(buf, sizeof buf, "  rev %.2f", n / ts.steps_per_rev);
              line += buf;
            }
            for (const auto& g : k.groups)
              if (g.rotor) {
                std::snprintf(buf, sizeof buf, "  %s CT %.5f", g.name.c_str(), g.CT);
                line += buf;
              }
            if (cfg.rotors.empty()) {
              std::snprintf(buf, sizeof buf, "  CL %.5f", k.total.CL);
              line += buf;
            }
            line += "  wake nodes " + std::to_string(solver.wake_nodes()) + "  ETA " + fmt_eta(eta);
            if (tty) std::fprintf(stderr, "\r%-110s", line.c_str());
            else std::fprintf(stderr, "%s\n", line.c_str());
            if (tty && n == ts.steps) std::fprintf(stderr, "\n");
          }
        }
      }
    } catch (const NumericalFault&) {
      if (!opt.quiet && tty) std::fprintf(stderr, "\n");
      // Keep what was written; make the last state visible.
      const State st = state();
      try {
        out.vtk(solver.step(), solver.time(), st);
      } catch (const std::exception&) {
      }
      throw;
    }
    if (c.probes.cols() > 0) {
      ScopedTimer t(solver.times(), "output");
      Points u;
      solver.velocity_at(c.probes, u);
      write_file_atomic(opt.out_dir / "probes.csv", probes_csv(c.probes, u));
    }
    times = solver.times();
    report.wake_nodes = solver.wake_nodes();
    if (verify) {
      extra_verify = {{"verify_every", c.fmm_verify_every},
                      {"verify_count", solver.verifications()},
                      {"verify_max_rel_l2", solver.max_verify_error()}};
    }
    if (const auto* a = dynamic_cast<const AutoEvaluator*>(&solver.evaluator())) {
      // Every call of both evaluators when the wake nodes have their own (solver.fmm.wake_tolerance).
      long direct = a->direct_calls(), fmm = a->fmm_calls(), fallbacks = a->fmm_fallbacks();
      const auto* w = dynamic_cast<const AutoEvaluator*>(&solver.wake_evaluator());
      if (w && w != a) {
        direct += w->direct_calls();
        fmm += w->fmm_calls();
        fallbacks += w->fmm_fallbacks();
      }
      extra_verify["auto_direct_evaluations"] = direct;
      extra_verify["auto_fmm_evaluations"] = fmm;
      extra_verify["auto_fmm_fallbacks"] = fallbacks;
    }
    extra["wake_segments"] = solver.wake_segments();
    extra["solver"] = {{"lattice", std::string(to_string(c.lattice))},
                       {"linear", c.linear},
                       {"convection", c.convection},
                       {"factorizations", solver.factorizations()},
                       {"rigid", solver.rigid()}};
    if (c.linear == "gmres") {
      const GmresOptions g = resolved_gmres(c);
      const LinearSummary& L = solver.linear_summary();
      nlohmann::json& j = extra["solver"]["gmres"] = gmres_json(g, L);
      j["solves"] = L.solves;
      j["iterations"] = L.last_iterations;
      j["total_iterations"] = L.total_iterations;
      j["max_iterations_used"] = L.max_iterations_used;
      j["residual"] = L.last_residual;
      j["max_residual"] = L.max_residual;
      j["converged"] = L.converged;
      if (!L.converged && !opt.quiet)
        std::fprintf(stderr, "fastwake: warning: GMRES missed its tolerance %.1e in some steps (largest residual %.3e)\n",
                     g.tolerance, L.max_residual);
    }
    extra["dt"] = ts.dt;
    extra["wake"] = {{"root_vortex", c.root_vortex}, {"start_step", c.wake_start_step}, {"max_rows", c.wake_max_rows}};
    if (ts.steps_per_rev > 0) extra["steps_per_revolution"] = ts.steps_per_rev;
  }
  avg.finish();
  report.steps = ts.steps;
  report.window_steps = avg.n;
  report.total_average = avg.total;
  report.groups_average = avg.groups;
  for (auto& s : strip_sum) s /= std::max(1, avg.n);
  write_file_atomic(opt.out_dir / "spanwise.csv", spanwise_csv(cfg.surfaces, strip_sum, cfg, ref, c.freestream));

  report.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json j = extra;
  nlohmann::json extra_evaluator = nlohmann::json::object();
  j["fastwake_version"] = FASTWAKE_VERSION;
  j["case"] = c.name;
  j["case_file"] = c.file.string();
  j["type"] = unsteady ? "unsteady" : "steady";
  j["status"] = "ok";
  j["steps"] = unsteady ? ts.steps : 1;
  j["threads"] = threads;
  j["wall_time_s"] = report.wall_time_s;
  nlohmann::json timing;
  for (const char* k : {"wake_velocity", "convect", "assemble", "solve", "loads", "output"})
    timing[k] = times.seconds.count(k) ? times.seconds.at(k) : 0.0;
  j["timing"] = timing;
  j["bound_panels"] = report.bound_panels;
  j["wake_nodes"] = report.wake_nodes;
  if (c.evaluator == "treecode" || c.evaluator == "fmm" || c.evaluator == "auto") {
    const ResolvedTree r = resolved_tree(c.evaluator, tree_options(c));
    extra_evaluator = {{"tolerance", c.fmm_tolerance}, {"order", r.order}, {"theta", r.theta},
                       {"leaf_size", r.leaf_size}, {"core_epsilon", r.core_epsilon}};
    if (c.evaluator == "auto") {
      extra_evaluator["auto_break_even_interactions"] = auto_break_even_interactions(c.fmm_tolerance);
      extra_evaluator["auto_work_ratio"] = kAutoWorkRatio;
    }
  }
  if (c.fmm_wake_tolerance && c.evaluator != "direct" && c.type == SimulationType::Unsteady) {
    // The wake nodes' own evaluator (UnsteadyOptions::wake_tolerance).
    TreecodeOptions w = tree_options(c);
    w.tolerance = c.wake_tolerance();
    const ResolvedTree r = resolved_tree(c.evaluator, w);
    extra_evaluator["wake_tolerance"] = w.tolerance;
    extra_evaluator["wake_order"] = r.order;
    extra_evaluator["wake_theta"] = r.theta;
    if (c.evaluator == "auto") extra_evaluator["wake_auto_break_even_interactions"] = auto_break_even_interactions(w.tolerance);
  }
  if (c.fmm_segment_split && c.evaluator != "direct") extra_evaluator["segment_split"] = *c.fmm_segment_split;
  j["evaluator"] = {{"name", c.evaluator},
                    {"core_model", std::string(to_string(c.kernel.model))},
                    {"vatistas_n", c.kernel.vatistas_n},
                    {"core_radius", c.core_radius},
                    {"wake_core_radius", c.wake_core_radius.value_or(c.core_radius)}};
  if (unsteady) {
    j["evaluator"]["core_growth"] = c.core_growth;
    if (c.core_growth == "diffusion") {
      j["evaluator"]["kinematic_viscosity"] = *c.kinematic_viscosity;
      j["evaluator"]["core_growth_factor"] = c.core_growth_factor;
      j["evaluator"]["core_growth_rate"] = c.wake_core_growth_rate();
    }
  }
  for (auto& [k, v] : extra_evaluator.items()) j["evaluator"][k] = v;
  for (auto& [k, v] : extra_verify.items()) j["evaluator"][k] = v;
  j["reference"] = {{"density", ref.density}, {"velocity", ref.velocity}, {"area", ref.area},
                    {"length", ref.length}, {"point", {ref.point.x(), ref.point.y(), ref.point.z()}}};
  nlohmann::json fin, av;
  fin["total"] = coeff_json(report.total);
  for (const auto& g : report.groups) fin["groups"][g.name] = group_json(g);
  for (const auto& [name, a] : surface_final) fin["surfaces"][name] = coeff_json(a);
  av["total"] = coeff_json(report.total_average);
  for (const auto& g : report.groups_average) av["groups"][g.name] = group_json(g);
  j["coefficients"]["final"] = fin;
  j["coefficients"]["average"] = av;
  j["coefficients"]["average_window"] = unsteady ? "last " + std::to_string(avg.n) + " steps" : "steady solution (single state)";
  j["coefficients"]["average_steps"] = avg.n;
  write_file_atomic(opt.out_dir / "summary.json", j.dump(2) + "\n");
  return report;
}

}  // namespace fastwake
