// Decomposition beyond six sides: time per call and, as counters, the mean irregular count of
// the plain corner-to-corner fan and of the optimised decomposition over a fixed random set.
//   build/bin/qp_decompose_bench                    the N = 7..10 table (sides 1..12)
//   build/bin/qp_decompose_bench --benchmark_filter=BM_decompose_large   N = 16, sides 1..50
//   build/bin/qp_decompose_bench --benchmark_filter=BM_decompose_sixteen  N = 16, every side 125
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "qp/core/decompose/decompose.h"

namespace {

// A fixed set of valid inputs: `count` side lists of N sides in 1..max_side, even totals.
std::vector<std::vector<int>> inputs(int n, int max_side, int count) {
  std::mt19937 rng(1000 + n);
  std::vector<std::vector<int>> out;
  while (static_cast<int>(out.size()) < count) {
    std::vector<int> l(n);
    int total = 0;
    for (auto& x : l) {
      x = 1 + static_cast<int>(rng() % max_side);
      total += x;
    }
    if (total % 2 != 0) continue;
    out.push_back(l);
  }
  return out;
}

void run(benchmark::State& state, int max_side, int count) {
  const int n = static_cast<int>(state.range(0));
  const auto set = inputs(n, max_side, count);
  double plain = 0, optimised = 0;
  for (const auto& l : set) {
    const auto all = qp::decomposition_candidates(l);
    optimised += all.front().irregular_count;
    plain += qp::corner_fan_decomposition(l).irregular_count;
  }
  size_t i = 0;
  for (auto _ : state) {
    auto d = qp::decompose(set[i++ % set.size()]);
    benchmark::DoNotOptimize(d);
  }
  state.counters["plain_irregular"] = plain / count;
  state.counters["optimised_irregular"] = optimised / count;
}

void BM_decompose(benchmark::State& state) { run(state, 12, 50); }
BENCHMARK(BM_decompose)->DenseRange(7, 10)->Unit(benchmark::kMillisecond);

void BM_decompose_large(benchmark::State& state) { run(state, 50, 20); }
BENCHMARK(BM_decompose_large)->Arg(16)->Unit(benchmark::kMillisecond);

// The search for the largest patch the API takes by default: 16 sides of 125 (2,000 edges).
void BM_decompose_sixteen_sides_of_125(benchmark::State& state) {
  const std::vector<int> sides(16, 125);
  for (auto _ : state) {
    auto d = qp::decompose(sides);
    benchmark::DoNotOptimize(d);
  }
}
BENCHMARK(BM_decompose_sixteen_sides_of_125)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
