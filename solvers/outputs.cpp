#include "solvers/outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/writers.hpp"
#include "fmm/fmm.hpp"
#include "solvers/checkpoint.hpp"
#include "solvers/simulation.hpp"

namespace fastwake {

std::vector<std::string> output_files() {
  return {"loads.csv", "summary.json", "spanwise.csv", "azimuthal.csv", "probes.csv", "trim.json", "vtk", "tecplot",
          "results.h5", "checkpoint.h5", "checkpoint.h5.partial"};
}

namespace {

/// The columns of loads.csv, and one step's values (shared by loads.csv and results.h5).
struct LoadsColumns {
  std::vector<std::string> header;
  std::vector<bool> profile;  ///< per group: a CQ_profile column (rotors with a section polar)
  bool verify = false;        ///< a verify_rel_l2 column (NaN where not measured)

  explicit LoadsColumns(const RunContext& ctx)
      : header{"step", "time", "CFx", "CFy", "CFz", "CMx", "CMy", "CMz"},
        verify(ctx.c.type == SimulationType::Unsteady && ctx.c.evaluator != EvaluatorKind::Direct && ctx.c.fmm_verify_every > 0) {
    for (const auto& g : ctx.cfg.groups) {
      for (const char* k : {"CFx", "CFy", "CFz", "CMx", "CMy", "CMz"}) header.push_back(g + "." + k);
      if (ctx.cfg.rotor_sum(g)) {
        header.push_back(g + ".CT");
        header.push_back(g + ".CQ");
      } else if (ctx.cfg.rotor(g)) {
        header.push_back(g + ".CT");
        header.push_back(g + ".CQ");
        if (ctx.cfg.rotor(g)->polar) header.push_back(g + ".CQ_profile");
        if (ctx.cfg.hub_moments)
          for (const char* k : {"CMx_hub", "CMy_hub", "CMz_hub"}) header.push_back(g + "." + k);
      }
    }
    for (const auto& g : ctx.cfg.groups) profile.push_back(ctx.cfg.rotor(g) && ctx.cfg.rotor(g)->polar);
    if (verify) header.push_back("verify_rel_l2");
  }

  /// The values of `header`, the step first.
  std::vector<double> row(const StepRecord& r) const {
    std::vector<double> v{static_cast<double>(r.step), r.time};
    auto six = [&](const Coefficients& c) {
      for (int i = 0; i < 3; ++i) v.push_back(c.CF(i));
      for (int i = 0; i < 3; ++i) v.push_back(c.CM(i));
    };
    six(r.coefficients.total.body);
    for (const auto& g : r.coefficients.groups) {
      six(g.c.body);
      if (g.rotor) {
        v.push_back(g.CT);
        v.push_back(g.CQ);
        if (profile[static_cast<size_t>(&g - r.coefficients.groups.data())]) v.push_back(g.CQ_profile);
        if (g.hub)
          for (int i = 0; i < 3; ++i) v.push_back(g.CM_hub(i));
      }
    }
    if (verify) v.push_back(r.verify_error);
    return v;
  }
};

/// loads.csv: one row per step, appended and flushed every step, so a stopped run keeps its history.
class LoadsCsv final : public Output {
 public:
  explicit LoadsCsv(const RunContext& ctx) : columns_(ctx) {
    const std::vector<std::string>& header = columns_.header;
    const std::filesystem::path file = ctx.dir / "loads.csv";
    std::string head;
    for (size_t i = 0; i < header.size(); ++i) head += (i ? "," : "") + header[i];
    if (ctx.restart_step >= 0) {
      // A restarted run: the rows up to its checkpoint's step stay, the later ones (written after
      // the checkpoint, before the run stopped) go; then the run appends.
      std::ifstream in(file);
      std::string line, kept;
      if (!std::getline(in, line) || line != head)
        throw std::runtime_error(file.string() + ": not the loads.csv of this case (its header differs); cannot restart into it");
      kept = line + "\n";
      const auto commas = std::count(head.begin(), head.end(), ',');
      while (std::getline(in, line)) {
        // A row cut short by the stop (it has fewer columns) was the last one written.
        if (std::count(line.begin(), line.end(), ',') != commas) break;
        if (std::stol(line.substr(0, line.find(','))) > ctx.restart_step) break;
        kept += line + "\n";
      }
      in.close();
      write_file_atomic(file, kept);
      out_.open(file, std::ios::app);
    } else {
      out_.open(file, std::ios::trunc);
      if (out_) out_ << head << "\n";
    }
    if (!out_) throw std::runtime_error("cannot write " + file.string());
  }

