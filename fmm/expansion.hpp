#pragma once
// Cartesian Taylor multipole expansion of the vector potential of straight vortex segments.
//
// A segment a→b with circulation Γ is a line of vector charge Γ·(b − a) ds, s ∈ [0, 1]; its vector
// potential is A(x) = Γ/(4π) (b − a) ∫₀¹ ds / |x − y(s)|, y(s) = a + s (b − a), and its velocity is
// u = ∇ × A (the singular Biot–Savart law). About a centre c, with f(r) = 1/|r| and r = x − c,
//   A(x) = (1/4π) Σ_{|k|≤p} (−1)^{|k|} ∂^k f(r) · M_k,
//   M_k  = Σ_segments Γ (b − a) ∫₀¹ (y(s) − c)^k / k! ds          (P2M; vector moments)
//   u(x) = (1/4π) Σ_{|k|≤p} (−1)^{|k|} ∇∂^k f(r) × M_k,
// k a multi-index (k! = kx! ky! kz!, d^k = dx^kx dy^ky dz^kz). The moment integrand is a polynomial
// of degree |k| ≤ p in s, so Gauss–Legendre with ⌈(p + 1)/2⌉ points gives M_k exactly (to rounding).
// Derivatives of f up to order p + 1 come from the recurrence for the Taylor coefficients
// b_k = ∂^k f / k! (Duan & Krasny 2001; Lindsay & Krasny 2001):
//   |k| |r|² b_k + (2|k| − 1) Σ_i r_i b_{k−e_i} + (|k| − 1) Σ_i b_{k−2e_i} = 0,   b_0 = 1/|r|.
// The far field converges for |r| > cell radius, with error ~ (radius/|r|)^(p+1).
//
// For evaluation the moments are folded once per cell into the "curl form" Q (3 numbers per
// derivative multi-index m, |m| ≤ p + 1): u(x) = Σ_m b_m(r) Q_m, so evaluating a cell at a target
// costs one recurrence step and three multiply-adds per term. Since 1/|r| is harmonic, b_m with
// m_z ≥ 2 is a combination of b's of the same degree with smaller m_z (fold_harmonic), so Q is
// folded onto the (p + 2)² multi-indices with m_z ≤ 1 and only those are stored, evaluated (the
// M2P's recurrence closes on them) and used by M2L: 144 terms instead of 364 at p = 10. M2M (shift
// of the moments from a child centre to its parent's) is exact:
// M'_k = Σ_{l≤k} M_l (c_child − c_parent)^{k−l} / (k − l)!.
//
// FMM (local expansions of the velocity about a target-cell centre z): with R = z − c and
// D_n = ∂^n f(R) = n! b_n(R), the velocity near z is the polynomial u(z + ρ) = Σ_{|j|≤p} U_j ρ^j,
//   U_j = (1/j!) Σ_{1≤|m|≤p+1−|j|} D_{m+j}(R) Q_m / m!                     (M2L),
// the Taylor series of Σ_m b_m(x − c) Q_m truncated at total degree |m| + |j| ≤ p + 1, so that U_0 is
// exactly the treecode's value at z. The polynomial is harmonic (Σ_i ∂²_i D = 0 holds term by term),
// so M2L sums only the U_j with j_z ≤ 1 and builds the others from Σ_i (k_i + 2)(k_i + 1) U_{k+2e_i}
// = 0. L2L re-centres the polynomial exactly (three one-axis binomial shifts, as M2M); L2P evaluates
// it. M2L runs SIMD over up to kTargetBlock source cells at once.
//
// Layouts: moments M: term_count(p) × 3 doubles, [term][component]; local expansion U:
// term_count(p) × 3, [term][component]; multi-indices in graded order (|k| = 0, 1, 2, …; within a
// degree kx descending, then ky descending), index given by term_index(). Curl form Q (folded):
// harmonic_term_count(p + 1) × 3, [term][component], the multi-indices with m_z ≤ 1 in the same
// order, index given by harmonic_term_index().
#include <vector>

#include "core/types.hpp"
#include "fmm/p2p.hpp"

