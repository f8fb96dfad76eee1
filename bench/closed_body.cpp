// Closed-body linear solvers on a sphere (issue 5): dense LU (pinned) against GMRES with the dense
// matrix and with the matrix-free fast evaluator, with and without the near-field preconditioner.
//
// Each (size, method) runs once in a forked child process, so that its peak resident memory
// (wait4's ru_maxrss) is its own; the parent prints one table row per run and, with --json FILE,
// writes every row. The unit sphere is a cube sphere (6·d² quads, V∞ = (1, 0, 0)); the error is the
// area-weighted RMS of the surface velocity against 1.5·P_t(V∞), as in tests/closed_body_test.cpp.
//
//   closed_body [--divisions 13,26,52] [--methods lu,gmres-dense,...] [--json FILE] [--lu-max P]
//               [--fmm-tolerance T]   (the treecode's tolerance for the products and the loads; 1e-6)
// Methods: lu, gmres-dense-none, gmres-dense-nf, gmres-fmm-none, gmres-fmm-nf. LU and the dense
// products are skipped above --lu-max panels (default 20000: 8P² bytes twice, 6.6 GB at 20k).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/closed_body.hpp"
#include "solvers/steady.hpp"

using namespace fastwake;

namespace {

struct Row {
  int panels = 0;
  std::string method;
  double total_s = 0, assemble_s = 0, solve_s = 0, loads_s = 0, setup_s = 0;
  int iterations = 0;
  double residual = 0;
  double velocity_error = 0;
  double peak_mb = 0;
  bool ok = false;
};

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');) out.push_back(t);
  return out;
}

Row run(int divisions, const std::string& method, double fmm_tolerance) {
  SphereParams p;
  p.mesh = SphereMesh::CubeSphere;
  p.cube_divisions = divisions;
  SteadyOptions opt;
  opt.placement = LatticePlacement::MeshCoincident;
  opt.kernel.model = CoreModel::Singular;
  opt.evaluator = EvaluatorKind::Auto;  // loads and matrix-free products: treecode at these sizes
  opt.tree.tolerance = fmm_tolerance;
  opt.wake_length = 1.0;
  if (method != "lu") {
    opt.linear.kind = LinearSolverKind::Gmres;
    opt.linear.gmres.matvec = method.find("fmm") != std::string::npos ? GmresMatvec::Fast : GmresMatvec::Dense;
    opt.linear.gmres.preconditioner =
        method.substr(method.size() - 2) == "nf" ? GmresPreconditioner::NearField : GmresPreconditioner::None;
    // The treecode product is a fixed linear operator, so GMRES converges on it to any
    // tolerance; 1e-6 is far below the discretisation error either way.
    opt.linear.gmres.tolerance = opt.linear.gmres.matvec == GmresMatvec::Fast ? 1e-6 : 1e-8;
  }
  ReferenceValues ref;
  const Vec3 vinf(1, 0, 0);
  const auto t0 = std::chrono::steady_clock::now();
  const SteadySolution sol = solve_steady({make_sphere(p, "sphere", "sphere")}, vinf, opt, ref);
  Row r;
  r.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.panels = p.num_panels();
  r.method = method;
  auto phase = [&](const char* k) { return sol.times.seconds.count(k) ? sol.times.seconds.at(k) : 0.0; };
  r.assemble_s = phase("assemble");
  r.solve_s = phase("solve");
  r.loads_s = phase("loads");
  r.setup_s = sol.linear.setup_seconds;
  r.iterations = sol.linear.last_iterations;
  r.residual = sol.linear.last_residual;
  const Lattice& L = sol.lattices[0];
  double e = 0, a = 0;
  for (int i = 0; i < L.num_rings(); ++i) {
    const Vec3 n = L.normals.col(i);
    e += L.areas(i) * (Vec3(sol.closed_flow[0].velocity.col(i)) - 1.5 * (vinf - vinf.dot(n) * n)).squaredNorm();
    a += L.areas(i);
  }
  r.velocity_error = std::sqrt(e / a);
  r.ok = sol.linear.converged && std::isfinite(r.velocity_error);
  return r;
}

