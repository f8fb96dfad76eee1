#include "core/case.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <map>
#include <sstream>

#include <toml++/toml.h>

#include "core/lifting_mesh.hpp"
#include "core/mesh_io.hpp"

namespace fastwake {

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

Mat3 MirrorSpec::reflection() const {
  Mat3 m = Mat3::Identity();
  m(plane == "yz" ? 0 : plane == "xz" ? 1 : 2, plane == "yz" ? 0 : plane == "xz" ? 1 : 2) = -1.0;
  return m;
}

const FrameSpec* CaseSpec::frame(const std::string& name) const {
  for (const FrameSpec& f : frames)
    if (f.name == name) return &f;
  return nullptr;
}

std::vector<const FrameSpec*> CaseSpec::frame_path(const std::string& name) const {
  std::vector<const FrameSpec*> path;
  for (const FrameSpec* f = name.empty() ? nullptr : frame(name); f; f = f->parent.empty() ? nullptr : frame(f->parent))
    path.insert(path.begin(), f);
  return path;
}

namespace {

struct Context {
  std::string file;
  /// Dotted keys set (or tables created) from the command line, e.g. "surface[0].chord", each with
  /// the --set argument that did it. A later --set of the same key wins.
  std::vector<std::pair<std::string, std::string>> overridden;

  /// The --set argument responsible for `full` (the key itself, a value inside it, or a table it
  /// created), or nullptr if the key comes from the file.
  const std::string* override_of(const std::string& full) const {
    for (auto it = overridden.rbegin(); it != overridden.rend(); ++it) {
      const std::string& k = it->first;
      if (k == full) return &it->second;
      if (k.size() > full.size() && k.compare(0, full.size(), full) == 0 && (k[full.size()] == '.' || k[full.size()] == '['))
        return &it->second;
    }
    return nullptr;
  }
};

std::string join(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
}

/// "key[index]" (appended piecewise: GCC 12 warns falsely on "[" + std::to_string(i)).
std::string indexed(std::string key, size_t index) {
  key += '[';
  key += std::to_string(index);
  key += ']';
  return key;
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}

std::string render(const toml::node& n) {
  std::ostringstream os;
  if (auto s = n.as_string()) os << '"' << s->get() << '"';
  else if (auto i = n.as_integer()) os << i->get();
  else if (auto f = n.as_floating_point()) os << f->get();
  else if (auto b = n.as_boolean()) os << (b->get() ? "true" : "false");
  else os << type_name(n);
  return os.str();
}

/// Reads one TOML table against the schema that the calling code spells out key by key; records
/// which keys were read so that finish() can reject the rest with a suggestion.
class Reader {
 public:
  Reader(const toml::table& t, std::string prefix, const Context& ctx, int line)
      : t_(t), prefix_(std::move(prefix)), ctx_(ctx), line_(line) {}

  [[noreturn]] void fail(const toml::node* n, std::string_view key, const std::string& what) const {
    const std::string full = join(prefix_, key);
    std::ostringstream os;
    if (const std::string* arg = ctx_.override_of(full)) {
      os << "--set " << *arg << ": key '" << full << "': " << what;
    } else {
      os << ctx_.file;
      const int line = n ? static_cast<int>(n->source().begin.line) : line_;
      if (line > 0) os << ":" << line;
      os << ": key '" << full << "': " << what;
    }
    throw InputError(os.str());
  }

  const toml::node* find(std::string_view key) {
    known_.insert(std::string(key));
    return t_.get(key);
  }

  /// A required key is absent. The error waits for finish(): if the table holds a misspelling of
  /// the key, "case.toml:18: unknown key 'surface[0].chrod'; did you mean 'chord'?" says more than
  /// "missing required key 'chord'", and only when every key has been read is it known which keys
  /// are misspelt. Until then the caller gets NaN or "" for the value.
  void missing(std::string_view key, const std::string& expected) {
    if (!missing_) missing_ = std::make_pair(std::string(key), expected);
  }

  double number(std::string_view key, std::optional<double> def, const std::function<bool(double)>& ok = {},
                const char* range = nullptr) {
    const toml::node* n = find(key);
    if (!n) {
      if (!def) {
        missing(key, "a number");
        return std::nan("");
      }
      return *def;
    }
    double v;
    if (auto f = n->as_floating_point()) v = f->get();
    else if (auto i = n->as_integer()) v = static_cast<double>(i->get());
    else fail(n, key, "expected a number, got " + described(*n));
    if (!std::isfinite(v) || (ok && !ok(v)))
      fail(n, key, std::string("expected ") + (range ? range : "a finite number") + ", got " + render(*n));
    return v;
  }

  std::optional<double> optional_number(std::string_view key, const std::function<bool(double)>& ok,
                                        const char* range) {
    if (!t_.get(key)) {
      known_.insert(std::string(key));
      return std::nullopt;
    }
    return number(key, 0.0, ok, range);
  }

  long integer(std::string_view key, long def, long lo, long hi) {
    const toml::node* n = find(key);
    if (!n) return def;
    long v = 0;
    if (auto i = n->as_integer()) v = static_cast<long>(i->get());
    else if (auto f = n->as_floating_point(); f && std::floor(f->get()) == f->get() && std::abs(f->get()) < 1e15)
      v = static_cast<long>(f->get());
    else fail(n, key, "expected an integer, got " + described(*n));
    if (v < lo || v > hi)
      fail(n, key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                       std::to_string(v));
    return v;
  }

  bool boolean(std::string_view key, bool def) {
    const toml::node* n = find(key);
    if (!n) return def;
    if (auto b = n->as_boolean()) return b->get();
    fail(n, key, "expected true or false, got " + described(*n));
  }

  std::string string(std::string_view key, std::optional<std::string> def) {
    const toml::node* n = find(key);
    if (!n) {
      if (!def) {
        missing(key, "a string");
        return {};
      }
      return *def;
    }
    if (auto s = n->as_string()) return s->get();
    std::string hint;
    if (ctx_.override_of(join(prefix_, key)))
      hint = "; a --set value that reads as TOML keeps its TOML type, quote it to pass a string: --set '" +
             join(prefix_, key) + "=\"...\"'";
    fail(n, key, "expected a string, got " + described(*n) + hint);
  }

  std::string choice(std::string_view key, const std::string& def, const std::vector<std::string>& allowed) {
    const toml::node* n = find(key);
    const std::string v = string(key, def);
    if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) {
        if (!list.empty()) list += ", ";
        list += '"';
        list += a;
        list += '"';
      }
      fail(n, key, "expected one of " + list + ", got \"" + v + "\"" + suggestion(v, allowed));
    }
    return v;
  }

  /// A choice among the spellings of EnumNames<E> (core/options.hpp).
  template <NamedEnum E>
  E choice(std::string_view key, E def) {
    return *enum_from_string<E>(choice(key, std::string(to_string(def)), enum_names<E>()));
  }