  void step(const StepRecord& r) override {
    const std::vector<double> v = columns_.row(r);
    out_ << r.step;
    const size_t last = columns_.verify ? v.size() - 1 : v.size();
    for (size_t i = 1; i < last; ++i) out_ << ',' << csv_number(v[i]);
    if (columns_.verify) {
      if (std::isnan(v.back())) out_ << ",";
      else out_ << ',' << csv_number(v.back());
    }
    out_ << "\n";
    out_.flush();
  }

 private:
  LoadsColumns columns_;
  std::ofstream out_;
};

/// results.h5 (output.hdf5): loads.csv's time histories at full precision, one dataset per
/// column ("loads.<column>", one value per step), written at the end of a successful run.
class ResultsHdf5 final : public Output {
 public:
  explicit ResultsHdf5(const RunContext& ctx) : ctx_(ctx), columns_(ctx) {}
  void step(const StepRecord& r) override { rows_.push_back(columns_.row(r)); }
  void finish(Simulation& sim, const RunReport&) override {
    ScopedTimer t(sim.times(), "output");
    Checkpoint f;
    f.step = rows_.empty() ? -1 : static_cast<int>(rows_.back()[0]);
    for (size_t c = 0; c < columns_.header.size(); ++c) {
      std::vector<double> v;
      for (const auto& row : rows_) v.push_back(row[c]);
      f.put("loads." + columns_.header[c], v);
    }
    f.put_string("case.name", ctx_.c.name);
    f.put_string("case.effective_toml", ctx_.c.effective_toml);
    f.write(ctx_.dir / "results.h5", "fastwake-results");
  }
  void save(Checkpoint& c) const override {
    std::vector<double> all;
    for (const auto& row : rows_) all.insert(all.end(), row.begin(), row.end());
    c.put("results.rows", all, static_cast<long>(rows_.size()));
  }
  void restore(const Checkpoint& c) override {
    const Eigen::MatrixXd m = c.matrix("results.rows");
    rows_.assign(static_cast<size_t>(m.rows()), std::vector<double>(static_cast<size_t>(m.cols())));
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index k = 0; k < m.cols(); ++k) rows_[static_cast<size_t>(r)][static_cast<size_t>(k)] = m(r, k);
  }

 private:
  const RunContext& ctx_;
  LoadsColumns columns_;
  std::vector<std::vector<double>> rows_;
};

/// vtk/: surfaces (dCp, G, normals) and wakes (G, and rc when cores grow) every output.every
/// steps and at the last, and the .pvd series; on a fault, the state it stopped in.
class VtkSeries final : public Output {
 public:
  explicit VtkSeries(const RunContext& ctx)
      : dir_(ctx.dir / "vtk"), every_(ctx.c.vtk_every), encoding_(ctx.c.vtk_encoding), pvd_(ctx.c.file.stem().string() + ".pvd") {}

