// Layouts above six sides: histograms of the default layout's largest valence and of its
// irregular count against the index bound N - 4, for the chain search alone
// (DecomposeOptions::chain_search_only) and for the default (the chord search ranked by
// rank.h), over a fixed random set; and the time of the default layout per patch.
//   build/bin/qp_layout_bench                 the 600-input set (N = 7..16, sides 2..8)
//   build/bin/qp_layout_bench --timing        also the N <= 16, sides <= 12 timing set
//   build/bin/qp_layout_bench --sides 4,4,4,4,4,4,4,4   one input, both searches
//   build/bin/qp_layout_bench --prefer        N <= 6: straight corners and irregular counts
//                                             per preference (random200, 5,000 random inputs)
//   build/bin/qp_layout_bench --side-singularities [--per-input]
//                                             the default layout of 300 random inputs (N =
//                                             7..16, sides 2..8): singularities on a side,
//                                             largest valence, irregular count, time
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "qp/core/decompose/decompose.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/quality/quality.h"
#include "qp/core/quality/rank.h"
#include "solve_patch.h"

namespace {

using Clock = std::chrono::steady_clock;

// `count` inputs: N uniform in n_lo..n_hi, sides uniform in lo..hi, even totals (fixed seed).
std::vector<std::vector<int>> random_set(unsigned seed, int count, int n_lo, int n_hi, int lo,
                                         int hi) {
  std::mt19937 rng(seed);
  std::vector<std::vector<int>> out;
  while (static_cast<int>(out.size()) < count) {
    const int n = n_lo + static_cast<int>(rng() % (n_hi - n_lo + 1));
    std::vector<int> l(n);
    int total = 0;
    for (auto& x : l) {
      x = lo + static_cast<int>(rng() % (hi - lo + 1));
      total += x;
    }
    if (total % 2 != 0) continue;
    out.push_back(l);
  }
  return out;
}

struct Outcome {
  qp::RankKey key;
  double ms = 0;
};

// The first layout with its quality (as the ranking measures it) and the wall time: of the
// default search, or of the chain search alone.
Outcome run(const std::vector<int>& sides, bool chains_only) {
  qp::DecomposeOptions opts;
  opts.chain_search_only = chains_only;
  const auto t0 = Clock::now();
  auto ranked = qp::ranked_decompositions(sides, opts);
  Outcome o;
  if (!ranked || ranked->empty()) return o;
  auto& best = ranked->front();
  // Quality of the chosen layout (the chain search's own order does not measure it).
  if (!best.quality) {
    auto q = qp::fill_patch(sides, best.decomposition);
    if (q && q->quality) {
      best.rank.min_scaled_jacobian = q->quality->min_scaled_jacobian;
      best.rank.mean_scaled_jacobian = q->quality->mean_scaled_jacobian;
    }
  }
  o.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  o.key = best.rank;
  return o;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

void histogram(const char* title, const std::map<int, int>& h, int total) {
  std::printf("%s\n", title);
  for (const auto& [k, c] : h) std::printf("  %3d: %5d (%5.1f %%)\n", k, c, 100.0 * c / total);
}

std::string show(const std::vector<int>& l) {
  std::ostringstream o;
  for (size_t i = 0; i < l.size(); ++i) o << (i ? "," : "") << l[i];
  return o.str();
}

// The random200 list of bench_inputs.txt.
std::vector<std::vector<int>> random200() {
  std::ifstream in(QP_BENCH_INPUTS);
  std::vector<std::vector<int>> out;
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) {
      inside = line.rfind("# random200", 0) == 0;
      continue;
    }
    if (!inside || line.empty()) continue;
    std::stringstream ls(line);
    std::vector<int> l;
    for (int x; ls >> x;) l.push_back(x);
    out.push_back(l);
  }
  return out;
}

