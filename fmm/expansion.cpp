#include "fmm/expansion.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

namespace fastwake {

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define FASTWAKE_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#define FASTWAKE_ALWAYS_INLINE inline __attribute__((always_inline))
#define FASTWAKE_LAMBDA_INLINE __attribute__((always_inline))
#else
#define FASTWAKE_CLONES
#define FASTWAKE_ALWAYS_INLINE inline
#define FASTWAKE_LAMBDA_INLINE
#endif

void gauss_legendre(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  if (n < 1) throw std::invalid_argument("gauss_legendre: n must be at least 1");
  nodes.assign(static_cast<size_t>(n), 0.0);
  weights.assign(static_cast<size_t>(n), 0.0);
  // P_n(x) and P_n'(x) by the three-term recurrence.
  auto legendre = [n](double x, double& p, double& dp) {
    double p0 = 1, p1 = x;
    for (int k = 2; k <= n; ++k) {
      const double pk = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
      p0 = p1;
      p1 = pk;
    }
    if (n == 1) p0 = 1;
    p = p1;
    dp = n * (x * p1 - p0) / (x * x - 1);
  };
  for (int i = 0; i < n; ++i) {
    // Newton on P_n from the Chebyshev-like initial guess; nodes on [−1, 1] then mapped to [0, 1].
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double p = 0, dp = 1;
    for (int it = 0; it < 100; ++it) {
      legendre(x, p, dp);
      const double dx = p / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    legendre(x, p, dp);
    nodes[static_cast<size_t>(i)] = 0.5 * (1 - x);
    weights[static_cast<size_t>(i)] = 1.0 / ((1 - x * x) * dp * dp);  // 2/((1−x²)P'²) on [−1,1], halved
  }
}

SegmentExpansion::SegmentExpansion(int order) : p_(order) {
  if (order < 0 || order > kMaxOrder)
    throw std::invalid_argument("SegmentExpansion: order must be in 0 … " + std::to_string(kMaxOrder));
  gauss_legendre((p_ + 2) / 2, gl_nodes_, gl_weights_);
  const int nd = derivative_terms();
  kx_.resize(static_cast<size_t>(nd));
  ky_ = kz_ = kx_;
  down_.assign(6 * static_cast<size_t>(nd), nd * kTargetBlock);
  ca_.assign(static_cast<size_t>(nd), 0.0);
  cb_ = ca_;
  for (int n = 0; n <= p_ + 1; ++n)
    for (int x = n; x >= 0; --x)
      for (int y = n - x; y >= 0; --y) {
        const int z = n - x - y;
        const auto i = static_cast<size_t>(term_index(x, y, z));
        kx_[i] = x;
        ky_[i] = y;
        kz_[i] = z;
        const int k[3] = {x, y, z};
        for (int d = 0; d < 3; ++d) {
          int km[3] = {x, y, z};
          if (k[d] >= 1) {
            km[d] -= 1;
            down_[6 * i + static_cast<size_t>(d)] = term_index(km[0], km[1], km[2]) * kTargetBlock;
          }
          if (k[d] >= 2) {
            km[d] -= 1;
            down_[6 * i + 3 + static_cast<size_t>(d)] = term_index(km[0], km[1], km[2]) * kTargetBlock;
          }
        }
        if (n > 0) {
          ca_[i] = -(2.0 * n - 1) / n;
          cb_[i] = -(n - 1.0) / n;
        }
      }
  inv_int_.assign(static_cast<size_t>(p_ + 2), 0.0);
  for (int i = 1; i <= p_ + 1; ++i) inv_int_[static_cast<size_t>(i)] = 1.0 / i;
  factorial_.assign(static_cast<size_t>(p_ + 2), 1.0);
  for (int i = 1; i <= p_ + 1; ++i) factorial_[static_cast<size_t>(i)] = factorial_[static_cast<size_t>(i - 1)] * i;
  index_factorial_.resize(static_cast<size_t>(nd));
  for (size_t i = 0; i < index_factorial_.size(); ++i)
    index_factorial_[i] = factorial_[static_cast<size_t>(kx_[i])] * factorial_[static_cast<size_t>(ky_[i])] *
                          factorial_[static_cast<size_t>(kz_[i])];
  inv_index_factorial_.resize(index_factorial_.size());
  for (size_t i = 0; i < index_factorial_.size(); ++i) inv_index_factorial_[i] = 1.0 / index_factorial_[i];
  // The harmonic relation for every multi-index with kz ≥ 2 (|k| ≤ p + 1), in increasing kz and in
  // graded order within a kz: the fold of the curl form reads it backwards by kz, the M2L's
  // rebuild of its local terms forwards.
  for (int m = 0; m < nd; ++m) {
    const auto mu = static_cast<size_t>(m);
    if (kz_[mu] < 2) continue;
    harmonic_relation_.push_back({m, term_index(kx_[mu] + 2, ky_[mu], kz_[mu] - 2),
                                  term_index(kx_[mu], ky_[mu] + 2, kz_[mu] - 2),
                                  -(kx_[mu] + 2.0) * (kx_[mu] + 1) / (kz_[mu] * (kz_[mu] - 1.0)),
                                  -(ky_[mu] + 2.0) * (ky_[mu] + 1) / (kz_[mu] * (kz_[mu] - 1.0))});
  }
  std::stable_sort(harmonic_relation_.begin(), harmonic_relation_.end(),
                   [this](const HarmonicRelation& a, const HarmonicRelation& b) {
                     return kz_[static_cast<size_t>(a.m)] < kz_[static_cast<size_t>(b.m)];
                   });
  relation_kz_begin_.assign(static_cast<size_t>(p_ + 3), 0);  // entries with kz = z: [begin[z], begin[z + 1])
  for (size_t i = 0; i < harmonic_relation_.size(); ++i)
    relation_kz_begin_[static_cast<size_t>(kz_[static_cast<size_t>(harmonic_relation_[i].m)]) + 1] =
        static_cast<int>(i) + 1;
  for (size_t z = 1; z < relation_kz_begin_.size(); ++z)
    relation_kz_begin_[z] = std::max(relation_kz_begin_[z], relation_kz_begin_[z - 1]);
  // M2L pairs (j, m) with |j| ≤ p, j_z ≤ 1, 1 ≤ |m| ≤ p + 1 − |j|, m_z ≤ 1 (the folded curl form),
  // grouped by j; the local terms with j_z ≥ 2 follow from the harmonic relation.
  m2l_begin_.assign(1, 0);
  for (int j = 0; j < local_terms(); ++j) {
    const auto ju = static_cast<size_t>(j);
    if (kz_[ju] >= 2) continue;
    m2l_j_.push_back(j);
    for (int m = 1; m < nd; ++m) {
      const auto mu = static_cast<size_t>(m);
      if (kz_[mu] >= 2 || kx_[ju] + ky_[ju] + kz_[ju] + kx_[mu] + ky_[mu] + kz_[mu] > p_ + 1) continue;
      m2l_m_.push_back(harmonic_term_index(kx_[mu], ky_[mu], kz_[mu]));
      m2l_n_.push_back(term_index(kx_[ju] + kx_[mu], ky_[ju] + ky_[mu], kz_[ju] + kz_[mu]));
    }
    m2l_begin_.push_back(static_cast<int>(m2l_m_.size()));
  }
  harmonic_graded_.resize(static_cast<size_t>(harmonic_term_count(p_ + 1)));
  for (int m = 0; m < nd; ++m)
    if (kz_[static_cast<size_t>(m)] <= 1)
      harmonic_graded_[static_cast<size_t>(
          harmonic_term_index(kx_[static_cast<size_t>(m)], ky_[static_cast<size_t>(m)], kz_[static_cast<size_t>(m)]))] = m;
}

namespace {

// Σ over points of g·X[kx]·Y[ky]·Z[kz] for every term: the P2M inner product, SIMD over points.
// pw holds X, Y, Z: (p + 1) rows of `stride` points each, then g: 3 rows; h: 3 rows of scratch.
// Per (kx, ky) the rows h = X[kx]·Y[ky]·g are made once and serve every kz. npt is a multiple of
// kP2MLanes (the caller pads with zero weights), and each sum runs in kP2MLanes partial sums (two
// vectors per component), so the three sums' dependency chains do not bound the loop.
constexpr int kP2MLanes = 16;
FASTWAKE_CLONES void p2m_points(int p, int npt, int stride, const double* pw, double* h, double* M) {
  const double* X = pw;
  const double* Y = pw + (p + 1) * stride;
  const double* Z = pw + 2 * (p + 1) * stride;
  const double* gx = pw + 3 * (p + 1) * stride;
  const double* gy = gx + stride;
  const double* gz = gy + stride;
  double* hx = h;
  double* hy = h + stride;
  double* hz = h + 2 * stride;
  for (int kx = 0; kx <= p; ++kx)
    for (int ky = 0; ky <= p - kx; ++ky) {
      const double* x = X + kx * stride;
      const double* y = Y + ky * stride;
#pragma omp simd
      for (int q = 0; q < npt; ++q) {
        const double xy = x[q] * y[q];
        hx[q] = xy * gx[q];
        hy[q] = xy * gy[q];
        hz[q] = xy * gz[q];
      }
      for (int kz = 0; kz <= p - kx - ky; ++kz) {
        const double* z = Z + kz * stride;
        alignas(64) double ax[kP2MLanes] = {}, ay[kP2MLanes] = {}, az[kP2MLanes] = {};
        for (int q0 = 0; q0 < npt; q0 += kP2MLanes) {
#pragma omp simd
          for (int t = 0; t < kP2MLanes; ++t) {
            ax[t] += hx[q0 + t] * z[q0 + t];
            ay[t] += hy[q0 + t] * z[q0 + t];
            az[t] += hz[q0 + t] * z[q0 + t];
          }
        }
        double sx = 0, sy = 0, sz = 0;
        for (int t = 0; t < kP2MLanes; ++t) {
          sx += ax[t];
          sy += ay[t];
          sz += az[t];
        }
        double* m = M + 3 * term_index(kx, ky, kz);
        m[0] += sx;
        m[1] += sy;
        m[2] += sz;
      }
    }
}

}  // namespace

int SegmentExpansion::moment_scratch_size() const {
  const int npt = kP2MChunk * static_cast<int>(gl_nodes_.size());
  return std::max({(3 * (p_ + 1) + 6) * npt, 2 * moment_size() + 3 * (p_ + 1), 3 * derivative_terms()});
}

void SegmentExpansion::p2m(const SegmentRange& s, const Vec3& c, double* M, double* pw) const {
  const int nq = static_cast<int>(gl_nodes_.size()), stride = kP2MChunk * nq, n1 = p_ + 1;
  double* X = pw;
  double* Y = pw + n1 * stride;
  double* Z = pw + 2 * n1 * stride;
  double* gx = pw + 3 * n1 * stride;
  double* gy = gx + stride;
  double* gz = gy + stride;
  for (long j0 = 0; j0 < s.count; j0 += kP2MChunk) {
    const long j1 = std::min<long>(s.count, j0 + kP2MChunk);
    int npt = 0;
    for (long j = j0; j < j1; ++j) {
      const Vec3 a(s.ax[j], s.ay[j], s.az[j]);
      const Vec3 l = Vec3(s.bx[j], s.by[j], s.bz[j]) - a;
      for (int q = 0; q < nq; ++q, ++npt) {
        const Vec3 d = a + gl_nodes_[static_cast<size_t>(q)] * l - c;
        const Vec3 g = (s.gamma[j] * gl_weights_[static_cast<size_t>(q)]) * l;
        gx[npt] = g.x();
        gy[npt] = g.y();
        gz[npt] = g.z();
        X[npt] = Y[npt] = Z[npt] = 1;
        for (int k = 1; k <= p_; ++k) {  // d^k / k!, by the reciprocals (divisions took a quarter of P2M/10)
          const double ik = inv_int_[static_cast<size_t>(k)];
          X[k * stride + npt] = X[(k - 1) * stride + npt] * (d.x() * ik);
          Y[k * stride + npt] = Y[(k - 1) * stride + npt] * (d.y() * ik);
          Z[k * stride + npt] = Z[(k - 1) * stride + npt] * (d.z() * ik);
        }
      }
    }
    for (; npt % kP2MLanes != 0; ++npt) {  // padding: zero weight, finite powers
      gx[npt] = gy[npt] = gz[npt] = 0;
      for (int k = 0; k <= p_; ++k) X[k * stride + npt] = Y[k * stride + npt] = Z[k * stride + npt] = 0;
    }
    p2m_points(p_, npt, stride, pw, gz + stride, M);
  }
}

// M2M and L2L both factorise into three one-dimensional binomial shifts by t (x, then y, then z),
// each closed within |k| ≤ p: O(p⁴) instead of O(p⁶), exact. Moments gather from lower indices,
//   M'_k = Σ_{j ≤ k_a} M_{k − j e_a} · t_a^j / j!,
// local expansions (polynomials re-centred) from higher ones,
//   U'_j = Σ_{s ≥ 0} U_{j + s e_a} · (j_a + s)! / j_a! · t_a^s / s!.
void SegmentExpansion::shift_axes(const double* in, const Vec3& t, bool local, double* out, double* scratch) const {
  const int n = term_count(p_), n1 = p_ + 1;
  double* A = scratch;
  double* B = scratch + 3 * n;
  double* pw = scratch + 6 * n;  // t_a^j / j!, 3 rows of p + 1
  for (int a = 0; a < 3; ++a) {
    pw[a * n1] = 1;
    for (int j = 1; j <= p_; ++j) pw[a * n1 + j] = pw[a * n1 + j - 1] * t[a] / j;
  }
  const double* src = in;
  for (int a = 0; a < 3; ++a) {
    double* dst = a == 1 ? A : B;  // in → B → A → B
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<size_t>(i);
      int l[3] = {kx_[k], ky_[k], kz_[k]};
      const int ka = l[a], terms = local ? p_ - (l[0] + l[1] + l[2]) : ka;
      double sx = 0, sy = 0, sz = 0;
      for (int j = 0; j <= terms; ++j) {
        l[a] = local ? ka + j : ka - j;
        const int li = term_index(l[0], l[1], l[2]);
        const double f = local ? pw[a * n1 + j] * factorial_[static_cast<size_t>(ka + j)] / factorial_[static_cast<size_t>(ka)]
                               : pw[a * n1 + j];
        sx += src[3 * li + 0] * f;
        sy += src[3 * li + 1] * f;
        sz += src[3 * li + 2] * f;
      }
      dst[3 * i + 0] = sx;
      dst[3 * i + 1] = sy;
      dst[3 * i + 2] = sz;
    }
    src = dst;
  }
  for (int i = 0; i < 3 * n; ++i) out[i] += B[i];
}

void SegmentExpansion::m2m(const double* child, const Vec3& cc, const Vec3& pc, double* parent, double* scratch) const {
  shift_axes(child, cc - pc, false, parent, scratch);
}

void SegmentExpansion::curl_form(const double* M, double* Qc, double* scratch) const {
  const int nm = moment_terms();
  double* Q = scratch;  // over every multi-index, graded order
  for (int i = 0; i < 3 * derivative_terms(); ++i) Q[i] = 0;
  for (int i = 0; i < nm; ++i) {
    const auto k = static_cast<size_t>(i);
    const int x = kx_[k], y = ky_[k], z = kz_[k];
    const double sign = ((x + y + z) % 2 == 0 ? 1.0 : -1.0) * (0.25 / kPi);
    const double fx = factorial_[static_cast<size_t>(x)], fy = factorial_[static_cast<size_t>(y)],
                 fz = factorial_[static_cast<size_t>(z)];
    const double mx = M[3 * i + 0], my = M[3 * i + 1], mz = M[3 * i + 2];
    // j = x: (k+e_x)! = (x+1)! y! z!; e_x × M = (0, −Mz, My)
    {
      const double s = sign * factorial_[static_cast<size_t>(x + 1)] * fy * fz;
      double* q = Q + 3 * term_index(x + 1, y, z);
      q[1] -= s * mz;
      q[2] += s * my;
    }
    {  // j = y: e_y × M = (Mz, 0, −Mx)
      const double s = sign * fx * factorial_[static_cast<size_t>(y + 1)] * fz;
      double* q = Q + 3 * term_index(x, y + 1, z);
      q[0] += s * mz;
      q[2] -= s * mx;
    }
    {  // j = z: e_z × M = (−My, Mx, 0)
      const double s = sign * fx * fy * factorial_[static_cast<size_t>(z + 1)];
      double* q = Q + 3 * term_index(x, y, z + 1);
      q[0] -= s * my;
      q[1] += s * mx;
    }
  }
  fold_harmonic(Q);
  for (size_t h = 0; h < harmonic_graded_.size(); ++h)
    for (size_t c = 0; c < 3; ++c) Qc[3 * h + c] = Q[3 * static_cast<size_t>(harmonic_graded_[h]) + c];
}

void SegmentExpansion::fold_harmonic(double* Q) const {
  // b_m for m_z ≥ 2 through the harmonic relation of 1/|r| (Σ_i ∂²_i ∂^k (1/|r|) = 0, k = m − 2e_z):
  //   b_m = −[(m_x + 2)(m_x + 1) b_{m−2e_z+2e_x} + (m_y + 2)(m_y + 1) b_{m−2e_z+2e_y}] / (m_z (m_z − 1)),
  // so Q_m moves onto those two terms of the same degree. From the highest m_z down, every Q_m with
  // m_z ≥ 2 ends on m_z ∈ {0, 1}. Exact for any sum Σ_m Q_m ∂^m g with g harmonic: the M2P
  // (g = 1/|r|) and the M2L (g = ∂^j (1/|r|)), and to every truncated degree (a degree maps onto
  // itself).
  for (int z = p_ + 1; z >= 2; --z)
    for (int i = relation_kz_begin_[static_cast<size_t>(z)]; i < relation_kz_begin_[static_cast<size_t>(z) + 1]; ++i) {
      const HarmonicRelation& r = harmonic_relation_[static_cast<size_t>(i)];
      double* q = Q + 3 * r.m;
      double* qa = Q + 3 * r.a;
      double* qb = Q + 3 * r.b;
      for (int c = 0; c < 3; ++c) {
        qa[c] += r.ca * q[c];
        qb[c] += r.cb * q[c];
        q[c] = 0;
      }
    }
}

namespace {

// The Taylor coefficients b_m(r), |m| < nd, for one r per lane (rows of kTargetBlock in b, plus the
// zero sentinel row nd), SIMD over the lanes: the recurrence of the file comment, over every
// multi-index (the M2L needs them all: D_{m+j} for any j).
// `sentinel` is the row the down offsets point to for absent indices (derivative_terms()); nd may
// be smaller (the graded order keeps lower degrees first).
// The lanes' r and 1/r² are copied to locals, which the stores to b cannot alias, so they stay in
// registers through the recurrence; the offsets come pre-scaled, six per term from one table.
FASTWAKE_CLONES void taylor_lanes(int nd, int sentinel, const int* down, const double* ca_, const double* cb_,
                                  const double* rx_, const double* ry_, const double* rz_, double* b) {
  constexpr int L = kTargetBlock;
  alignas(64) double rx[L], ry[L], rz[L], inv_r2[L];
  for (int t = 0; t < L; ++t) {
    rx[t] = rx_[t];
    ry[t] = ry_[t];
    rz[t] = rz_[t];
    inv_r2[t] = 1.0 / (rx[t] * rx[t] + ry[t] * ry[t] + rz[t] * rz[t]);
    b[t] = std::sqrt(inv_r2[t]);
    b[sentinel * L + t] = 0;  // the sentinel row for absent k − e_i, k − 2e_i
  }
  for (int m = 1; m < nd; ++m) {
    const int* o = down + 6 * m;
    const double* b1x = b + o[0];
    const double* b1y = b + o[1];
    const double* b1z = b + o[2];
    const double* b2x = b + o[3];
    const double* b2y = b + o[4];
    const double* b2z = b + o[5];
    double* bm = b + m * L;
    const double ca = ca_[m], cb = cb_[m];
#pragma omp simd
    for (int t = 0; t < L; ++t)
      bm[t] = (ca * (rx[t] * b1x[t] + ry[t] * b1y[t] + rz[t] * b1z[t]) + cb * (b2x[t] + b2y[t] + b2z[t])) * inv_r2[t];
  }
}

// The M2P on the harmonic subset (evaluate, up to derivative degree kMaxDegree). The curl form is
// folded onto the multi-indices with kz ≤ 1 (curl_form), so the M2P needs b_k for those only: 2n + 1
// per degree n instead of (n + 1)(n + 2)/2, (p + 2)² in all against term_count(p + 1) (144 against
// 364 at p = 10). The recurrence closes on that subset: for kz ≤ 1, k − e_z has kz = 0 and
// k − 2e_z does not exist, so no coefficient with kz ≥ 2 is ever needed.
// Within degree n take the rows r = n − kx = 0 … n, each with j = kz = 0, 1 (row 0 has no j = 1;
// its slot holds a zero). Then the five terms a coefficient needs sit at fixed offsets from it:
//   k − e_x at (n − 1, r, j),  k − e_y at (n − 1, r − 1, j),  k − e_z at (n − 1, r − 1, 0) (j = 1),
//   k − 2e_x at (n − 2, r, j), k − 2e_y at (n − 2, r − 2, j).
// The scratch keeps every degree block followed by four zero entries (rows n + 1 and n + 2), and
// four before degree 0, so absent multi-indices (kx < 1 or < 2: rows past the block; ky < 1 or < 2:
// rows before it) read zeros. With n a compile-time constant the compiler unrolls a degree (no
// index tables, the weights −(2n−1)/n and −(n−1)/n as constants, 1/|r|² folded into them once per
// degree): a coefficient costs four or five vector operations plus three for u += b_m Q_m.
// Layout, in entries of kTargetBlock doubles: four zero entries, then per degree n its 2(n + 1)
// entries (row r, slot j at 2r + j) and four zero entries.
namespace harmonic {

constexpr int L = kTargetBlock;
constexpr int kMaxDegree = SegmentExpansion::kMaxOrder + 1;
constexpr int kUnrolled = 17;   // degrees unrolled completely (p ≤ 16: down to ≈ 1e-9 at the default
                                // θ); above, each degree's rows in a loop
constexpr int kLead = 4;
constexpr int start(int n) { return kLead + n * n + 5 * n; }
constexpr int entries(int max_degree) { return start(max_degree + 1); }

// Degree n ≥ 2 of the coefficients, and u += b_m Q_m for its m; kRolled: its rows in a loop. The
// restrict qualifiers tell the compiler what holds here: the entries written are not read through
// Q (without them the earlier, full-set instance ran 15–25 % slower at M2P/7 and 9).
template <int n, bool kRolled>
FASTWAKE_ALWAYS_INLINE void degree(double* __restrict b, const double* rx, const double* ry, const double* rz,
                                   const double* inv_r2, const double* __restrict Q, double* uu, double* vv,
                                   double* ww) {
  constexpr double ca = -(2.0 * n - 1) / n, cb = -(n - 1.0) / n;
  const double* B1 = b + start(n - 1) * L;
  const double* B2 = b + start(n - 2) * L;
  double* Bn = b + start(n) * L;
  alignas(64) double ax[L], ay[L], az[L], bb[L];
  for (int t = 0; t < L; ++t) {
    const double a = ca * inv_r2[t];
    ax[t] = a * rx[t];
    ay[t] = a * ry[t];
    az[t] = a * rz[t];
    bb[t] = cb * inv_r2[t];
  }
  const double* qn = Q + 3 * harmonic_term_index(n, 0, 0);
  // Row r's coefficient j (the folded Q's row r ≥ 1 holds j = 0, 1 at 2r − 1 + j, row 0 its j = 0).
  auto coefficient = [&](int r, auto j_constant) FASTWAKE_LAMBDA_INLINE {
    constexpr int j = decltype(j_constant)::value;
    const double* x1 = B1 + (2 * r + j) * L;  // (n − 1, r, j)
    const double* y1 = x1 - 2 * L;            // (n − 1, r − 1, j)
    const double* z1 = B1 + (2 * r - 2) * L;  // (n − 1, r − 1, 0), read for j = 1 only
    const double* x2 = B2 + (2 * r + j) * L;  // (n − 2, r, j)
    const double* y2 = x2 - 4 * L;            // (n − 2, r − 2, j)
    double* out = Bn + (2 * r + j) * L;
    const double* q = qn + 3 * (r == 0 ? 0 : 2 * r - 1 + j);
    const double qx = q[0], qy = q[1], qz = q[2];
#pragma omp simd
    for (int t = 0; t < L; ++t) {
      double bt = ax[t] * x1[t] + ay[t] * y1[t] + bb[t] * (x2[t] + y2[t]);
      if constexpr (j == 1) bt += az[t] * z1[t];
      out[t] = bt;
      uu[t] += bt * qx;
      vv[t] += bt * qy;
      ww[t] += bt * qz;
    }
  };
  using J0 = std::integral_constant<int, 0>;
  using J1 = std::integral_constant<int, 1>;
  coefficient(0, J0{});
  for (int t = 0; t < L; ++t) Bn[L + t] = 0;  // row 0 has no j = 1
  if constexpr (kRolled) {
#pragma GCC unroll 1
    for (int r = 1; r <= n; ++r) {
      coefficient(r, J0{});
      coefficient(r, J1{});
    }
  } else {
#pragma GCC unroll 32
    for (int r = 1; r <= n; ++r) {
      coefficient(r, J0{});
      coefficient(r, J1{});
    }
  }
  for (int t = 0; t < 4 * L; ++t) Bn[2 * (n + 1) * L + t] = 0;
}

template <int... i>
FASTWAKE_ALWAYS_INLINE void degrees(std::integer_sequence<int, i...>, int max_degree, double* b, const double* rx,
                                    const double* ry, const double* rz, const double* inv_r2, const double* Q,
                                    double* uu, double* vv, double* ww) {
  ((i + 2 <= max_degree ? degree<i + 2, (i + 2 > kUnrolled)>(b, rx, ry, rz, inv_r2, Q, uu, vv, ww) : void()), ...);
}

// The first 64-byte boundary in b (the M2P's scratch has L − 1 doubles to spare): an entry per cache
// line, so no load of an entry is split across two lines. The earlier indexed recurrence ran
// 1.25–1.35× faster on aligned rows than on a std::vector's (M2P/12 and M2P/14 of
// bench/operator_benchmark).
inline double* align_rows(double* b) {
  const auto a = reinterpret_cast<std::uintptr_t>(b);
  return b + ((64 - a % 64) % 64) / sizeof(double);
}

// u += Σ_{1 ≤ |m| ≤ D, m_z ≤ 1} b_m(r) Q_m per lane, 1 ≤ D ≤ kMaxDegree; b: entries(D) entries of
// scratch.
FASTWAKE_CLONES void m2p(int D, const double* rx_, const double* ry_, const double* rz_, const double* Q, double* b,
                         double* u, double* v, double* w) {
  alignas(64) double rx[L], ry[L], rz[L], inv_r2[L], uu[L], vv[L], ww[L];
  for (int t = 0; t < L; ++t) {
    rx[t] = rx_[t];
    ry[t] = ry_[t];
    rz[t] = rz_[t];
    inv_r2[t] = 1.0 / (rx[t] * rx[t] + ry[t] * ry[t] + rz[t] * rz[t]);
    uu[t] = u[t];
    vv[t] = v[t];
    ww[t] = w[t];
  }
  for (int i = 0; i < kLead * L; ++i) b[i] = 0;
  double* B0 = b + start(0) * L;  // b_0 = 1/|r|, its empty slot and the four zero entries
  for (int t = 0; t < L; ++t) B0[t] = std::sqrt(inv_r2[t]);
  for (int t = 0; t < 5 * L; ++t) B0[L + t] = 0;
  double* B1 = b + start(1) * L;  // b_{e_i} = −r_i/|r|³: row 0 (1,0,0) | row 1 (0,1,0) (0,0,1)
  for (int t = 0; t < L; ++t) {
    const double s = -B0[t] * inv_r2[t];
    const double bx = s * rx[t], by = s * ry[t], bz = s * rz[t];
    B1[t] = bx;
    B1[L + t] = 0;
    B1[2 * L + t] = by;
    B1[3 * L + t] = bz;
    uu[t] += bx * Q[3];
    vv[t] += bx * Q[4];
    ww[t] += bx * Q[5];
    uu[t] += by * Q[6];
    vv[t] += by * Q[7];
    ww[t] += by * Q[8];
    uu[t] += bz * Q[9];
    vv[t] += bz * Q[10];
    ww[t] += bz * Q[11];
  }
  for (int t = 0; t < 4 * L; ++t) B1[4 * L + t] = 0;
  degrees(std::make_integer_sequence<int, kMaxDegree - 1>{}, D, b, rx, ry, rz, inv_r2, Q, uu, vv, ww);
  for (int t = 0; t < L; ++t) {
    u[t] = uu[t];
    v[t] = vv[t];
    w[t] = ww[t];
  }
}

}  // namespace harmonic

// U_j += (1/j!) Σ_m D_{m+j} Q̃_m for the lanes' sources, then summed over the lanes in lane order.
// D: derivative rows (kTargetBlock each), qt: Q̃ rows [3m + component][lane].
FASTWAKE_CLONES void m2l_pairs(int nl, const int* jl, const int* begin, const int* mi, const int* ni,
                               const double* inv_jfact, const double* D, const double* qt, double* U) {
  constexpr int L = kTargetBlock;
  for (int g = 0; g < nl; ++g) {
    const int j = jl[g];
    // Two sets of sums, for the even and the odd pairs: one set's three chains of fused
    // multiply-adds bound the loop by their latency (M2L/10 ran at ≈ 10 cycles per pair).
    alignas(64) double ax[2 * L] = {}, ay[2 * L] = {}, az[2 * L] = {};
    const int k0 = begin[g], k1 = begin[g + 1];
    int k = k0;
    for (; k + 1 < k1; k += 2) {
      const double* d0 = D + ni[k] * L;
      const double* q0 = qt + 3 * mi[k] * L;
      const double* d1 = D + ni[k + 1] * L;
      const double* q1 = qt + 3 * mi[k + 1] * L;
#pragma omp simd
      for (int t = 0; t < L; ++t) {
        ax[t] += d0[t] * q0[t];
        ay[t] += d0[t] * q0[L + t];
        az[t] += d0[t] * q0[2 * L + t];
        ax[L + t] += d1[t] * q1[t];
        ay[L + t] += d1[t] * q1[L + t];
        az[L + t] += d1[t] * q1[2 * L + t];
      }
    }
    if (k < k1) {
      const double* d0 = D + ni[k] * L;
      const double* q0 = qt + 3 * mi[k] * L;
#pragma omp simd
      for (int t = 0; t < L; ++t) {
        ax[t] += d0[t] * q0[t];
        ay[t] += d0[t] * q0[L + t];
        az[t] += d0[t] * q0[2 * L + t];
      }
    }
    double sx = 0, sy = 0, sz = 0;
    for (int t = 0; t < 2 * L; ++t) {
      sx += ax[t];
      sy += ay[t];
      sz += az[t];
    }
    U[3 * j + 0] += sx * inv_jfact[j];
    U[3 * j + 1] += sy * inv_jfact[j];
    U[3 * j + 2] += sz * inv_jfact[j];
  }
}

// u += Σ_j U_j ρ^j per lane (ρ = target − z); pw: powers, 3 × (p + 1) rows of kTargetBlock.
FASTWAKE_CLONES void l2p_lanes(int nl, int p, const int* kx, const int* ky, const int* kz, const double* U,
                               const Vec3& z, const double* tx, const double* ty, const double* tz, double* pw,
                               double* u, double* v, double* w) {
  constexpr int L = kTargetBlock;
  double* X = pw;
  double* Y = pw + (p + 1) * L;
  double* Z = pw + 2 * (p + 1) * L;
  for (int t = 0; t < L; ++t) {
    X[t] = Y[t] = Z[t] = 1;
    const double rx = tx[t] - z.x(), ry = ty[t] - z.y(), rz = tz[t] - z.z();
    for (int k = 1; k <= p; ++k) {
      X[k * L + t] = X[(k - 1) * L + t] * rx;
      Y[k * L + t] = Y[(k - 1) * L + t] * ry;
      Z[k * L + t] = Z[(k - 1) * L + t] * rz;
    }
  }
  alignas(64) double uu[L], vv[L], ww[L];
  for (int t = 0; t < L; ++t) {
    uu[t] = u[t];
    vv[t] = v[t];
    ww[t] = w[t];
  }
  for (int j = 0; j < nl; ++j) {
    const double* x = X + kx[j] * L;
    const double* y = Y + ky[j] * L;
    const double* zz = Z + kz[j] * L;
    const double qx = U[3 * j + 0], qy = U[3 * j + 1], qz = U[3 * j + 2];
#pragma omp simd
    for (int t = 0; t < L; ++t) {
      const double mono = x[t] * y[t] * zz[t];
      uu[t] += mono * qx;
      vv[t] += mono * qy;
      ww[t] += mono * qz;
    }
  }
  for (int t = 0; t < L; ++t) {
    u[t] = uu[t];
    v[t] = vv[t];
    w[t] = ww[t];
  }
}

}  // namespace

void SegmentExpansion::evaluate(const double* Q, const Vec3& c, const double* tx, const double* ty,
                                const double* tz, double* b, double* u, double* v, double* w, int order) const {
  alignas(64) double rx[kTargetBlock], ry[kTargetBlock], rz[kTargetBlock];
  for (int t = 0; t < kTargetBlock; ++t) {
    rx[t] = tx[t] - c.x();
    ry[t] = ty[t] - c.y();
    rz[t] = tz[t] - c.z();
  }
  const int degree = std::clamp(order, 0, p_) + 1;
  harmonic::m2p(degree, rx, ry, rz, Q, harmonic::align_rows(b), u, v, w);
}

int SegmentExpansion::evaluate_scratch_size() const {
  return harmonic::entries(p_ + 1) * kTargetBlock + kTargetBlock - 1;
}

void SegmentExpansion::m2l(int count, const double* const* Q, const Vec3* centres, const Vec3& z, double* U,
                           double* scratch) const {
  constexpr int L = kTargetBlock;
  const int nd = derivative_terms();
  const int nh = harmonic_term_count(p_ + 1);
  double* D = scratch;                                    // (nd + 1) rows
  double* qt = scratch + static_cast<size_t>(nd + 1) * L;  // 3·nh rows
  alignas(64) double rx[L], ry[L], rz[L];
  for (int t = 0; t < L; ++t) {
    const Vec3 r = t < count ? Vec3(z - centres[t]) : Vec3(1, 0, 0);  // idle lanes: finite, Q̃ = 0
    rx[t] = r.x();
    ry[t] = r.y();
    rz[t] = r.z();
  }
  taylor_lanes(nd, nd, down_.data(), ca_.data(), cb_.data(), rx, ry, rz, D);
  for (int m = 0; m < nd; ++m) {
    const double f = index_factorial_[static_cast<size_t>(m)];
    for (int t = 0; t < L; ++t) D[m * L + t] *= f;  // D_n = n! b_n
  }
  for (int h = 0; h < nh; ++h) {
    const double inv = inv_index_factorial_[static_cast<size_t>(harmonic_graded_[static_cast<size_t>(h)])];
    for (int c = 0; c < 3; ++c)
      for (int t = 0; t < L; ++t) qt[(3 * h + c) * L + t] = t < count ? Q[t][3 * h + c] * inv : 0.0;
  }
  // The terms with j_z ≤ 1 into Ub, the others from the harmonic relation of the velocity's
  // polynomial (Σ_i (k_i + 2)(k_i + 1) U_{k+2e_i} = 0: it holds for every m of the truncated sum,
  // since Σ_i ∂²_i D_{m+k} = 0), in increasing j_z; then U += Ub.
  double* Ub = qt + static_cast<size_t>(3 * nh) * L;
  for (int i = 0; i < local_size(); ++i) Ub[i] = 0;
  m2l_pairs(static_cast<int>(m2l_j_.size()), m2l_j_.data(), m2l_begin_.data(), m2l_m_.data(), m2l_n_.data(),
            inv_index_factorial_.data(), D, qt, Ub);
  for (const HarmonicRelation& r : harmonic_relation_)
    if (r.m < local_terms())  // |m| ≤ p
      for (int c = 0; c < 3; ++c) Ub[3 * r.m + c] = r.ca * Ub[3 * r.a + c] + r.cb * Ub[3 * r.b + c];
  for (int i = 0; i < local_size(); ++i) U[i] += Ub[i];
}

void SegmentExpansion::l2l(const double* parent, const Vec3& pc, const Vec3& cc, double* child, double* scratch) const {
  shift_axes(parent, cc - pc, true, child, scratch);
}

void SegmentExpansion::l2p(const double* U, const Vec3& z, const double* tx, const double* ty, const double* tz,
                           double* scratch, double* u, double* v, double* w) const {
  l2p_lanes(local_terms(), p_, kx_.data(), ky_.data(), kz_.data(), U, z, tx, ty, tz, scratch, u, v, w);
}

Vec3 SegmentExpansion::local_velocity(const double* U, const Vec3& z, const Vec3& x) const {
  std::vector<double> scratch(static_cast<size_t>(local_scratch_size()));
  double tx[kTargetBlock], ty[kTargetBlock], tz[kTargetBlock], u[kTargetBlock] = {}, v[kTargetBlock] = {},
      w[kTargetBlock] = {};
  for (int t = 0; t < kTargetBlock; ++t) {
    tx[t] = x.x();
    ty[t] = x.y();
    tz[t] = x.z();
  }
  l2p(U, z, tx, ty, tz, scratch.data(), u, v, w);
  return {u[0], v[0], w[0]};
}

Vec3 SegmentExpansion::velocity(const double* M, const Vec3& centre, const Vec3& x) const {
  std::vector<double> Q(static_cast<size_t>(curl_size())),
      scratch(static_cast<size_t>(std::max(evaluate_scratch_size(), moment_scratch_size())));
  curl_form(M, Q.data(), scratch.data());
  double tx[kTargetBlock], ty[kTargetBlock], tz[kTargetBlock], u[kTargetBlock] = {}, v[kTargetBlock] = {},
      w[kTargetBlock] = {};
  for (int t = 0; t < kTargetBlock; ++t) {
    tx[t] = x.x();
    ty[t] = x.y();
    tz[t] = x.z();
  }
  evaluate(Q.data(), centre, tx, ty, tz, scratch.data(), u, v, w);
  return {u[0], v[0], w[0]};
}

std::vector<double> SegmentExpansion::taylor_coefficients(const Vec3& r) const {
  // Runs the general recurrence (M2L's) for r in every lane and reads back lane 0.
  const int nd = derivative_terms();
  std::vector<double> b(static_cast<size_t>(nd + 1) * kTargetBlock);
  alignas(64) double rx[kTargetBlock], ry[kTargetBlock], rz[kTargetBlock];
  for (int t = 0; t < kTargetBlock; ++t) {
    rx[t] = r.x();
    ry[t] = r.y();
    rz[t] = r.z();
  }
  taylor_lanes(nd, nd, down_.data(), ca_.data(), cb_.data(), rx, ry, rz, b.data());
  std::vector<double> out(static_cast<size_t>(derivative_terms()));
  for (int m = 0; m < derivative_terms(); ++m) out[static_cast<size_t>(m)] = b[static_cast<size_t>(m * kTargetBlock)];
  return out;
}

}  // namespace fastwake
