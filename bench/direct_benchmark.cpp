// Google Benchmark of the direct (O(N·M)) evaluator, DirectEvaluator::induced_velocity.
//
// Problem: N random segments (length uniform in [0.05, 0.15], random direction, start point in the
// unit box, circulation uniform in [−1, 1]) and N targets uniform in the unit box; Vatistas n = 2
// core, rc = 1e-3 — the default wake kernel. Sizes N = 256 … 8192.
//
// Reported: items_per_second = interactions (segments × targets) per second of wall-clock time, and
// the same as the counter "interactions_per_s"; "threads" is the OpenMP thread count used.
// BM_Direct uses OpenMP's default thread count (OMP_NUM_THREADS or all cores);
// BM_DirectSingleThread pins one thread, so the parallel speed-up is the ratio of the two in one run.
// BM_P2pIsa/<isa>/N runs the P2P block kernel itself (fmm/p2p.hpp) on one thread with a given
// instruction set (0 portable, 1 AVX2, 2 AVX-512; skipped where the CPU lacks it), so the instances
// can be compared on one machine in one run. BM_DirectVsPeak/<threads> pairs every iteration of
// direct summation (N = 8,192) with a run of the FMA chains of bench/fma_peak and reports the
// useful flops' fraction of that peak ("fraction").
//
//   direct_benchmark --benchmark_min_time=0.2 --benchmark_repetitions=5
//                    --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <omp.h>

#include <chrono>
#include <cstdint>
#include <random>
#include <string>

#include "bench/cpu_time.hpp"
#include "bench/fma_chains.hpp"

#include "fmm/evaluator.hpp"
#include "fmm/p2p.hpp"

