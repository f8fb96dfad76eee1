#include "solvers/simulation.hpp"

#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "solvers/faults.hpp"
#include "solvers/steady.hpp"
#include "solvers/unsteady.hpp"

namespace fastwake {

double Simulation::verify_error() const { return std::nan(""); }

namespace {

// summary.json's block of the GMRES settings and its preconditioner's set-up (each simulation
// adds its own iteration counts).
nlohmann::json gmres_json(const GmresOptions& g, const LinearSummary& L) {
  nlohmann::json j = {{"tolerance", g.tolerance},
                      {"restart", g.restart},
                      {"max_iterations", g.max_iterations},
                      {"matvec", std::string(to_string(g.matvec))},
                      {"preconditioner", std::string(to_string(g.preconditioner))}};
  if (g.preconditioner == GmresPreconditioner::NearField) {
    j["near_radius"] = g.near_radius;
    j["near_field_nonzeros"] = L.near_field_nonzeros;
    j["near_field_setup_s"] = L.setup_seconds;
  }
  return j;
}

/// One vortex-lattice solution with a flat wake (solvers/steady.hpp).
class SteadySimulation final : public Simulation {
 public:
  SteadySimulation(const CaseSpec& c, const Configuration& cfg, const ReferenceValues& ref)
      : c_(c), cfg_(cfg), ref_(ref), opt_(steady_options(c, cfg, ref)) {
  }
  int last_step() const override { return 0; }
  void advance(int) override {
    sol_ = solve_steady(cfg_.surfaces, c_.freestream, opt_, ref_);
    times_ = sol_->times;
    if (!sol_->total.force.allFinite()) throw NumericalFault(0, "loads are not finite");
  }
  int step() const override { return 0; }
  double time() const override { return 0.0; }
  Snapshot snapshot() const override;
  int wake_nodes() const override { return sol_ ? sol_->system.num_wake_nodes : 0; }
  void velocity_at(const Points& x, Points& u) override {
    Segments segs;
    sol_->system.fill_segments(sol_->G, {opt_.core_radius, opt_.core_radius}, segs);
    make_evaluator(opt_.evaluator, opt_.kernel, &opt_.tree)->induced_velocity(segs, x, u);
    u.colwise() += c_.freestream;
  }
  PhaseTimes& times() override { return times_; }
  nlohmann::json summary(bool warn) const override;
  nlohmann::json evaluator_summary() const override { return nlohmann::json::object(); }