  Vec3 vec3(std::string_view key, const Vec3& def) {
    const toml::node* n = find(key);
    if (!n) return def;
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) fail(n, key, "expected an array of 3 numbers, got " + render_array(*n));
    Vec3 v;
    for (size_t i = 0; i < 3; ++i) {
      const toml::node& e = *a->get(i);
      if (auto f = e.as_floating_point()) v[static_cast<Eigen::Index>(i)] = f->get();
      else if (auto k = e.as_integer()) v[static_cast<Eigen::Index>(i)] = static_cast<double>(k->get());
      else fail(n, key, "expected an array of 3 numbers, element " + std::to_string(i) + " is " + type_name(e));
      if (!std::isfinite(v[static_cast<Eigen::Index>(i)])) fail(n, key, "expected finite numbers");
    }
    return v;
  }

  /// A table of [r/R, value] pairs: r/R strictly increasing from at most `from` to 1 (covering the
  /// blade), every value accepted by `ok`.
  /// An array of [x, value] pairs, x strictly increasing and covering [from, 1]; `x` names the
  /// coordinate and `whole` what the table must cover in the messages.
  std::vector<std::pair<double, double>> table_pairs(std::string_view key, double from,
                                                     const std::function<bool(double)>& ok, const char* what,
                                                     const std::string& x = "r/R",
                                                     const std::string& whole = "the blade, r/R from the root cutout") {
    const toml::node* n = find(key);
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a || a->size() < 2) fail(n, key, "expected an array of at least two [" + x + ", value] pairs");
    std::vector<std::pair<double, double>> out;
    for (size_t i = 0; i < a->size(); ++i) {
      const toml::array* q = a->get(i)->as_array();
      double v[2];
      bool good = q && q->size() == 2;
      for (size_t k = 0; good && k < 2; ++k) {
        const toml::node& e = *q->get(k);
        if (auto f = e.as_floating_point()) v[k] = f->get();
        else if (auto j = e.as_integer()) v[k] = static_cast<double>(j->get());
        else good = false;
        good = good && std::isfinite(v[k]);
      }
      if (!good) fail(n, key, "element " + std::to_string(i) + " is not a pair of finite numbers [" + x + ", value]");
      if (!out.empty() && !(v[0] > out.back().first))
        fail(n, key, x + " must increase strictly; element " + std::to_string(i) + " has " + x + " " + std::to_string(v[0]) +
                         " after " + std::to_string(out.back().first));
      if (!ok(v[1])) fail(n, key, "element " + std::to_string(i) + ": expected " + what + ", got " + std::to_string(v[1]));
      out.emplace_back(v[0], v[1]);
    }
    if (out.front().first > from + 1e-12 || out.back().first < 1.0 - 1e-12)
      fail(n, key, "the table must cover " + whole + " " + std::to_string(from) + " to 1; it covers " +
                       std::to_string(out.front().first) + " ... " + std::to_string(out.back().first));
    return out;
  }

  /// An array of strings (absent: empty).
  std::vector<std::string> strings(std::string_view key) {
    const toml::node* n = find(key);
    std::vector<std::string> out;
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) fail(n, key, "expected an array of strings, got " + described(*n));
    for (size_t i = 0; i < a->size(); ++i) {
      const auto* e = a->get(i)->as_string();
      if (!e) fail(n, key, "expected an array of strings; element " + std::to_string(i) + " is " + type_name(*a->get(i)));
      out.push_back(e->get());
    }
    return out;
  }

  const toml::table* table(std::string_view key) {
    const toml::node* n = find(key);
    if (!n) return nullptr;
    if (auto t = n->as_table()) return t;
    fail(n, key, "expected a table, got " + type_name(*n));
  }

  /// Rejects every key that was not read, suggesting the closest known key, then a missing
  /// required key. Every Reader must end with finish().
  void finish() const {
    for (auto&& [k, v] : t_) {
      const std::string key(k.str());
      if (known_.count(key)) continue;
      std::vector<std::string> known(known_.begin(), known_.end());
      if (missing_ && closest(key, known) == missing_->first)
        unknown_key(k, v, known, " (required key '" + missing_->first + "' is missing)");
      std::string list;
      for (const auto& s : known) list += " " + s;
      unknown_key(k, v, known, known.empty() ? "" : " (known keys here:" + list + ")");
    }
    if (missing_) fail(nullptr, missing_->first, "missing required key (expected " + missing_->second + ")");
  }

  int line() const { return line_; }
  const std::string& file() const { return ctx_.file; }

 private:
  [[noreturn]] void unknown_key(const toml::key& k, const toml::node& v, const std::vector<std::string>& known,
                                const std::string& tail) const {
    const std::string key(k.str());
    const std::string full = join(prefix_, key);
    std::ostringstream os;
    if (const std::string* arg = ctx_.override_of(full)) {
      os << "--set " << *arg << ": ";
    } else {
      os << ctx_.file;
      const int line = static_cast<int>(k.source().begin.line ? k.source().begin.line : v.source().begin.line);
      if (line > 0) os << ":" << line;
      os << ": ";
    }
    os << "unknown key '" << full << "'" << suggestion(key, known) << tail;
    throw InputError(os.str());
  }
  /// "a string (\"wide\")": the type, and the value where it is short enough to quote.
  static std::string described(const toml::node& n) {
    if (!(n.is_string() || n.is_integer() || n.is_floating_point() || n.is_boolean())) return render_array(n);
    std::string v = render(n);
    if (v.size() > 40) v = v.substr(0, 37) + "...";
    return type_name(n) + " (" + v + ")";
  }
  static std::string render_array(const toml::node& n) {
    if (auto a = n.as_array()) return "an array of " + std::to_string(a->size());
    return type_name(n);
  }
  /// The known key closest to v if it is close enough to be a misspelling of it, else "".
  static std::string closest(const std::string& v, const std::vector<std::string>& known) {
    std::string best;
    size_t bd = std::string::npos;
    for (const auto& k : known) {
      const size_t d = edit_distance(v, k);
      if (d < bd) bd = d, best = k;
    }
    return !best.empty() && bd <= std::max<size_t>(2, v.size() / 3) ? best : std::string();
  }
  static std::string suggestion(const std::string& v, const std::vector<std::string>& known) {
    const std::string best = closest(v, known);
    return best.empty() ? std::string() : "; did you mean '" + best + "'?";
  }

  const toml::table& t_;
  std::string prefix_;
  const Context& ctx_;
  int line_;
  std::set<std::string> known_;
  std::optional<std::pair<std::string, std::string>> missing_;  // first missing required key, expected type
};

int line_of(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

// --- command-line overrides ---------------------------------------------------------------------

struct PathPart {
  std::string key;
  std::optional<size_t> index;
};

/// The dotted form of parts[0, end), indices in brackets.
std::string path_prefix(const std::vector<PathPart>& parts, size_t end) {
  std::string out;
  for (size_t i = 0; i < end; ++i) {
    out = join(out, parts[i].key);
    if (parts[i].index) out = indexed(out, *parts[i].index);
  }
  return out;
}

std::vector<PathPart> split_path(const std::string& path, const std::string& arg) {
  std::vector<PathPart> parts;
  std::stringstream ss(path);
  std::string tok;
  while (std::getline(ss, tok, '.')) {
    if (tok.empty()) throw InputError("--set " + arg + ": empty key in path '" + path + "'");
    const bool numeric = std::all_of(tok.begin(), tok.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); });
    if (numeric && !parts.empty() && !parts.back().index) {
      // At most 9 digits: no array holds more, and stoul would throw on an overflow (found by fuzz_case).
      if (tok.size() > 9) throw InputError("--set " + arg + ": index '" + tok + "' is out of range");
      parts.back().index = std::stoul(tok);
      continue;
    }
    PathPart p;
    const auto lb = tok.find('[');
    if (lb != std::string::npos) {
      const auto rb = tok.find(']', lb);
      if (rb == std::string::npos || rb != tok.size() - 1)
        throw InputError("--set " + arg + ": malformed index in '" + tok + "'");
      p.key = tok.substr(0, lb);
      try {
        p.index = std::stoul(tok.substr(lb + 1, rb - lb - 1));
      } catch (const std::exception&) {
        throw InputError("--set " + arg + ": malformed index in '" + tok + "'");
      }
    } else {
      p.key = tok;
    }
    parts.push_back(p);
  }
  if (parts.empty()) throw InputError("--set " + arg + ": expected key.path=value");
  return parts;
}

/// Applies one override; returns the dotted key as the readers name it, with array indices in
/// brackets ("surface[0].chord" for both surface.0.chord and surface[0].chord).
std::string apply_override(toml::table& root, const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--set " + arg + ": expected key.path=value");
  const std::string path = arg.substr(0, eq), text = arg.substr(eq + 1);
  std::vector<PathPart> parts = split_path(path, arg);
  // A surface may be addressed by its name: --set rotor.collective_deg=5 is surface[i].collective_deg
  // for the [[surface]] named "rotor" (the section names always win).
  static const std::set<std::string> sections{"simulation", "freestream", "reference", "solver", "wake",
                                              "output",     "surface",    "ground",    "symmetry"};
  if (parts.size() >= 2 && !parts[0].index && !sections.count(parts[0].key)) {
    if (const toml::array* surfaces = root.get("surface") ? root.get("surface")->as_array() : nullptr) {
      for (size_t i = 0; i < surfaces->size(); ++i) {
        const toml::table* st = surfaces->get(i)->as_table();
        const toml::node* name = st ? st->get("name") : nullptr;
        if (name && name->as_string() && name->as_string()->get() == parts[0].key) {
          parts[0] = PathPart{"surface", i};
          break;
        }
      }
    }
  }

  toml::table parsed;
  bool as_toml = true;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    as_toml = false;
  }

  toml::table* t = &root;
  std::string dotted;
  for (size_t i = 0; i < parts.size(); ++i) {
    const PathPart& p = parts[i];
    dotted = join(dotted, p.key);
    if (p.index) dotted = indexed(dotted, *p.index);
    const bool last = i + 1 == parts.size();
    if (last && !p.index) {
      if (as_toml) t->insert_or_assign(p.key, *parsed.get("v"));
      else t->insert_or_assign(p.key, text);
      break;
    }
    toml::node* n = t->get(p.key);
    if (p.index) {
      toml::array* a = n ? n->as_array() : nullptr;
      if (!a) throw InputError("--set " + arg + ": '" + join(path_prefix(parts, i), p.key) + "' is not an array in the case file");
      if (*p.index >= a->size())
        throw InputError("--set " + arg + ": index " + std::to_string(*p.index) + " out of range for '" +
                         join(path_prefix(parts, i), p.key) + "' (it has " + std::to_string(a->size()) +
                         (a->size() == 1 ? " entry, index 0" : " entries, indices 0 to " + std::to_string(a->size() - 1)) +
                         ")");
      toml::node* e = a->get(*p.index);
      if (last) {
        if (as_toml) a->replace(a->begin() + static_cast<std::ptrdiff_t>(*p.index), *parsed.get("v"));
        else a->replace(a->begin() + static_cast<std::ptrdiff_t>(*p.index), text);
        break;
      }
      t = e->as_table();
      if (!t) throw InputError("--set " + arg + ": '" + dotted + "' is not a table");
    } else {
      if (!n) {
        t->insert_or_assign(p.key, toml::table{});
        n = t->get(p.key);
      }
      t = n->as_table();
      if (!t && n->is_array_of_tables())
        throw InputError("--set " + arg + ": '" + dotted + "' is an array of tables; give an index, e.g. " + dotted +
                         ".0." + parts[i + 1].key + " or " + dotted + "[0]." + parts[i + 1].key);
      if (!t && n->is_array())
        throw InputError("--set " + arg + ": '" + dotted + "' is an array of values, not a table; set an element (" +
                         dotted + ".0=VALUE or " + dotted + "[0]=VALUE) or the whole array (" + dotted + "=[...])");
      if (!t) throw InputError("--set " + arg + ": '" + dotted + "' is not a table in the case file");
    }
  }
  return dotted;
}