// Per preference: inputs with a straight corner, mean irregular count, min SJ below 0.2,
// median time.
void prefer_table(const char* name, const std::vector<std::vector<int>>& set) {
  std::printf("%s (%zu inputs)\n", name, set.size());
  std::printf("  %-22s %9s %9s %9s %9s %9s\n", "prefer", "straight", "irregular", "sj<0.2",
              "mean sj", "ms/patch");
  int paper_straight = 0;
  for (auto p : {qp::Prefer::kPaper, qp::Prefer::kFewestSingularities, qp::Prefer::kQuality}) {
    qp::PatchRequest opts;
    opts.prefer = p;
    int straight = 0, poor = 0;
    double irregular = 0, sj = 0;
    std::vector<double> ms;
    for (const auto& l : set) {
      const auto t0 = Clock::now();
      auto q = qp::testing::solve_patch(l, opts);
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      if (!q || !q->quality) continue;
      straight += q->quality->straight_corners > 0;
      poor += q->quality->min_scaled_jacobian < qp::kPoorQuality;
      irregular += static_cast<double>(q->singularities.size());
      sj += q->quality->min_scaled_jacobian;
    }
    if (p == qp::Prefer::kPaper) paper_straight = straight;
    const char* label = p == qp::Prefer::kPaper                 ? "paper"
                        : p == qp::Prefer::kFewestSingularities ? "fewest_singularities"
                                                                : "quality";
    std::printf("  %-22s %9d %9.3f %9d %9.3f %9.3f", label, straight, irregular / set.size(), poor,
                sj / set.size(), median(ms));
    if (p != qp::Prefer::kPaper && paper_straight > 0) {
      std::printf("  (straight: %.0f %% of paper)", 100.0 * straight / paper_straight);
    }
    std::printf("\n");
  }
}

