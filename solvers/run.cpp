#include "solvers/run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "fmm/p2p.hpp"
#include "solvers/checkpoint.hpp"
#include "solvers/progress.hpp"
#include "solvers/resources.hpp"
#include "solvers/simulation.hpp"

namespace fastwake {

namespace {

int use_threads(int requested) {
#ifdef _OPENMP
  if (requested > 0) omp_set_num_threads(requested);
  return omp_get_max_threads();
#else
  (void)requested;
  return 1;
#endif
}

/// Creates the folder and removes an earlier run's outputs, so nothing stale passes for a result.
void prepare_folder(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  for (const std::string& f : output_files()) std::filesystem::remove_all(dir / f);
}

/// The checkpoint a restart continues from, checked against the case: the same case (its keys
/// and --set overrides; the files it names are not compared), the same kind of machine for the
/// same bits (a warning otherwise), and a step before the end. Throws InputError (exit code 2).
Checkpoint restart_checkpoint(const CaseSpec& c, const std::filesystem::path& dir, const TimeSettings& time) {
  if (c.type != SimulationType::Unsteady) throw InputError(c.file.string() + ": --restart: a steady case has no checkpoints");
  if (c.trim) throw InputError(c.file.string() + ": --restart: a case with [trim] runs several cases; restart is for one run");
  Checkpoint cp;
  try {
    cp = Checkpoint::read(checkpoint_file(dir));
  } catch (const std::runtime_error& e) {
    throw InputError(std::string("--restart ") + dir.string() + ": " + e.what());
  }
  const std::vector<std::string> changed = case_differences(cp.string("case.effective_toml"), c.effective_toml);
  std::vector<std::string> relevant;
  for (const std::string& d : changed)
    if (d.rfind("output.checkpoint_every ", 0) != 0) relevant.push_back(d);
  if (!relevant.empty()) {
    std::string what;
    for (const std::string& d : relevant) what += "\n  " + d;
    throw InputError(c.file.string() + ": --restart " + dir.string() + ": the case differs from the one the checkpoint (step " +
                     std::to_string(cp.step) + ") was written for:" + what);
  }
  if (cp.step >= time.steps)
    throw InputError("--restart " + dir.string() + ": the checkpoint is of step " + std::to_string(cp.step) +
                     ", the last of the run; nothing is left to do");
  if (cp.string("run.isa") != to_string(p2p_isa()))
    std::fprintf(stderr,
                 "fastwake: warning: the checkpoint was written with the %s P2P kernel, this run uses %s: the results go on, "
                 "but not bit for bit\n",
                 cp.string("run.isa").c_str(), std::string(to_string(p2p_isa())).c_str());
  return cp;
}

void warn_if_inaccurate(const CaseSpec& c, int n, double error) {
  if (!std::isnan(error) && error > 10 * c.wake_tolerance())
    std::fprintf(stderr,
                 "fastwake: warning: step %d: the %s evaluator's measured error %.2e is above 10x its tolerance %.1e\n",
                 n, std::string(to_string(c.evaluator)).c_str(), error, c.wake_tolerance());
}

}  // namespace

RunReport run_case(const CaseSpec& c, const RunOptions& opt) {
  const auto start = std::chrono::steady_clock::now();
  const int threads = use_threads(opt.threads);
  check_memory(c, opt.processes_here);  // before anything is built
  const Configuration cfg = build_configuration(c);
  check_geometry(c, cfg);
  const ReferenceValues ref = resolve_reference(c, cfg.surfaces);
  const TimeSettings time = resolve_time(c);
  std::optional<Checkpoint> resume;
  // An MPI run: every process marches the whole state; only part 0 writes.
  const bool writer = opt.share.part == 0;
  if (opt.restart) resume = restart_checkpoint(c, opt.out_dir, time);
  else if (writer) prepare_folder(opt.out_dir);
  const RunContext ctx{c, cfg, ref, time, opt.out_dir, threads, opt.quiet, start, resume ? resume->step : -1,
                       std::max(1, opt.share.parts)};
  const auto outputs = writer ? make_outputs(ctx) : std::vector<std::unique_ptr<Output>>{};
  const auto sim = make_simulation(c, cfg, ref, time, opt.share);
  // The progress line is for time marches; a steady case is one solve.
  Progress progress(time, opt.quiet || !writer || c.type == SimulationType::Steady, !cfg.rotors.empty());

  RunReport report;
  for (const Surface& s : cfg.surfaces) report.bound_panels += s.mesh.num_panels();
  CoefficientAverage average;
  const int last = sim->last_step();
  int first = 0;
  if (resume) {
    sim->restore(*resume);
    average.restore(*resume);
    for (const auto& o : outputs) o->restore(*resume);
    first = resume->step + 1;
    if (!opt.quiet)
      std::fprintf(stderr, "fastwake: restarting from the checkpoint of step %d of %d\n", resume->step, last);
  }
  try {
    for (int n = first; n <= last; ++n) {
      sim->advance(n);
      const Snapshot st = sim->snapshot();
      const StepCoefficients k = step_coefficients(st, cfg, ref, c.freestream);
      const StepRecord record{n, sim->time(), st, k, sim->verify_error(), n == last, n > last - time.window, sim.get()};
      {
        ScopedTimer t(sim->times(), "output");
        for (const auto& o : outputs) o->step(record);
      }
      if (record.in_window) average.add(k);
      report.total = k.total;
      report.groups = k.groups;
      warn_if_inaccurate(c, n, record.verify_error);
      if (writer && c.checkpoint_every > 0 && n % c.checkpoint_every == 0 && n < last) {
        ScopedTimer t(sim->times(), "checkpoint");
        Checkpoint cp;
        sim->save(cp);
        average.save(cp);
        for (const auto& o : outputs) o->save(cp);
        cp.put_string("case.effective_toml", c.effective_toml);
        cp.put_string("run.isa", std::string(to_string(p2p_isa())));
        cp.put_int("run.threads", threads);
        cp.step = n;
        cp.write(checkpoint_file(opt.out_dir));
      }
      progress.step(n, sim->time(), k, sim->wake_nodes());
    }
  } catch (const NumericalFault&) {
    progress.interrupted();
    const Snapshot st = sim->snapshot();  // keep what was written; make the last state visible
    for (const auto& o : outputs) o->fault(sim->step(), sim->time(), st);
    throw;
  }
  const StepCoefficients mean = average.mean();
  report.steps = time.steps;
  report.window_steps = average.count();
  report.total_average = mean.total;
  report.groups_average = mean.groups;
  report.wake_nodes = sim->wake_nodes();
  for (const auto& o : outputs) o->finish(*sim, report);
  report.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace fastwake