  void step(const StepRecord& r) override {
    if (r.step % every_ == 0 || r.last) write(r.step, r.time, r.state);
  }
  void fault(int step, double time, const Snapshot& st) override {
    if (st.empty()) return;
    // A fault before the step's loads were computed (a singular matrix at step 0) leaves no state
    // whose panels and loads match: there is nothing to show.
    long rings = 0;
    for (size_t k = 0; k < st.lattices.size(); ++k) {
      rings += st.lattices[k]->num_rings();
      if (st.G[k].size() != st.lattices[k]->num_rings()) return;
    }
    if (!st.panels || st.panels->dcp.size() != rings || st.panels->force.cols() != rings) return;
    try {
      write(step, time, st);
    } catch (const std::exception&) {
      // The fault is what the user needs to see; a state that cannot be written adds nothing.
    }
  }
  void save(Checkpoint& c) const override {
    std::vector<double> times;
    std::vector<long> parts;
    std::vector<std::string> files;
    for (const PvdEntry& e : entries_) {
      times.push_back(e.time);
      parts.push_back(e.part);
      files.push_back(e.file);
    }
    c.put("vtk.times", times);
    c.put_ints("vtk.parts", parts);
    c.put_strings("vtk.files", files);
    c.put_int("vtk.last_step", last_step_);
  }
  void restore(const Checkpoint& c) override {
    const std::vector<double>& times = c.doubles("vtk.times");
    const std::vector<long>& parts = c.ints("vtk.parts");
    const std::vector<std::string> files = c.strings("vtk.files");
    if (times.size() != parts.size() || times.size() != files.size()) throw std::runtime_error("checkpoint: inconsistent vtk entries");
    entries_.clear();
    for (size_t i = 0; i < times.size(); ++i) entries_.push_back({times[i], static_cast<int>(parts[i]), files[i]});
    last_step_ = static_cast<int>(c.integer("vtk.last_step"));
  }

 private:
  void write(int step, double time, const Snapshot& st);
  Eigen::MatrixXd wake_core_radii(const WakeStrip& w, const CoreRadii& cores) const;

  std::filesystem::path dir_;
  int every_;
  VtkEncoding encoding_;
  std::string pvd_;
  std::vector<PvdEntry> entries_;
  int last_step_ = -1;
};

Eigen::MatrixXd VtkSeries::wake_core_radii(const WakeStrip& w, const CoreRadii& cores) const {
  // Ring (r, k) spans rows r and r + 1: its core radius is that of its trailing sides' age r + 1/2.
  Eigen::MatrixXd rc(1, w.num_rings());
  for (int r = 0; r < w.rows(); ++r)
    for (int k = 0; k + 1 < w.width; ++k) rc(0, w.ring(r, k)) = cores.wake_at(r + 0.5);
  return rc;
}

void VtkSeries::write(int step, double time, const Snapshot& st) {
  if (step == last_step_) return;
  last_step_ = step;
  std::filesystem::create_directories(dir_);
  char tag[16];
  std::snprintf(tag, sizeof tag, "%06d", step);
  int part = 0;
  for (size_t s = 0; s < st.surfaces->size(); ++s) {
    const Lattice& L = *st.lattices[s];
    const std::string base = (*st.surfaces)[s].name;
    const Eigen::MatrixXd G = st.G[s].transpose();
    const Eigen::MatrixXd dcp = st.panels->dcp.segment(st.offset[s], L.num_rings()).transpose();
    const std::string sf = base + "_surface_" + tag + ".vtp";
    write_file_atomic(dir_ / sf, vtp_polydata(L.nodes, L.rings, {{"dCp", dcp}, {"G", G}, {"normal", L.normals}}, encoding_));
    entries_.push_back({time, part++, sf});
    const WakeStrip& w = *st.wakes[s];
    if (w.num_rings() == 0) continue;
    const std::string wf = base + "_wake_" + tag + ".vtp";
    std::vector<CellField> fields{{"G", st.wake_gamma[s].transpose()}};
    if (st.cores) fields.push_back({"rc", wake_core_radii(w, *st.cores)});
    write_file_atomic(dir_ / wf, vtp_polydata(w.nodes, w.rings(), fields, encoding_));
    entries_.push_back({time, part++, wf});
  }
  write_file_atomic(dir_ / pvd_, pvd_collection(entries_));
}

/// tecplot/: Tecplot ASCII files of the surfaces (dCp, G, normal) and of the wakes (G) at the
/// steps vtk/ writes, one FEQUADRILATERAL zone per surface or wake (output.tecplot).
class TecplotSeries final : public Output {
 public:
  explicit TecplotSeries(const RunContext& ctx) : ctx_(ctx), dir_(ctx.dir / "tecplot") {}
  void step(const StepRecord& r) override {
    if (r.step % ctx_.c.vtk_every == 0 || r.last) write(r.step, r.time, r.state);
  }

