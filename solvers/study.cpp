#include "solvers/study.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "core/case.hpp"
#include "core/writers.hpp"
#include "solvers/configuration.hpp"
#include "solvers/resources.hpp"

namespace fastwake {

namespace fs = std::filesystem;

std::vector<std::string> StudySpec::sets_of(const StudyMember& m, const std::vector<std::string>& extra) const {
  std::vector<std::string> out;
  for (size_t a = 0; a < axes.size(); ++a)
    for (const std::string& s : axes[a].values[m.value[a]].sets) out.push_back(s);
  out.insert(out.end(), extra.begin(), extra.end());
  return out;
}

namespace {

// The most members the product of a study's axes may make (docs/study.md).
constexpr long kMaxStudyMembers = 10000;

std::string format_count(double n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, n < 1e9 ? "%.0f" : "%.3g", n);
  return buf;
}

/// Error reporting for the study file: "study.toml:12: key 'axis[0].name': …".
struct StudyReader {
  std::string file;

  [[noreturn]] void fail(const toml::node* n, const std::string& key, const std::string& what) const {
    std::ostringstream os;
    os << file;
    if (n && n->source().begin.line > 0) os << ":" << n->source().begin.line;
    os << ": key '" << key << "': " << what;
    throw InputError(os.str());
  }
  void only(const toml::table& t, const std::string& prefix, const std::set<std::string>& known) const {
    for (auto&& [k, v] : t)
      if (!known.count(std::string(k.str()))) {
        std::string list;
        for (const auto& s : known) list += " " + s;
        fail(&v, prefix + std::string(k.str()), "unknown key (known keys here:" + list + ")");
      }
  }
  std::string string(const toml::table& t, const std::string& prefix, const char* key, const std::string* def) const {
    const toml::node* n = t.get(key);
    if (!n) {
      if (def) return *def;
      fail(&t, prefix + key, "missing required key (expected a string)");
    }
    if (auto s = n->as_string()) return s->get();
    if (auto i = n->as_integer()) return std::to_string(i->get());
    fail(n, prefix + key, "expected a string");
  }
  std::vector<std::string> strings(const toml::table& t, const std::string& prefix, const char* key) const {
    std::vector<std::string> out;
    const toml::node* n = t.get(key);
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) fail(n, prefix + key, "expected an array of strings");
    for (const auto& e : *a) {
      if (!e.as_string()) fail(n, prefix + key, "expected an array of strings");
      out.push_back(e.as_string()->get());
    }
    return out;
  }
  const toml::array* tables(const toml::table& t, const std::string& key) const {
    const toml::node* n = t.get(key);
    if (!n) return nullptr;
    const toml::array* a = n->as_array();
    if (!a || !a->is_array_of_tables() || a->empty()) fail(n, key, "expected one or more [[" + key + "]] tables");
    return a;
  }
};

std::string folder_name(const std::string& label) {
  std::string out;
  for (char ch : label) {
    const bool ok = std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '-' || ch == '+';
    out += ch == ' ' ? '_' : ch == '=' ? '-' : ok ? ch : '-';
  }
  return out;
}

/// Every averaged coefficient of summary.json for these groups: total.*, then <group>.*.
std::vector<std::string> default_outputs(const Configuration& cfg) {
  std::vector<std::string> out;
  for (const char* k : {"CFx", "CFy", "CFz", "CMx", "CMy", "CMz"}) out.push_back(std::string("total.") + k);
  for (const std::string& g : cfg.groups) {
    for (const char* k : {"CFx", "CFy", "CFz", "CMx", "CMy", "CMz"}) out.push_back(g + "." + k);
    if (cfg.rotor(g) || cfg.rotor_sum(g)) {
      for (const char* k : {"CT", "CQ", "CQ_induced", "CQ_profile", "FM"}) out.push_back(g + "." + k);
      if (cfg.hub_moments && cfg.rotor(g))
        for (const char* k : {"CMx_hub", "CMy_hub", "CMz_hub"}) out.push_back(g + "." + k);
    }
  }
  return out;
}

}  // namespace

