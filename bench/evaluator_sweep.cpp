// Speed and accuracy sweep of the fast evaluators against direct summation, all in one run.
//
//   evaluator_sweep --sizes 1e3,1e4,1e5 --geometry rotor-wake|random|rings --tolerance 1e-6
//                   [--repeats 5] [--threads N] [--core-fraction F] [--order P] [--theta T]
//                   [--leaf-size L] [--min-far-size M] [--segment-split F] [--skip-treecode] --json FILE
//   evaluator_sweep --geometry vtp --files a.vtp[,b.vtp…] [--core-radius RC] … --json FILE
//
// --core-fraction sets TreecodeOptions::core_fraction (the core criterion's ε as a fraction of the
// tolerance; default 1/30), --order, --theta and --leaf-size override the tolerance-driven choices of both fast
// evaluators (to measure error against order), --min-far-size the smallest multipole cell,
// --segment-split TreecodeOptions::segment_split (default 0, off), --skip-treecode leaves the treecode out.
// For each size N (number of segments) it builds the geometry, times DirectEvaluator,
// TreecodeEvaluator and FmmEvaluator (tolerance-driven defaults) on the same segments and targets —
// one warm-up call each, then the median wall time of `repeats` calls — and compares the results:
//   rel_l2  = ‖u_fast − u_direct‖₂ / ‖u_direct‖₂ over all (or the sampled) targets,
//   max_rel = max_t |u_fast,t − u_direct,t| / RMS_t |u_direct,t|   (largest error on the RMS scale).
// Above 1e5 segments the direct reference runs on a fixed, seeded sample of 2000 targets (timed the
// same way) and direct_s is extrapolated linearly in the number of targets (direct_sampled = true).
// peak_rss_mb is the process's peak resident set so far (getrusage), so it is monotone over a sweep
// in increasing size; fmm_phases holds the FMM's phase wall times of its last timed call.
// direct_cpu_s, treecode_cpu_s and fmm_cpu_s are the medians of the process's CPU time per call
// (all threads; direct_cpu_s extrapolated like direct_s): the host's steal does not inflate them,
// so on a shared machine their ratios are the steadier measure of the evaluators' cost.
//
// Geometries (targets = wake nodes):
//   rotor-wake  the wake of a long free-wake run: a two-bladed lattice, R = 1, trailing and shed
//               segments of 20 ring strips shed from r = 0.2…1 (tip-clustered) at 10° per step, so
//               36 rows per turn and ≈ 2950 segments per turn: N sets the wake's length (1e4 ≈ 3.4
//               turns, 1e6 ≈ 340 turns), as it grows in a simulation. The wake descends 0.1 R per
//               turn at the blade, speeding up to the far-wake 0.6 R per turn of hover momentum
//               theory at CT = 0.0046 (see rotor_wake()); mild contraction, bound circulation ~ r²√(1−r²) with a 5 % unsteady ripple; Vatistas core
//               rc = 0.005 R (the Caradonna–Tung case's). Targets = lattice nodes ≈ N/2.
//   rotor-wake-5turns  the same lattice refined instead: always 5 turns at a constant 0.1 R per
//               turn, radial and azimuthal resolution growing as √N (the sweep's geometry before
//               the FMM landed; a dense stress case).
//   random      N segments of length ≤ 0.17 in the unit box, Γ ∈ [−1, 1], rc ∈ [0, 0.005];
//               targets = the start points of every second segment (N/2).
//   rings       coaxial rings of radius 1, spacing 0.05, rc = 0.01; targets = every second ring node.
//   vtp         a wake written by a FastWake run: `--files a.vtp,b.vtp` names the `*_wake_NNNNNN.vtp`
//               files of one output step (vtk/ of the run's output directory), `--core-radius` the
//               case's solver.core_radius (default 0.005715, the Caradonna–Tung cases'). The ring
//               panels' shared edges are merged into segments with the difference of the ring
//               circulations G, as in the solver; targets = the wake nodes. --sizes is not used.
#include <nlohmann/json.hpp>
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <numeric>
#include <sstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/cpu_time.hpp"
#include "core/allocator.hpp"
#include "core/vtp_reader.hpp"
#include "fmm/evaluator.hpp"
#include "fmm/fmm.hpp"
#include "fmm/treecode.hpp"