// --- schema -----------------------------------------------------------------------------------

const auto positive = [](double v) { return v > 0; };
const auto non_negative = [](double v) { return v >= 0; };

Spacing read_spacing(Reader& r, std::string_view key, Spacing def) {
  const std::string s = r.choice(key, std::string(to_string(def)), {"uniform", "cosine"});
  return s == "uniform" ? Spacing::Uniform : Spacing::Cosine;
}

/// `camber = "2412"`: a NACA 4-digit designation; its first two digits give the mean line (the
/// thickness digits are accepted and ignored: the lattice is a mean surface). Or `camber_table`:
/// [x/c, z/c] pairs over the whole chord.
MeanLine read_camber(Reader& r, const toml::table& t) {
  MeanLine c;
  if (t.get("camber_table")) {
    if (t.get("camber")) r.fail(t.get("camber"), "camber", "give either camber (a NACA 4-digit code) or camber_table, not both");
    c.table = r.table_pairs("camber_table", 0.0, [](double z) { return std::abs(z) < 0.5; }, "a mean-line height z/c in (-0.5, 0.5)",
                            "x/c", "the chord, x/c from");
    if (std::abs(c.table.front().second) > 1e-9 || std::abs(c.table.back().second) > 1e-9)
      r.fail(t.get("camber_table"), "camber_table", "a mean line starts and ends on the chord line: z/c = 0 at x/c = 0 and 1");
    r.find("camber");
    return c;
  }
  r.find("camber_table");
  if (!t.get("camber")) {
    r.find("camber");
    return c;
  }
  const std::string v = r.string("camber", "");
  if (v.size() != 4 || !std::all_of(v.begin(), v.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
    r.fail(t.get("camber"), "camber", "expected a NACA 4-digit designation such as \"2412\", got \"" + v + "\"");
  c.m = (v[0] - '0') / 100.0;
  c.p = (v[1] - '0') / 10.0;
  if (c.m > 0 && c.p == 0) r.fail(t.get("camber"), "camber", "\"" + v + "\": a cambered section needs its camber position (second digit 1-9)");
  if (c.m == 0) c.p = 0;
  return c;
}

void read_flat_plate(Reader& r, const toml::table& t, FlatPlateParams& p) {
  p.span = r.number("span", std::nullopt, positive, "a positive length");
  if (t.get("chord_table")) {
    for (const char* k : {"chord", "taper_ratio"})
      if (t.get(k)) r.fail(t.get(k), k, "chord_table gives the chord; leave out chord and taper_ratio");
    p.chord_table = r.table_pairs("chord_table", 0.0, [](double c) { return c > 0; }, "a positive chord", "|2y/span|",
                                  "the half span, |2y/span| from");
    p.chord = p.chord_table.front().second;
    r.find("chord");
    r.find("taper_ratio");
  } else {
    p.chord = r.number("chord", std::nullopt, positive, "a positive length");
  }
  if (t.get("twist_table"))
    p.twist_table = r.table_pairs("twist_table", 0.0, [](double v) { return std::abs(v) < 90; }, "a twist in (-90, 90) degrees",
                                  "|2y/span|", "the half span, |2y/span| from");
  else
    r.find("twist_table");
  const auto angle = [](double v) { return std::abs(v) < 90; };
  p.alpha_deg = r.number("alpha_deg", 0.0, angle, "an angle in (-90, 90) degrees");
  p.sweep_deg = r.number("sweep_deg", 0.0, angle, "an angle in (-90, 90) degrees");
  p.dihedral_deg = r.number("dihedral_deg", 0.0, angle, "an angle in (-90, 90) degrees");
  if (p.chord_table.empty())
    p.taper_ratio = r.number("taper_ratio", 1.0, [](double v) { return v > 0 && v <= 10; }, "a tip/root chord ratio in (0, 10]");
  p.chordwise_panels = static_cast<int>(r.integer("chordwise_panels", 4, 1, 10000));
  p.spanwise_panels = static_cast<int>(r.integer("spanwise_panels", 8, 1, 100000));
  p.chordwise_spacing = read_spacing(r, "chordwise_spacing", Spacing::Uniform);
  p.spanwise_spacing = read_spacing(r, "spanwise_spacing", Spacing::Cosine);
  p.origin = r.vec3("origin", Vec3::Zero());
  p.camber = read_camber(r, t);
}

void read_rotor(Reader& r, const toml::table& t, RotorSpec& s) {
  RotorParams& p = s.params;
  p.blades = static_cast<int>(r.integer("blades", 2, 1, 64));
  p.radius = r.number("radius", std::nullopt, positive, "a positive length");
  const toml::node* chord = t.get("chord");
  const toml::node* ar = t.get("aspect_ratio");
  p.root_cutout = r.number("root_cutout", 0.2, [](double v) { return v >= 0 && v < 0.95; }, "r/R in [0, 0.95)");
  if (chord && ar) r.fail(ar, "aspect_ratio", "give either chord or aspect_ratio (R/c), not both");
  if (t.get("chord_table")) {
    for (const char* k : {"chord", "aspect_ratio", "taper_ratio"})
      if (t.get(k)) r.fail(t.get(k), k, "chord_table gives the chord; leave out chord, aspect_ratio and taper_ratio");
    p.chord_table = r.table_pairs("chord_table", p.root_cutout, [](double c) { return c > 0; }, "a positive chord");
    r.find("chord");
    r.find("aspect_ratio");
    r.find("taper_ratio");
  } else if (ar) {
    p.chord = p.radius / r.number("aspect_ratio", std::nullopt, positive, "a positive R/c");
    r.find("chord");
  } else {
    r.find("aspect_ratio");
    p.chord = r.number("chord", std::nullopt, positive, "a positive length (or give aspect_ratio = R/c, or chord_table)");
  }
  if (p.chord_table.empty())
    p.taper_ratio = r.number("taper_ratio", 1.0, [](double v) { return v > 0 && v <= 10; }, "a tip/root chord ratio in (0, 10]");
  const auto angle = [](double v) { return std::abs(v) < 90; };
  p.collective_deg = r.number("collective_deg", std::nullopt, angle, "an angle in (-90, 90) degrees");
  if (t.get("twist_table")) {
    if (t.get("twist_deg")) r.fail(t.get("twist_deg"), "twist_deg", "give either twist_deg (linear) or twist_table, not both");
    p.twist_table = r.table_pairs("twist_table", p.root_cutout, [](double v) { return std::abs(v) < 90; },
                                  "a twist in (-90, 90) degrees");
    r.find("twist_deg");
  } else {
    p.twist_deg = r.number("twist_deg", 0.0, [](double v) { return std::abs(v) < 90; }, "an angle in (-90, 90) degrees");
    r.find("twist_table");
  }
  p.precone_deg = r.number("precone_deg", 0.0, angle, "an angle in (-90, 90) degrees");
  p.pitch_axis = r.number("pitch_axis", 0.25, [](double v) { return v >= 0 && v <= 1; }, "a chord fraction in [0, 1]");
  p.chordwise_panels = static_cast<int>(r.integer("chordwise_panels", 6, 1, 10000));
  p.spanwise_panels = static_cast<int>(r.integer("spanwise_panels", 15, 1, 100000));
  p.chordwise_spacing = read_spacing(r, "chordwise_spacing", Spacing::Uniform);
  p.spanwise_spacing = read_spacing(r, "spanwise_spacing", Spacing::Cosine);
  p.counter_clockwise = r.choice("rotation", "ccw", {"ccw", "cw"}) == "ccw";
  p.camber = read_camber(r, t);
  const toml::node* rpm = t.get("rpm");
  const toml::node* om = t.get("omega");
  if (rpm && om) r.fail(om, "omega", "give either rpm or omega (rad/s), not both");
  if (!rpm && !om) {
    r.find("rpm");
    r.find("omega");
    r.fail(nullptr, "rpm", "missing required key: the rotor speed as rpm or omega (rad/s)");
  }
  if (rpm) {
    s.omega = r.number("rpm", std::nullopt, positive, "a positive speed in rev/min") * 2.0 * kPi / 60.0;
    r.find("omega");
  } else {
    s.omega = r.number("omega", std::nullopt, positive, "a positive angular speed in rad/s");
    r.find("rpm");
  }
  s.dpsi_deg = r.number("dpsi_deg", 10.0, [](double v) { return v > 0 && v <= 90; }, "an azimuth step in (0, 90] degrees");
  s.slow_start_steps = static_cast<int>(r.integer("slow_start_steps", 0, 0, 1000000));
  s.hub_origin = r.vec3("hub_origin", Vec3::Zero());
  s.hub_orientation_deg = r.vec3("hub_orientation_deg", Vec3::Zero());
}

/// The section keys of blades and wings: `section_polar` (a CSV polar, relative to the case file's
/// folder) and `viscous_correction` (which needs the polar).
void read_section(Reader& r, const toml::table& t, SectionSpec& sec) {
  if (const toml::node* pn = r.find("section_polar")) {
    std::filesystem::path path(r.string("section_polar", ""));
    if (path.is_relative()) path = std::filesystem::path(r.file()).parent_path() / path;
    try {
      sec.polar = std::make_shared<const Polar>(read_polar(path));
      sec.polar_line = line_of(*pn);
    } catch (const PolarError& e) {
      r.fail(pn, "section_polar", e.what());
    }
  }
  sec.viscous_correction = r.boolean("viscous_correction", false);
  if (sec.viscous_correction && !sec.polar)
    r.fail(t.get("viscous_correction"), "viscous_correction",
           "the viscous correction matches the lattice to a section polar: give section_polar too");
}

void read_sphere(Reader& r, const toml::table& t, SphereParams& p) {
  p.radius = r.number("radius", 1.0, positive, "a positive length");
  p.center = r.vec3("center", Vec3::Zero());
  p.mesh = r.choice("mesh", SphereMesh::LatLong);
  const char* other = p.mesh == SphereMesh::LatLong ? "latitude_panels and longitude_panels" : "cube_divisions";
  for (const char* k : {"latitude_panels", "longitude_panels", "cube_divisions"}) {
    const bool latlong_key = std::string_view(k) != "cube_divisions";
    if (t.get(k) && latlong_key != (p.mesh == SphereMesh::LatLong))
      r.fail(t.get(k), k, std::string("belongs to mesh = \"") + (latlong_key ? "lat-long" : "cube-sphere") +
                              "\", not to this mesh (use " + other + ")");
  }
  p.latitude_panels = static_cast<int>(r.integer("latitude_panels", 32, 2, 4000));
  p.longitude_panels = static_cast<int>(r.integer("longitude_panels", 64, 3, 8000));
  p.cube_divisions = static_cast<int>(r.integer("cube_divisions", 18, 1, 2000));
}

void read_fuselage(Reader& r, const toml::table& t, FuselageParams& p) {
  p.length = r.number("length", std::nullopt, positive, "a positive length");
  p.max_diameter = r.number("max_diameter", std::nullopt, positive, "a positive length");
  p.nose_length = r.number("nose_length", 0.25 * p.length, positive, "a positive length");
  p.tail_length = r.number("tail_length", 0.35 * p.length, positive, "a positive length");
  if (std::isfinite(p.length) && p.nose_length + p.tail_length > p.length)
    r.fail(t.get("tail_length") ? t.get("tail_length") : t.get("nose_length"), t.get("tail_length") ? "tail_length" : "nose_length",
           "nose_length + tail_length (" + std::to_string(p.nose_length + p.tail_length) + ") exceed the length (" +
               std::to_string(p.length) + ")");
  p.nose = r.choice("nose_shape", BodyEnd::Elliptic);
  p.tail = r.choice("tail_shape", BodyEnd::Ogive);
  p.height_ratio = r.number("height_ratio", 1.0, [](double v) { return v > 0 && v <= 100; }, "a ratio in (0, 100]");
  p.axial_panels = static_cast<int>(r.integer("axial_panels", 40, 2, 100000));
  p.circumferential_panels = static_cast<int>(r.integer("circumferential_panels", 24, 3, 100000));
  p.origin = r.vec3("origin", Vec3::Zero());
}

void read_mesh_file(Reader& r, const toml::table& t, const Context& ctx, SurfaceSpec& s) {
  const std::string f = r.string("file", std::nullopt);
  const double scale = r.number("scale", 1.0, positive, "a positive scale factor");
  const Vec3 translate = r.vec3("translate", Vec3::Zero());
  const std::optional<double> tol = r.optional_number("merge_tolerance", non_negative, "a non-negative length");
  const bool flip = r.boolean("flip_normals", false);
  const std::string te = s.closed ? std::string() : r.choice("trailing_edge", "lines", {"lines", "+x", "-x", "+y", "-y", "+z", "-z"});
  if (s.closed && t.get("trailing_edge"))
    r.fail(t.get("trailing_edge"), "trailing_edge", "belongs to a lifting mesh (closed = false); a closed body sheds no wake");
  if (f.empty()) return;  // missing: reported by finish()
  std::filesystem::path path(f);
  if (path.is_relative()) path = std::filesystem::path(ctx.file).parent_path() / path;
  s.mesh_file = path.string();
  // First pass with a tolerance relative to the mesh's size (the size is known only after reading).
  ObjImport in;
  try {
    in = read_mesh(path, 0.0);
    Mesh& m = in.mesh;
    const double size = (m.nodes.rowwise().maxCoeff() - m.nodes.rowwise().minCoeff()).norm();
    in = read_mesh(path, tol.value_or(1e-6 * size) / scale);
  } catch (const MeshFileError& e) {
    r.fail(t.get("file"), "file", e.what());
  }
  s.imported = std::move(in.mesh);
  s.imported.nodes = (scale * s.imported.nodes).colwise() + translate;
  if (flip)
    for (int i = 0; i < s.imported.num_panels(); ++i) {
      const Eigen::Vector4i q = s.imported.panels.col(i);
      s.imported.panels.col(i) = q(2) == q(3) ? Eigen::Vector4i(q(0), q(2), q(1), q(1)) : Eigen::Vector4i(q.reverse());
    }
  try {
    s.imported.validate();
  } catch (const std::invalid_argument& e) {
    r.fail(t.get("file"), "file", s.mesh_file + ": " + e.what());
  }
  if (s.closed) return;
  s.trailing_edge = te;
  TrailingEdgeMark mark;
  if (te == "lines") {
    mark.edges = in.lines;  // none: make_lifting_mesh says so, once the patch itself is known to be right
  } else {
    mark.direction = Vec3::Zero();
    mark.direction(te[1] - 'x') = te[0] == '+' ? 1.0 : -1.0;
  }
  try {
    s.lifting_mesh = std::make_shared<const Surface>(make_lifting_mesh(s.imported, mark, s.name, s.group));
  } catch (const std::invalid_argument& e) {
    r.fail(t.get("file"), "file", s.mesh_file + ": " + e.what());
  }
  s.imported = s.lifting_mesh->mesh;
}

/// The mesh of a closed surface, for the closed-surface check.
Mesh closed_mesh_of(const SurfaceSpec& s) {
  if (s.generator == Generator::Sphere) return make_sphere(s.sphere, s.name, s.group).mesh;
  if (s.generator == Generator::Fuselage) return make_fuselage(s.fuselage, s.name, s.group).mesh;
  return s.imported;
}

SurfaceSpec read_surface(const toml::table& t, size_t index, const Context& ctx) {
  Reader r(t, indexed("surface", index), ctx, line_of(t));
  SurfaceSpec s;
  s.name = r.string("name", "surface" + std::to_string(index));
  s.group = r.string("group", s.name);
  s.frame = r.string("frame", "");
  s.generator = r.choice("generator", Generator::FlatPlate);
  const bool closed_generator =
      s.generator == Generator::Sphere || s.generator == Generator::Fuselage || s.generator == Generator::Mesh;
  s.closed = r.boolean("closed", closed_generator);
  if (s.closed != closed_generator && s.generator != Generator::Mesh)
    r.fail(t.get("closed"), "closed",
           closed_generator ? "a " + std::string(to_string(s.generator)) + " is a closed body; leave out closed or set it to true"
                            : "generator \"" + std::string(to_string(s.generator)) + "\" makes an open (lifting) surface; closed = true needs a "
                              "closed body (generator = \"sphere\")");
  if (s.is_rotor() || s.generator == Generator::FlatPlate) read_section(r, t, s.section);
  if (s.is_rotor()) read_rotor(r, t, s.rotor);
  else if (s.generator == Generator::Sphere) read_sphere(r, t, s.sphere);
  else if (s.generator == Generator::Fuselage) read_fuselage(r, t, s.fuselage);
  else if (s.generator == Generator::Mesh) read_mesh_file(r, t, ctx, s);
  else read_flat_plate(r, t, s.plate);
  r.finish();
  if (s.closed) {
    // The check every closed mesh passes: consistent outward normals, no holes (thesis §4.4).
    const std::string problem = check_closed_mesh(closed_mesh_of(s)).problem();
    const bool file = s.generator == Generator::Mesh;
    if (!problem.empty())
      r.fail(file ? t.get("file") : t.get("generator"), file ? "file" : "generator",
             "closed surface '" + s.name + "'" + (file ? " (" + s.mesh_file + ")" : std::string()) + ": " + problem);
  }
  return s;
}

/// A [[frame]] table. Its parent must be a frame declared above it (so there are no cycles).
FrameSpec read_frame(const toml::table& t, size_t index, const Context& ctx, const std::vector<FrameSpec>& above) {
  Reader r(t, indexed("frame", index), ctx, line_of(t));
  FrameSpec f;
  f.name = r.string("name", std::nullopt);
  f.parent = r.string("parent", "");
  f.origin = r.vec3("origin", Vec3::Zero());
  f.orientation_deg = r.vec3("orientation_deg", Vec3::Zero());
  f.velocity = r.vec3("velocity", Vec3::Zero());
  f.omega = r.vec3("omega", Vec3::Zero());
  f.slow_start_steps = static_cast<int>(r.integer("slow_start_steps", 0, 0, 1000000));
  r.finish();
  auto known = [&](const std::string& n) {
    return std::any_of(above.begin(), above.end(), [&](const FrameSpec& g) { return g.name == n; });
  };
  if (f.name.empty()) r.fail(t.get("name"), "name", "expected a non-empty frame name");
  if (known(f.name)) r.fail(t.get("name"), "name", "frame names must be unique; '" + f.name + "' appears twice");
  if (!f.parent.empty() && !known(f.parent)) {
    std::string list;
    for (const FrameSpec& g : above) list += (list.empty() ? "" : ", ") + ("'" + g.name + "'");
    r.fail(t.get("parent"), "parent",
           "no frame '" + f.parent + "' above this one (a parent is declared before its children" +
               (list.empty() ? std::string(")") : "; frames above: " + list + ")"));
  }
  return f;
}

/// A [[surface]] with mirror_of: the mirror image of an earlier rotor, with only its name, group and
/// plane of its own.
SurfaceSpec read_mirror(const toml::table& t, size_t index, const Context& ctx, const CaseSpec& c) {
  Reader r(t, indexed("surface", index), ctx, line_of(t));
  MirrorSpec m;
  m.of = r.string("mirror_of", std::nullopt);
  const auto original = std::find_if(c.surfaces.begin(), c.surfaces.end(), [&](const SurfaceSpec& o) { return o.name == m.of; });
  if (original == c.surfaces.end())
    r.fail(t.get("mirror_of"), "mirror_of", "no surface '" + m.of + "' above this one to mirror");
  if (!original->is_rotor())
    r.fail(t.get("mirror_of"), "mirror_of", "surface '" + m.of + "' is a " + std::string(to_string(original->generator)) +
                                                "; mirror_of mirrors rotors (a mirrored rotor turns the other way)");
  for (auto&& [k, v] : t) {
    const std::string key(k.str());
    if (key != "mirror_of" && key != "mirror_plane" && key != "mirror_frame" && key != "name" && key != "group")
      r.fail(&v, key, "a mirrored surface takes its geometry and motion from '" + m.of +
                          "' (mirror_of); it has only name, group, mirror_plane and mirror_frame");
  }
  SurfaceSpec s = *original;
  s.name = r.string("name", "surface" + std::to_string(index));
  s.group = r.string("group", s.name);
  m.plane = r.choice("mirror_plane", "xz", {"xz", "yz", "xy"});
  m.frame = r.string("mirror_frame", "");
  r.finish();
  if (!m.frame.empty()) {
    const auto path = c.frame_path(original->frame);
    if (std::none_of(path.begin(), path.end(), [&](const FrameSpec* f) { return f->name == m.frame; }))
      r.fail(t.get("mirror_frame"), "mirror_frame",
             "frame '" + m.frame + "' is not '" + m.of + "''s frame or one of its parents" +
                 (original->frame.empty() ? std::string(" (it sits in the case axes)") : " (it sits in '" + original->frame + "')"));
  }
  s.rotor.params.counter_clockwise = !original->rotor.params.counter_clockwise;
  s.mirror = m;
  return s;
}

/// A probe set: {type = "points" | "line" | "circle" | "plane", …} → points appended to `out`.
void read_probe_set(Reader& r, const toml::table& t, std::vector<Vec3>& out) {
  const std::string type = r.choice("type", "points", {"points", "line", "circle", "plane"});
  auto count = [&](const char* key) { return static_cast<int>(r.integer(key, 0, 1, 10000000)); };
  if (type == "points") {
    const toml::node* n = r.find("points");
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a) r.fail(n, "points", "expected an array of points [[x, y, z], ...]");
    for (size_t i = 0; i < a->size(); ++i) {
      const toml::array* q = a->get(i)->as_array();
      Vec3 v;
      bool ok = q && q->size() == 3;
      for (size_t k = 0; ok && k < 3; ++k) {
        const toml::node& e = *q->get(k);
        if (auto f = e.as_floating_point()) v[static_cast<Eigen::Index>(k)] = f->get();
        else if (auto j = e.as_integer()) v[static_cast<Eigen::Index>(k)] = static_cast<double>(j->get());
        else ok = false;
        ok = ok && std::isfinite(v[static_cast<Eigen::Index>(k)]);
      }
      if (!ok) r.fail(n, "points", "expected an array of points [[x, y, z], ...]; element " + std::to_string(i) + " is not 3 finite numbers");
      out.push_back(v);
    }
    return;
  }
  if (type == "line") {
    const Vec3 a = r.vec3("start", Vec3::Zero()), b = r.vec3("end", Vec3::Zero());
    if (!t.get("start") || !t.get("end") || !t.get("points"))
      r.fail(nullptr, t.get("start") ? (t.get("end") ? "points" : "end") : "start",
             "missing required key: a line of probes needs start, end and points");
    const int n = count("points");
    for (int i = 0; i < n; ++i) out.push_back(n == 1 ? a : Vec3(a + (b - a) * (static_cast<double>(i) / (n - 1))));
    return;
  }
  if (type == "circle") {
    const Vec3 c = r.vec3("center", Vec3::Zero());
    const Vec3 nrm = r.vec3("normal", Vec3::UnitZ());
    const double radius = r.number("radius", std::nullopt, positive, "a positive radius");
    if (!t.get("points")) r.fail(nullptr, "points", "missing required key: the number of probes on the circle");
    const int n = count("points");
    if (!(nrm.norm() > 0)) r.fail(t.get("normal"), "normal", "expected a non-zero vector");
    // Start direction: the first of x, y, z that is not along the normal, made perpendicular.
    const Vec3 k = nrm.normalized();
    Vec3 e1 = Vec3::UnitX() - k.x() * k;
    if (e1.norm() < 1e-6) e1 = Vec3::UnitY() - k.y() * k;
    e1.normalize();
    const Vec3 e2 = k.cross(e1);
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * kPi * i / n;
      out.push_back(c + radius * (std::cos(a) * e1 + std::sin(a) * e2));
    }
    return;
  }
  // plane: origin + i/(nu−1)·u + j/(nv−1)·v
  const Vec3 o = r.vec3("origin", Vec3::Zero()), u = r.vec3("u", Vec3::Zero()), v = r.vec3("v", Vec3::Zero());
  const toml::node* pn = r.find("points");
  const toml::array* pa = pn ? pn->as_array() : nullptr;
  if (!t.get("u") || !t.get("v")) r.fail(nullptr, t.get("u") ? "v" : "u", "missing required key: a plane of probes needs origin, u, v and points = [nu, nv]");
  if (!pa || pa->size() != 2 || !pa->get(0)->as_integer() || !pa->get(1)->as_integer() ||
      pa->get(0)->as_integer()->get() < 1 || pa->get(1)->as_integer()->get() < 1 ||
      pa->get(0)->as_integer()->get() * pa->get(1)->as_integer()->get() > 10000000)
    r.fail(pn, "points", "expected [nu, nv], two positive integers (at most 1e7 probes)");
  const int nu = static_cast<int>(pa->get(0)->as_integer()->get()), nv = static_cast<int>(pa->get(1)->as_integer()->get());
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i)
      out.push_back(o + (nu > 1 ? static_cast<double>(i) / (nu - 1) : 0.0) * u +
                    (nv > 1 ? static_cast<double>(j) / (nv - 1) : 0.0) * v);
}

}  // namespace