StudySpec read_study(const fs::path& file, const std::vector<std::string>& extra) {
  StudyReader r{file.string()};
  {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) throw InputError(r.file + ": cannot open study file: no such file");
  }
  toml::table root;
  try {
    root = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << r.file << ":" << e.source().begin.line << ":" << e.source().begin.column << ": malformed TOML: " << e.description();
    throw InputError(os.str());
  }
  r.only(root, "", {"study", "axis", "plot"});
  StudySpec s;
  s.file = file;
  const toml::table* st = root.get("study") ? root.get("study")->as_table() : nullptr;
  if (!st) r.fail(root.get("study"), "study", "missing required table [study] (with case = \"<base case file>\")");
  r.only(*st, "study.", {"name", "case", "outputs", "members"});
  const std::string stem = file.stem().string();
  s.name = r.string(*st, "study.", "name", &stem);
  s.base_case = r.string(*st, "study.", "case", nullptr);
  if (s.base_case.is_relative()) s.base_case = file.parent_path() / s.base_case;
  s.outputs = r.strings(*st, "study.", "outputs");

  const toml::array* axes = r.tables(root, "axis");
  if (!axes) r.fail(&root, "axis", "missing required key: at least one [[axis]] table");
  std::map<std::string, size_t> axis_index;
  for (size_t a = 0; a < axes->size(); ++a) {
    const toml::table& at = *axes->get(a)->as_table();
    const std::string p = "axis[" + std::to_string(a) + "].";
    r.only(at, p, {"name", "value"});
    StudyAxis axis;
    axis.name = r.string(at, p, "name", nullptr);
    if (axis.name.empty() || axis.name.find_first_of(" ,=\"") != std::string::npos)
      r.fail(at.get("name"), p + "name", "expected a name without spaces, commas, '=' or quotes");
    if (axis_index.count(axis.name) || axis.name == "member" || axis.name == "status" || axis.name == "message")
      r.fail(at.get("name"), p + "name", "axis '" + axis.name + "' is defined twice or is a column name of study.csv");
    const toml::node* vn = at.get("value");
    const toml::array* va = vn ? vn->as_array() : nullptr;
    if (!va || va->empty() || !va->is_array_of_tables())
      r.fail(vn ? vn : &at, p + "value", "axis '" + axis.name + "' has no values: expected one or more [[axis.value]] tables");
    std::set<std::string> labels;
    for (size_t v = 0; v < va->size(); ++v) {
      const toml::table& vt = *va->get(v)->as_table();
      const std::string q = p + "value[" + std::to_string(v) + "].";
      r.only(vt, q, {"label", "set"});
      AxisValue value;
      value.label = r.string(vt, q, "label", nullptr);
      if (value.label.empty() || value.label.find_first_of(" ,=\"") != std::string::npos)
        r.fail(vt.get("label"), q + "label", "expected a label without spaces, commas, '=' or quotes");
      if (!labels.insert(value.label).second) r.fail(vt.get("label"), q + "label", "label '" + value.label + "' appears twice");
      value.sets = r.strings(vt, q, "set");
      if (const toml::node* sn = vt.get("set")) value.line = static_cast<int>(sn->source().begin.line);
      for (const std::string& set : value.sets)
        if (set.find('=') == std::string::npos)
          r.fail(vt.get("set"), q + "set", "expected \"key.path=value\" overrides, got \"" + set + "\"");
      axis.values.push_back(value);
    }
    axis_index[axis.name] = s.axes.size();
    s.axes.push_back(axis);
  }

  // Members: the product of the axes (last axis fastest), or the explicit list.
  auto make_member = [&](const std::vector<size_t>& idx) {
    StudyMember m;
    m.value = idx;
    for (size_t a = 0; a < s.axes.size(); ++a)
      m.label += (a ? " " : "") + s.axes[a].name + "=" + s.axes[a].values[idx[a]].label;
    m.folder = folder_name(m.label);
    return m;
  };
  if (const toml::node* mn = st->get("members")) {
    const toml::array* ma = mn->as_array();
    if (!ma || ma->empty() || !ma->is_array_of_tables())
      r.fail(mn, "study.members", "expected an array of tables {axis = \"label\", ...}, one per member");
    for (size_t i = 0; i < ma->size(); ++i) {
      const toml::table& mt = *ma->get(i)->as_table();
      const std::string p = "study.members[" + std::to_string(i) + "]";
      std::vector<size_t> idx(s.axes.size());
      for (size_t a = 0; a < s.axes.size(); ++a) {
        const toml::node* ln = mt.get(s.axes[a].name);
        if (!ln || !ln->as_string()) r.fail(mn, p + "." + s.axes[a].name, "expected the label of axis '" + s.axes[a].name + "'");
        const std::string l = ln->as_string()->get();
        const auto& vals = s.axes[a].values;
        const auto it = std::find_if(vals.begin(), vals.end(), [&](const AxisValue& v) { return v.label == l; });
        if (it == vals.end()) r.fail(mn, p + "." + s.axes[a].name, "axis '" + s.axes[a].name + "' has no value '" + l + "'");
        idx[a] = static_cast<size_t>(it - vals.begin());
      }
      for (auto&& [k, v] : mt)
        if (!axis_index.count(std::string(k.str()))) r.fail(&v, p + "." + std::string(k.str()), "no such axis");
      s.members.push_back(make_member(idx));
    }
  } else {
    // Every member is validated (and would be run): a few axes of a few values multiply fast.
    double product = 1;
    for (const StudyAxis& a : s.axes) product *= static_cast<double>(a.values.size());
    if (product > kMaxStudyMembers)
      r.fail(st, "study.axis", "the axes make " + format_count(product) + " members, more than " +
                                   std::to_string(kMaxStudyMembers) + "; split the study, or list the members to run in study.members");
    std::vector<size_t> idx(s.axes.size(), 0);
    while (true) {
      s.members.push_back(make_member(idx));
      size_t a = s.axes.size();
      while (a > 0 && ++idx[a - 1] == s.axes[a - 1].values.size()) idx[--a] = 0;
      if (a == 0) break;
    }
  }
  std::set<std::string> folders;
  for (const StudyMember& m : s.members)
    if (!folders.insert(m.folder).second)
      r.fail(st, "study.members", "two members share the folder '" + m.folder + "' (member " + m.label + ")");

  // Every member's case must be valid before anything runs.
  std::vector<std::string> outputs;
  for (const StudyMember& m : s.members) {
    try {
      const CaseSpec c = read_case(s.base_case, s.sets_of(m, extra));
      check_memory(c);  // a member that cannot fit is refused now, before anything is built or run
      if (outputs.empty()) outputs = default_outputs(build_configuration(c));
    } catch (const InputError& e) {
      // The line of the axis value whose override failed, when it was one of them.
      std::string where = r.file;
      for (size_t a = 0; a < s.axes.size(); ++a) {
        const AxisValue& v = s.axes[a].values[m.value[a]];
        for (const std::string& set : v.sets)
          if (std::string(e.what()).rfind("--set " + set + ":", 0) == 0 && v.line > 0)
            where = r.file + ":" + std::to_string(v.line) + ": axis '" + s.axes[a].name + "' value '" + v.label + "'";
      }
      throw InputError(where + ": member " + m.label + ": " + e.what());
    }
  }
  for (const std::string& o : s.outputs)
    if (std::find(outputs.begin(), outputs.end(), o) == outputs.end()) {
      std::string list;
      for (const auto& k : outputs) list += " " + k;
      r.fail(st->get("outputs"), "study.outputs", "no output '" + o + "' (the averaged coefficients are:" + list + ")");
    }
  if (s.outputs.empty()) s.outputs = outputs;

  if (const toml::array* pa = r.tables(root, "plot")) {
    for (size_t i = 0; i < pa->size(); ++i) {
      const toml::table& pt = *pa->get(i)->as_table();
      const std::string p = "plot[" + std::to_string(i) + "].";
      r.only(pt, p, {"x", "y", "lines", "per", "title", "file"});
      StudyPlot plot;
      const std::string none;
      plot.x = r.string(pt, p, "x", nullptr);
      plot.y = r.string(pt, p, "y", nullptr);
      plot.lines = r.string(pt, p, "lines", &none);
      plot.per = r.string(pt, p, "per", &none);
      plot.title = r.string(pt, p, "title", &none);
      const std::string def = folder_name(plot.y + (plot.per.empty() ? "" : "-per-" + plot.per) + "-vs-" + plot.x) + ".png";
      plot.file = r.string(pt, p, "file", &def);
      for (const auto& [key, axis] : {std::pair{"x", plot.x}, {"lines", plot.lines}, {"per", plot.per}})
        if (!axis.empty() && !axis_index.count(axis)) r.fail(pt.get(key), p + key, "no axis '" + axis + "'");
      if (std::find(s.outputs.begin(), s.outputs.end(), plot.y) == s.outputs.end() && plot.y != "wall_time_s" &&
          plot.y != "wake_segments")
        r.fail(pt.get("y"), p + "y", "'" + plot.y + "' is not a column of study.csv (study.outputs, wall_time_s, wake_segments)");
      if (plot.file.find('/') != std::string::npos || fs::path(plot.file).extension() != ".png")
        r.fail(pt.get("file"), p + "file", "expected a file name ending in .png (written in the study's folder)");
      s.plots.push_back(plot);
    }
  }
  return s;
}

