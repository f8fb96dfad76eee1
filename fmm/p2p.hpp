#pragma once
// The near-field (P2P) block kernel shared by every evaluator: a block of kTargetBlock targets
// against a contiguous range of segments (or a list of such ranges), SIMD over the block's
// targets, the law of SegmentKernel (core/vortex.hpp, its scalar reference) for each pair.
// DirectEvaluator calls it chunk by chunk of all segments in blocks of kWideBlock targets, the
// treecode and the FMM with the near cells of one target block: one kernel, one loop.
//
// Every target sums its sources one by one in range order, so for a given instruction set the
// result does not depend on the thread count or on the target's place in its block. The
// instruction sets differ in the last bits (fmm/README.md): the portable instance repeats
// segment_velocity's operations exactly (its bits); AVX2 fuses multiply-adds; AVX-512 also replaces
// the square roots and the division by refined reciprocal (square-root) approximations. Each
// matches the scalar reference to a few ulp, times the pair's own condition number
// (tests/p2p_test.cpp states the bound).
#include <cstddef>
#include <string_view>
#include <vector>

#include "core/vortex.hpp"

namespace fastwake {

/// Targets per SIMD block (one AVX-512 register of doubles).
inline constexpr int kTargetBlock = 8;
/// Targets per block of p2p_block_wide (two AVX-512 registers), for direct summation.
inline constexpr int kWideBlock = 2 * kTargetBlock;

/// Instruction sets of the P2P kernel.
enum class SimdIsa { Portable, Avx2, Avx512 };
std::string_view to_string(SimdIsa isa);

/// The instruction set p2p_block uses: the widest this CPU supports, or a narrower one named by the
/// environment variable FASTWAKE_P2P_ISA ("portable" or "avx2"), read once. "portable" gives the
/// bits of SegmentKernel, the same on every machine (up to std::pow for a general Vatistas n).
SimdIsa p2p_isa();
/// Whether this build and CPU can run `isa` (Portable always).
bool p2p_isa_available(SimdIsa isa);

/// The kernel's per-segment quantities of one Segments, for one kernel and one instruction set:
/// r0 = b − a (times Γ/(4π) in the AVX-512 instance), the core term, the on-line threshold and
/// Γ/(4π). A range that points to them (SegmentRange::of with a P2pSources) is summed without the
/// per-chunk preparation the kernel otherwise repeats for every block of targets, which took 5 %
/// of direct summation's time and 9 % of the FMM's near field (fmm/README.md). The values are
/// those the kernel would make itself, so the sums are the same bits either way.
struct P2pSources {
  SimdIsa isa = SimdIsa::Portable;
  CoreModel model = CoreModel::Singular;
  int vatistas_n = 0;
  std::vector<double> r0x, r0y, r0z, core, thr, g;

  /// Makes the quantities of every segment of s (OpenMP over chunks of segments; element by
  /// element, so the thread count does not change them). Reuses the arrays' memory.
  void prepare(const SegmentKernel& kernel, const Segments& s, SimdIsa with = p2p_isa());
  size_t size() const { return g.size(); }
  /// Whether these quantities are the ones `kernel` needs with instruction set `with`.
  bool fits(const SegmentKernel& kernel, SimdIsa with) const;
};

/// A contiguous range of segments in SoA layout (pointers into a Segments, not owning), and
/// optionally the kernel's prepared quantities of that Segments (`prepared`, `first` = the index of
/// the range's first segment there).
struct SegmentRange {
  const double *ax, *ay, *az, *bx, *by, *bz, *gamma, *rc;
  long count;
  const P2pSources* prepared = nullptr;
  size_t first = 0;

  /// Segments [begin, end) of s; with `p` (prepared for s), summed with its quantities.
  static SegmentRange of(const Segments& s, size_t begin, size_t end, const P2pSources* p = nullptr) {
    return {s.ax.data() + begin, s.ay.data() + begin, s.az.data() + begin, s.bx.data() + begin,
            s.by.data() + begin, s.bz.data() + begin, s.gamma.data() + begin, s.rc.data() + begin,
            static_cast<long>(end - begin), p, begin};
  }
};

/// Ranges [begin[i], end[i]) of one Segments, i < count, taken in list order: the near cells of
/// one target block, gathered by the fast evaluators so that one P2P call keeps the block's
/// targets and sums in registers across all of them (a tangled wake's near cells hold 4–15
/// segments each, so per-call costs mattered). `prepared`: as in SegmentRange.
struct SegmentRanges {
  const Segments* segments;
  const int* begin;
  const int* end;
  int count;
  const P2pSources* prepared = nullptr;

  SegmentRange operator[](int i) const {
    return SegmentRange::of(*segments, static_cast<size_t>(begin[i]), static_cast<size_t>(end[i]), prepared);
  }
};

/// Adds to u, v, w[0..kTargetBlock) the velocity induced at the block's targets (tx, ty, tz, each
/// kTargetBlock long) by the segments of `src`, in range order, with the widest instruction set of
/// this CPU (p2p_isa()). No allocation; per-source quantities come from src.prepared or, without
/// it, are made per chunk in a 12 KiB stack buffer. Throws std::invalid_argument if src.prepared
/// was made for another kernel or instruction set, or does not reach to the range's end.
void p2p_block(const SegmentKernel& kernel, const SegmentRange& src, const double* tx, const double* ty,
               const double* tz, double* u, double* v, double* w);
/// The same for the segments of every range of `src`, range after range: the same sums as one
/// p2p_block call per range in that order, bit for bit.
void p2p_block(const SegmentKernel& kernel, const SegmentRanges& src, const double* tx, const double* ty,
               const double* tz, double* u, double* v, double* w);

/// p2p_block for kWideBlock targets (tx … w each kWideBlock long): two registers of targets per
/// source, so each source's quantities are loaded and prepared once per 16 targets and the two
/// halves' arithmetic overlaps. Bit for bit two p2p_block calls on the halves (every lane runs the
/// same operations in the same order). DirectEvaluator's block.
void p2p_block_wide(const SegmentKernel& kernel, const SegmentRange& src, const double* tx, const double* ty,
                    const double* tz, double* u, double* v, double* w);

/// p2p_block with a given instruction set, for tests and benchmarks; throws std::invalid_argument
/// if it is not available.
void p2p_block(SimdIsa isa, const SegmentKernel& kernel, const SegmentRange& src, const double* tx,
               const double* ty, const double* tz, double* u, double* v, double* w);
void p2p_block(SimdIsa isa, const SegmentKernel& kernel, const SegmentRanges& src, const double* tx,
               const double* ty, const double* tz, double* u, double* v, double* w);
void p2p_block_wide(SimdIsa isa, const SegmentKernel& kernel, const SegmentRange& src, const double* tx,
                    const double* ty, const double* tz, double* u, double* v, double* w);

}  // namespace fastwake
