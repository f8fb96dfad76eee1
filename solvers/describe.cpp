// `fastwake check`: what a case would run, in words.
#include <algorithm>
#include <functional>
#include <sstream>

#include "solvers/configuration.hpp"
#include "solvers/resources.hpp"

namespace fastwake {

namespace {

void describe_time(std::ostream& os, const CaseSpec& c) {
  const TimeSettings t = resolve_time(c);
  os << "  " << t.steps << " steps of dt = " << t.dt;
  if (t.steps_per_rev > 0)
    os << " (" << t.steps_per_rev << " steps per revolution, " << t.steps / t.steps_per_rev << " revolutions)";
  os << ", convection " << to_string(c.convection) << ", averaging the last " << t.window << " steps\n";
  int rotors = 0;
  for (const SurfaceSpec& s : c.surfaces) rotors += s.is_rotor();
  if (rotors > 1) {
    os << "  time step rule: " << (c.dt ? "simulation.dt" : "the smallest dpsi_deg/omega of the rotors")
       << "; revolutions count the first rotor's turns; per step:";
    for (const SurfaceSpec& s : c.surfaces)
      if (s.is_rotor()) os << " '" << s.name << "' " << s.rotor.omega * t.dt * 180.0 / kPi << " deg";
    os << "\n";
  }
  os << "  wake: free, root vortex " << (c.root_vortex ? "on" : "off") << ", shedding from step " << c.wake_start_step
     << ", "
     << (c.wake_max_rows > 0 ? "at most " + std::to_string(c.wake_max_rows) + " rows" : std::string("all rows kept"))
     << (c.wake_max_distance > 0 ? ", rows farther than " + std::to_string(c.wake_max_distance) + " from the trailing edge dropped"
                                 : std::string())
     << (c.wake_coarsen_after > 0
             ? ", rows older than " + std::to_string(c.wake_coarsen_after) + " merged pairwise (coarsen_after)"
             : std::string())
     << "\n";
}

/// The sections of a blade or wing: mean line, polar, viscous correction (nothing for flat,
/// inviscid sections).
void describe_section(std::ostream& os, const SurfaceSpec& s, const MeanLine& camber) {
  if (camber.flat() && !s.section.polar) return;
  os << "    section:";
  if (!camber.table.empty()) {
    double top = 0;
    for (const auto& [x, z] : camber.table) top = std::abs(z) > std::abs(top) ? z : top;
    os << " tabulated mean line, " << camber.table.size() << " points, largest z/c " << top;
  } else if (camber.m > 0) {
    os << " NACA mean line, camber " << camber.m * 100 << " % at " << camber.p * 100 << " % chord";
  }
  if (!camber.flat())
    os << " (thin-airfoil zero-lift angle " << camber.zero_lift_angle() * 180.0 / kPi << " deg)" << (s.section.polar ? ";" : "");
  if (const Polar* p = s.section.polar.get()) {
    const PolarTable& t = p->tables.front();
    os << " polar " << p->file << " (";
    if (p->by_reynolds()) {
      os << p->tables.size() << " tables, Re " << t.reynolds << " to " << p->tables.back().reynolds << "; ";
    }
    os << t.alpha_deg.size() << " rows, alpha " << t.alpha_deg.front() << " to " << t.alpha_deg.back() << " deg, cl max "
       << t.cl_max() << (p->by_reynolds() ? " at the lowest Re" : "") << "): profile drag"
       << (s.section.viscous_correction ? ", viscous correction of the lattice (solver.viscous)" : ", lattice inviscid");
  }
  os << "\n";
}

void describe_surface(std::ostream& os, const SurfaceSpec& s) {
  const std::string head = "'" + s.name + "' (group '" + s.group + "'): ";
  switch (s.generator) {
    case Generator::Rotor: {
      const RotorParams& p = s.rotor.params;
      os << "  rotor " << head << p.blades << " blades, R " << p.radius << ", c " << p.chord_at(0.75) << " at 0.75 R";
      if (!p.chord_table.empty() || p.taper_ratio != 1.0)
        os << " (" << p.chord_at(p.root_cutout) << " at the root, " << p.chord_at(1.0) << " at the tip, "
           << (p.chord_table.empty() ? "linear taper" : std::to_string(p.chord_table.size()) + "-point chord table") << ")";
      os << ", collective " << p.collective_deg << " deg, twist ";
      if (p.twist_table.empty()) os << p.twist_deg << " deg";
      else
        os << std::to_string(p.twist_table.size()) << "-point table (pitch " << p.pitch_deg_at(p.root_cutout)
           << " deg at the root, " << p.pitch_deg_at(1.0) << " deg at the tip)";
      os << ", precone " << p.precone_deg << " deg, "
         << s.rotor.omega << " rad/s " << (p.counter_clockwise ? "ccw" : "cw") << ", " << p.chordwise_panels << " x "
         << p.spanwise_panels << " panels per blade";
      if (s.mirror)
        os << ", the mirror image of '" << s.mirror->of << "' across the " << s.mirror->plane << " plane of "
           << (s.mirror->frame.empty() ? std::string("the case axes") : "frame '" + s.mirror->frame + "'");
      else
        os << ", hub at " << s.rotor.hub_origin.transpose() << ", angles " << s.rotor.hub_orientation_deg.transpose()
           << " deg in " << (s.frame.empty() ? std::string("the case axes") : "frame '" + s.frame + "'");
      os << "\n";
      describe_section(os, s, p.camber);
      return;
    }
    case Generator::Sphere: {
      const SphereParams& p = s.sphere;
      os << "  closed surface " << head << "sphere, radius " << p.radius << ", center " << p.center.transpose() << ", "
         << (p.mesh == SphereMesh::LatLong
                 ? "lat-long " + std::to_string(p.latitude_panels) + " x " + std::to_string(p.longitude_panels)
                 : "cube sphere 6 x " + std::to_string(p.cube_divisions) + "^2")
         << ", " << p.num_panels() << " panels, no wake\n";
      return;
    }
    case Generator::Fuselage: {
      const FuselageParams& p = s.fuselage;
      os << "  closed surface " << head << "fuselage, length " << p.length << ", max diameter " << p.max_diameter
         << ", nose " << to_string(p.nose) << " " << p.nose_length << ", tail " << to_string(p.tail)
         << " " << p.tail_length << ", height ratio " << p.height_ratio << ", "
         << p.axial_panels << " x " << p.circumferential_panels << " panels, no wake\n";
      return;
    }
    case Generator::Mesh:
      if (s.lifting_mesh) {
        const StructuredGrid& g = *s.lifting_mesh->grid;
        os << "  surface " << head << "mesh " << s.mesh_file << ", " << g.chordwise << " x " << g.spanwise
           << " panels (chordwise x spanwise), mean chord " << s.lifting_mesh->chord << ", trailing edge from "
           << (s.trailing_edge == "lines" ? std::string("the file's lines") : "the side furthest along " + s.trailing_edge) << "\n";
        return;
      }
      os << "  closed surface " << head << "mesh " << s.mesh_file << ", " << s.imported.num_nodes() << " nodes, "
         << s.imported.num_panels() << " panels, no wake\n";
      return;
    case Generator::FlatPlate:
      os << "  surface " << head << to_string(s.generator) << ", span " << s.plate.span << ", chord " << s.plate.chord;
      if (!s.plate.chord_table.empty() || s.plate.taper_ratio != 1.0)
        os << " at the root, " << s.plate.chord_at(1.0) << " at the tips ("
           << (s.plate.chord_table.empty() ? "linear taper" : std::to_string(s.plate.chord_table.size()) + "-point chord table")
           << ")";
      os << ", alpha " << s.plate.alpha_deg << " deg";
      if (!s.plate.twist_table.empty())
        os << ", twist " << s.plate.twist_table.size() << "-point table (" << s.plate.twist_deg_at(0.0) << " deg at the root, "
           << s.plate.twist_deg_at(1.0) << " deg at the tips)";
      os << ", " << s.plate.chordwise_panels << " x " << s.plate.spanwise_panels << " panels ("
         << to_string(s.plate.chordwise_spacing) << " x " << to_string(s.plate.spanwise_spacing) << ")\n";
      describe_section(os, s, s.plate.camber);
      return;
  }
}

void describe_solver(std::ostream& os, const CaseSpec& c) {
  os << "  lattice " << to_string(c.lattice) << ", evaluator " << to_string(c.evaluator) << ", linear "
     << to_string(c.linear) << ", core " << to_string(c.kernel.model) << " (n = " << c.kernel.vatistas_n
     << ", rc = " << c.core_radius << ", wake rc = " << c.wake_core_radius.value_or(c.core_radius) << ")\n";
  for (const CaseSpec::ImageSpec& image : c.images) {
    const ImagePlane& p = image.plane;
    if (p.symmetry)
      os << "  symmetry plane through the origin, normal " << p.normal.transpose()
         << ": every segment has its mirror image; totals and wing groups include the mirror half\n";
    else
      os << "  ground plane through " << p.point.transpose() << ", normal " << p.normal.transpose()
         << ": every segment has its image; wake nodes crossing it go back to their mirror positions\n";
  }
  if (c.images.size() == 2) os << "  both planes: every segment has three images\n";
  if (c.force_method == ForceMethod::Pressure &&
      std::any_of(c.surfaces.begin(), c.surfaces.end(), [](const SurfaceSpec& s) { return s.is_rotor() && s.section.polar; }))
    os << "  note: loads.force = \"pressure\" with a blade polar: the induced torque carries the normal force's tilt "
          "(docs/theory.md, \"Loads\"); loads.force = \"kutta-joukowski\" gives the power and FM\n";
  if (std::any_of(c.surfaces.begin(), c.surfaces.end(), [](const SurfaceSpec& s) { return s.section.viscous_correction; }))
    os << "  viscous correction: section cl to within " << c.viscous.tolerance << ", at most " << c.viscous.max_iterations
       << " corrections per solve, relaxation " << c.viscous.relaxation << "\n";
  if (c.type == SimulationType::Unsteady && c.core_growth == CoreGrowth::Diffusion)
    os << "  wake cores grow by diffusion: rc² = rc_wake² + 4·α·δ·ν·age with ν = " << *c.kinematic_viscosity
       << ", δ = " << c.core_growth_factor << " (d(rc²)/dt = " << c.wake_core_growth_rate() << ")\n";
}

void describe_gmres(std::ostream& os, const CaseSpec& c) {
  os << "  gmres: tolerance " << resolved_gmres(c).tolerance << ", restart " << c.gmres_restart << ", at most "
     << c.gmres_max_iterations << " products, matvec " << to_string(c.gmres_matvec) << ", preconditioner "
     << to_string(c.gmres_preconditioner);
  if (c.gmres_preconditioner == GmresPreconditioner::NearField) os << " (radius " << c.gmres_near_radius << " panel sizes)";
  os << "\n";
}

/// The frame tree: each frame under its parent, with the surfaces attached to it.
void describe_frames(std::ostream& os, const CaseSpec& c) {
  if (c.frames.empty()) return;
  os << "  frames (origin and 3-1-2 angles in the parent's axes):\n";
  auto attached = [&](const std::string& frame) {
    std::string names;
    for (const SurfaceSpec& s : c.surfaces)
      if (s.frame == frame && !s.mirror) names += (names.empty() ? "" : ", ") + s.name;
    return names;
  };
  const std::function<void(const std::string&, int)> tree = [&](const std::string& parent, int depth) {
    for (const FrameSpec& f : c.frames) {
      if (f.parent != parent) continue;
      os << "    " << std::string(static_cast<size_t>(2 * depth), ' ') << f.name << ": origin " << f.origin.transpose()
         << ", angles " << f.orientation_deg.transpose() << " deg";
      if (!f.velocity.isZero(0)) os << ", velocity " << f.velocity.transpose();
      if (!f.omega.isZero(0)) os << ", omega " << f.omega.transpose() << " rad/s";
      if (f.slow_start_steps > 1) os << " (slow start over " << f.slow_start_steps << " steps)";
      const std::string names = attached(f.name);
      if (!names.empty()) os << "; surfaces " << names;
      os << "\n";
      tree(f.name, depth + 1);
    }
  };
  os << "    (case axes)";
  if (const std::string names = attached(""); !names.empty()) os << "; surfaces " << names;
  os << "\n";
  tree("", 1);
}

}  // namespace

std::string describe_case(const CaseSpec& c) {
  const Configuration cfg = build_configuration(c);
  const ReferenceValues ref = resolve_reference(c, cfg.surfaces);
  std::ostringstream os;
  const bool unsteady = c.type == SimulationType::Unsteady;
  os << "case '" << c.name << "' (" << c.file.string() << "): "
     << (unsteady ? "unsteady free-wake vortex-lattice simulation" : "steady vortex-lattice solution") << "\n";
  os << "  free stream " << c.freestream.transpose() << ", density " << c.density;
  if (c.freestream_from_ratios)
    os << " (from freestream.advance_ratio and climb_ratio: flight along +x, climb along +z, on the first rotor's tip speed)";
  os << "\n";
  os << "  reference: V " << ref.velocity << ", area " << ref.area << ", length " << ref.length << ", point "
     << ref.point.transpose() << "\n";
  describe_solver(os, c);
  if (unsteady)
    describe_time(os, c);
  else if (std::any_of(cfg.surfaces.begin(), cfg.surfaces.end(), [](const Surface& s) { return s.lifting; }))
    os << "  wake: flat, " << resolve_wake_length(c, cfg.surfaces, ref) << " long along the free stream\n";
  else
    os << "  wake: none (closed bodies only)\n";
  int panels = 0;
  for (const Surface& s : cfg.surfaces) panels += s.mesh.num_panels();
  for (const SurfaceSpec& s : c.surfaces) describe_surface(os, s);
  describe_frames(os, c);
  os << "  " << panels << " bound panels in all\n";
  {
    std::string source;
    const double limit = memory_limit(c, source);
    os << "  memory: " << estimate_resources(c).describe() << "; limit " << format_bytes(limit) << " (" << source << ")\n";
  }
  if (c.linear == LinearSolverKind::Gmres) describe_gmres(os, c);
  if (c.probes.cols() > 0) os << "  " << c.probes.cols() << " velocity probes (probes.csv)\n";
  // What the run writes besides loads.csv, spanwise.csv and summary.json (docs/cli.md).
  std::string files;
  if (c.vtk)
    files += std::string(", vtk/ (") + (c.vtk_encoding == VtkEncoding::Ascii ? "ASCII" : "binary") +
             (unsteady ? ", every " + std::to_string(c.vtk_every) + " steps" : std::string()) + ")";
  if (c.tecplot) files += ", tecplot/";
  if (c.hdf5) files += ", results.h5";
  if (c.checkpoint_every > 0)
    files += ", checkpoint.h5 every " + std::to_string(c.checkpoint_every) + " steps (fastwake run --restart DIR goes on from it)";
  if (!files.empty()) os << "  also writes" << files.substr(1) << "\n";
  return os.str();
}

}  // namespace fastwake
