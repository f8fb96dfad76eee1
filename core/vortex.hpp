#pragma once
// The straight vortex-segment Biot–Savart kernel with its core models. This is the one place the
// law is written down: influence-matrix assembly and load computation call SegmentKernel, and it is
// the scalar reference of the SIMD block kernel (fmm/p2p.hpp) that direct summation and the
// treecode/FMM near field use — that kernel follows segment_velocity step by step (its portable
// instance gives these bits; tests/p2p_test.cpp bounds the SIMD instances' difference).
//
// Segment a→b with circulation Γ (positive by the right-hand rule about a→b), target x:
//   r1 = x − a, r2 = x − b, r0 = b − a
//   u = Γ/(4π) · (r1×r2)/D · r0·(r1/|r1| − r2/|r2|)
// with D = |r1×r2|² for the singular law (thesis eq. 3.29). Since |r1×r2| = h·|r0| (h: distance of x
// from the segment's line), a core of radius rc is applied through D:
//   Vatistas (thesis eq. 3.30):  D = (|r1×r2|^(2n) + (rc·|r0|)^(2n))^(1/n)   (n = 2 default)
//   Rankine (solid-body core):   D = max(|r1×r2|², (rc·|r0|)²)
//   cut-off:                     u = 0 where h < rc, singular law outside.
// Points on the segment's line (h = 0, including the end points) get zero velocity.
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/types.hpp"

namespace fastwake {

enum class CoreModel { Singular, Vatistas, Rankine, CutOff };

std::string_view to_string(CoreModel m);
std::optional<CoreModel> core_model_from_string(std::string_view s);

struct SegmentKernel {
  CoreModel model = CoreModel::Vatistas;
  int vatistas_n = 2;  ///< Vatistas exponent n ≥ 1 (n = 1 is Scully's profile).

  /// Adds to (u, v, w) the velocity at (px, py, pz) of segment a→b with circulation gamma and core
  /// radius rc (rc = 0 gives the singular law for every model). Inline so that loops over SoA
  /// arrays vectorise.
  inline void accumulate(double px, double py, double pz, double ax, double ay, double az,
                         double bx, double by, double bz, double gamma, double rc, double& u,
                         double& v, double& w) const;

