#pragma once
// Parametric studies (`fastwake study`, docs/study.md): a base case and axes of labelled values,
// each value a set of case-key overrides; the members are the product of the axes (or an explicit
// list), run as separate `fastwake run` processes, a few at a time, each in its own folder; then
// one table (study.csv, study.md) and the plots the study file asks for.
#include <filesystem>
#include <string>
#include <vector>

namespace fastwake {

/// One value of an axis: its label and the overrides ("key=value", as for --set) it stands for.
struct AxisValue {
  std::string label;
  std::vector<std::string> sets;
  int line = 0;  ///< of its `set` in the study file (0: none)
};

struct StudyAxis {
  std::string name;
  std::vector<AxisValue> values;
};

/// A plot of the table: y against the values of axis x, one line per value of axis `lines`.
struct StudyPlot {
  std::string x, y, lines, per, title, file;
};

/// One member: an index into each axis' values.
struct StudyMember {
  std::vector<size_t> value;  ///< per axis
  std::string label;          ///< "blades=2 configuration=0-0-10"
  std::string folder;         ///< "blades-2_configuration-0-0-10"
};

struct StudySpec {
  std::filesystem::path file;
  std::string name;                  ///< study.name (default: the file's stem)
  std::filesystem::path base_case;   ///< study.case, resolved against the study file's folder
  std::vector<std::string> outputs;  ///< study.outputs (empty: every averaged coefficient)
  std::vector<StudyAxis> axes;
  std::vector<StudyMember> members;  ///< product of the axes, or study.members
  std::vector<StudyPlot> plots;

  /// The overrides of member m: its axis values' sets in axis order, then `extra`.
  std::vector<std::string> sets_of(const StudyMember& m, const std::vector<std::string>& extra = {}) const;
};

/// Reads a study file and validates every member's case (read_case with its overrides, then
/// `extra`) before anything runs; errors are InputError naming the file, line and key.
StudySpec read_study(const std::filesystem::path& file, const std::vector<std::string>& extra = {});

/// True when `file` is a TOML file with a top-level [study] table (false if it cannot be parsed:
/// read_case then reports why).
bool is_study_file(const std::filesystem::path& file);
/// What a study would run (for `fastwake check STUDY.toml`).
std::string describe_study(const StudySpec& s);

struct StudyOptions {
  std::filesystem::path out_dir;  ///< default results/<study name>
  int jobs = 1;                   ///< members at a time
  int threads = 0;                ///< per member (0: cores / jobs, at least 1)
  bool force = false;             ///< rerun members that have a summary.json
  bool quiet = false;
  std::vector<std::string> sets;  ///< applied to every member
  long member = -1;               ///< >= 0: run only this member (0-based; a job-array task), write no table
  bool collect = false;           ///< run nothing: tabulate what the members' folders hold
};

/// Runs the members that are not done, writes study.csv and study.md and the plots. Returns the
/// number of failed members (their rows say why). With opt.member, runs that one member only (unless
/// it is done) and returns 1 if it failed; with opt.collect, runs nothing and tabulates the members'
/// folders (a member without summary.json is a failed row).
int run_study(const StudySpec& s, const StudyOptions& opt);

/// The Slurm scripts of a study (docs/study.md, "On a cluster"), written to its output folder:
/// study.slurm (a job array, task k running member k with `--member k`), collect.slurm (the table,
/// from what the tasks left) and submit.sh (submits the array, then collect.slurm after it).
/// Returns the folder. Absolute paths: the scripts run where the study was emitted.
std::filesystem::path emit_slurm(const StudySpec& s, const StudyOptions& opt);

/// The plotting script (fastwake_plot.py) beside the executable or in ../share/fastwake; empty if
/// neither exists.
std::filesystem::path plot_script();
/// Runs the plotting script with `args` under /usr/bin/python3; returns its exit code.
int run_plot_script(const std::vector<std::string>& args);

}  // namespace fastwake