 private:
  const CaseSpec& c_;
  const Configuration& cfg_;
  ReferenceValues ref_;
  SteadyOptions opt_;
  std::optional<SteadySolution> sol_;
  PhaseTimes times_;
};

Snapshot SteadySimulation::snapshot() const {
  Snapshot st;
  if (!sol_) return st;
  const SteadySolution& sol = *sol_;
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
  return st;
}

/// summary.json "viscous_correction": the iteration and every strip's state after the last solve.
void add_viscous_json(nlohmann::json& j, const ViscousCorrection& vc, const std::vector<Surface>& surfaces, bool warn) {
  if (!vc.active()) return;
  const ViscousStats& st = vc.stats();
  const ViscousOptions& o = vc.options();
  constexpr double deg = 180.0 / kPi;
  nlohmann::json strips = nlohmann::json::array();
  for (const SectionStrip& s : vc.strips())
    strips.push_back({{"surface", surfaces[static_cast<size_t>(s.surface)].name},
                      {"alpha_deg", s.alpha * deg},
                      {"cl_lattice", s.cl_lattice},
                      {"cl_polar", s.cl_polar},
                      {"delta_alpha_deg", s.delta_alpha * deg},
                      {"reynolds", s.reynolds}});
  j["viscous_correction"] = {{"tolerance", o.tolerance},
                             {"max_iterations", o.max_iterations},
                             {"relaxation", o.relaxation},
                             {"solves", st.solves},
                             {"iterations", st.iterations},
                             {"last_iterations", st.last_iterations},
                             {"unconverged_solves", st.unconverged},
                             {"residual", st.residual},
                             {"converged", st.residual <= o.tolerance},
                             {"max_delta_alpha_deg", st.max_delta_alpha * deg},
                             {"strips", strips}};
  if (warn && st.residual > o.tolerance)
    std::fprintf(stderr,
                 "fastwake: warning: the viscous correction ended %d iterations at a section-cl residual of %.3e, above "
                 "its tolerance %.1e (solver.viscous)\n",
                 st.last_iterations, st.residual, o.tolerance);
}

nlohmann::json SteadySimulation::summary(bool warn) const {
  const SteadySolution& sol = *sol_;
  nlohmann::json j;
  j["wake_segments"] = sol.system.num_wake_segments;
  j["bound_segments"] = static_cast<int>(sol.system.segments.size()) - sol.system.num_wake_segments;
  j["wake_length"] = opt_.wake_length;
  nlohmann::json& s = j["solver"] = {{"lattice", std::string(to_string(c_.lattice))},
                                     {"linear", std::string(to_string(c_.linear))}};
  const bool lu = c_.linear == LinearSolverKind::Lu;
  if (lu) s["rcond"] = sol.rcond;
  if (!sol.closed.empty()) {
    if (lu) s["pinned_rings"] = static_cast<int>(sol.closed.size());
    nlohmann::json tr = nlohmann::json::array();
    for (Eigen::Index k = 0; k < sol.transpiration.size(); ++k) tr.push_back(sol.transpiration(k));
    s["closed_transpiration"] = tr;
  }
  if (!lu) {
    const GmresOptions& g = opt_.linear.gmres;
    const LinearSummary& L = sol.linear;
    nlohmann::json& gj = s["gmres"] = gmres_json(g, L);
    gj["iterations"] = L.last_iterations;
    gj["residual"] = L.last_residual;
    gj["converged"] = L.converged;
    if (!L.converged && warn)
      std::fprintf(stderr,
                   "fastwake: warning: GMRES stopped after %d products at relative residual %.3e, above its tolerance "
                   "%.1e\n",
                   L.last_iterations, L.last_residual, g.tolerance);
  }
  add_viscous_json(j, sol.viscous, sol.surfaces, warn);
  return j;
}

UnsteadyOptions with_share(UnsteadyOptions o, const TargetShare& share) {
  o.share = share;
  return o;
}

/// The time march with a free wake (solvers/unsteady.hpp).
class UnsteadySimulation final : public Simulation {
 public:
  UnsteadySimulation(const CaseSpec& c, const Configuration& cfg, const ReferenceValues& ref, const TimeSettings& ts,
                     const TargetShare& share)
      : c_(c), ts_(ts), solver_(cfg.surfaces, frame_chains(cfg), c.freestream, with_share(unsteady_options(c, ts, &cfg), share), ref) {}
  int last_step() const override { return ts_.steps; }
  void advance(int n) override {
    if (n == 0) solver_.initialize();
    else solver_.advance();
  }
  int step() const override { return solver_.step(); }
  double time() const override { return solver_.time(); }
  Snapshot snapshot() const override;
  double verify_error() const override { return solver_.last_verify_error(); }
  int wake_nodes() const override { return solver_.wake_nodes(); }
  void velocity_at(const Points& x, Points& u) override { solver_.velocity_at(x, u); }
  PhaseTimes& times() override { return solver_.times(); }
  nlohmann::json summary(bool warn) const override;
  nlohmann::json evaluator_summary() const override;
  void save(Checkpoint& c) const override { solver_.save(c); }
  void restore(const Checkpoint& c) override { solver_.restore(c); }