// Singularities on a side of the default layout over the 300 inputs: how many inputs have
// one, how many of all singularities they are, with the largest valence and the irregular
// count beside them (the figures of bench/README.md); one line per input with `per_input`.
void side_singularity_table(bool per_input) {
  const auto set = random_set(20240612, 300, 7, 16, 2, 8);
  int with_side = 0, on_sides = 0, singular = 0;
  std::map<int, int> max_valence, excess;
  std::vector<double> ms;
  for (const auto& l : set) {
    const auto t0 = Clock::now();
    auto q = qp::testing::solve_patch(l, qp::PatchRequest{});
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    if (!q) {
      std::printf("error: %s: %s\n", show(l).c_str(), q.error().message.c_str());
      continue;
    }
    qp::Topology t;
    t.num_vertices = static_cast<int>(q->mesh.vertices.size());
    t.sides = q->mesh.sides;
    t.corners = q->mesh.corners;
    t.singularities = q->singularities;
    const int side = qp::side_singularities(t);
    const qp::RankKey key = qp::rank_key(q->singularities);
    with_side += side > 0;
    on_sides += side;
    singular += key.irregular;
    ++max_valence[key.max_valence];
    ++excess[key.irregular - (static_cast<int>(l.size()) - 4)];
    if (per_input) {
      std::printf("%s: max %d irregular %d on sides %d\n", show(l).c_str(), key.max_valence,
                  key.irregular, side);
    }
  }
  const int total = static_cast<int>(set.size());
  std::printf("%d inputs, N = 7..16, sides 2..8, seed 20240612 (the first 300 of the set)\n",
              total);
  std::printf("inputs with a singularity on a side: %d (%.1f %%)\n", with_side,
              100.0 * with_side / total);
  std::printf("singularities on a side: %d of %d (%.1f %%)\n", on_sides, singular,
              100.0 * on_sides / singular);
  histogram("largest valence:", max_valence, total);
  histogram("irregular vertices - (N - 4):", excess, total);
  std::printf("median ms per patch: %.2f\n", median(ms));
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--side-singularities") {
      bool per_input = false;
      for (int j = 1; j < argc; ++j) per_input = per_input || std::string(argv[j]) == "--per-input";
      side_singularity_table(per_input);
      return 0;
    }
    if (std::string(argv[i]) == "--prefer") {
      prefer_table("random200", random200());
      prefer_table("random 5000, N = 3..6, sides 1..12, seed 11",
                   random_set(11, 5000, 3, 6, 1, 12));
      return 0;
    }
  }
  bool timing = false;
  std::vector<std::vector<int>> set;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--timing") timing = true;
    if (a == "--sides" && i + 1 < argc) {
      std::vector<int> l;
      std::stringstream in(argv[++i]);
      for (std::string tok; std::getline(in, tok, ',');) l.push_back(std::stoi(tok));
      set.push_back(l);
    }
  }
  const bool single = !set.empty();
  if (!single) set = random_set(20240612, 600, 7, 16, 2, 8);
  std::map<int, int> before_max, after_max, before_excess, after_excess;
  int worse = 0, better = 0, at_bound_before = 0, at_bound_after = 0;
  double sj_before = 0, sj_after = 0;
  int poor_before = 0, poor_after = 0;
  std::map<int, std::vector<double>> ms_before, ms_after;
  for (const auto& l : set) {
    const int n = static_cast<int>(l.size());
    const Outcome b = run(l, true);
    const Outcome a = run(l, false);
    ++before_max[b.key.max_valence];
    ++after_max[a.key.max_valence];
    ++before_excess[b.key.irregular - (n - 4)];
    ++after_excess[a.key.irregular - (n - 4)];
    at_bound_before += b.key.max_valence <= 5 && b.key.irregular == n - 4;
    at_bound_after += a.key.max_valence <= 5 && a.key.irregular == n - 4;
    // Compare by the ranking alone (valences, then quality), not by the fixed order.
    qp::RankKey ka = a.key, kb = b.key;
    ka.decomposed = kb.decomposed = true;
    ka.order_by = kb.order_by = ka.then_by = kb.then_by = 0;
    if (qp::rank_before(kb, ka)) {
      ++worse;
      std::printf(
          "worse: %s before max %d excess %d irregular %d sj %.3f, after max %d "
          "excess %d irregular %d sj %.3f\n",
          show(l).c_str(), kb.max_valence, kb.valence_excess, kb.irregular,
          kb.min_scaled_jacobian.value_or(-9), ka.max_valence, ka.valence_excess, ka.irregular,
          ka.min_scaled_jacobian.value_or(-9));
    }
    if (qp::rank_before(ka, kb)) ++better;
    if (!(a.key.max_valence <= 5 && a.key.irregular == n - 4)) {
      std::printf("off the bound: %s after max %d irregular %d\n", show(l).c_str(),
                  a.key.max_valence, a.key.irregular);
    }
    sj_before += b.key.min_scaled_jacobian.value_or(0);
    sj_after += a.key.min_scaled_jacobian.value_or(0);
    poor_before += b.key.min_scaled_jacobian.value_or(0) < 0.2;
    poor_after += a.key.min_scaled_jacobian.value_or(0) < 0.2;
    ms_before[n].push_back(b.ms);
    ms_after[n].push_back(a.ms);
    if (single) {
      std::printf(
          "%s: before max %d irregular %d sj %.3f (%.1f ms); after max %d irregular %d "
          "sj %.3f (%.1f ms)\n",
          show(l).c_str(), b.key.max_valence, b.key.irregular,
          b.key.min_scaled_jacobian.value_or(-9), b.ms, a.key.max_valence, a.key.irregular,
          a.key.min_scaled_jacobian.value_or(-9), a.ms);
    }
  }
  if (single) return 0;
  const int total = static_cast<int>(set.size());
  std::printf("%d inputs, N = 7..16, sides 2..8, seed 20240612\n", total);
  histogram("largest valence, before:", before_max, total);
  histogram("largest valence, after:", after_max, total);
  histogram("irregular vertices - (N - 4), before:", before_excess, total);
  histogram("irregular vertices - (N - 4), after:", after_excess, total);
  std::printf(
      "at the bound (max valence 5, N - 4 irregular): before %d (%.1f %%), after %d "
      "(%.1f %%)\n",
      at_bound_before, 100.0 * at_bound_before / total, at_bound_after,
      100.0 * at_bound_after / total);
  std::printf("after ranks better than before: %d, worse: %d\n", better, worse);
  std::printf(
      "min scaled Jacobian of the default layout: mean before %.3f, after %.3f; below "
      "0.2: before %d, after %d\n",
      sj_before / total, sj_after / total, poor_before, poor_after);
  std::printf("median ms per patch (before / after), by N:\n");
  std::vector<double> all_b10, all_a10, all_b, all_a;
  for (const auto& [n, v] : ms_after) {
    std::printf("  N=%2d: %7.2f / %7.2f\n", n, median(ms_before[n]), median(v));
    for (double x : ms_before[n]) (n <= 10 ? all_b10 : all_b).push_back(x);
    for (double x : v) (n <= 10 ? all_a10 : all_a).push_back(x);
  }
  std::printf("  N<=10: %7.2f / %7.2f\n", median(all_b10), median(all_a10));
  all_b.insert(all_b.end(), all_b10.begin(), all_b10.end());
  all_a.insert(all_a.end(), all_a10.begin(), all_a10.end());
  std::printf("  N<=16: %7.2f / %7.2f\n", median(all_b), median(all_a));
  if (timing) {
    const auto big = random_set(77, 100, 7, 16, 1, 12);
    std::vector<double> t10, t16;
    for (const auto& l : big) {
      const Outcome a = run(l, false);
      (l.size() <= 10 ? t10 : t16).push_back(a.ms);
    }
    std::vector<double> all = t10;
    all.insert(all.end(), t16.begin(), t16.end());
    std::printf(
        "timing set (100 inputs, N = 7..16, sides 1..12): median %.2f ms (N <= 10: %.2f ms, "
        "N = 11..16: %.2f ms), max %.2f ms\n",
        median(all), median(t10), median(t16), *std::max_element(all.begin(), all.end()));
  }
  return 0;
}
