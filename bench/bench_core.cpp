// Benchmarks of the core pipeline stages over the fixed input lists of bench_inputs.txt
// (random200, large20 and the specific inputs), single thread. Every benchmark times each
// patch separately and reports the median over patches of each patch's median time
// ("median_us") and the mean per patch ("mean_us"); the reference implementation's figures
// are medians per patch too. Benchmarks without "_cached" run with no selection cache.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/explore/explore.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/geometry/place_vertices.h"
#include "qp/core/select/ilp.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/select/selection_cache.h"
#include "qp/core/topology/build_topology.h"
#include "solve_patch.h"

namespace {

using Sides = std::vector<int>;

// Named input sets from the file: a line starting with "# name:" opens set `name`.
std::map<std::string, std::vector<Sides>> read_inputs(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::map<std::string, std::vector<Sides>> sets;
  std::string line, current = "unnamed";
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      std::string name = line.substr(1);
      name.erase(0, name.find_first_not_of(' '));
      current = name.substr(0, name.find_first_of(": "));
      continue;
    }
    std::istringstream fields(line);
    Sides s;
    for (int v; fields >> v;) s.push_back(v);
    if (!s.empty()) sets[current].push_back(s);
  }
  return sets;
}

std::string label(const Sides& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) out += (i ? "," : "") + std::to_string(s[i]);
  return out;
}

// Everything a stage needs, computed once outside the timed region.
struct Prepared {
  Sides sides;
  qp::PatternChoice choice;
  const qp::Pattern* pattern = nullptr;
  qp::Topology topology;
  std::vector<qp::Vec3> boundary;
};

Prepared prepare(const Sides& sides) {
  Prepared p;
  p.sides = sides;
  auto choice = qp::select_default(sides);
  if (!choice) throw std::runtime_error("no default choice for " + label(sides));
  p.choice = *choice;
  p.pattern = qp::find_pattern(static_cast<int>(sides.size()), p.choice.id);
  p.topology = qp::build_topology(*p.pattern, p.choice.variables, p.choice.permutation);
  p.boundary = *qp::boundary_positions(sides, {});
  return p;
}

// A unit of work on one prepared patch; returns how many calls it made (times are per call).
using Work = std::function<int(const Prepared&)>;

