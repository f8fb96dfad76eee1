#include "solvers/unsteady.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

#include "core/closed_body.hpp"
#include "solvers/checkpoint.hpp"
#include "solvers/faults.hpp"
#include "solvers/circulation_solver.hpp"
#include "solvers/convection.hpp"

namespace fastwake {

Pose FrameChain::pose(int step, double dt) const {
  Pose p;
  for (const FrameMotion& f : frames) p = p.compose(f.pose(step, dt));
  return p;
}

bool FrameChain::operator==(const FrameChain& o) const {
  if (frames.size() != o.frames.size()) return false;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameMotion &a = frames[i], &b = o.frames[i];
    if (a.origin != b.origin || a.orientation != b.orientation || a.velocity != b.velocity ||
        a.omega_body != b.omega_body || a.slow_start_steps != b.slow_start_steps)
      return false;
  }
  return true;
}

UnsteadySolver::UnsteadySolver(std::vector<Surface> body_surfaces, std::vector<FrameChain> frames,
                               const Vec3& freestream, const UnsteadyOptions& opt, const ReferenceValues& ref)
    : surfaces_(std::move(body_surfaces)), frames_(std::move(frames)), freestream_(freestream), opt_(opt), ref_(ref) {
  if (!(opt_.dt > 0)) throw std::invalid_argument("UnsteadySolver: dt must be positive");
  if (frames_.size() != surfaces_.size()) throw std::invalid_argument("UnsteadySolver: one frame chain per surface");
  if (!(opt_.core_growth >= 0)) throw std::invalid_argument("UnsteadySolver: core_growth must be non-negative");
  cores_ = {opt_.rc_bound, opt_.rc_wake, opt_.core_growth, opt_.dt};
  evaluator_ = make_evaluator(opt_.evaluator, opt_.kernel, &opt_.tree);
  if (!(opt_.wake_tolerance >= 0)) throw std::invalid_argument("UnsteadySolver: wake_tolerance must be non-negative");
  if (opt_.wake_tolerance > 0 && opt_.wake_tolerance != opt_.tree.tolerance) {
    TreecodeOptions wake = opt_.tree;
    wake.tolerance = opt_.wake_tolerance;
    wake_evaluator_ = make_evaluator(opt_.evaluator, opt_.kernel, &wake);
  }
  for (const Surface& s : surfaces_) {
    offset_.push_back(nb_);
    // Closed surfaces: rings on the mesh, control points at centroids (no chordwise structure).
    body_lattices_.push_back(build_lattice(s, s.closed ? LatticePlacement::MeshCoincident : opt_.placement));
    if (s.closed) closed_.push_back(closed_block(nb_, body_lattices_.back().num_rings(), body_lattices_.back().areas));
    nb_ += body_lattices_.back().num_rings();
  }
  lattices_ = body_lattices_;
  wakes_.resize(surfaces_.size());
  prev_u_.resize(surfaces_.size());
  poses_.resize(surfaces_.size());
  // One rigid body: every surface moves with the same frame chain, so the influence of the bound
  // lattice on itself never changes and its LU is computed once.
  for (size_t s = 0; s < frames_.size(); ++s) {
    int b = -1;
    for (size_t r = 0; r < s && b < 0; ++r)
      if (frames_[r] == frames_[s]) b = body_[r];
    body_.push_back(b >= 0 ? b : num_bodies_++);
  }
  rigid_ = num_bodies_ <= 1;
  cps_.resize(3, nb_);
  normals_.resize(3, nb_);
  cp_velocity_.resize(3, nb_);
  areas_.resize(nb_);
  for (size_t s = 0; s < surfaces_.size(); ++s) areas_.segment(offset_[s], body_lattices_[s].num_rings()) = body_lattices_[s].areas;
  G_ = Eigen::VectorXd::Zero(nb_);
  G_prev_ = G_;
  circulation_ = std::make_unique<CirculationSolver>(opt_.linear, closed_, areas_);
  circulation_->set_ring_names([this](int g) { return bound_ring_name(surfaces_, offset_, g); });
  if (opt_.force == ForceMethod::KuttaJoukowski) lifting_ = lifting_rings(surfaces_, body_lattices_);
  viscous_ = ViscousCorrection(surfaces_, body_lattices_, offset_, opt_.viscous);
  tangents_ = Points::Zero(3, nb_);
}