namespace fastwake {

/// Number of multi-indices k with |k| ≤ order.
inline constexpr int term_count(int order) { return order < 0 ? 0 : (order + 1) * (order + 2) * (order + 3) / 6; }

/// Number of multi-indices k with |k| ≤ order and k_z ≤ 1 (2n + 1 of each degree n): the terms of
/// the folded curl form, which the M2P evaluates (SegmentExpansion::fold_harmonic).
inline constexpr int harmonic_term_count(int order) { return order < 0 ? 0 : (order + 1) * (order + 1); }

/// Position of multi-index (kx, ky, kz), kz ≤ 1, among those with kz ≤ 1 in graded order: degree n
/// starts at n², and its row r = ky + kz holds (n − r, r, 0) and, for r ≥ 1, (n − r, r − 1, 1).
inline constexpr int harmonic_term_index(int kx, int ky, int kz) {
  const int n = kx + ky + kz, r = ky + kz;
  return r == 0 ? n * n : n * n + 2 * r - 1 + kz;
}

/// Number of (local term j, curl-form term m) pairs of one M2L at order p: |j| ≤ p, j_z ≤ 1 (the
/// other local terms follow from the harmonic relation), 1 ≤ |m| ≤ p + 1 − |j|, m_z ≤ 1 (the
/// folded curl form's other terms are zero).
inline constexpr long m2l_pair_count(int order) {
  long n = 0;
  for (int d = 0; d <= order; ++d) n += static_cast<long>(2 * d + 1) * (harmonic_term_count(order + 1 - d) - 1);
  return n;
}

/// Position of multi-index (kx, ky, kz) in graded order.
inline constexpr int term_index(int kx, int ky, int kz) {
  const int n = kx + ky + kz, a = ky + kz;
  return n * (n + 1) * (n + 2) / 6 + a * (a + 1) / 2 + kz;
}

/// Nodes on [0, 1] and weights (summing to 1) of the n-point Gauss–Legendre rule.
void gauss_legendre(int n, std::vector<double>& nodes, std::vector<double>& weights);

class SegmentExpansion {
 public:
  static constexpr int kMaxOrder = 40;
  /// Expansion order 0 ≤ p ≤ kMaxOrder (moments up to |k| = p, derivatives up to p + 1).
  explicit SegmentExpansion(int order);

  int order() const { return p_; }
  int moment_terms() const { return term_count(p_); }
  int derivative_terms() const { return term_count(p_ + 1); }
  /// Doubles per cell for the moments and for the curl form.
  int moment_size() const { return 3 * moment_terms(); }
  int curl_size() const { return 3 * harmonic_term_count(p_ + 1); }
  /// Doubles of scratch for p2m / m2m / curl_form and for evaluate ((p + 2)(p + 7) + 4 entries of
  /// kTargetBlock doubles: the harmonic subset with its zero padding, and lanes − 1 to spare for
  /// aligning the entries to cache lines).
  int moment_scratch_size() const;
  int evaluate_scratch_size() const;

  /// Adds to M the moments about `centre` of the segments of `src` (P2M).
  void p2m(const SegmentRange& src, const Vec3& centre, double* M, double* scratch) const;
  /// Adds to `parent` (about parent_centre) the moments `child` (about child_centre), shifted (M2M).
  void m2m(const double* child, const Vec3& child_centre, const Vec3& parent_centre, double* parent,
           double* scratch) const;
  /// Writes the folded curl form Q (curl_size() doubles) of the moments M (includes the 1/(4π));
  /// scratch of moment_scratch_size().
  void curl_form(const double* M, double* Q, double* scratch) const;
  /// Folds a curl form over every multi-index (3 · derivative_terms() doubles, graded order) onto
  /// those with m_z ≤ 1 through the harmonic relation of 1/|r|, leaving Σ_m b_m(r) Q_m (and every
  /// degree's share of it) unchanged and the m_z ≥ 2 entries zero.
  void fold_harmonic(double* Q) const;
  /// Adds to u, v, w[0..kTargetBlock) the far-field velocity of curl form Q about `centre` at the
  /// block's targets, from the terms of the expansion up to `order` (≤ p; the moments' degree; a
  /// well-separated cell needs fewer, see truncated_order()). Allocation-free; scratch of
  /// evaluate_scratch_size().
  void evaluate(const double* Q, const Vec3& centre, const double* tx, const double* ty, const double* tz,
                double* scratch, double* u, double* v, double* w, int order = 1 << 20) const;

