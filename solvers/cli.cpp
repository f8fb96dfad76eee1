#include "solvers/cli.hpp"

#include <cstdio>
#include <string>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/guavlam.hpp"
#include "solvers/resources.hpp"
#include "solvers/run.hpp"
#include "solvers/study.hpp"
#include "solvers/trim.hpp"

namespace fastwake {

namespace {

/// The short result on stdout: size, time and the coefficients a user looks at first.
void print_result(const CaseSpec& spec, const RunReport& r, const std::filesystem::path& out_dir) {
  if (spec.type == SimulationType::Unsteady)
    std::printf("case %s: %d bound panels, %d steps, %d wake nodes, %.3f s\n", spec.name.c_str(), r.bound_panels,
                r.steps, r.wake_nodes, r.wall_time_s);
  else
    std::printf("case %s: steady, %d bound panels, %.3f s\n", spec.name.c_str(), r.bound_panels, r.wall_time_s);
  const bool unsteady = spec.type == SimulationType::Unsteady;
  const AeroCoefficients& t = unsteady ? r.total_average : r.total;
  const char* what = unsteady ? "averaged over the last" : "total";
  if (unsteady) std::printf("  %s %d steps:\n", what, r.window_steps);
  if (!spec.has_rotor())
    std::printf("  total: CL = %.5f  CD = %.5f  CY = %.3e  CMy = %.5f\n", t.CL, t.CD, t.CY, t.body.CM.y());
  const auto& groups = unsteady ? r.groups_average : r.groups;
  for (const auto& g : groups) {
    if (g.rotor) {
      // The figure of merit only with Kutta–Joukowski loads: the pressure-normal torque carries
      // the blade pitch (docs/cli.md, "Rotor coefficients").
      std::string extra;
      if (g.CQ_profile != 0) extra += " (profile " + std::to_string(g.CQ_profile) + ")";
      if (spec.force_method == ForceMethod::KuttaJoukowski) {
        char fm[32];
        std::snprintf(fm, sizeof fm, "  FM = %.3f", figure_of_merit(g));
        extra += fm;
      }
      std::printf("  %s: CT = %.6f  CQ = %.7f%s\n", g.name.c_str(), g.CT, g.CQ, extra.c_str());
      if (g.CQ_profile != 0 && spec.force_method == ForceMethod::Pressure)
        std::printf("    (CQ's induced part is the pressure-normal loads', which carry the blade pitch: set loads.force = "
                    "\"kutta-joukowski\" for the power and FM)\n");
    } else if (groups.size() > 1)
      std::printf("  %s: CL = %.5f  CD = %.5f\n", g.name.c_str(), g.c.CL, g.c.CD);
  }
  std::printf("  results in %s\n", out_dir.string().c_str());
}

}  // namespace

int fastwake_main(int argc, char** argv, const ProcessWorld& world) {
  CLI::App app{"FastWake: unsteady vortex-lattice solver with fast wake evaluation", "fastwake"};
  app.set_version_flag("--version", std::string("fastwake ") + FASTWAKE_VERSION);
  app.require_subcommand(1);

  std::string case_file;
  std::string out_dir;
  int threads = 0;
  std::vector<std::string> sets;
  bool quiet = false;

  CLI::App* run = app.add_subcommand("run", "run a case and write its results");
  run->add_option("case", case_file, "case file (TOML)")->required();
  run->add_option("--out", out_dir, "output folder (default: results/<case file stem>/)");
  const CLI::Validator positive_int(
      [](std::string& v) -> std::string {
        try {
          size_t used = 0;
          const long n = std::stol(v, &used);
          if (used == v.size() && n >= 1) return {};
        } catch (const std::exception&) {
        }
        return "expected a positive whole number of threads, got '" + v + "'";
      },
      "N>=1");
  run->add_option("--threads", threads, "OpenMP threads (default: all)")->check(positive_int);
  run->add_option("--set", sets, "override a case key: --set key.path=value (repeatable)")->take_all();
  run->add_flag("--quiet,-q", quiet, "print only errors");
  std::string restart_dir;
  run->add_option("--restart", restart_dir,
                  "continue the run in this output folder from its checkpoint (output.checkpoint_every), writing on there");

  CLI::App* check = app.add_subcommand("check", "parse and validate a case, print what would run");
  check->add_option("case", case_file, "case file (TOML)")->required();
  check->add_option("--set", sets, "override a case key: --set key.path=value (repeatable)")->take_all();

  std::string study_file;
  int jobs = 1;
  bool force = false;
  CLI::App* study = app.add_subcommand("study", "run a parametric study: every member of a base case's axes, then a table and plots");
  study->add_option("study", study_file, "study file (TOML)")->required();
  study->add_option("--out", out_dir, "output folder (default: results/<study name>/)");
  study->add_option("--jobs,-j", jobs, "members run at a time (default 1)")->check(positive_int);
  study->add_option("--threads", threads, "OpenMP threads per member (default: cores / jobs)")->check(positive_int);
  study->add_option("--set", sets, "override a case key in every member: --set key.path=value (repeatable)")->take_all();
  study->add_flag("--force", force, "rerun members that finished before (default: keep them)");
  study->add_flag("--quiet,-q", quiet, "print only errors");
  long study_member = -1;
  bool study_collect = false, study_slurm = false;
  CLI::Option* member_opt =
      study->add_option("--member", study_member, "run only member K (0-based, as a job-array task), write no table")
          ->check(CLI::NonNegativeNumber);
  CLI::Option* collect_opt =
      study->add_flag("--collect", study_collect, "run nothing: write the table from what the members' folders hold");
  CLI::Option* slurm_opt = study->add_flag(
      "--emit-slurm", study_slurm, "write a Slurm job array (study.slurm), its table job (collect.slurm) and submit.sh; run nothing");
  member_opt->excludes(collect_opt)->excludes(slurm_opt);
  collect_opt->excludes(slurm_opt);

  std::string plot_dir, plot_x, plot_y, plot_lines, plot_per, plot_out;
  CLI::App* plot = app.add_subcommand("plot", "plot a run's loads and spanwise loads, or a column of a study's table (PNG)");
  plot->add_option("folder", plot_dir, "a run's output folder, or a study's (with --y)")->required();
  plot->add_option("--out", plot_out, "where to write: a folder for a run (default <folder>/plots), a .png for a study");
  plot->add_option("--x", plot_x, "study: the axis along x");
  plot->add_option("--y", plot_y, "study: the column plotted (e.g. total.CFz)");
  plot->add_option("--lines", plot_lines, "study: one line per value of this axis");
  plot->add_option("--per", plot_per, "study: divide by the numeric label of this axis");

  std::string guavlam_control;
  bool import_run = false;
  CLI::App* import = app.add_subcommand("import-guavlam", "write a GUAVLAM case (CaseControl, .geom, .wake) as a FastWake case");
  import->add_option("CaseControl", guavlam_control, "the GUAVLAM CaseControl file")->required();
  import->add_option("--out", out_dir, "folder for case.toml and the meshes (default: guavlam-<output name>/)");
  import->add_flag("--run", import_run, "run the imported case too (into results/<its name>/)");
  import->add_flag("--quiet,-q", quiet, "print only errors");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  if (world.launched && !run->parsed()) {
    std::cerr << "fastwake: error: under mpirun only `fastwake run` is distributed (a study spreads over a cluster as a job "
                 "array: fastwake study --emit-slurm; docs/mpi.md)\n";
    return 2;
  }

  if (plot->parsed()) {
    const std::filesystem::path dir(plot_dir);
    if (plot_y.empty()) {
      std::vector<std::string> args{"run", dir.string()};
      if (!plot_out.empty()) args.insert(args.end(), {"--out", plot_out});
      return run_plot_script(args);
    }
    const std::filesystem::path csv = std::filesystem::is_directory(dir) ? dir / "study.csv" : dir;
    if (plot_x.empty()) {
      std::cerr << "fastwake: error: plot of a study: --x AXIS is needed with --y\n";
      return 2;
    }
    std::vector<std::string> args{"study", csv.string(), "--x", plot_x, "--y", plot_y, "--out",
                                  plot_out.empty() ? (csv.parent_path() / (plot_y + "-vs-" + plot_x + ".png")).string() : plot_out};
    if (!plot_lines.empty()) args.insert(args.end(), {"--lines", plot_lines});
    if (!plot_per.empty()) args.insert(args.end(), {"--per", plot_per});
    return run_plot_script(args);
  }

  try {
    if (import->parsed()) {
      std::filesystem::path dir = out_dir;
      if (dir.empty()) {
        const GuavlamCase g = read_guavlam(guavlam_control);
        dir = "guavlam-" + (g.name.empty() ? std::string("case") : g.name);
      }
      std::vector<std::string> notes;
      const std::filesystem::path written = import_guavlam(guavlam_control, dir, &notes);
      for (const std::string& n : notes) std::cerr << "fastwake: note: " << n << "\n";
      if (!quiet) std::printf("imported %s -> %s (run it with: fastwake run %s)\n", guavlam_control.c_str(), written.string().c_str(), written.string().c_str());
      if (!import_run) return 0;
      const CaseSpec spec = read_case(written);
      RunOptions opt;
      opt.out_dir = std::filesystem::path("results") / spec.name;
      opt.threads = threads;
      opt.quiet = quiet;
      const RunReport r = run_case(spec, opt);
      if (!quiet) print_result(spec, r, opt.out_dir);
      return 0;
    }
    if (study->parsed()) {
      const StudySpec s = read_study(study_file, sets);
      StudyOptions o;
      o.out_dir = out_dir;
      o.jobs = jobs;
      o.threads = threads;
      o.force = force;
      o.quiet = quiet;
      o.sets = sets;
      o.member = study_member;
      o.collect = study_collect;
      if (study_slurm) {
        const std::filesystem::path dir = emit_slurm(s, o);
        std::cout << "wrote " << (dir / "study.slurm").string() << " (" << s.members.size() << " array tasks), collect.slurm and submit.sh\n"
                  << "submit with: bash " << (dir / "submit.sh").string() << "\n";
        return 0;
      }
      return run_study(s, o) == 0 ? 0 : 1;
    }
    if (check->parsed() && is_study_file(case_file)) {
      std::cout << describe_study(read_study(case_file, sets)) << "study is valid (every member's case too)\n";
      return 0;
    }
    const CaseSpec spec = read_case(case_file, sets);
    if (check->parsed()) {
      check_case_limits(spec);
      std::cout << describe_case(spec) << "case is valid\n";
      return 0;
    }
    RunOptions opt;
    opt.out_dir = out_dir.empty() ? std::filesystem::path("results") / spec.file.stem() : std::filesystem::path(out_dir);
    opt.threads = threads;
    opt.quiet = quiet;
    opt.share = world.share;
    opt.processes_here = world.on_this_machine;
    if (!restart_dir.empty()) {
      if (!out_dir.empty() && std::filesystem::path(out_dir) != std::filesystem::path(restart_dir))
        throw InputError("--restart " + restart_dir + " writes on in that folder; --out " + out_dir + " names another");
      opt.out_dir = restart_dir;
      opt.restart = true;
    }
    if (!quiet) std::cerr << "fastwake: running '" << spec.name << "' -> " << opt.out_dir.string() << "\n";
    if (spec.trim && world.launched)
      throw InputError(spec.file.string() + ": a case with [trim] runs several cases one after another; under mpirun only "
                       "a single run is distributed (run it without mpirun)");
    if (spec.trim) {
      const TrimResult t = run_trimmed(case_file, sets, opt);
      if (!quiet) print_result(t.spec, t.report, opt.out_dir);
      if (!t.converged) {
        std::cerr << "fastwake: trim did not reach CT " << spec.trim->target_ct << " within " << spec.trim->max_iterations
                  << " runs (trim.json has them)\n";
        return 1;
      }
      return 0;
    }
    const RunReport r = run_case(spec, opt);
    if (!quiet) print_result(spec, r, opt.out_dir);
    return 0;
  } catch (const InputError& e) {
    std::cerr << "fastwake: error: " << e.what() << "\n";
    return 2;
  } catch (const NumericalFault& e) {
    std::cerr << "fastwake: simulation stopped at " << e.what() << " (outputs written so far are kept)\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "fastwake: error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace fastwake