// `repeat` = 1: each iteration runs every patch once, in turn (a patch meets caches and branch
// history its predecessor left). `repeat` = 5: each iteration runs every patch five times in a
// row, every run a sample, as the reference harness times the paper's code.
void run_timed(benchmark::State& state, const std::vector<Prepared>& patches, const Work& work,
               int repeat) {
  using Clock = std::chrono::steady_clock;
  std::vector<std::vector<float>> samples(patches.size());
  for (auto _ : state) {
    for (size_t i = 0; i < patches.size(); ++i) {
      for (int r = 0; r < repeat; ++r) {
        const auto t0 = Clock::now();
        const int calls = work(patches[i]);
        const auto t1 = Clock::now();
        samples[i].push_back(std::chrono::duration<float, std::micro>(t1 - t0).count() /
                             static_cast<float>(calls));
      }
    }
  }
  std::vector<double> medians;
  double sum = 0;
  for (auto& s : samples) {
    if (s.empty()) continue;
    std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
    medians.push_back(s[s.size() / 2]);
    sum += medians.back();
  }
  if (medians.empty()) return;
  std::nth_element(medians.begin(), medians.begin() + medians.size() / 2, medians.end());
  state.counters["median_us"] = medians[medians.size() / 2];
  state.counters["mean_us"] = sum / static_cast<double>(medians.size());
  state.counters["patches"] = static_cast<double>(patches.size());
  // CPU time per patch (less disturbed by other processes than the wall-clock medians).
  state.counters["cpu_per_patch"] = benchmark::Counter(
      static_cast<double>(patches.size() * repeat),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// The reference cost of merely writing F quads into preallocated arrays: each quad of the
// patch's face count gets four vertex ids from a row-major grid numbering.
int fill_quads_baseline(const Prepared& p, std::vector<qp::Quad>& out) {
  const int f = static_cast<int>(p.topology.faces.size());
  const int width = std::max(1, static_cast<int>(p.sides[0]));
  for (int k = 0; k < f; ++k) {
    const int row = k / width, col = k - row * width;
    const int a = row * (width + 1) + col;
    out[k] = {a, a + 1, a + width + 2, a + width + 1};
  }
  benchmark::DoNotOptimize(out.data());
  benchmark::ClobberMemory();
  return 1;
}

void register_all(const std::string& set, const std::vector<Sides>& inputs) {
  auto patches = std::make_shared<std::vector<Prepared>>();
  for (const auto& s : inputs) patches->push_back(prepare(s));
  auto add = [&](const std::string& name, Work work, int repeat = 1) {
    benchmark::RegisterBenchmark(("BM_" + name + "/" + set).c_str(), [patches, work, repeat](
                                                                         benchmark::State& st) {
      run_timed(st, *patches, work, repeat);
    })->Unit(benchmark::kMicrosecond);
  };
  add("select_default", [](const Prepared& p) {
    benchmark::DoNotOptimize(qp::select_default(p.sides));
    return 1;
  });
  add("build_topology", [](const Prepared& p) {
    benchmark::DoNotOptimize(
        qp::build_topology(*p.pattern, p.choice.variables, p.choice.permutation));
    return 1;
  });
  add("place_vertices", [](const Prepared& p) {
    auto boundary = qp::boundary_positions(p.sides, {});
    benchmark::DoNotOptimize(qp::place_vertices(p.topology, *boundary));
    return 1;
  });
  // The two geometries through the options overload (boundary included, one thread):
  // "laplacian" must cost what place_vertices does, "smooth" is the default's positions step.
  add("place_vertices_laplacian", [](const Prepared& p) {
    auto boundary = qp::boundary_positions(p.sides, {}, qp::Geometry::kLaplacian);
    qp::PositionOptions opts;
    opts.context.geometry = qp::Geometry::kLaplacian;
    opts.context.threads = 1;
    benchmark::DoNotOptimize(qp::place_vertices(p.topology, *boundary, opts));
    return 1;
  });
  add("place_vertices_smooth", [](const Prepared& p) {
    auto boundary = qp::boundary_positions(p.sides, {}, qp::Geometry::kSmooth);
    qp::PositionOptions opts;  // as the fill stage sets them for the default boundary
    opts.context.threads = 1;
    opts.convex_boundary = true;
    benchmark::DoNotOptimize(qp::place_vertices(p.topology, *boundary, opts));
    return 1;
  });
  add("place_vertices_2threads", [](const Prepared& p) {
    auto boundary = qp::boundary_positions(p.sides, {});
    benchmark::DoNotOptimize(qp::place_vertices(p.topology, *boundary, 2));
    return 1;
  });
  // "All of it" with the default options (a large patch's positions may use two threads),
  // and the same on one thread.
  add("quadrangulate", [](const Prepared& p) {
    benchmark::DoNotOptimize(qp::testing::solve_patch(p.sides));
    return 1;
  });
  add("quadrangulate_1thread", [](const Prepared& p) {
    qp::PatchRequest opts;
    opts.context.threads = 1;
    benchmark::DoNotOptimize(qp::testing::solve_patch(p.sides, opts));
    return 1;
  });
  // Both again, each patch timed five times in a row (the reference harness's method).
  add(
      "quadrangulate_repeated",
      [](const Prepared& p) {
        benchmark::DoNotOptimize(qp::testing::solve_patch(p.sides));
        return 1;
      },
      5);
  add(
      "quadrangulate_1thread_repeated",
      [](const Prepared& p) {
        qp::PatchRequest opts;
        opts.context.threads = 1;
        benchmark::DoNotOptimize(qp::testing::solve_patch(p.sides, opts));
        return 1;
      },
      5);
  // The same with a warm selection cache (the API's default): the first pass fills it.
  static qp::SelectionCache cache(qp::SelectionCache::kDefaultCapacity);
  add("select_default_cached", [](const Prepared& p) {
    benchmark::DoNotOptimize(qp::select_default(p.sides, &cache));
    return 1;
  });
  add("quadrangulate_cached", [](const Prepared& p) {
    qp::PatchRequest opts;
    opts.context.selection_cache = &cache;
    benchmark::DoNotOptimize(qp::testing::solve_patch(p.sides, opts));
    return 1;
  });
  add("adjust", [](const Prepared& p) {
    // One adjust = one call; every variable is increased in turn and the time divided.
    const int m = static_cast<int>(p.choice.variables.size());
    for (int k = 0; k < m; ++k)
      benchmark::DoNotOptimize(qp::adjust(p.sides, p.choice, k, qp::Direction::kIncrease));
    return m;
  });
  add("list_alternatives", [](const Prepared& p) {
    benchmark::DoNotOptimize(qp::list_alternatives(p.sides));
    return 1;
  });
  size_t max_faces = 0;
  for (const auto& p : *patches) max_faces = std::max(max_faces, p.topology.faces.size());
  auto buffer = std::make_shared<std::vector<qp::Quad>>(max_faces + 1);
  add("fill_quads_baseline",
      [buffer](const Prepared& p) { return fill_quads_baseline(p, *buffer); });
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  // QP_ILP=glpk: GLPK for every program (IlpMethod::kGlpk); default the exact solver first.
  if (const char* m = std::getenv("QP_ILP"); m && std::string(m) == "glpk") {
    qp::set_ilp_method(qp::IlpMethod::kGlpk);
  }
  const auto sets = read_inputs(QP_BENCH_INPUTS);
  for (const auto& [name, inputs] : sets) {
    if (name == "specific") {
      for (const auto& s : inputs) {
        if (s.size() >= 3 || qp::select_default(s).ok()) register_all(label(s), {s});
      }
    } else {
      register_all(name, inputs);
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