 private:
  const CaseSpec& c_;
  TimeSettings ts_;
  UnsteadySolver solver_;
};

Snapshot UnsteadySimulation::snapshot() const {
  Snapshot st;
  st.surfaces = &solver_.surfaces();
  st.panels = &solver_.panel_loads();
  for (size_t s = 0; s < solver_.num_surfaces(); ++s) {
    st.lattices.push_back(&solver_.lattice(s));
    st.wakes.push_back(&solver_.wake(s));
    st.G.push_back(solver_.bound_circulation(s));
    st.wake_gamma.push_back(solver_.wake(s).gamma);
    st.offset.push_back(solver_.bound_offset(s));
    st.poses.push_back(solver_.pose(s));
  }
  if (solver_.cores().growth > 0) st.cores = &solver_.cores();
  return st;
}

nlohmann::json UnsteadySimulation::summary(bool warn) const {
  nlohmann::json j;
  j["wake_segments"] = solver_.wake_segments();
  nlohmann::json& s = j["solver"] = {{"lattice", std::string(to_string(c_.lattice))},
                                     {"linear", std::string(to_string(c_.linear))},
                                     {"convection", std::string(to_string(c_.convection))},
                                     {"factorizations", solver_.factorizations()},
                                     {"rigid", solver_.rigid()}};
  if (c_.linear == LinearSolverKind::Lu && std::isfinite(solver_.min_rcond())) s["min_rcond"] = solver_.min_rcond();
  if (c_.linear == LinearSolverKind::Gmres) {
    const GmresOptions& g = solver_.options().linear.gmres;
    const LinearSummary& L = solver_.linear_summary();
    nlohmann::json& gj = s["gmres"] = gmres_json(g, L);
    gj["solves"] = L.solves;
    gj["iterations"] = L.last_iterations;
    gj["total_iterations"] = L.total_iterations;
    gj["max_iterations_used"] = L.max_iterations_used;
    gj["residual"] = L.last_residual;
    gj["max_residual"] = L.max_residual;
    gj["converged"] = L.converged;
    if (!L.converged && warn)
      std::fprintf(stderr, "fastwake: warning: GMRES missed its tolerance %.1e in some steps (largest residual %.3e)\n",
                   g.tolerance, L.max_residual);
  }
  j["dt"] = ts_.dt;
  j["wake"] = {{"root_vortex", c_.root_vortex}, {"start_step", c_.wake_start_step}, {"max_rows", c_.wake_max_rows}, {"max_distance", c_.wake_max_distance},
               {"coarsen_after", c_.wake_coarsen_after}};
  if (ts_.steps_per_rev > 0) j["steps_per_revolution"] = ts_.steps_per_rev;
  add_viscous_json(j, solver_.viscous(), solver_.surfaces(), warn);
  return j;
}

nlohmann::json UnsteadySimulation::evaluator_summary() const {
  nlohmann::json j = nlohmann::json::object();
  if (c_.evaluator != EvaluatorKind::Direct && c_.fmm_verify_every > 0)
    j = {{"verify_every", c_.fmm_verify_every},
         {"verify_count", solver_.verifications()},
         {"verify_max_rel_l2", solver_.max_verify_error()}};
  if (const AutoChoices* a = solver_.evaluator().auto_choices()) {
    // Every call of both evaluators when the wake nodes have their own (solver.fmm.wake_tolerance).
    AutoChoices sum = *a;
    const AutoChoices* w = solver_.wake_evaluator().auto_choices();
    if (w && w != a) sum += *w;
    j["auto_direct_evaluations"] = sum.direct;
    j["auto_fmm_evaluations"] = sum.fmm;
    j["auto_fmm_fallbacks"] = sum.fallbacks;
  }
  return j;
}

}  // namespace

void Simulation::save(Checkpoint&) const { throw std::logic_error("checkpoints are for unsteady cases"); }
void Simulation::restore(const Checkpoint&) { throw std::logic_error("checkpoints are for unsteady cases"); }

std::unique_ptr<Simulation> make_simulation(const CaseSpec& c, const Configuration& cfg, const ReferenceValues& ref,
                                            const TimeSettings& time, const TargetShare& share) {
  if (c.type == SimulationType::Steady) return std::make_unique<SteadySimulation>(c, cfg, ref);
  return std::make_unique<UnsteadySimulation>(c, cfg, ref, time, share);
}

}  // namespace fastwake