  Vec3 velocity(const Vec3& x, const Vec3& a, const Vec3& b, double gamma, double rc) const {
    double u = 0, v = 0, w = 0;
    accumulate(x.x(), x.y(), x.z(), a.x(), a.y(), a.z(), b.x(), b.y(), b.z(), gamma, rc, u, v, w);
    return {u, v, w};
  }
};

/// The kernel for one core model, branch-free so that loops over targets vectorise. N is the
/// Vatistas exponent when known at compile time (1 or 2), 0 to use `n`.
template <CoreModel M, int N = 0>
inline void segment_velocity(double px, double py, double pz, double ax, double ay, double az, double bx,
                             double by, double bz, double gamma, double rc, int n, double& u, double& v,
                             double& w) {
  const double r1x = px - ax, r1y = py - ay, r1z = pz - az;
  const double r2x = px - bx, r2y = py - by, r2z = pz - bz;
  const double r0x = bx - ax, r0y = by - ay, r0z = bz - az;
  const double cx = r1y * r2z - r1z * r2y;
  const double cy = r1z * r2x - r1x * r2z;
  const double cz = r1x * r2y - r1y * r2x;
  const double c2 = cx * cx + cy * cy + cz * cz;
  const double l2 = r0x * r0x + r0y * r0y + r0z * r0z;
  const double n1 = std::sqrt(r1x * r1x + r1y * r1y + r1z * r1z);
  const double n2 = std::sqrt(r2x * r2x + r2y * r2y + r2z * r2z);
  const double core2 = rc * rc * l2;  // (rc·|r0|)²
  double den = c2;
  if constexpr (M == CoreModel::Vatistas) {
    if constexpr (N == 2) {
      den = std::sqrt(c2 * c2 + core2 * core2);
    } else if constexpr (N == 1) {
      den = c2 + core2;
    } else {
      den = std::pow(std::pow(c2, n) + std::pow(core2, n), 1.0 / n);
    }
  } else if constexpr (M == CoreModel::Rankine) {
    den = c2 > core2 ? c2 : core2;
  }
  // On the segment's line: h² = c2/l2 below (1e-10·|r0|)², an end point, or a zero-length segment.
  // Bitwise (not short-circuit) so that the test is a lane mask, not a branch.
  bool zero = (c2 <= 1e-20 * l2 * l2) | (n1 == 0.0) | (n2 == 0.0);
  if constexpr (M == CoreModel::CutOff) zero = zero | (c2 < core2);
  // r0·(r1/|r1| − r2/|r2|) / D with a single division: ((r0·r1)|r2| − (r0·r2)|r1|) / (|r1||r2| D).
  const double dot = (r0x * r1x + r0y * r1y + r0z * r1z) * n2 - (r0x * r2x + r0y * r2y + r0z * r2z) * n1;
  const double f_all = gamma * (0.25 / kPi) * dot / (n1 * n2 * den);  // computed unconditionally, then masked
  const double f = zero ? 0.0 : f_all;
  u += f * cx;
  v += f * cy;
  w += f * cz;
}

inline void SegmentKernel::accumulate(double px, double py, double pz, double ax, double ay, double az,
                                      double bx, double by, double bz, double gamma, double rc, double& u,
                                      double& v, double& w) const {
  switch (model) {
    case CoreModel::Singular:
      segment_velocity<CoreModel::Singular>(px, py, pz, ax, ay, az, bx, by, bz, gamma, rc, 0, u, v, w);
      return;
    case CoreModel::Vatistas:
      if (vatistas_n == 2)
        segment_velocity<CoreModel::Vatistas, 2>(px, py, pz, ax, ay, az, bx, by, bz, gamma, rc, 2, u, v, w);
      else if (vatistas_n == 1)
        segment_velocity<CoreModel::Vatistas, 1>(px, py, pz, ax, ay, az, bx, by, bz, gamma, rc, 1, u, v, w);
      else
        segment_velocity<CoreModel::Vatistas>(px, py, pz, ax, ay, az, bx, by, bz, gamma, rc, vatistas_n, u, v, w);
      return;
    case CoreModel::Rankine:
      segment_velocity<CoreModel::Rankine>(px, py, pz, ax, ay, az, bx, by, bz, gamma, rc, 0, u, v, w);
      return;
    case CoreModel::CutOff:
      segment_velocity<CoreModel::CutOff>(px, py, pz, ax, ay, az, bx, by, bz, gamma, rc, 0, u, v, w);
      return;
  }
}

}  // namespace fastwake

namespace fastwake {

/// Lamb–Oseen vortex: v(r) = Γ/(2πr)·(1 − exp(−r²/(4νt))) has its peak swirl at r = sqrt(4αν t), with
/// α the positive root of e^α = 1 + 2α.
inline constexpr double kLambOseenAlpha = 1.2564312086261697;

/// Core radius of a vortex filament that started with radius rc0 and diffused for time t (Squire's
/// model, as in Bhagwat & Leishman, J. AHS 47(3), 2002): rc² = rc0² + 4·α·δ·ν·t, where ν is the
/// kinematic viscosity and δ ≥ 1 the eddy-viscosity factor (δ = 1: laminar diffusion; tip vortices of
/// rotors: δ ≈ 1 + a1·Γ/ν, a1 ≈ 6.5e-5). `growth` = 4·α·δ·ν is the rate of change of rc² (length²/time).
inline double diffused_core_radius(double rc0, double growth, double t) {
  return std::sqrt(rc0 * rc0 + growth * t);
}
inline double core_growth_rate(double nu, double delta) { return 4.0 * kLambOseenAlpha * delta * nu; }

/// Straight segments in structure-of-arrays layout, the evaluators' input: end points a and b,
/// net circulation gamma (one entry per physical segment) and core radius rc.
struct Segments {
  std::vector<double> ax, ay, az, bx, by, bz, gamma, rc;

  size_t size() const { return gamma.size(); }
  void resize(size_t n) {
    for (auto* v : {&ax, &ay, &az, &bx, &by, &bz, &gamma, &rc}) v->resize(n);
  }
  void set(size_t i, const Vec3& a, const Vec3& b, double g, double r) {
    ax[i] = a.x(); ay[i] = a.y(); az[i] = a.z();
    bx[i] = b.x(); by[i] = b.y(); bz[i] = b.z();
    gamma[i] = g; rc[i] = r;
  }
};

}  // namespace fastwake