  /// FMM: doubles per local expansion, and of scratch for m2l / l2l / l2p.
  int local_terms() const { return term_count(p_); }
  int local_size() const { return 3 * local_terms(); }
  int local_scratch_size() const {
    return (derivative_terms() + 1 + 3 * harmonic_term_count(p_ + 1)) * kTargetBlock + local_size();
  }
  /// Adds to U (about z) the local expansion of the `count` ≤ kTargetBlock curl forms Q[i] about
  /// centres[i] (M2L). Allocation-free; scratch of local_scratch_size().
  void m2l(int count, const double* const* Q, const Vec3* centres, const Vec3& z, double* U, double* scratch) const;
  /// Adds to `child` (about child_centre) the local expansion `parent` (about parent_centre), shifted (L2L).
  void l2l(const double* parent, const Vec3& parent_centre, const Vec3& child_centre, double* child,
           double* scratch) const;
  /// Adds to u, v, w[0..kTargetBlock) the local expansion U about z at the block's targets (L2P).
  void l2p(const double* U, const Vec3& z, const double* tx, const double* ty, const double* tz, double* scratch,
           double* u, double* v, double* w) const;
  /// Convenience for tests (allocates): the velocity at x of local expansion U about z.
  Vec3 local_velocity(const double* U, const Vec3& z, const Vec3& x) const;

  /// Convenience for tests (allocates): the far-field velocity of moments M about centre at x.
  Vec3 velocity(const double* M, const Vec3& centre, const Vec3& x) const;
  /// Convenience for tests (allocates): Taylor coefficients b_k = ∂^k(1/|r|)/k!, |k| ≤ p + 1, by the
  /// general recurrence over every multi-index (the one M2L uses), not by the M2P's.
  std::vector<double> taylor_coefficients(const Vec3& r) const;

 private:
  // Segments per P2M batch (scratch size). bench/operator_benchmark BM_P2M on the Zen 5: 16 against
  // 8 / 32 / 64 segments: P2M/10 29.7 against 42.4 / 33.1 / 35.7 µs, P2M/14 83 against 100 / 215 /
  // 355 µs (the power rows of 32 segments at p = 10 no longer fit the 48 KiB L1).
  static constexpr int kP2MChunk = 16;
  /// Adds to `out` the term_count(p) vector coefficients `in` shifted by t (M2M: local = false;
  /// L2L: local = true). Scratch of 6·term_count(p) + 3(p + 1).
  void shift_axes(const double* in, const Vec3& t, bool local, double* out, double* scratch) const;

  int p_;
  std::vector<double> gl_nodes_, gl_weights_;
  // Per multi-index of the derivative set (|k| ≤ p + 1):
  std::vector<int> kx_, ky_, kz_;
  // Six row offsets (in doubles: term index × kTargetBlock) per multi-index, of k − e_x, k − e_y,
  // k − e_z, k − 2e_x, k − 2e_y, k − 2e_z (absent: the zero sentinel row, derivative_terms()).
  std::vector<int> down_;
  std::vector<double> ca_, cb_;           // recurrence weights −(2n−1)/n, −(n−1)/n
  std::vector<double> factorial_;         // 0! … (p + 1)!
  std::vector<double> inv_int_;           // 1/k, k = 1 … p + 1 (index 0 unused)
  std::vector<double> index_factorial_, inv_index_factorial_;  // k! = kx! ky! kz! per multi-index, 1/k!
  std::vector<int> harmonic_graded_;      // graded index of each folded curl-form term
  // M2L pairs grouped by local term j = m2l_j_[g] (the j with j_z ≤ 1): m2l_begin_[g] …
  // m2l_begin_[g + 1] index m2l_m_ (the folded curl-form term m, harmonic_term_index) and m2l_n_
  // (the derivative term m + j, term_index).
  std::vector<int> m2l_j_, m2l_begin_, m2l_m_, m2l_n_;
  // The harmonic relation b_m = ca·b_a + cb·b_b (a = m − 2e_z + 2e_x, b = m − 2e_z + 2e_y) for every
  // m with m_z ≥ 2, |m| ≤ p + 1, in increasing m_z; relation_kz_begin_[z] … [z + 1] spans m_z = z.
  // The same coefficients fold a curl form (Q_a += ca·Q_m, from the highest m_z down) and rebuild a
  // local expansion (U_m = ca·U_a + cb·U_b, from the lowest up).
  struct HarmonicRelation {
    int m, a, b;
    double ca, cb;
  };
  std::vector<HarmonicRelation> harmonic_relation_;
  std::vector<int> relation_kz_begin_;
};

}  // namespace fastwake
