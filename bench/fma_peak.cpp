// FP64 fused multiply-add throughput of this machine: the yardstick for the direct kernel's
// "fraction of peak" (fast-evaluator issue; the chains are in bench/fma_chains.hpp).
// bench/direct_benchmark's BM_DirectVsPeak runs the same chains paired with the kernel.
#include <benchmark/benchmark.h>

#include "bench/fma_chains.hpp"

namespace {

using namespace fastwake::bench;

void BM_FmaPeak(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const int w = fma_lanes();
  if (w == 0) {
    state.SkipWithError("no AVX2/FMA on this CPU");
    return;
  }
  const long iters = 20'000'000;
  double sink = 0;
  for (auto _ : state) sink += run_fma_chains(threads, iters);
  benchmark::DoNotOptimize(sink);
  const double flops = fma_chain_flops(threads, iters);
  state.counters["GFLOPs"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["lanes"] = w;
}

}  // namespace

BENCHMARK(BM_FmaPeak)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