CaseSpec read_case(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  Context ctx;
  ctx.file = file.string();
  {
    std::error_code ec;
    if (std::filesystem::is_directory(file, ec)) throw InputError(ctx.file + ": is a folder, not a case file");
    if (!std::filesystem::exists(file, ec)) throw InputError(ctx.file + ": cannot open case file: no such file");
    std::ifstream probe(file);
    if (!probe) throw InputError(ctx.file + ": cannot open case file (is it readable?)");
  }
  toml::table root;
  try {
    root = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << ctx.file << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": malformed TOML: " << e.description();
    throw InputError(os.str());
  }
  for (const std::string& o : overrides) ctx.overridden.emplace_back(apply_override(root, o), o);

  CaseSpec c;
  c.file = file;
  {
    std::ostringstream os;
    os << root;  // the case with its overrides applied, as TOML (a checkpoint's identity of its case)
    c.effective_toml = os.str();
  }
  Reader top(root, "", ctx, 0);
  int freestream_line = 0;
  struct {
    std::optional<double> advance_ratio, climb_ratio;
    int line = 0;
    std::string key;
  } flight;

  if (const toml::table* t = top.table("simulation")) {
    Reader r(*t, "simulation", ctx, line_of(*t));
    c.name = r.string("name", file.stem().string());
    c.type = r.choice("type", SimulationType::Steady);
    if (t->get("steps")) c.steps = static_cast<int>(r.integer("steps", 0, 0, 100000000));
    else r.find("steps");
    c.revolutions = r.optional_number("revolutions", positive, "a positive number of revolutions");
    if (c.steps && c.revolutions) r.fail(t->get("revolutions"), "revolutions", "give either steps or revolutions, not both");
    c.dt = r.optional_number("dt", positive, "a positive time step");
    if (t->get("average_steps")) c.average_steps = static_cast<int>(r.integer("average_steps", 1, 1, 100000000));
    else r.find("average_steps");
    c.average_revolutions = r.optional_number("average_revolutions", positive, "a positive number of revolutions");
    if (const toml::node* m = r.find("max_memory")) {
      // Bytes as a number, or a string with a unit: "16 GiB", "500 MB".
      double bytes = std::nan("");
      if (auto f = m->as_floating_point()) bytes = f->get();
      else if (auto i = m->as_integer()) bytes = static_cast<double>(i->get());
      else if (auto text = m->as_string()) {
        std::istringstream in(text->get());
        double v = 0;
        std::string unit, rest;
        if (in >> v) {
          in >> unit >> rest;
          static const std::map<std::string, double> units{{"", 1},        {"B", 1},         {"kB", 1e3},      {"MB", 1e6},
                                                           {"GB", 1e9},     {"TB", 1e12},     {"KiB", 1024.0},  {"MiB", 1048576.0},
                                                           {"GiB", 1073741824.0}, {"TiB", 1099511627776.0}};
          const auto u = units.find(unit);
          if (u != units.end() && rest.empty()) bytes = v * u->second;
        }
      }
      if (!(bytes > 0) || !std::isfinite(bytes))
        r.fail(m, "max_memory", "expected a positive number of bytes or a size with its unit (\"16 GiB\", \"500 MB\"), got " + render(*m));
      c.max_memory = bytes;
    }
    if (c.type == SimulationType::Unsteady && !c.steps && !c.revolutions)
      r.fail(nullptr, "steps", "missing required key for an unsteady case: steps (or revolutions for rotor cases)");
    r.finish();
  } else {
    c.name = file.stem().string();
  }

  if (const toml::table* t = top.table("freestream")) {
    Reader r(*t, "freestream", ctx, line_of(*t));
    c.freestream = r.vec3("velocity", c.freestream);
    c.freestream_given = t->get("velocity") != nullptr;
    freestream_line = t->get("velocity") ? line_of(*t->get("velocity")) : line_of(*t);
    // The flight condition of the first rotor instead of a velocity (resolved below, once its
    // tip speed is known).
    const auto finite = [](double v) { return std::isfinite(v); };
    flight.advance_ratio = r.optional_number("advance_ratio", [](double v) { return v >= 0 && v <= 10; }, "a number in [0, 10]");
    flight.climb_ratio = r.optional_number("climb_ratio", finite, "a finite number");
    for (const char* k : {"advance_ratio", "climb_ratio"})
      if (const toml::node* n = t->get(k)) {
        flight.line = line_of(*n);
        flight.key = std::string("freestream.") + k;
        if (c.freestream_given)
          r.fail(n, k, "give either velocity or the rotor's advance_ratio and climb_ratio, not both");
      }
    c.density = r.number("density", 1.0, positive, "a positive density");
    c.kinematic_viscosity = r.optional_number("kinematic_viscosity", positive, "a positive kinematic viscosity (length²/time)");
    r.finish();
  }

  if (const toml::table* t = top.table("reference")) {
    Reader r(*t, "reference", ctx, line_of(*t));
    c.ref_velocity = r.optional_number("velocity", positive, "a positive speed");
    c.ref_area = r.optional_number("area", positive, "a positive area");
    c.ref_length = r.optional_number("length", positive, "a positive length");
    c.ref_point = r.vec3("point", Vec3::Zero());
    r.finish();
  }

  if (const toml::table* t = top.table("solver")) {
    Reader r(*t, "solver", ctx, line_of(*t));
    c.lattice = *lattice_placement_from_string(r.choice("lattice", "quarter-chord", {"quarter-chord", "mesh"}));
    c.evaluator = r.choice("evaluator", EvaluatorKind::Auto);
    if (const toml::table* ft = r.table("fmm")) {
      Reader f(*ft, "solver.fmm", ctx, line_of(*ft));
      c.fmm_tolerance = f.number("tolerance", 1e-6, [](double v) { return v >= 1e-14 && v <= 0.1; },
                                 "a relative tolerance in [1e-14, 0.1]");
      c.fmm_wake_tolerance = f.optional_number("wake_tolerance", [](double v) { return v >= 1e-14 && v <= 0.1; },
                                               "a relative tolerance in [1e-14, 0.1]");
      if (ft->get("order")) c.fmm_order = static_cast<int>(f.integer("order", 8, 0, 24));
      else f.find("order");
      c.fmm_theta = f.optional_number("theta", [](double v) { return v > 0 && v < 1; }, "an opening angle in (0, 1)");
      if (ft->get("leaf_size")) c.fmm_leaf_size = static_cast<int>(f.integer("leaf_size", 48, 1, 100000));
      else f.find("leaf_size");
      c.fmm_core_fraction =
          f.optional_number("core_fraction", [](double v) { return v > 0 && v <= 1; }, "a fraction in (0, 1]");
      c.fmm_segment_split = f.optional_number("segment_split", [](double v) { return v == 0 || (v >= 0.5 && v <= 1e6); },
                                              "0 (off) or a factor in [0.5, 1e6]");
      c.fmm_verify_every = static_cast<int>(f.integer("verify_every", 50, 0, 1000000000));
      f.finish();
    }
    c.linear = r.choice("linear", LinearSolverKind::Lu);
    if (const toml::table* gt = r.table("gmres")) {
      Reader g(*gt, "solver.gmres", ctx, line_of(*gt));
      c.gmres_tolerance = g.optional_number("tolerance", [](double v) { return v >= 1e-15 && v < 1; },
                                            "a relative residual in [1e-15, 1)");
      c.gmres_restart = static_cast<int>(g.integer("restart", 60, 1, 10000));
      c.gmres_max_iterations = static_cast<int>(g.integer("max_iterations", 1000, 1, 100000000));
      c.gmres_matvec = g.choice("matvec", GmresMatvec::Dense);
      c.gmres_preconditioner = g.choice("preconditioner", GmresPreconditioner::NearField);
      c.gmres_near_radius = g.number("near_radius", 3.0, [](double v) { return v > 0 && v <= 100; },
                                     "a radius in (0, 100] mean panel sizes");
      g.finish();
    }
    if (const toml::table* vt = r.table("viscous")) {
      Reader v(*vt, "solver.viscous", ctx, line_of(*vt));
      c.viscous.tolerance = v.number("tolerance", 1e-4, [](double x) { return x >= 1e-12 && x <= 0.1; },
                                     "a section lift coefficient in [1e-12, 0.1]");
      c.viscous.max_iterations = static_cast<int>(v.integer("max_iterations", 50, 0, 100000));
      c.viscous.relaxation = v.number("relaxation", 1.0, [](double x) { return x > 0 && x <= 1.5; },
                                      "a relaxation factor in (0, 1.5]");
      v.finish();
    }
    c.kernel.model = *core_model_from_string(
        r.choice("core_model", "vatistas", {"vatistas", "rankine", "cutoff", "none"}));
    c.kernel.vatistas_n = static_cast<int>(r.integer("vatistas_n", 2, 1, 16));
    c.core_radius = r.number("core_radius", 0.0, non_negative, "a non-negative length");
    c.wake_core_radius = r.optional_number("wake_core_radius", non_negative, "a non-negative length");
    c.core_growth = r.choice("core_growth", CoreGrowth::None);
    c.core_growth_factor = r.number("core_growth_factor", 1.0, [](double v) { return v >= 1 && v <= 1e6; },
                                    "an eddy-viscosity factor in [1, 1e6]");
    c.convection = r.choice("convection", Convection::PredictorCorrector);
    r.finish();
  }

  if (const toml::table* t = top.table("wake")) {
    Reader r(*t, "wake", ctx, line_of(*t));
    c.wake_length = r.optional_number("length", positive, "a positive length");
    c.root_vortex = r.boolean("root_vortex", true);
    c.wake_start_step = static_cast<int>(r.integer("start_step", 0, 0, 100000000));
    c.wake_max_rows = static_cast<int>(r.integer("max_rows", 0, 0, 100000000));
    c.wake_max_distance = r.number("max_distance", 0.0, non_negative, "a non-negative length (0: off)");
    c.wake_coarsen_after = static_cast<int>(r.integer("coarsen_after", 0, 0, 100000000));
    r.finish();
  }

  const toml::table* ground_table = top.table("ground");
  const toml::table* symmetry_table = top.table("symmetry");
  if (ground_table) {
    Reader r(*ground_table, "ground", ctx, line_of(*ground_table));
    ImagePlane g;
    std::string key;
    if (ground_table->get("height")) {
      for (const char* k : {"point", "normal"})
        if (ground_table->get(k)) r.fail(ground_table->get(k), k, "give either height (the plane z = height) or point and normal, not both");
      g.point = Vec3(0, 0, r.number("height", 0.0, [](double v) { return std::isfinite(v); }, "a finite height"));
      key = "ground.height";
      r.find("point");
      r.find("normal");
    } else {
      r.find("height");
      g.point = r.vec3("point", Vec3::Zero());
      const Vec3 n = r.vec3("normal", Vec3::UnitZ());
      if (!(n.norm() > 0)) r.fail(ground_table->get("normal"), "normal", "expected a non-zero vector");
      g.normal = n.normalized();
      key = "ground.point";
    }
    c.images.push_back({g, line_of(*ground_table), key});
    r.finish();
  }
  if (symmetry_table) {
    Reader r(*symmetry_table, "symmetry", ctx, line_of(*symmetry_table));
    const std::string plane = r.choice("plane", "xz", {"xz", "yz", "xy"});
    ImagePlane m;
    m.symmetry = true;
    m.normal = plane == "xz" ? Vec3::UnitY() : plane == "yz" ? Vec3::UnitX() : Vec3::UnitZ();
    // With a ground, the images of images must close: in perpendicular planes they do (the
    // reflections commute, three images), at any other angle they would go on without end.
    if (!c.images.empty() && !(std::abs(c.images[0].plane.normal.dot(m.normal)) <= 1e-12))
      r.fail(symmetry_table->get("plane"), "plane",
             "expected a symmetry plane perpendicular to the ground, so that the images close (three of "
             "them); the plane " + plane + " is not");
    c.images.push_back({m, line_of(*symmetry_table), "symmetry.plane"});
    r.finish();
  }

  if (const toml::table* t = top.table("output")) {
    Reader r(*t, "output", ctx, line_of(*t));
    c.vtk = r.boolean("vtk", true);
    c.vtk_every = static_cast<int>(r.integer("every", 1, 1, 1000000000));
    c.vtk_encoding = r.choice("vtk_format", "binary", {"binary", "ascii"}) == "ascii" ? VtkEncoding::Ascii : VtkEncoding::Binary;
    c.tecplot = r.boolean("tecplot", false);
    c.hdf5 = r.boolean("hdf5", false);
    c.probes_average = r.boolean("probes_average", false);
    c.checkpoint_every = static_cast<int>(r.integer("checkpoint_every", 0, 0, 1000000000));
    if (c.checkpoint_every > 0 && c.type != SimulationType::Unsteady)
      r.fail(t->get("checkpoint_every"), "checkpoint_every", "checkpoints are for unsteady cases (a steady case is one solve)");
    std::vector<Vec3> probes;
    if (const toml::node* pn = r.find("probes")) {
      const std::string key = "output.probes";
      if (const toml::table* pt = pn->as_table()) {  // [output.probes]: one set
        Reader pr(*pt, key, ctx, line_of(*pt));
        read_probe_set(pr, *pt, probes);
        pr.finish();
      } else if (const toml::array* pa = pn->as_array(); pa && pa->is_array_of_tables() && !pa->empty()) {
        for (size_t i = 0; i < pa->size(); ++i) {  // [[output.probes]]: several sets
          const toml::table& pt = *pa->get(i)->as_table();
          Reader pr(pt, indexed(key, i), ctx, line_of(pt));
          read_probe_set(pr, pt, probes);
          pr.finish();
        }
      } else if (pa) {  // probes = [[x, y, z], ...]: a list of points
        toml::table wrapped;
        wrapped.insert("points", *pa);
        Reader pr(wrapped, "output", ctx, line_of(*pn));
        std::vector<Vec3> pts;
        read_probe_set(pr, wrapped, pts);
        probes = pts;
      } else {
        r.fail(pn, "probes", "expected a list of points [[x, y, z], ...] or a probe table ([output.probes] or [[output.probes]])");
      }
    }
    c.probes.resize(3, static_cast<Eigen::Index>(probes.size()));
    for (size_t i = 0; i < probes.size(); ++i) c.probes.col(static_cast<Eigen::Index>(i)) = probes[i];
    r.finish();
  }

  const toml::table* loads_table = top.table("loads");
  const toml::table* trim_table = top.table("trim");

  if (const toml::node* fn = top.find("frame")) {
    const toml::array* fa = fn->as_array();
    if (!fa || fa->empty() || !fa->is_array_of_tables()) top.fail(fn, "frame", "expected one or more [[frame]] tables");
    for (size_t i = 0; i < fa->size(); ++i) c.frames.push_back(read_frame(*fa->get(i)->as_table(), i, ctx, c.frames));
  }

  const toml::node* sn = top.find("surface");
  if (!sn) {
    top.finish();  // a misspelt [[surfaces]] is reported as such
    top.fail(nullptr, "surface", "missing required key: at least one [[surface]] table");
  }
  const toml::array* arr = sn->as_array();
  if (!arr || arr->empty() || !arr->is_array_of_tables())
    top.fail(sn, "surface", "expected one or more [[surface]] tables");
  std::set<std::string> names;
  for (size_t i = 0; i < arr->size(); ++i) {
    const toml::table& st = *arr->get(i)->as_table();
    c.surfaces.push_back(st.get("mirror_of") ? read_mirror(st, i, ctx, c) : read_surface(st, i, ctx));
    if (const std::string& f = c.surfaces.back().frame; !f.empty() && !st.get("mirror_of") && !c.frame(f)) {
      Reader r(st, indexed("surface", i), ctx, line_of(st));
      std::string list;
      for (const FrameSpec& g : c.frames) list += (list.empty() ? "" : ", ") + ("'" + g.name + "'");
      r.fail(st.get("frame"), "frame", "no frame '" + f + "'" + (list.empty() ? std::string(" (the case has no [[frame]])") : "; frames: " + list));
    }
    if (!names.insert(c.surfaces.back().name).second) {
      Reader r(st, indexed("surface", i), ctx, line_of(st));
      r.fail(st.get("name"), "name", "surface names must be unique; '" + c.surfaces.back().name + "' appears twice");
    }
  }
  top.finish();

  if (loads_table) {
    Reader r(*loads_table, "loads", ctx, line_of(*loads_table));
    std::vector<std::string> groups;
    for (const SurfaceSpec& s : c.surfaces)
      if (std::find(groups.begin(), groups.end(), s.group) == groups.end()) groups.push_back(s.group);
    auto list = [](const std::vector<std::string>& v) {
      std::string out;
      for (const auto& g : v) out += (out.empty() ? "'" : ", '") + g + "'";
      return out;
    };
    c.force_method = r.choice("force", ForceMethod::Pressure);
    c.hub_moments = r.boolean("hub_moments", false);
    c.total_excludes = r.strings("exclude_from_total");
    for (const std::string& g : c.total_excludes)
      if (std::find(groups.begin(), groups.end(), g) == groups.end())
        r.fail(loads_table->get("exclude_from_total"), "exclude_from_total", "no group '" + g + "'; groups: " + list(groups));
    if (c.total_excludes.size() >= groups.size() &&
        std::all_of(groups.begin(), groups.end(), [&](const std::string& g) {
          return std::find(c.total_excludes.begin(), c.total_excludes.end(), g) != c.total_excludes.end();
        }))
      r.fail(loads_table->get("exclude_from_total"), "exclude_from_total", "leaves every group out of the total");
    if (const toml::node* sn2 = r.find("sum")) {
      const toml::array* sa = sn2->as_array();
      if (!sa || sa->empty() || !sa->is_array_of_tables()) r.fail(sn2, "sum", "expected one or more [[loads.sum]] tables");
      for (size_t i = 0; i < sa->size(); ++i) {
        const toml::table& st = *sa->get(i)->as_table();
        Reader q(st, indexed("loads.sum", i), ctx, line_of(st));
        GroupSum g;
        g.name = q.string("name", std::nullopt);
        g.groups = q.strings("groups");
        q.finish();
        if (g.name.empty() || std::find(groups.begin(), groups.end(), g.name) != groups.end())
          q.fail(st.get("name"), "name", "expected a new group name (not empty, not one of " + list(groups) + ")");
        if (g.groups.size() < 2) q.fail(st.get("groups"), "groups", "expected at least two groups to sum");
        for (const std::string& m : g.groups)
          if (std::find(groups.begin(), groups.end(), m) == groups.end())
            q.fail(st.get("groups"), "groups", "no group '" + m + "'; groups: " + list(groups));
        groups.push_back(g.name);
        c.group_sums.push_back(g);
      }
    }
    r.finish();
  }

  if (trim_table) {
    Reader r(*trim_table, "trim", ctx, line_of(*trim_table));
    TrimSpec t;
    t.target_ct = r.number("target_ct", std::nullopt, [](double v) { return v > 0 && v < 1; }, "a thrust coefficient in (0, 1)");
    std::string first_rotor;
    for (const SurfaceSpec& s : c.surfaces)
      if (s.is_rotor() && first_rotor.empty()) first_rotor = s.group;
    if (first_rotor.empty()) r.fail(trim_table, "target_ct", "trim needs a rotor in the case");
    t.group = r.string("group", first_rotor);
    std::vector<std::string> names = r.strings("collective_of");
    t.tolerance = r.number("tolerance", 5e-3, [](double v) { return v >= 1e-9 && v <= 0.5; }, "a relative tolerance in [1e-9, 0.5]");
    t.max_iterations = static_cast<int>(r.integer("max_iterations", 8, 1, 100));
    r.finish();
    const auto rotor_of_group = std::find_if(c.surfaces.begin(), c.surfaces.end(),
                                             [&](const SurfaceSpec& s) { return s.is_rotor() && s.group == t.group; });
    if (rotor_of_group == c.surfaces.end())
      r.fail(trim_table->get("group"), "group", "no rotor group '" + t.group + "'");
    if (names.empty()) names.push_back(rotor_of_group->name);
    for (const std::string& n : names) {
      const auto it = std::find_if(c.surfaces.begin(), c.surfaces.end(), [&](const SurfaceSpec& s) { return s.name == n; });
      if (it == c.surfaces.end() || !it->is_rotor())
        r.fail(trim_table->get("collective_of"), "collective_of", "no rotor surface '" + n + "'");
      if (it->mirror)
        r.fail(trim_table->get("collective_of"), "collective_of",
               "'" + n + "' is a mirror image; name the rotor it mirrors ('" + it->mirror->of + "'), which moves both");
      t.surfaces.push_back(static_cast<size_t>(it - c.surfaces.begin()));
    }
    if (c.type != SimulationType::Unsteady) r.fail(trim_table, "target_ct", "trim needs an unsteady rotor case");
    c.trim = t;
  }

  // Cross-section checks that need the whole case (line: the table where the key belongs).
  auto where = [&](const char* table) {
    const toml::node* n = root.get(table);
    const int line = n ? line_of(*n) : 0;
    return line > 0 ? ctx.file + ":" + std::to_string(line) : ctx.file;
  };
  if (!c.freestream_given && c.has_rotor()) c.freestream = Vec3::Zero();  // rotors default to hover
  if (flight.advance_ratio || flight.climb_ratio) {
    const auto rotor = std::find_if(c.surfaces.begin(), c.surfaces.end(), [](const SurfaceSpec& s) { return s.is_rotor(); });
    if (rotor == c.surfaces.end())
      throw InputError(ctx.file + ":" + std::to_string(flight.line) + ": key '" + flight.key +
                       "': a ratio to a rotor's tip speed, but the case has no rotor; give freestream.velocity");
    // Flight along +x, climbing along +z, at these ratios to the first rotor's tip speed ΩR.
    const double tip = rotor->rotor.omega * rotor->rotor.params.radius;
    c.freestream = Vec3(0.0 - tip * flight.advance_ratio.value_or(0.0), 0.0, 0.0 - tip * flight.climb_ratio.value_or(0.0));
    c.freestream_given = true;
    c.freestream_from_ratios = true;
  }
  for (size_t i = 0; i < c.surfaces.size(); ++i) {
    const SectionSpec& sec = c.surfaces[i].section;
    if (sec.polar && sec.polar->by_reynolds() && !c.kinematic_viscosity)
      throw InputError(ctx.file + (sec.polar_line > 0 ? ":" + std::to_string(sec.polar_line) : std::string()) + ": key 'surface[" +
                       std::to_string(i) + "].section_polar': " + sec.polar->file + " has tables over the Reynolds number; give "
                       "freestream.kinematic_viscosity for the sections' Re = V c / nu (air at 15 °C: 1.46e-5 m²/s)");
  }
  if (c.type == SimulationType::Steady) {
    for (size_t i = 0; i < c.frames.size(); ++i)
      if (c.frames[i].moving())
        throw InputError(where("frame") + ": key 'frame[" + std::to_string(i) + "]." +
                         (c.frames[i].omega.isZero(0) ? "velocity" : "omega") + "': frame '" + c.frames[i].name +
                         "' moves; a steady case places surfaces with fixed frames only (simulation.type = \"unsteady\" for motion)");
    for (size_t i = 0; i < c.surfaces.size(); ++i)
      if (c.surfaces[i].is_rotor())
        throw InputError(where("surface") + ": surface[" + std::to_string(i) +
                         "] is a rotor: rotors need simulation.type = \"unsteady\"");
    if (!(c.freestream.norm() > 0))
      throw InputError(ctx.file + (freestream_line > 0 ? ":" + std::to_string(freestream_line) : std::string()) +
                       ": key 'freestream.velocity': a steady case needs a non-zero free stream");
  } else {
    if (c.core_growth == CoreGrowth::Diffusion && !c.kinematic_viscosity)
      throw InputError(where("freestream") +
                       ": key 'freestream.kinematic_viscosity': missing; solver.core_growth = \"diffusion\" needs the "
                       "fluid's kinematic viscosity (air at 15 °C: 1.46e-5 m²/s)");
    if (!c.dt && !c.has_rotor())
      throw InputError(where("simulation") + ": key 'simulation.dt': missing required key for an unsteady case without rotors");
    if (c.revolutions && !c.has_rotor())
      throw InputError(where("simulation") +
                       ": key 'simulation.revolutions': only rotor cases count revolutions; give simulation.steps");
    if (c.average_revolutions && !c.has_rotor())
      throw InputError(where("simulation") +
                       ": key 'simulation.average_revolutions': only rotor cases count revolutions; give "
                       "simulation.average_steps");
    if (!c.has_rotor() && !(c.freestream.norm() > 0) && !c.ref_velocity)
      throw InputError(where("freestream") +
                       ": key 'freestream.velocity': without rotors and without a free stream there is no reference "
                       "speed; set freestream.velocity or reference.velocity");
  }
  // A rotor's group holds that rotor's blades only (one hub per group for CT, CQ and moments).
  for (size_t i = 0; i < c.surfaces.size(); ++i) {
    if (!c.surfaces[i].is_rotor()) continue;
    for (size_t j = 0; j < c.surfaces.size(); ++j)
      if (j != i && c.surfaces[j].group == c.surfaces[i].group)
        throw InputError(where("surface") + ": key 'surface[" + std::to_string(j) + "].group': group '" +
                         c.surfaces[i].group + "' belongs to the rotor surface[" + std::to_string(i) +
                         "]; give every rotor a group of its own");
  }
  return c;
}

