// The corner search of a 64-point loop (qp::solve with a loop: candidates, topology ranking,
// the few best filled with positions, the answer's mesh), single thread, one benchmark per loop
// shape. The target is at most 50 ms a loop on the project's machine (bench/README.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "loop_shapes.h"
#include "qp/core/solve.h"

namespace {

// A star-shaped blob: 64 points at angles 2 pi i / 64, radius 1 plus three smooth waves
// with amplitudes and phases from a fixed seed.
std::vector<qp::Vec3> blob_loop() {
  std::mt19937 rng(64);
  std::uniform_real_distribution<double> phase(0, 2 * std::numbers::pi), amplitude(0.03, 0.12);
  const double a2 = amplitude(rng), a3 = amplitude(rng), a5 = amplitude(rng);
  const double p2 = phase(rng), p3 = phase(rng), p5 = phase(rng);
  std::vector<qp::Vec3> out;
  for (int i = 0; i < 64; ++i) {
    const double t = 2 * std::numbers::pi * i / 64;
    const double r =
        1 + a2 * std::cos(2 * t + p2) + a3 * std::cos(3 * t + p3) + a5 * std::cos(5 * t + p5);
    out.push_back({r * std::cos(t), r * std::sin(t), 0});
  }
  return out;
}

void run(benchmark::State& state, const std::vector<qp::Vec3>& loop) {
  qp::PatchRequest request;
  request.loop = qp::Loop{loop, {}, {}};
  request.context.threads = 1;
  int corners = 0;
  for (auto _ : state) {
    auto s = qp::solve(request);
    if (!s) throw std::runtime_error(s.error().message);
    corners = static_cast<int>(s->corners->chosen.corners.size());
    benchmark::DoNotOptimize(s->patch.mesh.vertices.data());
  }
  state.counters["corners"] = corners;
}

void BM_corner_search_circle(benchmark::State& s) { run(s, qp::testing::circle_loop(64)); }
void BM_corner_search_octagon(benchmark::State& s) { run(s, qp::testing::regular_loop(8, 8)); }
void BM_corner_search_hexadecagon(benchmark::State& s) { run(s, qp::testing::regular_loop(16, 4)); }
void BM_corner_search_rounded_triangle(benchmark::State& s) {
  run(s, qp::testing::rounded_loop(3, 0.2, 64));
}
void BM_corner_search_rounded_square(benchmark::State& s) {
  run(s, qp::testing::rounded_loop(4, 0.2, 64));
}
void BM_corner_search_lifted_square(benchmark::State& s) {
  run(s, qp::testing::regular_loop(4, 16, 0.3));
}
void BM_corner_search_blob(benchmark::State& s) { run(s, blob_loop()); }

BENCHMARK(BM_corner_search_circle)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_corner_search_octagon)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_corner_search_hexadecagon)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_corner_search_rounded_triangle)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_corner_search_rounded_square)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_corner_search_lifted_square)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_corner_search_blob)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