 private:
  void write(int step, double time, const Snapshot& st) const {
    std::filesystem::create_directories(dir_);
    char tag[16];
    std::snprintf(tag, sizeof tag, "%06d", step);
    // The header needs the fields' names and component counts only.
    const Eigen::MatrixXd scalar(1, 0), vector(3, 0);
    std::string surfaces = tecplot_header(ctx_.c.name + ": surfaces", {{"dCp", scalar}, {"G", scalar}, {"normal", vector}});
    std::string wakes = tecplot_header(ctx_.c.name + ": wakes", {{"G", scalar}});
    int wake_zones = 0;
    for (size_t s = 0; s < st.surfaces->size(); ++s) {
      const Lattice& L = *st.lattices[s];
      const std::string& name = (*st.surfaces)[s].name;
      const Eigen::MatrixXd G = st.G[s].transpose();
      const Eigen::MatrixXd dcp = st.panels->dcp.segment(st.offset[s], L.num_rings()).transpose();
      surfaces += tecplot_zone(name, L.nodes, L.rings, {{"dCp", dcp}, {"G", G}, {"normal", L.normals}}, time,
                               static_cast<int>(s) + 1);
      const WakeStrip& w = *st.wakes[s];
      if (w.num_rings() == 0) continue;
      wakes += tecplot_zone(name + " wake", w.nodes, w.rings(), {{"G", st.wake_gamma[s].transpose()}}, time, static_cast<int>(s) + 1);
      ++wake_zones;
    }
    write_file_atomic(dir_ / ("surfaces_" + std::string(tag) + ".dat"), surfaces);
    if (wake_zones > 0) write_file_atomic(dir_ / ("wakes_" + std::string(tag) + ".dat"), wakes);
  }

  const RunContext& ctx_;
  std::filesystem::path dir_;
};

/// spanwise.csv: per strip of every structured surface, averaged over the window. Forces are
/// accumulated in the surface's own (body) axes, so rotating blades average consistently.
class SpanwiseCsv final : public Output {
 public:
  explicit SpanwiseCsv(const RunContext& ctx) : ctx_(ctx), sum_(ctx.cfg.surfaces.size()) {}

  void step(const StepRecord& r) override {
    if (!r.in_window) return;
    ++count_;
    for (size_t s = 0; s < ctx_.cfg.surfaces.size(); ++s) {
      if (!ctx_.cfg.surfaces[s].grid) continue;
      const Points f = r.state.poses[s].R.transpose() * strip_forces(r.state, s);
      if (sum_[s].cols() == 0) sum_[s] = Points::Zero(3, f.cols());
      sum_[s] += f;
    }
  }
  void finish(Simulation&, const RunReport&) override;
  void save(Checkpoint& c) const override {
    c.put_int("spanwise.count", count_);
    for (size_t s = 0; s < sum_.size(); ++s) c.put("spanwise.sum." + std::to_string(s), Eigen::MatrixXd(sum_[s]));
  }
  void restore(const Checkpoint& c) override {
    count_ = static_cast<int>(c.integer("spanwise.count"));
    for (size_t s = 0; s < sum_.size(); ++s) sum_[s] = c.matrix("spanwise.sum." + std::to_string(s));
  }

 private:
  /// Per-strip forces of structured surfaces (3 × spanwise strips).
  static Points strip_forces(const Snapshot& st, size_t s) {
    const StructuredGrid g = *(*st.surfaces)[s].grid;
    Points f = Points::Zero(3, g.spanwise);
    for (int j = 0; j < g.spanwise; ++j)
      for (int i = 0; i < g.chordwise; ++i) f.col(j) += st.panels->force.col(st.offset[s] + g.panel(i, j));
    return f;
  }
  void blade_rows(CsvTable& t, const Surface& surf, const Points& force, const RotorGroup& rotor) const;
  void wing_rows(CsvTable& t, const Surface& surf, const Points& force) const;

