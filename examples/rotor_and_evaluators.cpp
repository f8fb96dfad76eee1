// A program built against an installed FastWake (examples/CMakeLists.txt, docs/library.md):
//
//   rotor_and_evaluators CASE.toml OUT_DIR
//
// 1. runs a case file, shortened to one revolution by an override, and prints its rotors' CT;
// 2. sums the velocity of a polygonal vortex ring on its axis directly and with the FMM, and
//    checks both: direct summation against the exact velocity of the polygon's straight sides
//    (Biot–Savart of a regular N-gon of circumradius R at height z on its axis:
//    u = Γ N R² sin(π/N) cos(π/N) / (2π (R² cos²(π/N) + z²) √(R² + z²))), and the FMM against direct
//    summation to its tolerance. Exit code 0 when both hold.
#include <cmath>
#include <cstdio>
#include <exception>

#include <fastwake/fastwake.hpp>

int main(int argc, char** argv) {
  using namespace fastwake;
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s CASE.toml OUT_DIR\n", argv[0]);
    return 2;
  }
  std::printf("FastWake %s\n", kLibraryVersion);
  try {
    // 1. A case, as `fastwake run CASE --set simulation.revolutions=1 --out OUT_DIR` runs it.
    const CaseSpec c = read_case(argv[1], {"simulation.revolutions=1", "simulation.average_revolutions=0.5", "output.vtk=false"});
    RunOptions o;
    o.out_dir = argv[2];
    o.quiet = true;
    const RunReport r = run_case(c, o);
    for (const GroupCoefficients& g : r.groups_average)
      if (g.rotor) std::printf("%s: CT = %.6f over the last %d steps\n", g.name.c_str(), g.CT, r.window_steps);

    // 2. A ring of 2000 straight segments (radius 1, circulation 1) and 400 targets on its axis.
    const int n = 2000, m = 400;
    const double pi = std::acos(-1.0);
    Segments ring;
    ring.resize(n);
    for (int i = 0; i < n; ++i) {
      const double a = 2 * pi * i / n, b = 2 * pi * (i + 1) / n;
      ring.set(static_cast<size_t>(i), Vec3(std::cos(a), std::sin(a), 0), Vec3(std::cos(b), std::sin(b), 0), 1.0, 0.0);
    }
    Points x(3, m);
    for (int k = 0; k < m; ++k) x.col(k) = Vec3(0, 0, -2.0 + 4.0 * (k + 0.5) / m);
    SegmentKernel kernel;
    kernel.model = CoreModel::Singular;
    TreecodeOptions options;
    options.tolerance = 1e-6;
    Points direct, fmm;
    DirectEvaluator(kernel).induced_velocity(ring, x, direct);
    FmmEvaluator(kernel, options).induced_velocity(ring, x, fmm);
    double worst = 0, num = 0, den = 0;
    const double s = std::sin(pi / n), co = std::cos(pi / n);
    for (int k = 0; k < m; ++k) {
      const double z = x(2, k);
      const double exact = n * s * co / (2 * pi * (co * co + z * z) * std::sqrt(1 + z * z));
      worst = std::max(worst, std::abs(direct(2, k) - exact) / std::abs(exact));
      num += (fmm.col(k) - direct.col(k)).squaredNorm();
      den += direct.col(k).squaredNorm();
    }
    const double fmm_error = std::sqrt(num / den);
    std::printf("ring on its axis: direct summation within %.1e of the exact polygon, the FMM within %.1e of direct\n",
                worst, fmm_error);
    return worst < 1e-12 && fmm_error < options.tolerance ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