namespace {

// Every leaf key of t as "path = value" (arrays of tables by index, other arrays whole).
void flatten(const toml::table& t, const std::string& prefix, std::map<std::string, std::string>& out) {
  for (const auto& [k, v] : t) {
    const std::string path = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table()) {
      flatten(*sub, path, out);
    } else if (const toml::array* a = v.as_array(); a && a->is_array_of_tables() && !a->empty()) {
      for (size_t i = 0; i < a->size(); ++i) flatten(*a->get(i)->as_table(), path + "[" + std::to_string(i) + "]", out);
    } else {
      std::ostringstream os;
      v.visit([&os](const auto& node) { os << node; });
      out[path] = os.str();
    }
  }
}

}  // namespace

std::vector<std::string> case_differences(const std::string& before, const std::string& now) {
  std::map<std::string, std::string> a, b;
  flatten(toml::parse(before), "", a);
  flatten(toml::parse(now), "", b);
  std::vector<std::string> out;
  for (const auto& [k, v] : a) {
    const auto it = b.find(k);
    if (it == b.end()) out.push_back(k + " (was " + v + ", now not given)");
    else if (it->second != v) out.push_back(k + " (was " + v + ", now " + it->second + ")");
  }
  for (const auto& [k, v] : b)
    if (!a.count(k)) out.push_back(k + " (was not given, now " + v + ")");
  return out;
}

}  // namespace fastwake