  const RunContext& ctx_;
  std::vector<Points> sum_;
  int count_ = 0;
};

void SpanwiseCsv::finish(Simulation&, const RunReport&) {
  CsvTable t({"surface", "r_over_R", "cl", "dCT_dr"});
  for (size_t s = 0; s < ctx_.cfg.surfaces.size(); ++s) {
    const Surface& surf = ctx_.cfg.surfaces[s];
    if (!surf.grid || sum_[s].cols() == 0) continue;
    const Points force = sum_[s] / std::max(1, count_);
    if (const RotorGroup* rotor = ctx_.cfg.rotor(surf.group)) blade_rows(t, surf, force, *rotor);
    else wing_rows(t, surf, force);
  }
  write_file_atomic(ctx_.dir / "spanwise.csv", t.str());
}

void SpanwiseCsv::blade_rows(CsvTable& t, const Surface& surf, const Points& force, const RotorGroup& rotor) const {
  // Blade in hub axes: radius along the blade's span axis (in the hub plane), so the chordwise
  // offset of the strip's points from the pitch axis does not count; thrust along +z.
  const double W = rotor.omega, R = rotor.radius, rho = ctx_.ref.density;
  const BladeStrips blade = blade_strips(surf);
  for (size_t j = 0; j < blade.strips.size(); ++j) {
    const BladeStrip& s = blade.strips[j];
    const double thrust = force(2, static_cast<Eigen::Index>(j));
    const double dct = thrust / (rho * kPi * W * W * std::pow(R, 4)) / (s.dr() / R);
    t.add_row(surf.name, {s.r() / R, s.cl(thrust, rho, W), dct});
  }
}

void SpanwiseCsv::wing_rows(CsvTable& t, const Surface& surf, const Points& force) const {
  // Spanwise station from the arc length along the leading edge, mapped to [−1, 1].
  const StructuredGrid g = *surf.grid;
  const Eigen::VectorXd areas = panel_geometry(surf.mesh.nodes, surf.mesh.panels).areas;
  const Vec3 lift = lift_direction(ctx_.c.freestream);
  std::vector<double> arc(static_cast<size_t>(g.spanwise + 1), 0.0);
  for (int j = 1; j <= g.spanwise; ++j)
    arc[static_cast<size_t>(j)] = arc[static_cast<size_t>(j - 1)] +
                                  (surf.mesh.nodes.col(g.node(0, j)) - surf.mesh.nodes.col(g.node(0, j - 1))).norm();
  const double total = arc.back();
  for (int j = 0; j < g.spanwise; ++j) {
    double a = 0;
    for (int i = 0; i < g.chordwise; ++i) a += areas(g.panel(i, j));
    const double eta = (arc[static_cast<size_t>(j)] + arc[static_cast<size_t>(j + 1)]) / total - 1.0;
    t.add_row(surf.name, {eta, force.col(j).dot(lift) / (ctx_.ref.dynamic_pressure() * a), std::nan("")});
  }
}

/// azimuthal.csv: rotor blades' strip loads at every step of the window, with the blade's azimuth,
/// for forward flight (an r–ψ map; `fastwake plot` draws it). ψ is measured about the hub axis in
/// the sense of rotation from the direction the air leaves the disc (the free stream relative to
/// the hub, projected on the disc; the case's x without one): ψ = 0 at the tail, 90° advancing.
class AzimuthalCsv final : public Output {
 public:
  explicit AzimuthalCsv(const RunContext& ctx) : ctx_(ctx), table_({"surface", "step", "psi_deg", "r_over_R", "cl", "dCT_dr"}) {
    // The blades' strips in hub axes, made once: they do not change as the blades turn.
    for (const Surface& surf : ctx.cfg.surfaces)
      strips_.push_back(surf.grid && ctx.cfg.rotor(surf.group) ? blade_strips(surf) : BladeStrips{});
  }

