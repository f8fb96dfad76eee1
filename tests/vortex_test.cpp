// Unit tests of the straight-segment Biot–Savart kernel (core/vortex.hpp): analytic limits of the
// singular law, the core models' profiles, symmetries, a ring's dipole far field, and the inline
// accumulate() against a scalar reference written straight from the formula.
#include "core/vortex.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

namespace fastwake {
namespace {

// A non-unit circulation so a missing factor of Γ shows.
constexpr double kGamma = 1.7;

SegmentKernel make_kernel(CoreModel model, int n = 2) {
  SegmentKernel k;
  k.model = model;
  k.vatistas_n = n;
  return k;
}

// Every core model, Vatistas with n = 1 (Scully), 2 (default, fast path) and 3 (general pow path).
std::vector<SegmentKernel> all_kernels() {
  return {make_kernel(CoreModel::Singular), make_kernel(CoreModel::Vatistas, 1),
          make_kernel(CoreModel::Vatistas, 2), make_kernel(CoreModel::Vatistas, 3),
          make_kernel(CoreModel::Rankine),  make_kernel(CoreModel::CutOff)};
}

std::string label(const SegmentKernel& k) {
  // (Built with append: GCC 12 gives a false -Wrestrict on `s += " n=" + std::to_string(n)`.)
  std::string s(to_string(k.model));
  if (k.model == CoreModel::Vatistas) {
    s.append(" n=");
    s.append(std::to_string(k.vatistas_n));
  }
  return s;
}

bool all_finite(const Vec3& u) { return std::isfinite(u.x()) && std::isfinite(u.y()) && std::isfinite(u.z()); }

// Relative vector error |u − ref| / |ref|.
double rel_err(const Vec3& u, const Vec3& ref) { return (u - ref).norm() / ref.norm(); }

// ---------------------------------------------------------------------------------------------
// (a) Infinite-line limit: a segment of half-length L at distance h gives
//     |u| = Γ/(4πh) · 2L/√(L²+h²) → Γ/(2πh)   (relative deviation h²/(2L²)),
// directed by the right-hand rule: segment along +x, point at +z → velocity along −y
// (x̂ × ẑ = −ŷ); point at +y → velocity along +z.
TEST(SegmentKernel, InfiniteLineLimitAndRightHandRule) {
  const double L = 1e4;
  const Vec3 a(-L, 0, 0), b(L, 0, 0);
  // rc = 0 gives the singular law for every model (vortex.hpp contract).
  for (const SegmentKernel& k : all_kernels()) {
    for (double h : {0.3, 1.0, 7.0}) {
      const double expected = kGamma / (2 * kPi * h);
      const Vec3 uz = k.velocity(Vec3(0, 0, h), a, b, kGamma, 0.0);
      EXPECT_NEAR(uz.y(), -expected, 1e-6 * expected) << label(k) << " h=" << h;
      EXPECT_NEAR(uz.x(), 0.0, 1e-12 * expected) << label(k);
      EXPECT_NEAR(uz.z(), 0.0, 1e-12 * expected) << label(k);
      const Vec3 uy = k.velocity(Vec3(0, h, 0), a, b, kGamma, 0.0);
      EXPECT_NEAR(uy.z(), expected, 1e-6 * expected) << label(k) << " h=" << h;
      EXPECT_NEAR(uy.x(), 0.0, 1e-12 * expected) << label(k);
      EXPECT_NEAR(uy.y(), 0.0, 1e-12 * expected) << label(k);
      // A generic azimuth φ: point h(0, cos φ, sin φ) → Γ/(2πh) (0, −sin φ, cos φ).
      const double phi = 0.7;
      const Vec3 up = k.velocity(Vec3(0, h * std::cos(phi), h * std::sin(phi)), a, b, kGamma, 0.0);
      const Vec3 ref = expected * Vec3(0, -std::sin(phi), std::cos(phi));
      EXPECT_LT(rel_err(up, ref), 1e-6) << label(k) << " u=" << up.transpose() << " ref=" << ref.transpose();
      // The same with the axes cycled, so every velocity component is pinned:
      // segment along +y, point at +x → ŷ × x̂ = −ẑ; segment along +z, point at +y → ẑ × ŷ = −x̂.
      const Vec3 uy_seg = k.velocity(Vec3(h, 0, 0), Vec3(0, -L, 0), Vec3(0, L, 0), kGamma, 0.0);
      EXPECT_LT(rel_err(uy_seg, Vec3(0, 0, -expected)), 1e-6) << label(k) << " u=" << uy_seg.transpose();
      const Vec3 uz_seg = k.velocity(Vec3(0, h, 0), Vec3(0, 0, -L), Vec3(0, 0, L), kGamma, 0.0);
      EXPECT_LT(rel_err(uz_seg, Vec3(-expected, 0, 0)), 1e-6) << label(k) << " u=" << uz_seg.transpose();
    }
  }
}

// (b) Semi-infinite limit: a point abreast of one end of a long segment sees half the
//     infinite line, Γ/(4πh) (exactly Γ/(4πh) · L/√(L²+h²)).
TEST(SegmentKernel, SemiInfiniteLimit) {
  const double L = 1e4, h = 0.5;
  const double expected = kGamma / (4 * kPi * h);
  for (const SegmentKernel& k : {make_kernel(CoreModel::Singular), make_kernel(CoreModel::Vatistas, 2)}) {
    // Abreast of the start a and of the end b.
    const Vec3 u1 = k.velocity(Vec3(0, 0, h), Vec3(0, 0, 0), Vec3(L, 0, 0), kGamma, 0.0);
    const Vec3 u2 = k.velocity(Vec3(0, 0, h), Vec3(-L, 0, 0), Vec3(0, 0, 0), kGamma, 0.0);
    for (const Vec3& u : {u1, u2}) {
      EXPECT_NEAR(u.y(), -expected, 1e-7 * expected) << label(k) << " u=" << u.transpose();
      EXPECT_NEAR(u.x(), 0.0, 1e-12 * expected);
      EXPECT_NEAR(u.z(), 0.0, 1e-12 * expected);
    }
  }
}

// Finite segment against the classical form u = Γ/(4πh)(cos β1 − cos β2), with β1, β2 the angles
// between r0 and r1, r2 (Katz & Plotkin §2.13), for points beside, before and beyond the segment.
TEST(SegmentKernel, FiniteSegmentClassicalFormula) {
  const double L = 2.0;
  const SegmentKernel k = make_kernel(CoreModel::Singular);
  for (double x0 : {-3.0, -0.4, 0.0, 0.7, 1.0, 2.0, 2.5, 6.0}) {
    for (double h : {0.05, 0.6, 4.0}) {
      const double cb1 = x0 / std::hypot(x0, h);
      const double cb2 = (x0 - L) / std::hypot(x0 - L, h);
      const double expected = kGamma / (4 * kPi * h) * (cb1 - cb2);
      const Vec3 u = k.velocity(Vec3(x0, 0, h), Vec3(0, 0, 0), Vec3(L, 0, 0), kGamma, 0.0);
      // Beyond the ends cos β1 − cos β2 cancels (both formulas lose the same digits), so the
      // tolerance is relative to the size of the terms before cancellation.
      const double scale = kGamma / (4 * kPi * h) * (std::abs(cb1) + std::abs(cb2));
      EXPECT_NEAR(u.y(), -expected, 1e-13 * scale) << "x0=" << x0 << " h=" << h;
      EXPECT_EQ(u.x(), 0.0);
      EXPECT_NEAR(u.z(), 0.0, 1e-15 * std::abs(expected));
    }
  }
}

// (c) Symmetries. Reversing a→b or negating Γ flips the sign; the velocity is linear in Γ.
TEST(SegmentKernel, ReversalFlipsSign) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  auto rnd = [&] { return Vec3(U(rng), U(rng), U(rng)); };
  for (const SegmentKernel& k : all_kernels()) {
    for (int t = 0; t < 50; ++t) {
      const Vec3 a = rnd(), b = rnd(), x = rnd();
      const double rc = 0.3 * std::abs(U(rng));
      const Vec3 u = k.velocity(x, a, b, kGamma, rc);
      ASSERT_TRUE(all_finite(u));
      if (u.norm() == 0.0) continue;  // cut-off core
      EXPECT_LT(rel_err(k.velocity(x, b, a, kGamma, rc), -u), 1e-14) << label(k);
      EXPECT_LT(rel_err(k.velocity(x, a, b, -kGamma, rc), -u), 1e-14) << label(k);
      EXPECT_LT(rel_err(k.velocity(x, a, b, 3 * kGamma, rc), 3 * u), 1e-14) << label(k);
    }
  }
}

// Mirror symmetry. With u(x) = Γ/(4π)∫ dl × (x − y)/|x − y|³ and a reflection M (det M = −1),
// (M p) × (M q) = −M (p × q), so u_S(Mx) = −M u_{MS}(x), MS the reflected segment. A plane through
// the segment maps it onto itself (MS = S): u(Mx) = −M u(x). The plane bisecting it at right angles
// maps it onto its reverse (u_{MS} = −u_S): u(Mx) = M u(x). The core only depends on the distance h
// from the line, which both reflections keep, so this holds for every core model.
TEST(SegmentKernel, MirrorSymmetricPointsGiveMirroredVelocities) {
  const Vec3 a(0.2, -0.1, 0.4), b(1.1, 0.5, -0.3);
  const Vec3 mid = 0.5 * (a + b), t = (b - a).normalized();
  const Vec3 in_plane_normal = t.cross(Vec3(0.3, 0.9, 0.1)).normalized();  // ⟂ t: plane contains S
  auto reflect = [](const Vec3& n) { return Mat3(Mat3::Identity() - 2.0 * n * n.transpose()); };
  const Mat3 M_contain = reflect(in_plane_normal), M_bisect = reflect(t);
  std::mt19937 rng(777);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  for (const SegmentKernel& k : all_kernels()) {
    for (int s = 0; s < 30; ++s) {
      const Vec3 x = mid + Vec3(U(rng), U(rng), U(rng));
      const double rc = 0.2;
      const Vec3 u = k.velocity(x, a, b, kGamma, rc);
      if (u.norm() == 0.0) continue;  // inside a cut-off core
      const Vec3 u_contain = k.velocity(mid + M_contain * (x - mid), a, b, kGamma, rc);
      const Vec3 u_bisect = k.velocity(mid + M_bisect * (x - mid), a, b, kGamma, rc);
      EXPECT_LT(rel_err(u_contain, -(M_contain * u)), 1e-12)
          << label(k) << " u=" << u.transpose() << " mirrored=" << u_contain.transpose();
      EXPECT_LT(rel_err(u_bisect, M_bisect * u), 1e-12)
          << label(k) << " u=" << u.transpose() << " mirrored=" << u_bisect.transpose();
    }
  }
}

// (d) Points on the segment's line — inside, at the end points, beyond either end — get exactly
// zero for every core model and radius; and nothing anywhere is NaN or infinite, including points
// a hair off the line, next to the end points, and a zero-length segment.
TEST(SegmentKernel, ZeroOnTheLineAndNeverNaN) {
  const Vec3 a(0.1, -0.2, 0.3), b(1.3, 0.4, -0.5);
  const Vec3 r0 = b - a;
  const Vec3 perp = r0.cross(Vec3(0, 0, 1)).normalized();
  for (const SegmentKernel& k : all_kernels()) {
    for (double rc : {0.0, 1e-3, 0.1}) {
      for (double s : {-2.0, -0.5, 0.0, 1e-9, 0.25, 0.5, 1.0, 1.0 + 1e-9, 1.5, 3.0}) {
        const Vec3 x = a + s * r0;
        EXPECT_EQ(k.velocity(x, a, b, kGamma, rc), Vec3::Zero()) << label(k) << " rc=" << rc << " s=" << s;
      }
      // Near the line and near the end points: finite.
      for (double s : {-1.0, 0.0, 0.5, 1.0, 2.0}) {
        for (double h : {1e-14, 1e-10, 1e-8, 1e-4, 1.0}) {
          const Vec3 u = k.velocity(a + s * r0 + h * perp, a, b, kGamma, rc);
          EXPECT_TRUE(all_finite(u)) << label(k) << " rc=" << rc << " s=" << s << " h=" << h;
        }
      }
      // Zero-length segment: no velocity anywhere.
      EXPECT_EQ(k.velocity(Vec3(1, 2, 3), a, a, kGamma, rc), Vec3::Zero()) << label(k);
      EXPECT_EQ(k.velocity(a, a, a, kGamma, rc), Vec3::Zero()) << label(k);
    }
  }
}

// (e) Core profiles of an infinite line. With |r1×r2| = h|r0| and r0·(r1/|r1| − r2/|r2|) → 2|r0|
// for a long segment, the kernel reduces to
//   |u| = Γ/(4π) · h|r0| · 2|r0| / D,
// Vatistas D = |r0|² (h^(2n) + rc^(2n))^(1/n)  ⇒  |u| = Γ/(2π) · h / (h^(2n) + rc^(2n))^(1/n):
//   n = 2: Γ/(2π) · h/√(rc⁴ + h⁴);   n = 1: Γ/(2π) · h/(rc² + h²);
// Rankine D = |r0|² max(h², rc²)  ⇒  Γh/(2π rc²) inside, Γ/(2πh) outside;
// cut-off: 0 for h < rc, Γ/(2πh) outside.
// The finite-length factor |r0|/√(|r0|²+h²) differs from 1 by < 1e-10 here.
double infinite_line_speed(const SegmentKernel& k, double h, double rc) {
  const Vec3 u = k.velocity(Vec3(0, 0, h), Vec3(-1e4, 0, 0), Vec3(1e4, 0, 0), kGamma, rc);
  EXPECT_NEAR(u.x(), 0.0, 1e-14);
  EXPECT_NEAR(u.z(), 0.0, 1e-14);
  return -u.y();  // positive circulation: −y at +z
}

TEST(SegmentKernel, VatistasProfiles) {
  const double rc = 0.05;
  for (double h : {0.1 * rc, rc, 3 * rc}) {
    const double e2 = kGamma / (2 * kPi) * h / std::sqrt(std::pow(rc, 4) + std::pow(h, 4));
    EXPECT_NEAR(infinite_line_speed(make_kernel(CoreModel::Vatistas, 2), h, rc), e2, 1e-9 * e2) << "h/rc=" << h / rc;
    const double e1 = kGamma / (2 * kPi) * h / (rc * rc + h * h);
    EXPECT_NEAR(infinite_line_speed(make_kernel(CoreModel::Vatistas, 1), h, rc), e1, 1e-9 * e1) << "h/rc=" << h / rc;
    const double e3 = kGamma / (2 * kPi) * h / std::cbrt(std::pow(rc, 6) + std::pow(h, 6));
    EXPECT_NEAR(infinite_line_speed(make_kernel(CoreModel::Vatistas, 3), h, rc), e3, 1e-9 * e3) << "h/rc=" << h / rc;
  }
  // Known points of the n = 2 profile: peak Γ/(2π rc √2) at h = rc, a tenth of rc gives
  // ≈ Γ/(2π)·0.1/rc (solid-body rotation near the axis).
  const double peak = kGamma / (2 * kPi * rc * std::sqrt(2.0));
  EXPECT_NEAR(infinite_line_speed(make_kernel(CoreModel::Vatistas, 2), rc, rc), peak, 1e-9 * peak);
  const double near_axis = kGamma / (2 * kPi) * 0.1 / rc / std::sqrt(1 + 1e-4);
  EXPECT_NEAR(infinite_line_speed(make_kernel(CoreModel::Vatistas, 2), 0.1 * rc, rc), near_axis, 1e-9 * near_axis);
}

// Viscous core growth (diffused_core_radius): from a line vortex (rc0 = 0) the core radius after
// time t is the radius of peak swirl of the Lamb–Oseen vortex v(r) = Γ/(2πr)·(1 − exp(−r²/(4νt))),
// found here by bisection on the profile's slope, r²·dv/dr ∝ 2x·e^(−x) − (1 − e^(−x)) with
// x = r²/(4νt) (no α in the test). A wrong α (1.25, or 1 from the Gaussian width) misses the 1e-9
// tolerance by orders of magnitude. A finite rc0 adds in squares, and δ multiplies ν.
TEST(CoreGrowth, LineVortexGrowsToTheLambOseenPeakRadius) {
  for (const auto& [nu, t] : std::vector<std::pair<double, double>>{{1.46e-5, 0.05}, {1e-3, 2.0}, {0.3, 7.0}}) {
    const double width2 = 4 * nu * t;
    auto slope = [&](double r) {
      const double x = r * r / width2;
      return 2 * x * std::exp(-x) - (1 - std::exp(-x));
    };
    double lo = 0.5 * std::sqrt(width2), hi = 3 * std::sqrt(width2);  // rising at lo, falling at hi
    ASSERT_GT(slope(lo), 0);
    ASSERT_LT(slope(hi), 0);
    for (int i = 0; i < 200; ++i) (slope(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
    const double peak = 0.5 * (lo + hi);
    EXPECT_NEAR(diffused_core_radius(0.0, core_growth_rate(nu, 1.0), t), peak, 1e-9 * peak) << "nu " << nu << " t " << t;
  }
  // e^α = 1 + 2α: where d/dr of the Lamb–Oseen profile vanishes.
  EXPECT_NEAR(std::exp(kLambOseenAlpha), 1 + 2 * kLambOseenAlpha, 1e-14);
  const double rc0 = 0.01, nu = 1.5e-5, delta = 12, t = 0.3;
  const double grown = diffused_core_radius(rc0, core_growth_rate(nu, delta), t);
  EXPECT_NEAR(grown * grown, rc0 * rc0 + std::pow(diffused_core_radius(0, core_growth_rate(delta * nu, 1), t), 2), 1e-18);
  EXPECT_EQ(diffused_core_radius(rc0, 0.0, t), rc0);
}

TEST(SegmentKernel, RankineAndCutOffProfiles) {
  const double rc = 0.05;
  const SegmentKernel rankine = make_kernel(CoreModel::Rankine), cutoff = make_kernel(CoreModel::CutOff);
  for (double h : {0.1 * rc, 0.5 * rc, 0.9 * rc}) {
    const double inside = kGamma * h / (2 * kPi * rc * rc);
    EXPECT_NEAR(infinite_line_speed(rankine, h, rc), inside, 1e-9 * inside) << "h/rc=" << h / rc;
    EXPECT_EQ(infinite_line_speed(cutoff, h, rc), 0.0) << "h/rc=" << h / rc;
  }
  for (double h : {1.1 * rc, 2 * rc, 3 * rc}) {
    const double outside = kGamma / (2 * kPi * h);
    EXPECT_NEAR(infinite_line_speed(rankine, h, rc), outside, 1e-9 * outside) << "h/rc=" << h / rc;
    EXPECT_NEAR(infinite_line_speed(cutoff, h, rc), outside, 1e-9 * outside) << "h/rc=" << h / rc;
  }
}

// Far from the core every model tends to the singular law; Vatistas n deviates by ≈ (rc/h)^(2n)/n,
// so n = 1 is the slowest: relative deviation (rc/h)².
TEST(SegmentKernel, AllModelsTendToSingularFarFromCore) {
  const double rc = 0.01;
  for (const SegmentKernel& k : all_kernels()) {
    double previous = 1.0;
    for (double ratio : {10.0, 100.0, 1000.0}) {
      const double h = ratio * rc;
      // Against the singular law on the same segment, so the finite-length factor cancels.
      const double singular = infinite_line_speed(make_kernel(CoreModel::Singular), h, 0.0);
      const double dev = std::abs(infinite_line_speed(k, h, rc) - singular) / singular;
      EXPECT_LE(dev, 1.01 / (ratio * ratio) + 1e-9) << label(k) << " h/rc=" << ratio;
      EXPECT_LE(dev, previous + 1e-12) << label(k) << " h/rc=" << ratio;
      previous = dev;
    }
  }
}

// (f) A closed square ring of side s far away looks like a point vortex dipole of moment
// m = Γ A n (A = s², n by the right-hand rule of the loop):
//   u = 1/(4π) [3(m·r̂)r̂ − m] / r³.
// The ring's centre-symmetry cancels the quadrupole term, so the relative error falls like (s/r)²
// (on the ring's axis the coefficient is 1/2: err ≈ ½(s/r)²).
// Vatistas n = 1 is left out on purpose: the core acts through the distance h from each side's
// infinite line, and the in-plane direction below lies at h = s/2 from two sides' line extensions,
// so n = 1 adds a relative (rc/h)² ≈ 4e-6 that does not fall with r (see CoreDependsOnLineDistanceOnly).
TEST(SegmentKernel, SquareRingFarFieldIsADipole) {
  const double side = 1.0;
  const Mat3 R = Eigen::AngleAxisd(0.6, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  // Counter-clockwise about local +z, so n = R ẑ.
  std::array<Vec3, 4> corners = {Vec3(-0.5, -0.5, 0), Vec3(0.5, -0.5, 0), Vec3(0.5, 0.5, 0), Vec3(-0.5, 0.5, 0)};
  for (Vec3& c : corners) c = R * (side * c);
  const Vec3 n = R * Vec3::UnitZ();
  const Vec3 m = kGamma * side * side * n;
  const std::vector<Vec3> directions = {n, -n, R * Vec3::UnitX(), R * Vec3(1, 1, 0).normalized(),
                                        R * Vec3(0.3, -0.5, 0.8).normalized(), Vec3(-0.2, 0.7, 0.4).normalized()};
  const std::vector<std::pair<SegmentKernel, double>> kernels = {
      {make_kernel(CoreModel::Singular), 0.0}, {make_kernel(CoreModel::Vatistas, 2), 1e-3},
      {make_kernel(CoreModel::Vatistas, 3), 1e-3}, {make_kernel(CoreModel::Rankine), 1e-3},
      {make_kernel(CoreModel::CutOff), 1e-3}};
  for (const auto& [k, rc] : kernels) {
    std::array<double, 2> err{};
    const std::array<double, 2> dist = {50.0 * side, 200.0 * side};
    for (size_t d = 0; d < dist.size(); ++d) {
      for (const Vec3& rhat : directions) {
        const Vec3 x = dist[d] * rhat;
        Vec3 u = Vec3::Zero();
        for (int e = 0; e < 4; ++e) u += k.velocity(x, corners[e], corners[(e + 1) % 4], kGamma, rc);
        const double r = dist[d];
        const Vec3 dipole = (3.0 * m.dot(rhat) * rhat - m) / (4 * kPi * r * r * r);
        err[d] = std::max(err[d], rel_err(u, dipole));
      }
      EXPECT_LT(err[d], 0.6 * std::pow(side / dist[d], 2)) << label(k) << " r/s=" << dist[d] / side;
    }
    // Second order: 4× the distance → 16× smaller error.
    EXPECT_NEAR(err[0] / err[1], 16.0, 0.5) << label(k) << " err(50)=" << err[0] << " err(200)=" << err[1];
  }
}

// The core is a function of the distance h from the segment's infinite line only (vortex.hpp:
// D is built from |r1×r2| = h|r0|), wherever the point lies along the line — also beyond the ends.
// So velocity(core)/velocity(singular) = c2/D = (1 + (rc/h)^(2n))^(−1/n) for Vatistas, h²/rc² inside
// a Rankine core, for any axial position.
TEST(SegmentKernel, CoreDependsOnLineDistanceOnly) {
  const Vec3 a(0, 0, 0), b(1, 0, 0);
  const double rc = 0.02;
  const SegmentKernel singular = make_kernel(CoreModel::Singular);
  for (double x0 : {-5.0, 0.0, 0.3, 1.0, 12.0}) {
    for (double h : {0.5 * rc, rc, 4 * rc}) {
      const Vec3 x(x0, h, 0);
      const double us = singular.velocity(x, a, b, kGamma, 0.0).z();
      ASSERT_GT(us, 0.0);
      for (int n : {1, 2, 3}) {
        const double expected = std::pow(1 + std::pow(rc / h, 2 * n), -1.0 / n);
        const double ratio = make_kernel(CoreModel::Vatistas, n).velocity(x, a, b, kGamma, rc).z() / us;
        EXPECT_NEAR(ratio, expected, 1e-12) << "n=" << n << " x0=" << x0 << " h/rc=" << h / rc;
      }
      const double rankine = make_kernel(CoreModel::Rankine).velocity(x, a, b, kGamma, rc).z() / us;
      EXPECT_NEAR(rankine, std::min(1.0, h * h / (rc * rc)), 1e-12) << "x0=" << x0 << " h/rc=" << h / rc;
    }
  }
}

// (g) The inline, branch-light accumulate() against a plain scalar reference written straight from
// the formula in vortex.hpp with Eigen vectors and std::pow:
//   u = Γ/(4π) (r1×r2)/D · r0·(r1/|r1| − r2/|r2|),
//   D = |r1×r2|² (singular), (|r1×r2|^(2n) + (rc|r0|)^(2n))^(1/n) (Vatistas),
//   max(|r1×r2|², (rc|r0|)²) (Rankine); cut-off: zero where h = |r1×r2|/|r0| < rc.
Vec3 reference_velocity(const SegmentKernel& k, const Vec3& x, const Vec3& a, const Vec3& b, double gamma,
                        double rc) {
  const Vec3 r1 = x - a, r2 = x - b, r0 = b - a;
  const Vec3 c = r1.cross(r2);
  const double cn = c.norm(), core = rc * r0.norm();
  double D = cn * cn;
  switch (k.model) {
    case CoreModel::Singular:
      break;
    case CoreModel::Vatistas: {
      const double n = k.vatistas_n;
      D = std::pow(std::pow(cn, 2 * n) + std::pow(core, 2 * n), 1.0 / n);
      break;
    }
    case CoreModel::Rankine:
      D = std::max(cn * cn, core * core);
      break;
    case CoreModel::CutOff:
      if (cn / r0.norm() < rc) return Vec3::Zero();
      break;
  }
  return gamma / (4 * kPi) * c / D * r0.dot(r1 / r1.norm() - r2 / r2.norm());
}

TEST(SegmentKernel, AccumulateMatchesScalarReference) {
  std::mt19937 rng(20240607);
  std::uniform_real_distribution<double> U(-1.0, 1.0), R(0.0, 0.3), G(-2.0, 2.0);
  for (const SegmentKernel& k : all_kernels()) {
    int compared = 0;
    for (int t = 0; t < 1000; ++t) {
      const Vec3 x(U(rng), U(rng), U(rng)), a(U(rng), U(rng), U(rng)), b(U(rng), U(rng), U(rng));
      const double gamma = G(rng), rc = R(rng);
      const Vec3 ref = reference_velocity(k, x, a, b, gamma, rc);
      // accumulate() adds to what is there.
      const Vec3 start(0.25, -0.5, 1.0);
      double u = start.x(), v = start.y(), w = start.z();
      k.accumulate(x.x(), x.y(), x.z(), a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), gamma, rc, u, v, w);
      const Vec3 got = Vec3(u, v, w) - start;
      if (ref.norm() == 0.0) {
        EXPECT_EQ(Vec3(u, v, w), start) << label(k) << " pair " << t;
        continue;
      }
      // Compare the kernel's own value (not the shifted sum) at 1e-12 relative.
      const Vec3 direct = k.velocity(x, a, b, gamma, rc);
      EXPECT_LT(rel_err(direct, ref), 1e-12) << label(k) << " pair " << t << " got " << direct.transpose()
                                             << " ref " << ref.transpose();
      EXPECT_LT((got - ref).norm(), 1e-12 * std::max(ref.norm(), start.norm())) << label(k) << " pair " << t;
      ++compared;
    }
    EXPECT_GT(compared, 500) << label(k);
  }
}

}  // namespace
}  // namespace fastwake
