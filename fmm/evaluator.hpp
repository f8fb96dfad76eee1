#pragma once
// The velocity-evaluator interface (DESIGN.md): velocities induced by a set of straight vortex
// segments at a set of target points. Implementations: direct summation (the reference), the
// treecode (fmm/treecode.hpp) and the FMM (fmm/fmm.hpp), and "auto", which picks direct summation
// or the FMM per evaluation.
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "core/types.hpp"
#include "core/vortex.hpp"

namespace fastwake {

enum class EvaluatorKind { Direct, Treecode, Fmm, Auto };
std::string_view to_string(EvaluatorKind k);
std::optional<EvaluatorKind> evaluator_kind_from_string(std::string_view s);

class VelocityEvaluator {
 public:
  virtual ~VelocityEvaluator() = default;
  virtual std::string_view name() const = 0;
  /// Writes to out (resized to 3×M) the velocity at each target column induced by all segments.
  virtual void induced_velocity(const Segments& segments, const Points& targets, Points& out) = 0;
};

/// Exact summation with the shared P2P kernel (fmm/p2p.hpp, the law of SegmentKernel): OpenMP over
/// target blocks, SIMD over a block's targets. Each target's sum runs over the sources in the same
/// order whatever the thread count, so the result is bit-identical for any number of threads (on
/// one machine: the AVX-512, AVX2 and portable instances differ in the last bits).
class DirectEvaluator final : public VelocityEvaluator {
 public:
  explicit DirectEvaluator(SegmentKernel kernel = {}) : kernel_(kernel) {}
  std::string_view name() const override { return "direct"; }
  void induced_velocity(const Segments& segments, const Points& targets, Points& out) override;
  const SegmentKernel& kernel() const { return kernel_; }

 private:
  SegmentKernel kernel_;
};

struct TreecodeOptions;  // fmm/treecode.hpp

/// "auto" (AutoEvaluator, fmm/fmm.hpp): direct summation below this many interactions
/// (segments × targets) per evaluation; above, the FMM while it counts less work than direct.
/// Measured on the rotor-wake sweep at tolerance 1e-6 with the AVX-512 direct kernel
/// (bench/README.md): the FMM takes 1.15–1.2× as long as direct summation at 2e4 segments × 1e4
/// targets and is 3.4–6.3× faster at 1e5 × 5e4, so the break-even is near 3e4 segments × 1.5e4
/// targets ≈ 5e8 interactions.
inline constexpr double kAutoBreakEvenInteractions = 5e8;

/// The evaluator of `kind` with the shared kernel; `tree` holds the fast evaluators' accuracy
/// options (nullptr: defaults, relative tolerance 1e-6).
std::unique_ptr<VelocityEvaluator> make_evaluator(EvaluatorKind kind, const SegmentKernel& kernel,
                                                  const TreecodeOptions* tree = nullptr);

}  // namespace fastwake