void UnsteadySolver::place_surfaces() {
  for (size_t s = 0; s < surfaces_.size(); ++s) {
    const Pose p = frames_[s].pose(step_, opt_.dt);
    poses_[s] = p;
    const Lattice& B = body_lattices_[s];
    Lattice& L = lattices_[s];
    L.nodes = (p.R * B.nodes).colwise() + p.origin;
    L.control_points = (p.R * B.control_points).colwise() + p.origin;
    L.normals = p.R * B.normals;
    const int n = B.num_rings(), o = offset_[s];
    cps_.middleCols(o, n) = L.control_points;
    normals_.middleCols(o, n) = L.normals;
    if (viscous_.active()) tangents_.middleCols(o, n) = p.R * viscous_.tangents().middleCols(o, n);
    for (int i = 0; i < n; ++i) cp_velocity_.col(o + i) = p.point_velocity(L.control_points.col(i));
  }
}

void UnsteadySolver::rebuild_system() {
  system_ = build_vortex_system(lattices_, wakes_);
  system_.images = opt_.images;
}

int UnsteadySolver::wake_nodes() const {
  int n = 0;
  for (const WakeStrip& w : wakes_) n += w.num_rings() > 0 ? static_cast<int>(w.nodes.cols()) : 0;
  return n;
}

Points UnsteadySolver::all_wake_nodes() const {
  Points x(3, wake_nodes());
  Eigen::Index o = 0;
  for (const WakeStrip& w : wakes_) {
    if (w.num_rings() == 0) continue;
    x.middleCols(o, w.nodes.cols()) = w.nodes;
    o += w.nodes.cols();
  }
  return x;
}

std::string UnsteadySolver::wake_node_name(Eigen::Index i) const {
  for (size_t s = 0; s < wakes_.size(); ++s) {
    const WakeStrip& w = wakes_[s];
    if (w.num_rings() == 0) continue;
    if (i < w.nodes.cols()) {
      const long width = std::max<long>(1, static_cast<long>(w.width));
      return "node " + std::to_string(i + 1) + " (row " + std::to_string(i / width + 1) + ") of the wake of '" + surfaces_[s].name + "'";
    }
    i -= w.nodes.cols();
  }
  return "wake node " + std::to_string(i + 1);
}

void UnsteadySolver::check_wake_nodes(const Points& x, const char* what, bool bounded) const {
  if (wake_bound_ <= 0) {
    double size = 0;
    for (const Surface& s : surfaces_)
      if (s.mesh.num_nodes() > 0) size = std::max(size, (s.mesh.nodes.rowwise().maxCoeff() - s.mesh.nodes.rowwise().minCoeff()).norm());
    wake_bound_ = 1e6 * std::max(size, 1e-300);
  }
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    const double r = x.col(i).norm();
    if (!std::isfinite(r))
      throw NumericalFault(step_ + 1, std::string(what) + " of " + wake_node_name(i) + " became non-finite");
    if (bounded && r > wake_bound_) {
      char buf[160];
      std::snprintf(buf, sizeof buf, " is %.3g from the origin, more than 10^6 times the configuration's size (%.3g): the wake ran away",
                    r, wake_bound_ / 1e6);
      throw NumericalFault(step_ + 1, wake_node_name(i) + buf);
    }
  }
}

void UnsteadySolver::scatter_wake_nodes(const Points& x) {
  // The strips own the wake nodes; the vortex system's copy is refreshed where it is used
  // (wake_velocity()), its topology staying valid until the next shedding.
  Eigen::Index o = 0;
  for (WakeStrip& w : wakes_) {
    if (w.num_rings() == 0) continue;
    w.nodes = x.middleCols(o, w.nodes.cols());
    o += w.nodes.cols();
  }
}

void UnsteadySolver::shared_velocity(VelocityEvaluator& e, const Segments& segments, const Points& x, Points& u) {
  if (opt_.share.whole()) {
    e.induced_velocity(segments, x, u);
    return;
  }
  const ShareScope scope(e, opt_.share);  // collective: every process makes this call, in the same order
  e.induced_velocity(segments, x, u);
}

