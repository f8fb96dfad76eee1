// Google Benchmark of the fast evaluators' building blocks on one thread, the numbers behind the
// cost balance of fmm/fmm.cpp and fmm/treecode.cpp:
//   BM_P2P   one block of kTargetBlock targets against a leaf-sized range of segments
//            (items = segment–target interactions);
//   BM_M2P   one multipole evaluated at a block of targets (the treecode's far field; items = blocks);
//   BM_M2L   kTargetBlock source curl forms translated to one local expansion in one SIMD batch
//            (items = M2L operations, i.e. source cells);
//   BM_L2P   one local expansion evaluated at a block of targets (items = blocks);
//   BM_P2M   the moments of 48 segments about one centre (items = segments);
// the argument is the expansion order p (the segment count for P2P).
//
//   operator_benchmark --benchmark_min_time=0.2 --benchmark_repetitions=5
//                      --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "fmm/expansion.hpp"
#include "fmm/p2p.hpp"

namespace {

using namespace fastwake;

Segments random_segments(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> box(0.0, 0.2), g(-1.0, 1.0);
  Segments s;
  s.resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    const Vec3 a(box(rng), box(rng), box(rng));
    s.set(size_t(i), a, a + Vec3(box(rng), box(rng), box(rng)) * 0.3, g(rng), 0.005);
  }
  return s;
}

struct Block {
  alignas(64) double tx[kTargetBlock], ty[kTargetBlock], tz[kTargetBlock];
  alignas(64) double u[kTargetBlock] = {}, v[kTargetBlock] = {}, w[kTargetBlock] = {};
  explicit Block(double offset) {
    for (int t = 0; t < kTargetBlock; ++t) {
      tx[t] = offset + 0.01 * t;
      ty[t] = 0.3 - 0.02 * t;
      tz[t] = 0.1 + 0.005 * t;
    }
  }
};

void BM_P2P(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Segments s = random_segments(n, 1);
  const SegmentKernel kernel;  // Vatistas n = 2
  Block b(0.5);
  for (auto _ : state) {
    p2p_block(kernel, SegmentRange::of(s, 0, s.size()), b.tx, b.ty, b.tz, b.u, b.v, b.w);
    benchmark::DoNotOptimize(b.u);
  }
  state.SetItemsProcessed(state.iterations() * n * kTargetBlock);
}
BENCHMARK(BM_P2P)->Arg(16)->Arg(48)->Arg(256)->Arg(4096);

// Curl form of 48 segments about the origin, order p.
std::vector<double> curl_form(const SegmentExpansion& e, unsigned seed) {
  const Segments s = random_segments(48, seed);
  std::vector<double> M(size_t(e.moment_size()), 0.0), Q(size_t(e.curl_size())), scratch(size_t(e.moment_scratch_size()));
  e.p2m(SegmentRange::of(s, 0, s.size()), Vec3(0.1, 0.1, 0.1), M.data(), scratch.data());
  e.curl_form(M.data(), Q.data(), scratch.data());
  return Q;
}

void BM_M2P(benchmark::State& state) {
  const SegmentExpansion e(static_cast<int>(state.range(0)));
  const std::vector<double> Q = curl_form(e, 2);
  std::vector<double> scratch(size_t(e.evaluate_scratch_size()));
  Block b(2.0);
  for (auto _ : state) {
    e.evaluate(Q.data(), Vec3(0.1, 0.1, 0.1), b.tx, b.ty, b.tz, scratch.data(), b.u, b.v, b.w);
    benchmark::DoNotOptimize(b.u);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_M2P)->Arg(2)->Arg(3)->Arg(4)->Arg(5)->Arg(6)->Arg(7)->Arg(8)->Arg(9)->Arg(10)->Arg(11)->Arg(12)->Arg(14);

void BM_M2L(benchmark::State& state) {
  const SegmentExpansion e(static_cast<int>(state.range(0)));
  std::vector<std::vector<double>> Qs;
  std::vector<Vec3> centres;
  const double* qp[kTargetBlock];
  for (int i = 0; i < kTargetBlock; ++i) {
    Qs.push_back(curl_form(e, unsigned(10 + i)));
    centres.emplace_back(0.1 * i, -0.05 * i, 0.02 * i);
  }
  for (int i = 0; i < kTargetBlock; ++i) qp[i] = Qs[size_t(i)].data();
  std::vector<double> U(size_t(e.local_size()), 0.0), scratch(size_t(e.local_scratch_size()));
  for (auto _ : state) {
    e.m2l(kTargetBlock, qp, centres.data(), Vec3(3.0, 2.0, 1.0), U.data(), scratch.data());
    benchmark::DoNotOptimize(U.data());
  }
  state.SetItemsProcessed(state.iterations() * kTargetBlock);
}
BENCHMARK(BM_M2L)->Arg(4)->Arg(6)->Arg(8)->Arg(10)->Arg(12)->Arg(14);

void BM_L2P(benchmark::State& state) {
  const SegmentExpansion e(static_cast<int>(state.range(0)));
  std::vector<double> U(size_t(e.local_size())), scratch(size_t(e.local_scratch_size()));
  for (size_t i = 0; i < U.size(); ++i) U[i] = 1.0 / double(i + 1);
  Block b(0.05);
  for (auto _ : state) {
    e.l2p(U.data(), Vec3::Zero(), b.tx, b.ty, b.tz, scratch.data(), b.u, b.v, b.w);
    benchmark::DoNotOptimize(b.u);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_L2P)->Arg(4)->Arg(10)->Arg(14);

void BM_P2M(benchmark::State& state) {
  const SegmentExpansion e(static_cast<int>(state.range(0)));
  const Segments s = random_segments(48, 3);
  std::vector<double> M(size_t(e.moment_size()), 0.0), scratch(size_t(e.moment_scratch_size()));
  for (auto _ : state) {
    e.p2m(SegmentRange::of(s, 0, s.size()), Vec3(0.1, 0.1, 0.1), M.data(), scratch.data());
    benchmark::DoNotOptimize(M.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.size()));
}
BENCHMARK(BM_P2M)->Arg(3)->Arg(7)->Arg(10)->Arg(14);

}  // namespace

BENCHMARK_MAIN();