namespace {

using namespace fastwake;
using fastwake::bench::process_cpu_s;

struct Problem {
  Segments segments;
  Points targets;
};

// nr radial nodes, nt rows over `turns` turns; `descent(ψ)` is the wake's depth below the rotor
// after azimuth ψ (in R).
template <class Descent>
Problem rotor_lattice(int nr, int nt, double turns, Descent&& descent) {
  const int blades = 2;
  auto radius = [&](int i) { return 0.2 + 0.8 * (1 - std::cos(0.5 * kPi * i / (nr - 1))); };  // tip-clustered
  auto node = [&](int b, int i, int t) {
    const double psi = 2 * kPi * turns * t / (nt - 1), phi = b * 2 * kPi / blades - psi;
    const double r = radius(i) * (0.78 + 0.22 * std::exp(-psi / kPi));
    return Vec3(r * std::cos(phi), r * std::sin(phi), -descent(psi));
  };
  auto ring = [&](int i, int t) {  // ring strip i (between radial nodes i, i+1), row t; 0 outside
    if (i < 0 || i >= nr - 1 || t < 0 || t >= nt - 1) return 0.0;
    const double r = 0.5 * (radius(i) + radius(i + 1));
    return r * r * std::sqrt(std::max(0.0, 1 - r * r)) * (1 + 0.05 * std::sin(0.3 * t));
  };
  Problem p;
  std::vector<double> v;
  auto add = [&](const Vec3& a, const Vec3& b, double g) {
    const size_t k = p.segments.size();
    p.segments.resize(k + 1);
    p.segments.set(k, a, b, g, 0.005);
  };
  p.segments.ax.reserve(size_t(4 * nr * nt));
  for (int b = 0; b < blades; ++b) {
    for (int i = 0; i < nr; ++i)
      for (int t = 0; t + 1 < nt; ++t) add(node(b, i, t), node(b, i, t + 1), ring(i, t) - ring(i - 1, t));
    for (int t = 0; t < nt; ++t)
      for (int i = 0; i + 1 < nr; ++i) add(node(b, i + 1, t), node(b, i, t), ring(i, t) - ring(i, t - 1));
  }
  p.targets.resize(3, blades * nr * nt);
  for (int b = 0; b < blades; ++b)
    for (int i = 0; i < nr; ++i)
      for (int t = 0; t < nt; ++t) p.targets.col((b * nr + i) * nt + t) = node(b, i, t);
  return p;
}

// Fixed resolution, length ∝ N: 2 blades × (21 trailing + 20 shed) per row. The wake descends
// 0.1 R per turn at the blade and speeds up to 0.6 R per turn, the far-wake speed 2·v_i of hover
// momentum theory at the Caradonna–Tung thrust (v_i = ΩR·√(CT/2), CT = 0.0046: 2·v_i·2π/Ω = 0.60 R):
// pitch(ψ) = 0.6 − 0.5·exp(−ψ/2π) R per turn.
Problem rotor_wake(long n) {
  const int nr = 21, per_turn = 36;
  const int nt = std::max(3, static_cast<int>(std::lround(n / (2.0 * (2 * nr - 1)))));
  return rotor_lattice(nr, nt, (nt - 1) / static_cast<double>(per_turn), [](double psi) {
    const double turns = psi / (2 * kPi);
    return 0.6 * turns - 0.5 * (1 - std::exp(-turns));
  });
}

Problem rotor_wake_5turns(long n) {
  const int nr = std::max(4, static_cast<int>(std::lround(std::sqrt(n / 4.0) / 6.0)));
  const int nt = std::max(3, static_cast<int>(std::ceil(n / (4.0 * nr))));
  return rotor_lattice(nr, nt, 5.0, [](double psi) { return 0.1 * psi / (2 * kPi); });
}

Problem random_cloud(long n) {
  std::mt19937 rng(20240607u);
  std::uniform_real_distribution<double> box(0.0, 1.0), step(-0.1, 0.1), g(-1.0, 1.0), rc(0.0, 0.005);
  Problem p;
  p.segments.resize(size_t(n));
  for (long i = 0; i < n; ++i) {
    const Vec3 a(box(rng), box(rng), box(rng));
    p.segments.set(size_t(i), a, a + Vec3(step(rng), step(rng), step(rng)), g(rng), rc(rng));
  }
  p.targets.resize(3, n / 2);
  for (long t = 0; t < n / 2; ++t)
    p.targets.col(t) = Vec3(p.segments.ax[size_t(2 * t)], p.segments.ay[size_t(2 * t)], p.segments.az[size_t(2 * t)]);
  return p;
}

Problem rings(long n) {
  const int k = std::max(2, static_cast<int>(std::lround(std::sqrt(n / 16.0))));
  const int per = std::max(8, static_cast<int>(n / k));
  Problem p;
  p.segments.resize(size_t(k) * size_t(per));
  p.targets.resize(3, Eigen::Index(k) * (per / 2));
  auto node = [&](int r, int i) {
    const double phi = 2 * kPi * i / per;
    return Vec3(std::cos(phi), std::sin(phi), 0.05 * r);
  };
  for (int r = 0; r < k; ++r) {
    for (int i = 0; i < per; ++i) p.segments.set(size_t(r * per + i), node(r, i), node(r, i + 1), 1.0 + 0.01 * r, 0.01);
    for (int i = 0; i < per / 2; ++i) p.targets.col(Eigen::Index(r) * (per / 2) + i) = node(r, 2 * i);
  }
  return p;
}

// A wake from FastWake's VTK output: each ring panel (a polygon with circulation G) contributes G
// along its edges in its node order; edges shared by two panels are merged (Γ = G₁ − G₂), as the
// solver's wake segments are. Targets = the points.
Problem vtp_wake(const std::vector<std::string>& files, double core_radius) {
  Problem p;
  std::vector<Vec3> nodes;
  for (const std::string& file : files) {
    const VtpPolyData d = read_vtp(file, {"G"});
    const std::vector<long>& conn = d.connectivity;
    const std::vector<long>& offsets = d.offsets;
    const Eigen::MatrixXd& g = d.cells.at("G");
    const long base = static_cast<long>(nodes.size());
    for (Eigen::Index i = 0; i < d.points.cols(); ++i) nodes.emplace_back(d.points.col(i));
    std::map<std::pair<long, long>, double> edges;  // (lower node, higher node) → Γ from lower to higher
    long first = 0;
    for (size_t c = 0; c < offsets.size(); ++c) {
      const long last = offsets[c];
      for (long k = first; k < last; ++k) {
        const long a = conn[size_t(k)], b = conn[size_t(k + 1 < last ? k + 1 : first)];
        const double gc = g(0, Eigen::Index(c));
        if (a != b) edges[{std::min(a, b), std::max(a, b)}] += a < b ? gc : -gc;
      }
      first = last;
    }
    for (const auto& [e, gamma] : edges) {
      if (gamma == 0) continue;
      const size_t k = p.segments.size();
      p.segments.resize(k + 1);
      p.segments.set(k, nodes[size_t(base + e.first)], nodes[size_t(base + e.second)], gamma, core_radius);
    }
  }
  p.targets.resize(3, Eigen::Index(nodes.size()));
  for (size_t i = 0; i < nodes.size(); ++i) p.targets.col(Eigen::Index(i)) = nodes[i];
  return p;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Median wall time and median process CPU time of `repeats` calls after a warm-up. The CPU time
// sums the threads and leaves out the time the host gave to others (steal), so on a shared
// machine its ratios are steadier than the wall time's; OpenMP's spin-waiting at barriers counts.
struct Timing {
  double wall_s, cpu_s;
};
template <class F>
Timing time_median(int repeats, F&& f) {
  f();  // warm-up
  std::vector<double> t, c;
  for (int r = 0; r < repeats; ++r) {
    const double c0 = process_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    c.push_back(process_cpu_s() - c0);
  }
  return {median(t), median(c)};
}

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // kB on Linux
}

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "evaluator_sweep: " << why
            << "\nusage: evaluator_sweep --sizes 1e3,1e4,1e5 --geometry rotor-wake|random|rings --tolerance 1e-6"
               " [--repeats 5] [--threads N] [--core-fraction F] [--order P] [--theta T] [--leaf-size L] [--min-far-size M] [--segment-split F]"
               " [--skip-treecode] --json FILE\n"
               "       evaluator_sweep --geometry vtp --files a.vtp[,b.vtp...] [--core-radius RC] [options as above] --json FILE\n";
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  fastwake::keep_freed_memory();  // as the fastwake program does
  std::vector<long> sizes;
  std::string geometry = "rotor-wake", json_path;
  double tolerance = 1e-6;
  int repeats = 5, threads = 0;
  double core_fraction = TreecodeOptions{}.core_fraction, theta = 0;
  int order = -1, leaf_size = 0, min_far_size = -1;
  bool skip_treecode = false;
  std::vector<std::string> files;
  double core_radius = 0.005715, segment_split = 0;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) usage(std::string("missing value after ").append(a));
        return argv[++i];
      };
      if (a == "--sizes") {
        const std::string s = value();
        size_t pos = 0;
        while (pos <= s.size()) {
          const size_t comma = std::min(s.find(',', pos), s.size());
          sizes.push_back(std::lround(std::stod(s.substr(pos, comma - pos))));
          pos = comma + 1;
        }
      } else if (a == "--geometry") {
        geometry = value();
      } else if (a == "--tolerance") {
        tolerance = std::stod(value());
      } else if (a == "--repeats") {
        repeats = std::stoi(value());
      } else if (a == "--threads") {
        threads = std::stoi(value());
      } else if (a == "--core-fraction") {
        core_fraction = std::stod(value());
      } else if (a == "--order") {
        order = std::stoi(value());
      } else if (a == "--leaf-size") {
        leaf_size = std::stoi(value());
      } else if (a == "--theta") {
        theta = std::stod(value());
      } else if (a == "--segment-split") {
        segment_split = std::stod(value());
      } else if (a == "--min-far-size") {
        min_far_size = std::stoi(value());
      } else if (a == "--files") {
        std::stringstream list(value());
        for (std::string f; std::getline(list, f, ',');) files.push_back(f);
      } else if (a == "--core-radius") {
        core_radius = std::stod(value());
      } else if (a == "--skip-treecode") {
        skip_treecode = true;
      } else if (a == "--json") {
        json_path = value();
      } else {
        usage(std::string("unknown argument ").append(a));
      }
    }
  } catch (const std::logic_error&) {
    usage("bad number");
  }
  if (geometry == "vtp") {
    if (files.empty()) usage("--geometry vtp needs --files");
    sizes.assign(1, 0);
  }
  if (sizes.empty()) usage("--sizes is required");
  if (geometry != "rotor-wake" && geometry != "rotor-wake-5turns" && geometry != "random" && geometry != "rings" &&
      geometry != "vtp")
    usage("unknown geometry " + geometry);
  if (repeats < 1) usage("--repeats must be at least 1");
  if (threads > 0) omp_set_num_threads(threads);

  SegmentKernel kernel;  // Vatistas n = 2, the default wake kernel
  TreecodeOptions topt;
  topt.tolerance = tolerance;
  topt.core_fraction = core_fraction;
  topt.order = order;
  topt.theta = theta;
  topt.leaf_size = leaf_size;
  topt.min_far_size = min_far_size;
  topt.segment_split = segment_split;
  nlohmann::json out = nlohmann::json::array();
  std::printf("geometry %s, tolerance %g, %d threads, median of %d after a warm-up\n", geometry.c_str(), tolerance,
              omp_get_max_threads(), repeats);
  std::printf("%10s %9s %10s %10s %10s %8s %8s %10s %10s %10s %10s %3s %4s  fmm phases (s): build lists p2m m2m m2l l2l l2p near  cpu (s): direct fmm\n",
              "segments", "targets", "direct_s", "treecode_s", "fmm_s", "tc_x", "fmm_x", "tc_rel_l2", "fmm_rel_l2",
              "tc_max_rel", "fmm_max_rel", "p", "th");
  for (const long n : sizes) {
    Problem p;
    try {
      p = geometry == "vtp" ? vtp_wake(files, core_radius) : Problem{};
    } catch (const std::runtime_error& e) {
      std::cerr << "evaluator_sweep: " << e.what() << "\n";
      return 2;
    }
    if (geometry != "vtp")
      p = geometry == "rotor-wake"          ? rotor_wake(n)
                      : geometry == "rotor-wake-5turns" ? rotor_wake_5turns(n)
                      : geometry == "random"            ? random_cloud(n)
                                                        : rings(n);
    const long ns = static_cast<long>(p.segments.size()), nt = static_cast<long>(p.targets.cols());

    // Direct reference, on a seeded sample of targets above 1e5 segments.
    const bool sampled = ns > 100000;
    std::vector<int> sample(static_cast<size_t>(nt));
    std::iota(sample.begin(), sample.end(), 0);
    if (sampled) {
      std::mt19937 rng(12345u);
      std::shuffle(sample.begin(), sample.end(), rng);
      sample.resize(std::min<size_t>(2000, sample.size()));
      std::sort(sample.begin(), sample.end());
    }
    Points sample_targets(3, Eigen::Index(sample.size()));
    for (size_t i = 0; i < sample.size(); ++i) sample_targets.col(Eigen::Index(i)) = p.targets.col(sample[i]);
    DirectEvaluator direct(kernel);
    Points ref;
    // The sample's direct sum is timed like the fast evaluators (median of `repeats`): one call of a
    // few seconds would take a burst of the host's steal at full weight.
    const Timing direct_run = time_median(repeats, [&] { direct.induced_velocity(p.segments, sample_targets, ref); });
    const double scale = static_cast<double>(nt) / static_cast<double>(sample.size());
    const double direct_s = direct_run.wall_s * scale, direct_cpu_s = direct_run.cpu_s * scale;

    struct Errors {
      double rel_l2, max_rel;
    };
    auto compare = [&](const Points& fast) {
      double err2 = 0, ref2 = 0, err_max = 0;
      for (size_t i = 0; i < sample.size(); ++i) {
        const double e = (fast.col(sample[i]) - ref.col(Eigen::Index(i))).norm();
        err2 += e * e;
        ref2 += ref.col(Eigen::Index(i)).squaredNorm();
        err_max = std::max(err_max, e);
      }
      return Errors{std::sqrt(err2 / ref2), err_max / std::sqrt(ref2 / static_cast<double>(sample.size()))};
    };

    TreecodeEvaluator tree(kernel, topt);
    Points fast;
    double tree_s = NAN, tree_cpu_s = NAN;
    Errors te{NAN, NAN};
    if (!skip_treecode) {
      const Timing tt = time_median(repeats, [&] { tree.induced_velocity(p.segments, p.targets, fast); });
      tree_s = tt.wall_s;
      tree_cpu_s = tt.cpu_s;
      te = compare(fast);
    }
    const TreecodeStats st = tree.last_stats();

    FmmEvaluator fmm(kernel, topt);
    const Timing ft = time_median(repeats, [&] { fmm.induced_velocity(p.segments, p.targets, fast); });
    const double fmm_s = ft.wall_s, fmm_cpu_s = ft.cpu_s;
    const Errors fe = compare(fast);
    const FmmStats fs = fmm.last_stats();
    const double rss = peak_rss_mb();
    std::printf("%10ld %9ld %10.4g %10.4g %10.4g %8.2f %8.2f %10.3e %10.3e %10.3e %10.3e %3d %4.2f  %.3g %.3g %.3g %.3g %.3g %.3g %.3g %.3g  %.4g %.4g%s\n",
                ns, nt, direct_s, tree_s, fmm_s, direct_s / tree_s, direct_s / fmm_s, te.rel_l2, fe.rel_l2, te.max_rel,
                fe.max_rel, fmm.parameters().order, fmm.parameters().theta, fs.build_s, fs.lists_s, fs.p2m_s, fs.m2m_s,
                fs.m2l_s, fs.l2l_s, fs.l2p_s, fs.near_s, direct_cpu_s, fmm_cpu_s, sampled ? "  (direct sampled)" : "");
    std::fflush(stdout);
    auto num = [](double x) { return std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x); };
    out.push_back({{"geometry", geometry},
                   {"tolerance", tolerance},
                   {"threads", omp_get_max_threads()},
                   {"n_segments", ns},
                   {"n_targets", nt},
                   {"direct_s", direct_s},
                   {"treecode_s", num(tree_s)},
                   {"fmm_s", fmm_s},
                   {"direct_cpu_s", direct_cpu_s},
                   {"treecode_cpu_s", num(tree_cpu_s)},
                   {"fmm_cpu_s", fmm_cpu_s},
                   {"treecode_rel_l2", num(te.rel_l2)},
                   {"fmm_rel_l2", fe.rel_l2},
                   {"treecode_max_rel", num(te.max_rel)},
                   {"fmm_max_rel", fe.max_rel},
                   {"direct_sampled", sampled},
                   {"peak_rss_mb", rss},
                   {"treecode",
                    {{"order", tree.parameters().order},
                     {"core_fraction", core_fraction},
                     {"min_far_size", tree.parameters().min_far_size},
                     {"theta", tree.parameters().theta},
                     {"leaf_size", tree.parameters().leaf_size},
                     {"build_s", st.build_s},
                     {"upward_s", st.upward_s},
                     {"traversal_s", st.traversal_s},
                     {"cells", st.cells},
                     {"far_evaluations", st.far_evaluations},
                     {"far_terms", st.far_terms},
                     {"shifts", st.shifts},
                     {"near_pairs", st.near_pairs},
                     {"work", st.work},
                     {"work_over_direct", st.work / (static_cast<double>(ns) * static_cast<double>(nt))}}},
                   {"fmm",
                    {{"order", fmm.parameters().order},
                     {"theta", fmm.parameters().theta},
                     {"leaf_size", fmm.parameters().leaf_size},
                     {"target_leaf_size", fmm.parameters().target_leaf_size},
                     {"min_far_size", fmm.parameters().min_far_size},
                     {"source_cells", fs.source_cells},
                     {"target_cells", fs.target_cells},
                     {"m2l", fs.m2l},
                     {"m2p", fs.m2p},
                     {"near_pairs", fs.near_pairs},
                     {"far_terms", fs.far_terms},
                     {"shifts", fs.shifts},
                     {"segment_split", segment_split},
                     {"split_pieces", fs.split_pieces},
                     {"work", fs.work},
                     {"work_over_direct", fs.work / (static_cast<double>(ns) * static_cast<double>(nt))}}},
                   {"fmm_phases",
                    {{"tree_build_s", fs.build_s},
                     {"lists_s", fs.lists_s},
                     {"p2m_s", fs.p2m_s},
                     {"m2m_s", fs.m2m_s},
                     {"m2l_s", fs.m2l_s},
                     {"l2l_s", fs.l2l_s},
                     {"l2p_s", fs.l2p_s},
                     {"near_s", fs.near_s}}}});
  }
  if (!json_path.empty()) {
    std::ofstream f(json_path);
    if (!f) {
      std::cerr << "evaluator_sweep: cannot write " << json_path << "\n";
      return 1;
    }
    f << out.dump(2) << "\n";
  }
  return 0;
}