void UnsteadySolver::wake_velocity(Points& u) {
  // Free stream + bound lattice + every wake at every wake node, circulations of the last solve.
  // system_'s topology is that of the last solve; the wake may have moved since.
  system_.update_wake_nodes(wakes_);
  const Points x = all_wake_nodes();
  Eigen::VectorXd G(system_.num_rings);
  std::vector<Eigen::VectorXd> bound;
  for (size_t s = 0; s < surfaces_.size(); ++s) bound.push_back(bound_circulation(s));
  G = gather_circulations(system_, bound, wakes_);
  system_.fill_segments(G, cores_, segs_);
  shared_velocity(wake_evaluator_ ? *wake_evaluator_ : *evaluator_, segs_, x, u);
  if (verify_now_) verify(x, u);
  u.colwise() += freestream_;
  if (!u.allFinite()) check_wake_nodes(u, "the velocity", false);
}

void UnsteadySolver::velocity_at(const Points& x, Points& u) {
  std::vector<Eigen::VectorXd> bound;
  for (size_t s = 0; s < surfaces_.size(); ++s) bound.push_back(bound_circulation(s));
  const Eigen::VectorXd G = gather_circulations(system_, bound, wakes_);
  Segments segs;
  system_.fill_segments(G, cores_, segs);
  // An output's evaluation leaves the march alone: "auto"'s state (its next choice) is kept, so
  // probes change no result, and an MPI run's part 0, the only one with outputs, stays in step.
  const std::vector<double> state = evaluator_->state();
  evaluator_->induced_velocity(segs, x, u);
  evaluator_->set_state(state);
  u.colwise() += freestream_;
}

void UnsteadySolver::verify(const Points& x, const Points& u) {
  // Error watch: the fast evaluator against direct summation on a fixed, seeded sample of wake nodes.
  verify_now_ = false;
  const Eigen::Index n = x.cols();
  const Eigen::Index m = std::min<Eigen::Index>(opt_.verify_samples, n);
  if (m == 0) return;
  std::mt19937 rng(20261213u + static_cast<unsigned>(step_));
  std::vector<Eigen::Index> idx(static_cast<size_t>(n));
  std::iota(idx.begin(), idx.end(), Eigen::Index{0});
  std::shuffle(idx.begin(), idx.end(), rng);
  Points xs(3, m), ref;
  for (Eigen::Index i = 0; i < m; ++i) xs.col(i) = x.col(idx[static_cast<size_t>(i)]);
  DirectEvaluator(opt_.kernel).induced_velocity(segs_, xs, ref);
  double num = 0, den = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    num += (u.col(idx[static_cast<size_t>(i)]) - ref.col(i)).squaredNorm();
    den += ref.col(i).squaredNorm();
  }
  last_verify_error_ = den > 0 ? std::sqrt(num / den) : 0.0;
  max_verify_error_ = std::max(max_verify_error_, last_verify_error_);
  ++verifications_;
}

void UnsteadySolver::initialize() {
  initialize_wakes();
  G_prev_.setZero();
  solve_and_load();
}

void UnsteadySolver::initialize_wakes() {
  step_ = 0;
  place_surfaces();
  for (size_t s = 0; s < surfaces_.size(); ++s) {
    if (!surfaces_[s].lifting || surfaces_[s].trailing_edge.empty()) continue;
    Points te(3, static_cast<Eigen::Index>(lattices_[s].trailing_edge.size()));
    for (size_t k = 0; k < lattices_[s].trailing_edge.size(); ++k)
      te.col(static_cast<Eigen::Index>(k)) = lattices_[s].nodes.col(lattices_[s].trailing_edge[k]);
    wakes_[s].start(te);
    if (!opt_.root_vortex && surfaces_[s].root_end >= 0)
      wakes_[s].dropped_column = surfaces_[s].root_end == 0 ? 0 : wakes_[s].width - 1;
  }
}

