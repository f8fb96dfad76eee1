#pragma once
// Test problems shared by the fast-evaluator tests (treecode and FMM): seeded random segment clouds,
// a two-bladed helical tip-vortex wake and coaxial vortex rings, with the direct reference.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "fmm/evaluator.hpp"

namespace fastwake::testing {

struct ThreadCountGuard {
  int saved = omp_get_max_threads();
  ~ThreadCountGuard() { omp_set_num_threads(saved); }
};

// ---- geometries -------------------------------------------------------------------------------

struct Problem {
  Segments segments;
  Points targets;
};

// Random segments (length ≲ 0.2) in the unit box, Γ of both signs, small Vatistas cores; targets in
// a slightly larger box plus a few segment end points.
inline Problem random_cloud(size_t n, Eigen::Index m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> box(0.0, 1.0), step(-0.1, 0.1), g(-1.0, 1.0), rc(0.0, 0.005),
      tbox(-0.1, 1.1);
  Problem p;
  p.segments.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3 a(box(rng), box(rng), box(rng));
    p.segments.set(i, a, a + Vec3(step(rng), step(rng), step(rng)), g(rng), rc(rng));
  }
  p.targets.resize(3, m);
  for (Eigen::Index t = 0; t < m; ++t) p.targets.col(t) = Vec3(tbox(rng), tbox(rng), tbox(rng));
  // (No more end points than there are segments: with n < 20 this once read past them, found by make sanitize.)
  for (Eigen::Index t = 0; t < std::min<Eigen::Index>({m, 20, static_cast<Eigen::Index>(n)}); ++t)
    p.targets.col(t) = Vec3(p.segments.ax[size_t(t)], p.segments.ay[size_t(t)], p.segments.az[size_t(t)]);
  return p;
}

// Two tip helices (R = 1) of connected segments, pitch 0.1 R per turn, 5 turns, Vatistas core
// rc = 0.005 R, Γ = 1; targets = the helix nodes (segment end points) shifted by a small seeded
// jitter for half of them (so some sit inside the cores, some exactly on the nodes).
inline Problem rotor_helices(int per_turn, unsigned seed) {
  const int turns = 5, nseg = per_turn * turns;
  Problem p;
  p.segments.resize(size_t(2 * nseg));
  p.targets.resize(3, 2 * (nseg + 1));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.004, 0.004);
  auto node = [&](int blade, int i) {
    const double psi = 2 * kPi * i / per_turn, phi = blade * kPi - psi;
    const double r = 0.8 + 0.2 * std::exp(-psi / (2 * kPi));  // contraction
    return Vec3(r * std::cos(phi), r * std::sin(phi), -0.1 * psi / (2 * kPi));
  };
  for (int b = 0; b < 2; ++b) {
    for (int i = 0; i < nseg; ++i) p.segments.set(size_t(b * nseg + i), node(b, i), node(b, i + 1), 1.0, 0.005);
    for (int i = 0; i <= nseg; ++i) {
      Vec3 x = node(b, i);
      if (i % 2 == 1) x += Vec3(jitter(rng), jitter(rng), jitter(rng));
      p.targets.col(b * (nseg + 1) + i) = x;
    }
  }
  return p;
}

// Coaxial vortex rings (radius 1, spacing 0.25 along z, Γ alternating strength), core rc = 0.01;
// targets = ring nodes and points on a radial–axial grid.
inline Problem coaxial_rings(int rings, int per_ring) {
  Problem p;
  p.segments.resize(size_t(rings * per_ring));
  auto node = [&](int k, int i) {
    const double phi = 2 * kPi * i / per_ring;
    return Vec3(std::cos(phi), std::sin(phi), 0.25 * k);
  };
  std::vector<Vec3> t;
  for (int k = 0; k < rings; ++k)
    for (int i = 0; i < per_ring; ++i) {
      p.segments.set(size_t(k * per_ring + i), node(k, i), node(k, i + 1), 1.0 + 0.1 * k, 0.01);
      t.push_back(node(k, i));
    }
  for (int a = 0; a < 30; ++a)
    for (int r = 0; r < 30; ++r) t.emplace_back(0.05 * r * std::cos(0.3 * a), 0.05 * r * std::sin(0.3 * a), -0.5 + 0.1 * a);
  p.targets.resize(3, Eigen::Index(t.size()));
  for (size_t i = 0; i < t.size(); ++i) p.targets.col(Eigen::Index(i)) = t[i];
  return p;
}

inline double rel_l2(const Points& a, const Points& ref) { return (a - ref).norm() / ref.norm(); }

inline Points direct(const SegmentKernel& k, const Problem& p) {
  Points out;
  DirectEvaluator(k).induced_velocity(p.segments, p.targets, out);
  return out;
}

}  // namespace fastwake::testing