  void step(const StepRecord& r) override {
    if (!r.in_window) return;
    for (size_t s = 0; s < ctx_.cfg.surfaces.size(); ++s) {
      const Surface& surf = ctx_.cfg.surfaces[s];
      const RotorGroup* rotor = ctx_.cfg.rotor(surf.group);
      if (!surf.grid || !rotor) continue;
      const Pose& pose = r.state.poses[s];
      const BladeStrips& blade = strips_[s];
      const Vec3 axis = pose.R * Vec3::UnitZ(), e = pose.R * blade.span_axis;
      Vec3 d = ctx_.c.freestream - pose.velocity;
      d -= d.dot(axis) * axis;
      if (!(d.norm() > 1e-12 * std::max(1.0, ctx_.c.freestream.norm()))) d = Vec3::UnitX() - axis.x() * axis;
      const double sense = rotor->counter_clockwise ? 1.0 : -1.0;
      double psi = std::atan2(sense * axis.dot(d.cross(e)), d.dot(e)) * 180.0 / kPi;
      if (psi < 0) psi += 360.0;
      const StructuredGrid g = *surf.grid;
      const double W = rotor->omega, R = rotor->radius, rho = ctx_.ref.density;
      for (int j = 0; j < g.spanwise; ++j) {
        double thrust = 0;
        for (int i = 0; i < g.chordwise; ++i) thrust += Vec3(r.state.panels->force.col(r.state.offset[s] + g.panel(i, j))).dot(axis);
        const BladeStrip& st = blade.strips[static_cast<size_t>(j)];
        table_.add_row(surf.name, {static_cast<double>(r.step), psi, st.r() / R, st.cl(thrust, rho, W),
                                   thrust / (rho * kPi * W * W * std::pow(R, 4)) / (st.dr() / R)});
      }
    }
  }
  void finish(Simulation&, const RunReport&) override {
    if (!ctx_.c.has_rotor()) return;
    write_file_atomic(ctx_.dir / "azimuthal.csv", table_.str());
  }
  void save(Checkpoint& c) const override { c.put_strings("azimuthal.rows", table_.rows()); }
  void restore(const Checkpoint& c) override { table_.set_rows(c.strings("azimuthal.rows")); }

 private:
  const RunContext& ctx_;
  CsvTable table_;
  std::vector<BladeStrips> strips_;  ///< per surface (empty for non-blades)
};

/// probes.csv: x,y,z,u,v,w at the final step (or, with output.probes_average, their mean over the
/// averaging window's steps), one row per probe.
class ProbesCsv final : public Output {
 public:
  explicit ProbesCsv(const RunContext& ctx) : ctx_(ctx) {}
  void step(const StepRecord& r) override {
    if (!ctx_.c.probes_average || !r.in_window || !r.simulation || ctx_.c.probes.cols() == 0) return;
    Points u;
    r.simulation->velocity_at(ctx_.c.probes, u);
    if (count_ == 0) sum_ = Points::Zero(3, u.cols());
    sum_ += u;
    ++count_;
  }
  void finish(Simulation& sim, const RunReport&) override {
    ScopedTimer t(sim.times(), "output");
    const Points& x = ctx_.c.probes;
    Points u;
    if (ctx_.c.probes_average && count_ > 0) u = sum_ / count_;
    else sim.velocity_at(x, u);
    std::string out = "x,y,z,u,v,w\n";
    for (Eigen::Index i = 0; i < x.cols(); ++i) {
      for (int k = 0; k < 3; ++k) out += csv_number(x(k, i)) + ",";
      for (int k = 0; k < 3; ++k) out += csv_number(u(k, i)) + (k < 2 ? "," : "\n");
    }
    write_file_atomic(ctx_.dir / "probes.csv", out);
  }
  void save(Checkpoint& c) const override {
    c.put_int("probes.count", count_);
    c.put("probes.sum", Eigen::MatrixXd(sum_));
  }
  void restore(const Checkpoint& c) override {
    count_ = static_cast<int>(c.integer("probes.count"));
    sum_ = c.matrix("probes.sum");
  }