namespace {

using fastwake::CoreModel;
using fastwake::bench::process_cpu_s;
using fastwake::DirectEvaluator;
using fastwake::Points;
using fastwake::SegmentKernel;
using fastwake::Segments;
using fastwake::Vec3;

struct Problem {
  Segments segments;
  Points targets;
};

Problem make_problem(int64_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> box(0.0, 1.0), len(0.05, 0.15), gamma(-1.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  Problem p;
  p.segments.resize(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    const Vec3 a(box(rng), box(rng), box(rng));
    const Vec3 dir = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
    p.segments.set(static_cast<size_t>(i), a, a + len(rng) * dir, gamma(rng), 1e-3);
  }
  p.targets.resize(3, n);
  for (int64_t t = 0; t < n; ++t) p.targets.col(t) = Vec3(box(rng), box(rng), box(rng));
  return p;
}

// Direct summation with the default wake kernel (Vatistas n = 2).
DirectEvaluator wake_kernel_direct() {
  SegmentKernel kernel;
  kernel.model = CoreModel::Vatistas;
  kernel.vatistas_n = 2;
  return DirectEvaluator(kernel);
}

// threads = 0: OpenMP's default; otherwise that many threads for the duration of the benchmark.
void run_direct(benchmark::State& state, int threads) {
  const int64_t n = state.range(0);
  const Problem p = make_problem(n, 20240607u);
  DirectEvaluator evaluator = wake_kernel_direct();
  Points out;

  const int saved = omp_get_max_threads();
  if (threads > 0) omp_set_num_threads(threads);
  const int used = omp_get_max_threads();
  evaluator.induced_velocity(p.segments, p.targets, out);  // warm-up: sizes `out`, starts the pool

  for (auto _ : state) {
    evaluator.induced_velocity(p.segments, p.targets, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  omp_set_num_threads(saved);

  const int64_t interactions = n * n;
  state.SetItemsProcessed(state.iterations() * interactions);
  state.counters["interactions_per_s"] =
      benchmark::Counter(static_cast<double>(interactions), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["threads"] = used;
}

void BM_Direct(benchmark::State& state) { run_direct(state, 0); }
void BM_DirectSingleThread(benchmark::State& state) { run_direct(state, 1); }

// The floor in its own terms: useful flops of direct summation (55 per interaction) as a
// fraction of the FMA peak, both measured in the same iteration: FMA chains on `threads` threads
// (≈ 0.15 s), then DirectEvaluator on N = 8,192 segments and targets on as many threads. On a
// shared host the peak itself moves by 20 % within minutes, so pairing them keeps a slow minute
// from being set against a fast one. Counter `fraction`: the mean of the iterations' quotients.
// Counter `fraction_cpu`: the same quotient with both rates taken per CPU second of the process
// instead of per wall second, so that time the host gives to others (steal) during one half of an
// iteration does not count against it (each half runs ≈ 0.15 s, well above the scheduler tick).
void BM_DirectVsPeak(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  const int threads = static_cast<int>(state.range(0));
  if (fastwake::bench::fma_lanes() == 0) {
    state.SkipWithError("no AVX2/FMA on this CPU");
    return;
  }
  constexpr int64_t n = 8192;
  constexpr long fma_iters = 80'000'000;
  constexpr double kUsefulFlops = 55;  // per interaction (the count; bench/README.md)
  const Problem p = make_problem(n, 20240607u);
  DirectEvaluator evaluator = wake_kernel_direct();
  Points out;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  evaluator.induced_velocity(p.segments, p.targets, out);  // warm-up
  double sink = 0, fraction = 0, fraction_cpu = 0, peak = 0, rate = 0;
  for (auto _ : state) {
    const double c0 = process_cpu_s();
    const auto t0 = Clock::now();
    sink += fastwake::bench::run_fma_chains(threads, fma_iters);
    const auto t1 = Clock::now();
    const double c1 = process_cpu_s();
    evaluator.induced_velocity(p.segments, p.targets, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    const auto t2 = Clock::now();
    const double c2 = process_cpu_s();
    const double flops = fastwake::bench::fma_chain_flops(threads, fma_iters), pairs = static_cast<double>(n * n);
    fraction_cpu += kUsefulFlops * pairs / (c2 - c1) / (flops / (c1 - c0));
    const double flops_per_s = flops / std::chrono::duration<double>(t1 - t0).count();
    const double interactions_per_s = pairs / std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(std::chrono::duration<double>(t2 - t1).count());
    fraction += kUsefulFlops * interactions_per_s / flops_per_s;
    peak += flops_per_s * 1e-9;
    rate += interactions_per_s;
  }
  omp_set_num_threads(saved);
  benchmark::DoNotOptimize(sink);
  state.counters["fraction"] = benchmark::Counter(fraction, benchmark::Counter::kAvgIterations);
  state.counters["fraction_cpu"] = benchmark::Counter(fraction_cpu, benchmark::Counter::kAvgIterations);
  state.counters["peak_GFLOPs"] = benchmark::Counter(peak, benchmark::Counter::kAvgIterations);
  state.counters["interactions_per_s"] = benchmark::Counter(rate, benchmark::Counter::kAvgIterations);
  state.counters["threads"] = threads;
}

void BM_P2pIsa(benchmark::State& state) {
  const auto isa = static_cast<fastwake::SimdIsa>(state.range(0));
  if (!fastwake::p2p_isa_available(isa)) {
    state.SkipWithError("instruction set not available on this CPU");
    return;
  }
  const int64_t n = state.range(1);
  const Problem p = make_problem(n, 20240607u);
  SegmentKernel kernel;
  const auto all = fastwake::SegmentRange::of(p.segments, 0, p.segments.size());
  constexpr int kB = fastwake::kTargetBlock;
  alignas(64) double tx[kB], ty[kB], tz[kB], u[kB], v[kB], w[kB];
  for (auto _ : state) {
    for (int64_t t0 = 0; t0 + kB <= n; t0 += kB) {
      for (int t = 0; t < kB; ++t) {
        tx[t] = p.targets(0, t0 + t);
        ty[t] = p.targets(1, t0 + t);
        tz[t] = p.targets(2, t0 + t);
        u[t] = v[t] = w[t] = 0;
      }
      fastwake::p2p_block(isa, kernel, all, tx, ty, tz, u, v, w);
      benchmark::DoNotOptimize(u);
      benchmark::DoNotOptimize(v);
      benchmark::DoNotOptimize(w);
    }
  }
  state.SetLabel(std::string(fastwake::to_string(isa)));
  const int64_t interactions = (n / kB) * kB * n;
  state.SetItemsProcessed(state.iterations() * interactions);
  state.counters["interactions_per_s"] =
      benchmark::Counter(static_cast<double>(interactions), benchmark::Counter::kIsIterationInvariantRate);
}

// Wall-clock time: the work runs on OpenMP threads, not only the benchmark's own thread.
BENCHMARK(BM_Direct)->Arg(256)->Arg(1024)->Arg(4096)->Arg(8192)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DirectSingleThread)
    ->Arg(256)
    ->Arg(1024)
    ->Arg(4096)
    ->Arg(8192)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DirectVsPeak)->Arg(1)->Arg(2)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_P2pIsa)->ArgsProduct({{0, 1, 2}, {4096}})->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