nlohmann::json to_json(const Row& r) {
  return {{"panels", r.panels},         {"method", r.method},       {"total_s", r.total_s},
          {"assemble_s", r.assemble_s}, {"solve_s", r.solve_s},     {"loads_s", r.loads_s},
          {"precond_setup_s", r.setup_s}, {"iterations", r.iterations}, {"residual", r.residual},
          {"velocity_rms_error", r.velocity_error}, {"peak_rss_mb", r.peak_mb}, {"ok", r.ok}};
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> divisions{"13", "26", "52"};
  std::vector<std::string> methods{"lu", "gmres-dense-none", "gmres-dense-nf", "gmres-fmm-none", "gmres-fmm-nf"};
  std::string json_file;
  int lu_max = 20000;
  double fmm_tolerance = 1e-6;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has = i + 1 < argc;
    if (a == "--divisions" && has) divisions = split(argv[++i]);
    else if (a == "--methods" && has) methods = split(argv[++i]);
    else if (a == "--json" && has) json_file = argv[++i];
    else if (a == "--lu-max" && has) lu_max = std::stoi(argv[++i]);
    else if (a == "--fmm-tolerance" && has) fmm_tolerance = std::stod(argv[++i]);
    else {
      std::fprintf(stderr, "usage: closed_body [--divisions 13,26,52] [--methods lu,gmres-fmm-nf,...] [--json FILE] [--lu-max P] [--fmm-tolerance T]\n");
      return 2;
    }
  }
  nlohmann::json all = nlohmann::json::array();
  std::printf("%7s  %-17s %9s %9s %9s %9s %6s %10s %10s %9s\n", "panels", "method", "total[s]", "assem[s]", "solve[s]",
              "loads[s]", "iters", "residual", "vel.err", "peak[MB]");
  for (const std::string& d : divisions) {
    const int div = std::stoi(d);
    for (const std::string& m : methods) {
      if ((m == "lu" || m.find("dense") != std::string::npos) && 6 * div * div > lu_max) continue;
      int fd[2];
      if (pipe(fd) != 0) return 1;
      const pid_t pid = fork();
      if (pid == 0) {
        close(fd[0]);
        nlohmann::json j = to_json(run(div, m, fmm_tolerance));
        j["fmm_tolerance"] = fmm_tolerance;
        const std::string s = j.dump();
        if (write(fd[1], s.data(), s.size()) < 0) _exit(1);
        close(fd[1]);
        _exit(0);
      }
      close(fd[1]);
      std::string text;
      char buf[4096];
      for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) > 0;) text.append(buf, static_cast<size_t>(n));
      close(fd[0]);
      int status = 0;
      struct rusage ru {};
      wait4(pid, &status, 0, &ru);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || text.empty()) {
        std::printf("%7d  %-17s failed (status %d)\n", 6 * div * div, m.c_str(), status);
        continue;
      }
      nlohmann::json j = nlohmann::json::parse(text);
      j["peak_rss_mb"] = ru.ru_maxrss / 1024.0;  // kB on Linux
      std::printf("%7d  %-17s %9.3f %9.3f %9.3f %9.3f %6d %10.2e %10.4e %9.0f\n", j["panels"].get<int>(),
                  m.c_str(), j["total_s"].get<double>(), j["assemble_s"].get<double>(), j["solve_s"].get<double>(),
                  j["loads_s"].get<double>(), j["iterations"].get<int>(), j["residual"].get<double>(),
                  j["velocity_rms_error"].get<double>(), j["peak_rss_mb"].get<double>());
      std::fflush(stdout);
      all.push_back(j);
    }
  }
  if (!json_file.empty()) std::ofstream(json_file) << all.dump(2) << "\n";
  return 0;
}