 private:
  const RunContext& ctx_;
  Points sum_;
  int count_ = 0;
};

/// summary.json: the case, its settings, timing, wake size and coefficients (final and averaged).
class SummaryJson final : public Output {
 public:
  explicit SummaryJson(const RunContext& ctx) : ctx_(ctx) {}
  void step(const StepRecord& r) override {
    if (r.last) surfaces_ = surface_coefficients(r.state, ctx_.ref, ctx_.c.freestream);
  }
  void finish(Simulation& sim, const RunReport& report) override;

 private:
  nlohmann::json evaluator() const;
  nlohmann::json coefficients(const RunReport& report) const;

  const RunContext& ctx_;
  std::vector<std::pair<std::string, AeroCoefficients>> surfaces_;
};

nlohmann::json coefficient_json(const AeroCoefficients& a) {
  return {{"CFx", a.body.CF.x()}, {"CFy", a.body.CF.y()}, {"CFz", a.body.CF.z()},
          {"CMx", a.body.CM.x()}, {"CMy", a.body.CM.y()}, {"CMz", a.body.CM.z()},
          {"CL", a.CL},           {"CD", a.CD},           {"CY", a.CY}};
}

nlohmann::json group_json(const GroupCoefficients& g) {
  nlohmann::json j = coefficient_json(g.c);
  if (g.rotor) {
    j["CT"] = g.CT;
    j["CQ"] = g.CQ;
    j["CP"] = g.CQ;
    j["CQ_induced"] = g.CQ - g.CQ_profile;
    j["CQ_profile"] = g.CQ_profile;
    j["FM"] = figure_of_merit(g);
    j["mu"] = g.mu;
    j["lambda_c"] = g.lambda_c;
  }
  if (g.hub) {
    j["CMx_hub"] = g.CM_hub.x();
    j["CMy_hub"] = g.CM_hub.y();
    j["CMz_hub"] = g.CM_hub.z();
  }
  return j;
}

nlohmann::json SummaryJson::evaluator() const {
  const CaseSpec& c = ctx_.c;
  const bool unsteady = c.type == SimulationType::Unsteady;
  nlohmann::json j = {{"name", std::string(to_string(c.evaluator))},
                      {"core_model", std::string(to_string(c.kernel.model))},
                      {"vatistas_n", c.kernel.vatistas_n},
                      {"core_radius", c.core_radius},
                      {"wake_core_radius", c.wake_core_radius.value_or(c.core_radius)}};
  if (unsteady) {
    j["core_growth"] = std::string(to_string(c.core_growth));
    if (c.core_growth == CoreGrowth::Diffusion) {
      j["kinematic_viscosity"] = *c.kinematic_viscosity;
      j["core_growth_factor"] = c.core_growth_factor;
      j["core_growth_rate"] = c.wake_core_growth_rate();
    }
  }
  if (c.evaluator == EvaluatorKind::Direct) return j;
  const ResolvedTree r = resolved_tree(c.evaluator, tree_options(c));
  j.update({{"tolerance", c.fmm_tolerance}, {"order", r.order}, {"theta", r.theta}, {"leaf_size", r.leaf_size},
            {"core_epsilon", r.core_epsilon}});
  if (c.evaluator == EvaluatorKind::Auto) {
    j["auto_break_even_interactions"] = auto_break_even_interactions(c.fmm_tolerance);
    j["auto_work_ratio"] = kAutoWorkRatio;
  }
  if (c.fmm_wake_tolerance && unsteady) {
    // The wake nodes' own evaluator (UnsteadyOptions::wake_tolerance).
    TreecodeOptions w = tree_options(c);
    w.tolerance = c.wake_tolerance();
    const ResolvedTree rw = resolved_tree(c.evaluator, w);
    j.update({{"wake_tolerance", w.tolerance}, {"wake_order", rw.order}, {"wake_theta", rw.theta}});
    if (c.evaluator == EvaluatorKind::Auto)
      j["wake_auto_break_even_interactions"] = auto_break_even_interactions(w.tolerance);
  }
  if (c.fmm_segment_split) j["segment_split"] = *c.fmm_segment_split;
  return j;
}

nlohmann::json SummaryJson::coefficients(const RunReport& report) const {
  nlohmann::json fin, av, j;
  fin["total"] = coefficient_json(report.total);
  for (const auto& g : report.groups) fin["groups"][g.name] = group_json(g);
  for (const auto& [name, a] : surfaces_) fin["surfaces"][name] = coefficient_json(a);
  av["total"] = coefficient_json(report.total_average);
  for (const auto& g : report.groups_average) av["groups"][g.name] = group_json(g);
  j["final"] = fin;
  j["average"] = av;
  const bool unsteady = ctx_.c.type == SimulationType::Unsteady;
  j["average_window"] =
      unsteady ? "last " + std::to_string(report.window_steps) + " steps" : "steady solution (single state)";
  j["average_steps"] = report.window_steps;
  return j;
}

void SummaryJson::finish(Simulation& sim, const RunReport& report) {
  const CaseSpec& c = ctx_.c;
  const bool unsteady = c.type == SimulationType::Unsteady;
  nlohmann::json j = sim.summary(!ctx_.quiet);
  j["fastwake_version"] = FASTWAKE_VERSION;
  j["case"] = c.name;
  j["case_file"] = c.file.string();
  j["type"] = std::string(to_string(c.type));
  j["status"] = "ok";
  j["steps"] = unsteady ? ctx_.time.steps : 1;
  j["threads"] = ctx_.threads;
  j["processes"] = ctx_.processes;
  j["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - ctx_.start).count();
  nlohmann::json timing;
  const PhaseTimes& times = sim.times();
  for (const char* k : {"wake_velocity", "convect", "assemble", "solve", "loads", "output"})
    timing[k] = times.seconds.count(k) ? times.seconds.at(k) : 0.0;
  if (ctx_.c.checkpoint_every > 0) timing["checkpoint"] = times.seconds.count("checkpoint") ? times.seconds.at("checkpoint") : 0.0;
  j["timing"] = timing;
  j["bound_panels"] = report.bound_panels;
  j["wake_nodes"] = report.wake_nodes;
  j["evaluator"] = evaluator();
  const nlohmann::json measured = sim.evaluator_summary();
  for (auto it = measured.begin(); it != measured.end(); ++it) j["evaluator"][it.key()] = it.value();
  const ReferenceValues& ref = ctx_.ref;
  j["reference"] = {{"density", ref.density}, {"velocity", ref.velocity}, {"area", ref.area},
                    {"length", ref.length},   {"point", {ref.point.x(), ref.point.y(), ref.point.z()}}};
  j["coefficients"] = coefficients(report);
  write_file_atomic(ctx_.dir / "summary.json", j.dump(2) + "\n");
}

}  // namespace

std::vector<std::unique_ptr<Output>> make_outputs(const RunContext& ctx) {
  std::vector<std::unique_ptr<Output>> out;
  out.push_back(std::make_unique<LoadsCsv>(ctx));
  if (ctx.c.vtk) out.push_back(std::make_unique<VtkSeries>(ctx));
  if (ctx.c.tecplot) out.push_back(std::make_unique<TecplotSeries>(ctx));
  if (ctx.c.hdf5) out.push_back(std::make_unique<ResultsHdf5>(ctx));
  if (ctx.c.probes.cols() > 0) out.push_back(std::make_unique<ProbesCsv>(ctx));
  out.push_back(std::make_unique<SpanwiseCsv>(ctx));
  if (ctx.c.has_rotor() && ctx.c.type == SimulationType::Unsteady) out.push_back(std::make_unique<AzimuthalCsv>(ctx));
  out.push_back(std::make_unique<SummaryJson>(ctx));  // last: its presence means the run completed
  return out;
}

}  // namespace fastwake