void UnsteadySolver::save(Checkpoint& c) const {
  c.step = step_;
  c.put_int("solver.step", step_);
  c.put_int("solver.surfaces", static_cast<long>(surfaces_.size()));
  for (size_t s = 0; s < wakes_.size(); ++s) {
    const WakeStrip& w = wakes_[s];
    const std::string k = "wake." + std::to_string(s) + ".";
    c.put_ints(k + "layout", {w.width, w.dropped_column, w.coarse_rows});
    c.put(k + "nodes", Eigen::MatrixXd(w.nodes));
    c.put(k + "gamma", w.gamma);
    c.put(k + "history", Eigen::MatrixXd(prev_u_[s]));
  }
  c.put("solver.G", G_);
  c.put("solver.condition", circulation_->condition_state());
  c.put("solver.G_prev", G_prev_);
  c.put("solver.viscous", viscous_.state());
  const ViscousStats& v = viscous_.stats();
  c.put("solver.viscous_stats", std::vector<double>{static_cast<double>(v.solves), static_cast<double>(v.iterations),
                                                     static_cast<double>(v.last_iterations), static_cast<double>(v.unconverged),
                                                     v.residual, v.max_delta_alpha});
  c.put("solver.evaluator", evaluator_->state());
  c.put("solver.wake_evaluator", wake_evaluator_ ? wake_evaluator_->state() : std::vector<double>{});
  c.put("solver.verify", std::vector<double>{max_verify_error_, static_cast<double>(verifications_)});
  for (const auto& [name, seconds] : times_.seconds) c.put("times." + name, seconds);
}

void UnsteadySolver::restore(const Checkpoint& c) {
  if (c.integer("solver.surfaces") != static_cast<long>(surfaces_.size()))
    throw std::runtime_error("the checkpoint has " + std::to_string(c.integer("solver.surfaces")) + " surfaces, the case " +
                             std::to_string(surfaces_.size()));
  // The step-0 geometry first, where the uninterrupted run assembled its influence matrix (and,
  // for a rigid configuration, its only LU): the same matrix to the bit.
  initialize_wakes();
  assemble_matrix();
  if (rigid_) circulation_->prepare_near_field(near_field_factory(), 0);  // never rebuilt by a rigid configuration
  step_ = static_cast<int>(c.integer("solver.step"));
  place_surfaces();
  for (size_t s = 0; s < wakes_.size(); ++s) {
    WakeStrip& w = wakes_[s];
    const std::string k = "wake." + std::to_string(s) + ".";
    const std::vector<long>& layout = c.ints(k + "layout");
    if (layout.size() != 3 || layout[0] != w.width)
      throw std::runtime_error("wake " + std::to_string(s) + " of the checkpoint is " + std::to_string(layout.empty() ? 0 : layout[0]) +
                               " nodes wide, the case's " + std::to_string(w.width));
    w.dropped_column = static_cast<int>(layout[1]);
    w.coarse_rows = static_cast<int>(layout[2]);
    w.nodes = c.matrix(k + "nodes");
    w.gamma = c.vector(k + "gamma");
    prev_u_[s] = c.matrix(k + "history");
    if (w.width > 0 && (w.nodes.rows() != 3 || w.nodes.cols() % w.width != 0 || w.gamma.size() != w.num_rings()))
      throw std::runtime_error("wake " + std::to_string(s) + " of the checkpoint has an inconsistent layout");
  }
  G_ = c.vector("solver.G");
  G_prev_ = c.vector("solver.G_prev");
  if (c.has("solver.condition")) circulation_->set_condition_state(c.doubles("solver.condition"));
  if (G_.size() != nb_ || G_prev_.size() != nb_)
    throw std::runtime_error("the checkpoint has " + std::to_string(G_.size()) + " bound rings, the case " + std::to_string(nb_));
  const std::vector<double>& v = c.doubles("solver.viscous_stats");
  if (v.size() != 6) throw std::runtime_error("the checkpoint's viscous correction statistics are incomplete");
  ViscousStats stats;
  stats.solves = static_cast<long>(v[0]);
  stats.iterations = static_cast<long>(v[1]);
  stats.last_iterations = static_cast<int>(v[2]);
  stats.unconverged = static_cast<long>(v[3]);
  stats.residual = v[4];
  stats.max_delta_alpha = v[5];
  viscous_.set_state(c.doubles("solver.viscous"), stats);
  evaluator_->set_state(c.doubles("solver.evaluator"));
  if (wake_evaluator_) wake_evaluator_->set_state(c.doubles("solver.wake_evaluator"));
  const std::vector<double>& verify = c.doubles("solver.verify");
  max_verify_error_ = verify.at(0);
  verifications_ = static_cast<int>(verify.at(1));
  for (const char* name : {"wake_velocity", "convect", "assemble", "solve", "loads", "output", "checkpoint"})
    if (c.has(std::string("times.") + name)) times_.seconds[name] = c.number(std::string("times.") + name);
  rebuild_system();
  // The loads of the checkpointed step were written before it; until the next step's, zeros.
  loads_.force = Points::Zero(3, nb_);
  loads_.moment = Points::Zero(3, nb_);
  loads_.dcp = Eigen::VectorXd::Zero(nb_);
}