bool is_study_file(const fs::path& file) {
  try {
    const toml::table t = toml::parse_file(file.string());
    return t.get("study") && t.get("study")->is_table();
  } catch (const std::exception&) {
    return false;
  }
}

std::string describe_study(const StudySpec& s) {
  std::ostringstream os;
  os << "study '" << s.name << "' (" << s.file.string() << "): " << s.members.size() << " members of "
     << s.base_case.string() << "\n";
  for (const StudyAxis& a : s.axes) {
    os << "  axis " << a.name << ":";
    for (const AxisValue& v : a.values) os << " " << v.label;
    os << "\n";
  }
  os << "  outputs:";
  for (const std::string& o : s.outputs) os << " " << o;
  os << "\n";
  for (const StudyPlot& p : s.plots) os << "  plot " << p.file << ": " << p.y << (p.per.empty() ? "" : " per " + p.per) << " against " << p.x << (p.lines.empty() ? "" : ", one line per " + p.lines) << "\n";
  // The indices `--member K` (a job-array task) takes.
  const size_t shown = std::min<size_t>(s.members.size(), 20);
  for (size_t m = 0; m < shown; ++m) os << "  member " << m << ": " << s.members[m].label << "\n";
  if (shown < s.members.size()) os << "  … members " << shown << " to " << s.members.size() - 1 << " in the same order\n";
  return os.str();
}

namespace {

struct MemberResult {
  std::string status = "failed";  ///< ok, failed
  std::string message;
  double wall_time_s = 0;
  long wake_segments = 0;
  std::vector<std::optional<double>> values;  ///< per output
  bool reused = false;
};

/// The last non-empty line of a log (the error a failed run printed).
std::string last_line(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

MemberResult read_member(const fs::path& dir, const std::vector<std::string>& outputs) {
  MemberResult r;
  std::ifstream in(dir / "summary.json");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    r.message = "unreadable summary.json: " + std::string(e.what());
    return r;
  }
  r.status = "ok";
  r.wall_time_s = j.value("wall_time_s", 0.0);
  r.wake_segments = j.value("wake_segments", 0L);
  const nlohmann::json& avg = j["coefficients"]["average"];
  for (const std::string& o : outputs) {
    const size_t dot = o.rfind('.');
    const std::string group = o.substr(0, dot), key = o.substr(dot + 1);
    const nlohmann::json* node = nullptr;
    if (group == "total" && avg.contains("total")) node = &avg["total"];
    else if (avg.contains("groups") && avg["groups"].contains(group)) node = &avg["groups"][group];
    if (node && node->contains(key) && (*node)[key].is_number()) r.values.push_back((*node)[key].get<double>());
    else r.values.push_back(std::nullopt);
  }
  return r;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

void write_tables(const StudySpec& s, const std::vector<MemberResult>& results, const fs::path& dir) {
  std::ostringstream csv, md;
  csv << "member";
  md << "| member";
  for (const auto& a : s.axes) csv << "," << csv_field(a.name), md << " | " << a.name;
  csv << ",status,wall_time_s,wake_segments";
  md << " | status | wall (s) | wake segments";
  for (const auto& o : s.outputs) csv << "," << csv_field(o), md << " | " << o;
  csv << ",message\n";
  md << " |\n|";
  for (size_t i = 0; i < s.axes.size() + s.outputs.size() + 4; ++i) md << "---|";
  md << "\n";
  for (size_t m = 0; m < s.members.size(); ++m) {
    const StudyMember& mem = s.members[m];
    const MemberResult& r = results[m];
    csv << csv_field(mem.label);
    md << "| " << mem.label;
    for (size_t a = 0; a < s.axes.size(); ++a) {
      const std::string& l = s.axes[a].values[mem.value[a]].label;
      csv << "," << csv_field(l), md << " | " << l;
    }
    csv << "," << r.status << "," << number(r.wall_time_s) << "," << r.wake_segments;
    char wall[32];
    std::snprintf(wall, sizeof wall, "%.1f", r.wall_time_s);
    md << " | " << r.status << " | " << wall << " | " << r.wake_segments;
    for (size_t o = 0; o < s.outputs.size(); ++o) {
      const bool has = o < r.values.size() && r.values[o];
      csv << "," << (has ? number(*r.values[o]) : "");
      char v[32];
      if (has) std::snprintf(v, sizeof v, "%.4e", *r.values[o]);
      md << " | " << (has ? v : "");
    }
    csv << "," << csv_field(r.message) << "\n";
    md << " |\n";
  }
  write_file_atomic(dir / "study.csv", csv.str());
  std::ostringstream head;
  head << "# Study " << s.name << "\n\nBase case `" << s.base_case.filename().string() << "`, " << s.members.size()
       << " members (`fastwake study " << s.file.filename().string()
       << "`). Coefficients averaged over each member's window (summary.json, coefficients.average).\n\n";
  for (const auto& a : s.axes) {
    head << "- **" << a.name << "**:";
    for (const auto& v : a.values) {
      head << " `" << v.label << "`";
      if (!v.sets.empty()) {
        head << " (";
        for (size_t i = 0; i < v.sets.size(); ++i) head << (i ? ", " : "") << v.sets[i];
        head << ")";
      }
      head << ";";
    }
    head << "\n";
  }
  head << "\n";
  write_file_atomic(dir / "study.md", head.str() + md.str());
}

fs::path self_exe() { return fs::read_symlink("/proc/self/exe"); }

/// Starts `fastwake run` for one member; its output goes to <dir>/run.log.
pid_t start_member(const StudySpec& s, const StudyMember& m, const fs::path& dir, const StudyOptions& opt, int threads) {
  fs::create_directories(dir);
  std::vector<std::string> args{self_exe().string(), "run", s.base_case.string(), "--out", dir.string(), "--quiet",
                                "--threads", std::to_string(threads)};
  for (const std::string& set : s.sets_of(m, opt.sets)) {
    args.push_back("--set");
    args.push_back(set);
  }
  const std::string log = (dir / "run.log").string();
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    // This very executable, even if its file has been replaced since the study started.
    execv("/proc/self/exe", argv.data());
    std::fprintf(stderr, "fastwake study: cannot execute %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  if (pid < 0) throw std::runtime_error("cannot start a member run (fork failed)");
  return pid;
}

}  // namespace

namespace {

fs::path study_dir(const StudySpec& s, const StudyOptions& opt) {
  return opt.out_dir.empty() ? fs::path("results") / s.name : opt.out_dir;
}

int member_threads(const StudyOptions& opt, int jobs) {
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return opt.threads > 0 ? opt.threads : std::max(1, cores / jobs);
}

// The row of a member whose run failed or never finished.
MemberResult failed_member(const fs::path& md, const std::string& why) {
  MemberResult r;
  r.status = "failed";
  const fs::path log = md / "run.log";
  r.message = why;
  if (fs::exists(log)) r.message += ": " + last_line(log) + " (" + log.string() + ")";
  return r;
}

// study.csv, study.md and the plots; the number of failed members.
int tabulate(const StudySpec& s, const std::vector<MemberResult>& results, const fs::path& dir, const StudyOptions& opt) {
  const size_t n = s.members.size();
  write_tables(s, results, dir);
  const int failed = static_cast<int>(std::count_if(results.begin(), results.end(), [](const MemberResult& r) { return r.status != "ok"; }));
  if (!opt.quiet) std::cerr << "fastwake study " << s.name << ": wrote " << (dir / "study.csv").string() << " and study.md\n";
  for (const StudyPlot& p : s.plots) {
    std::vector<std::string> args{"study", (dir / "study.csv").string(), "--x", p.x, "--y", p.y, "--out", (dir / p.file).string()};
    if (!p.lines.empty()) args.insert(args.end(), {"--lines", p.lines});
    if (!p.per.empty()) args.insert(args.end(), {"--per", p.per});
    if (!p.title.empty()) args.insert(args.end(), {"--title", p.title});
    if (run_plot_script(args) != 0) std::cerr << "fastwake study " << s.name << ": warning: plot " << p.file << " was not written\n";
  }
  if (failed > 0 && !opt.quiet) std::cerr << "fastwake study " << s.name << ": " << failed << " of " << n << " members failed\n";
  return failed;
}

// One member, as a job-array task: run unless done, wait; 0 when it has its summary.json.
int run_one_member(const StudySpec& s, const StudyOptions& opt, const fs::path& dir) {
  const size_t n = s.members.size();
  if (opt.member < 0 || static_cast<size_t>(opt.member) >= n)
    throw InputError(s.file.string() + ": --member " + std::to_string(opt.member) + ": the study has members 0 to " +
                     std::to_string(n - 1));
  const StudyMember& m = s.members[static_cast<size_t>(opt.member)];
  const fs::path md = dir / m.folder;
  if (!opt.force && fs::exists(md / "summary.json")) {
    if (!opt.quiet) std::cerr << "fastwake study " << s.name << ": " << m.label << " done earlier (kept; --force reruns)\n";
    return 0;
  }
  std::error_code ec;
  fs::remove(md / "summary.json", ec);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = start_member(s, m, md, opt, member_threads(opt, 1));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  const bool ok = code == 0 && fs::exists(md / "summary.json");
  if (!opt.quiet) {
    char wall[32];
    std::snprintf(wall, sizeof wall, "%.1f s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    std::cerr << "fastwake study " << s.name << ": member " << opt.member << " (" << m.label << ") "
              << (ok ? std::string("ok, ") + wall : "FAILED: exit code " + std::to_string(code) + ": " + last_line(md / "run.log")) << "\n";
  }
  return ok ? 0 : 1;
}

}  // namespace

int run_study(const StudySpec& s, const StudyOptions& opt) {
  const fs::path dir = study_dir(s, opt);
  fs::create_directories(dir);
  if (opt.member >= 0) return run_one_member(s, opt, dir);
  const size_t n = s.members.size();
  if (opt.collect) {
    std::vector<MemberResult> results(n);
    for (size_t m = 0; m < n; ++m) {
      const fs::path md = dir / s.members[m].folder;
      results[m] = fs::exists(md / "summary.json") ? read_member(md, s.outputs)
                                                   : failed_member(md, "not run or not finished (no summary.json)");
    }
    return tabulate(s, results, dir, opt);
  }
  const int jobs = std::max(1, std::min<int>(opt.jobs, static_cast<int>(n)));
  const int threads = member_threads(opt, jobs);
  std::vector<MemberResult> results(n);
  std::vector<size_t> todo;
  size_t done = 0;
  auto report = [&](size_t m, const char* what) {
    ++done;
    if (opt.quiet) return;
    char wall[32];
    std::snprintf(wall, sizeof wall, "%.1f s", results[m].wall_time_s);
    std::cerr << "fastwake study " << s.name << ": [" << done << "/" << n << "] " << s.members[m].label << " " << what
              << (results[m].status == "ok" ? std::string(", ") + wall : ": " + results[m].message) << "\n";
  };
  for (size_t m = 0; m < n; ++m) {
    const fs::path md = dir / s.members[m].folder;
    if (!opt.force && fs::exists(md / "summary.json")) {
      results[m] = read_member(md, s.outputs);
      results[m].reused = true;
      report(m, "done earlier (kept; --force reruns)");
    } else {
      todo.push_back(m);
    }
  }
  if (!opt.quiet && !todo.empty())
    std::cerr << "fastwake study " << s.name << ": running " << todo.size() << " of " << n << " members, " << jobs
              << " at a time, " << threads << " thread" << (threads > 1 ? "s" : "") << " each -> " << dir.string() << "\n";
  std::map<pid_t, std::pair<size_t, std::chrono::steady_clock::time_point>> running;
  size_t next = 0;
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && static_cast<int>(running.size()) < jobs) {
      const size_t m = todo[next++];
      const fs::path md = dir / s.members[m].folder;
      std::error_code ec;
      fs::remove(md / "summary.json", ec);
      running[start_member(s, s.members[m], md, opt, threads)] = {m, std::chrono::steady_clock::now()};
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const size_t m = it->second.first;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second.second).count();
    running.erase(it);
    const fs::path md = dir / s.members[m].folder;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (code == 0 && fs::exists(md / "summary.json")) {
      results[m] = read_member(md, s.outputs);
    } else {
      results[m] = failed_member(md, "exit code " + std::to_string(code));
      results[m].wall_time_s = wall;
    }
    report(m, results[m].status == "ok" ? "ok" : "FAILED");
  }
  return tabulate(s, results, dir, opt);
}

fs::path emit_slurm(const StudySpec& s, const StudyOptions& opt) {
  const fs::path dir = fs::absolute(study_dir(s, opt));
  // #SBATCH lines are not shell words: no quoting there, so the folder must not need any.
  if (dir.string().find_first_of(" \t\n'\"\\$`%") != std::string::npos)
    throw InputError("--emit-slurm: the output folder " + dir.string() +
                     " has a space, quote, '$', '`' or '%' in its path, which #SBATCH --output cannot hold; choose another with --out");
  fs::create_directories(dir);
  const std::string job = folder_name(s.name);  // letters, digits, . - + only
  const int threads = opt.threads > 0 ? opt.threads : 1;
  auto quoted = [](const std::string& a) {
    std::string q = "'";
    for (char c : a) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  std::string command = quoted(self_exe().string()) + " study " + quoted(fs::absolute(s.file).string()) + " --out " +
                        quoted(dir.string()) + " --threads " + std::to_string(threads) + " --quiet";
  for (const std::string& set : opt.sets) command += " --set " + quoted(set);
  if (opt.force) command += " --force";
  const size_t n = s.members.size();
  std::ostringstream array;
  array << "#!/bin/bash\n"
        << "# FastWake study '" << job << "': one job-array task per member (" << n << " members), each a\n"
        << "# `fastwake run` in its own folder under " << dir.string() << ".\n"
        << "# Submit with submit.sh (this, then collect.slurm for the table); add your site's\n"
        << "# #SBATCH lines (partition, account, time) below.\n"
        << "#SBATCH --job-name=" << job << "\n"
        << "#SBATCH --array=0-" << n - 1;
  if (opt.jobs > 1) array << "%" << opt.jobs;  // at most --jobs tasks at a time
  array << "\n";
  if (n > 1001)
    array << "# " << n << " tasks: more than Slurm's default MaxArraySize of 1001; ask the site, or split the study.\n";
  array << "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=" << threads << "\n"
        << "#SBATCH --output=" << (dir / "slurm-%A_%a.out").string() << "\n"
        << "set -euo pipefail\n"
        << "exec " << command << " --member \"${SLURM_ARRAY_TASK_ID:?not a job-array task}\"\n";
  std::ostringstream collect;
  collect << "#!/bin/bash\n"
          << "# FastWake study '" << job << "': study.csv, study.md and the plots from what the array's tasks left\n"
          << "# (a member without summary.json is a failed row). submit.sh runs it after the array.\n"
          << "#SBATCH --job-name=" << job << "-collect\n#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
          << "#SBATCH --output=" << (dir / "slurm-collect-%j.out").string() << "\n"
          << "set -euo pipefail\n"
          << "exec " << command << " --collect\n";
  std::ostringstream submit;
  submit << "#!/bin/bash\n"
         << "# Submits the study's job array, then the table after every task has ended (ok or not).\n"
         << "set -euo pipefail\n"
         << "cd " << quoted(dir.string()) << "\n"
         << "array=$(sbatch --parsable study.slurm)\n"
         << "collect=$(sbatch --parsable --dependency=afterany:${array%%;*} collect.slurm)\n"
         << "echo \"study " << job << ": job array ${array%%;*} (" << n << " members), table job ${collect%%;*}\"\n";
  write_file_atomic(dir / "study.slurm", array.str());
  write_file_atomic(dir / "collect.slurm", collect.str());
  write_file_atomic(dir / "submit.sh", submit.str());
  for (const char* f : {"study.slurm", "collect.slurm", "submit.sh"})
    fs::permissions(dir / f, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
  return dir;
}

fs::path plot_script() {
  const fs::path exe_dir = self_exe().parent_path();
  for (const fs::path& p : {exe_dir / "fastwake_plot.py", exe_dir / ".." / "share" / "fastwake" / "fastwake_plot.py"})
    if (fs::exists(p)) return p;
  return {};
}

int run_plot_script(const std::vector<std::string>& args) {
  const fs::path script = plot_script();
  if (script.empty()) {
    std::cerr << "fastwake: error: the plotting script fastwake_plot.py is not installed beside " << self_exe().string() << "\n";
    return 2;
  }
  std::vector<std::string> argv_s{"/usr/bin/python3", script.string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    std::fprintf(stderr, "fastwake: error: cannot run /usr/bin/python3 (install python3-matplotlib)\n");
    _exit(127);
  }
  if (pid < 0) return 1;
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace fastwake