void UnsteadySolver::convect_wake(const Points& u) {
  // The predictor–corrector's second evaluation, at the predicted positions: circulations and
  // bound geometry frozen within the step.
  double field_s = 0;
  const VelocityField field = [&](const Points& xp, Points& up) {
    const auto t0 = std::chrono::steady_clock::now();
    scatter_wake_nodes(xp);
    {
      ScopedTimer t(times_, "wake_velocity");
      wake_velocity(up);
    }
    field_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  // Adams–Bashforth 2: the same node one step ago is hi = i − width in its strip (rows shifted by
  // shedding); the velocities of all strips one after the other.
  ConvectionHistory history;
  if (opt_.convection == Convection::AdamsBashforth2) {
    Eigen::Index cols = 0;
    for (const Points& h : prev_u_) cols += h.cols();
    history.velocity.resize(3, cols);
    Eigen::Index ho = 0;
    for (size_t s = 0; s < wakes_.size(); ++s) {
      const WakeStrip& w = wakes_[s];
      const Points& h = prev_u_[s];
      history.velocity.middleCols(ho, h.cols()) = h;
      if (w.num_rings() > 0)
        for (Eigen::Index i = 0; i < w.nodes.cols(); ++i) {
          const Eigen::Index hi = i - w.width;
          history.previous.push_back(hi >= 0 && hi < h.cols() ? ho + hi : -1);
        }
      ho += h.cols();
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  Points x = convect(opt_.convection, opt_.dt, all_wake_nodes(), u, field, &history);
  // A node that a step carried across an image plane goes back to its mirror position (the image
  // of its path): the plane's normal velocity is zero, only the finite step crosses it.
  for (const ImagePlane& plane : opt_.images.planes)
    for (Eigen::Index i = 0; i < x.cols(); ++i)
      if (plane.distance(x.col(i)) < 0) x.col(i) = plane.reflect(x.col(i));
  check_wake_nodes(x, "the position", true);
  times_.seconds["convect"] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() - field_s;
  if (opt_.convection == Convection::AdamsBashforth2) {
    Eigen::Index o = 0;
    for (size_t s = 0; s < wakes_.size(); ++s) {
      if (wakes_[s].num_rings() == 0) continue;
      const Eigen::Index n = wakes_[s].nodes.cols();
      prev_u_[s] = u.middleCols(o, n);
      o += n;
    }
  }
  scatter_wake_nodes(x);
}

void UnsteadySolver::advance() {
  if (step_ < 0) throw std::logic_error("UnsteadySolver::advance before initialize");
  last_verify_error_ = std::nan("");
  verify_now_ = opt_.verify_every > 0 && opt_.evaluator != EvaluatorKind::Direct && (step_ + 1) % opt_.verify_every == 0;
  // 1–2. Wake velocities at the current wake nodes and convection.
  if (wake_nodes() > 0 && !opt_.free_wake) {
    ScopedTimer t(times_, "convect");
    Points x = all_wake_nodes();
    x.colwise() += opt_.dt * freestream_;
    scatter_wake_nodes(x);
  } else if (wake_nodes() > 0) {
    Points u;
    {
      ScopedTimer t(times_, "wake_velocity");
      wake_velocity(u);
    }
    convect_wake(u);
  }
  // 3. Move the surfaces.
  ++step_;
  place_surfaces();
  // 4. Shed: the trailing edge at its new position closes a ring row with the last step's circulation.
  for (size_t s = 0; s < surfaces_.size(); ++s) {
    WakeStrip& w = wakes_[s];
    if (w.width == 0) continue;
    const Lattice& L = lattices_[s];
    Points te(3, w.width);
    for (int k = 0; k < w.width; ++k) te.col(k) = L.nodes.col(L.trailing_edge[static_cast<size_t>(k)]);
    if (step_ - 1 < opt_.wake_start_step) {
      w.start(te);  // not shedding yet: the strip only follows the trailing edge
      continue;
    }
    const Eigen::VectorXd Gs = bound_circulation(s);
    Eigen::VectorXd gnew(w.width - 1);
    for (int k = 0; k + 1 < w.width; ++k) gnew(k) = Gs(surfaces_[s].trailing_edge_panels[static_cast<size_t>(k)]);
    w.shed(te, gnew);
    // The history holds the velocities of the nodes before this shedding: node row r now was r − 1.
    Points& history = prev_u_[s];
    if (const int removed = w.coarsen(opt_.coarsen_after); removed >= 1 && history.cols() >= removed * w.width) {
      const Eigen::Index from = static_cast<Eigen::Index>(removed) * w.width, to = from - w.width;
      const Eigen::Index tail = history.cols() - from;
      history.middleCols(to, tail) = history.middleCols(from, tail).eval();
      history.conservativeResize(3, history.cols() - w.width);
    }
    w.truncate(opt_.max_wake_rows);
    if (opt_.max_wake_distance > 0) w.truncate(w.rows_within(opt_.max_wake_distance, te.rowwise().mean()));
    if (history.cols() > 0 && (opt_.max_wake_rows > 0 || opt_.max_wake_distance > 0))
      history.conservativeResize(3, std::min<Eigen::Index>(history.cols(), w.nodes.cols()));
  }
  G_prev_ = G_;
  solve_and_load();
}

void UnsteadySolver::assemble_matrix() {
  rebuild_system();
  const bool dense = opt_.linear.kind == LinearSolverKind::Lu || opt_.linear.gmres.matvec == GmresMatvec::Dense;
  if (dense && !assembled_) {
    // First step: the whole matrix.
    std::vector<int> col(static_cast<size_t>(system_.num_rings), -1);
    for (int g = 0; g < nb_; ++g) col[static_cast<size_t>(g)] = g;
    A_ = Eigen::MatrixXd::Zero(nb_, nb_);
    assemble_influence(opt_.kernel, system_, col, cps_, normals_, opt_.rc_bound, opt_.rc_wake, A_);
    assembled_ = true;
  } else if (dense && !rigid_) {
    // Only blocks between surfaces of different rigid bodies change (their relative position
    // does); blocks within a body are invariant under its rigid motion.
    for (size_t sj = 0; sj < surfaces_.size(); ++sj) {
      const int nj = lattices_[sj].num_rings(), oj = offset_[sj];
      std::vector<int> col(static_cast<size_t>(system_.num_rings), -1);
      for (int g = 0; g < nj; ++g) col[static_cast<size_t>(oj + g)] = g;
      for (size_t si = 0; si < surfaces_.size(); ++si) {
        if (body_[si] == body_[sj]) continue;
        const int ni = lattices_[si].num_rings(), oi = offset_[si];
        Eigen::MatrixXd block = Eigen::MatrixXd::Zero(ni, nj);
        assemble_influence(opt_.kernel, system_, col, cps_.middleCols(oi, ni), normals_.middleCols(oi, ni),
                           opt_.rc_bound, opt_.rc_wake, block);
        A_.block(oi, oj, ni, nj) = block;
      }
    }
  }
}

CirculationSolver::NearFieldFactory UnsteadySolver::near_field_factory() {
  return [this] {
    return make_near_field(opt_.kernel, lattices_, system_, cps_, normals_, opt_.rc_bound, opt_.linear.gmres.near_radius);
  };
}

void UnsteadySolver::solve_circulations(const Points& v_wake, const Points& onset) {
  Eigen::VectorXd rhs(nb_);
  for (int i = 0; i < nb_; ++i)
    rhs(i) = (Vec3(cp_velocity_.col(i)) - freestream_ - Vec3(v_wake.col(i))).dot(Vec3(normals_.col(i)));
  if (!circulation_->factorized()) circulation_->factorize(A_);
  // GMRES from the previous step's circulations (G_ still holds them).
  std::unique_ptr<LinearOperator> op;
  if (opt_.linear.kind == LinearSolverKind::Gmres) {
    if (opt_.linear.gmres.matvec == GmresMatvec::Dense) {
      op = std::make_unique<DenseOperator>(A_);
    } else {
      std::vector<int> col(static_cast<size_t>(system_.num_rings), -1);
      for (int g = 0; g < nb_; ++g) col[static_cast<size_t>(g)] = g;
      op = std::make_unique<InfluenceOperator>(*evaluator_, system_, col, cps_, normals_, opt_.rc_bound, opt_.rc_wake);
    }
  }
  const CirculationSolver::NearFieldFactory near_field = near_field_factory();
  // The viscous correction turns the corrected strips' normals against the kinematic onset.
  solve_with_correction(
      viscous_, rhs, onset, tangents_, normals_,
      [&](const Eigen::VectorXd& b) { circulation_->solve(op.get(), near_field, b, G_, step_); }, [&]() -> const Eigen::VectorXd& { return G_; });
}

void UnsteadySolver::solve_and_load() {
  // Bodies in relative motion: the blocks between them and the near field change every step.
  if (!rigid_) circulation_->invalidate();
  // The kinematic onset V∞ − V_cp at the control points (the viscous correction, closed-body loads).
  Points onset = -cp_velocity_;
  onset.colwise() += freestream_;
  {
    ScopedTimer t(times_, "assemble");
    assemble_matrix();
  }
  // The wake-induced velocity at the control points (right-hand side): every segment, the bound
  // rings' circulations zero.
  Eigen::VectorXd Gw = Eigen::VectorXd::Zero(system_.num_rings);
  for (size_t s = 0; s < wakes_.size(); ++s)
    if (wakes_[s].num_rings() > 0) Gw.segment(system_.wake_offset[s], wakes_[s].num_rings()) = wakes_[s].gamma;
  Points v_wake;
  {
    ScopedTimer t(times_, "assemble");
    system_.fill_segments(Gw, cores_, segs_);
    shared_velocity(*evaluator_, segs_, cps_, v_wake);
  }
  {
    ScopedTimer t(times_, "solve");
    solve_circulations(v_wake, onset);
  }
  ScopedTimer t(times_, "loads");
  Eigen::VectorXd Gall = Gw;
  Gall.head(nb_) = G_;
  // The bound-induced velocity (loads): only the segments of the bound lattices (the system lists
  // them first, the trailing edges among them) carry a bound circulation; the wake's segments
  // would add exact zeros.
  Eigen::VectorXd Gb = Eigen::VectorXd::Zero(system_.num_rings);
  Gb.head(nb_) = G_;
  system_.fill_bound_segments(Gb, cores_, bound_segs_);
  Points v_bound;
  evaluator_->induced_velocity(bound_segs_, cps_, v_bound);
  Points rel = v_bound + v_wake - cp_velocity_;
  rel.colwise() += freestream_;
  const Eigen::VectorXd dGdt = (G_ - G_prev_) / opt_.dt;
  if (opt_.force == ForceMethod::KuttaJoukowski) {
    // The velocity at each lifting bound edge's midpoint from every segment, minus the surface's.
    const std::vector<int> edges = force_edges(system_, lifting_);
    const Points mid = edge_midpoints(system_, edges);
    system_.fill_segments(Gall, cores_, segs_);
    Points v_edge;
    shared_velocity(*evaluator_, segs_, mid, v_edge);
    for (size_t k = 0; k < edges.size(); ++k) {
      const auto& e = system_.segments[static_cast<size_t>(edges[k])];
      const int ring = system_.is_bound(e.plus) && lifting_[static_cast<size_t>(e.plus)] ? e.plus : e.minus;
      const size_t s = static_cast<size_t>(std::upper_bound(offset_.begin(), offset_.end(), ring) - offset_.begin()) - 1;
      const auto c = static_cast<Eigen::Index>(k);
      v_edge.col(c) += freestream_ - poses_[s].point_velocity(mid.col(c));
    }
    loads_ = kutta_joukowski_loads(system_, Gall, edges, v_edge, normals_, areas_, cps_, dGdt, ref_);
  } else {
    loads_ = pressure_jump_loads(system_, Gall, normals_, areas_, cps_, rel, dGdt, ref_);
  }
  closed_surface_loads(surfaces_, lattices_, offset_, G_, rel, onset, ref_, loads_);
  if (!loads_.force.allFinite()) throw NumericalFault(step_, "panel loads became non-finite");
}

ForceMoment UnsteadySolver::surface_load(size_t s) const {
  return integrate_loads(loads_, offset_[s], lattices_[s].num_rings(), ref_.point);
}

}  // namespace fastwake
