// The regularity term of the network counts: a grid of four-sided patches whose opposite
// curves differ slightly becomes regular (no interior singularity); every answer keeps the
// constraints, never has a higher objective than the regularity-0 optimum it starts from,
// reports its fills' irregularity truthfully and a lower bound that an exhaustive search
// confirms; weight 0 leaves the exact L1 optimum alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "network_cages.h"
#include "qp/core/network/counts.h"
#include "qp/core/network/network.h"

namespace qp {
namespace {

using testing::grid_network;
using testing::random_counts;

void expect_valid(const CountProblem& pb, const std::vector<int>& counts) {
  ASSERT_EQ(counts.size(), pb.targets.size());
  for (std::size_t c = 0; c < counts.size(); ++c) {
    EXPECT_GE(counts[c], 1);
    if (pb.fixed[c]) {
      EXPECT_EQ(counts[c], pb.fixed[c]) << "curve " << c;
    }
  }
  for (const auto& list : pb.patch_curves) {
    long long total = 0;
    for (int c : list) total += counts[c];
    EXPECT_EQ(total % 2, 0);
    EXPECT_GE(total, 4);
  }
}

// The fills' irregularity of these counts, recomputed patch by patch (3 to 6 sides).
int fills_irregularity(const CountProblem& pb, const std::vector<int>& counts,
                       const PatchIrregularity& irr) {
  int total = 0;
  for (const auto& list : pb.patch_curves) {
    if (list.size() < 3 || list.size() > 6) continue;
    std::vector<int> sides;
    for (int c : list) sides.push_back(counts[c]);
    const int v = irr(sides);
    EXPECT_GE(v, 0);
    total += v;
  }
  return total;
}

double deviation_of(const CountProblem& pb, const std::vector<int>& counts) {
  double d = 0;
  for (std::size_t c = 0; c < counts.size(); ++c) d += std::abs(counts[c] - pb.targets[c]);
  return d;
}

TEST(NetworkRegularity, a_grid_of_quads_with_slightly_unequal_opposite_curves_becomes_regular) {
  int irregular_at_zero = 0;
  for (unsigned seed = 0; seed < 6; ++seed) {
    NetworkRequest r = grid_network(4, 3, 0.06, seed);
    r.edge_length = 1 / 4.5;  // targets about 4.5 +- 0.4: rounding gives unequal opposites
    NetworkRequest plain = r;
    plain.regularity = 0;
    auto s0 = solve_network(plain);
    ASSERT_TRUE(s0.ok()) << s0.error().message;
    // Weight 0: the exact L1 optimum, as the counts program alone gives it.
    auto graph = build_network(plain);
    ASSERT_TRUE(graph.ok());
    graph->problem.regularity = 0;
    auto exact = solve_counts(graph->problem);
    ASSERT_TRUE(exact.ok());
    EXPECT_EQ(s0->counts.counts, exact->counts);
    EXPECT_TRUE(s0->counts.optimal);
    ASSERT_TRUE(s0->quality.has_value());
    if (s0->quality->irregular_vertices > 0) ++irregular_at_zero;

    r.regularity = 1.0;
    auto s1 = solve_network(r);
    ASSERT_TRUE(s1.ok()) << s1.error().message;
    for (std::size_t p = 0; p < r.patches.size(); ++p) {
      const auto& sides = s1->patches[p].sides;
      ASSERT_EQ(sides.size(), 4u);
      EXPECT_EQ(sides[0], sides[2]) << "seed " << seed << " patch " << p;
      EXPECT_EQ(sides[1], sides[3]) << "seed " << seed << " patch " << p;
      EXPECT_EQ(s1->patches[p].irregular_count, 0) << "seed " << seed << " patch " << p;
    }
    ASSERT_TRUE(s1->quality.has_value());
    EXPECT_EQ(s1->quality->irregular_vertices, 0) << "seed " << seed;
    EXPECT_EQ(s1->quality->max_valence, 4) << "seed " << seed;
    EXPECT_EQ(s1->counts.irregularity, 0);
    // Regular counts cost deviation: never less than the L1 optimum.
    EXPECT_GE(s1->counts.deviation, s0->counts.deviation - 1e-9);
    expect_valid(graph->problem, s1->counts.counts);
  }
  // The grids are made so that plain rounding leaves singularities.
  EXPECT_GE(irregular_at_zero, 4);
}

TEST(NetworkRegularity, keeps_the_constraints_and_never_raises_the_objective) {
  const PatchIrregularity irr = fill_irregularity();
  int improved = 0, programs = 0;
  const auto check = [&](const CountProblem& base, double w, const std::string& what) {
    CountProblem pb = base;
    pb.regularity = 0;
    auto start = solve_counts(pb);
    if (!start.ok()) return;  // fixed counts without a valid total
    pb.regularity = w;
    auto got = solve_counts(pb);
    ASSERT_TRUE(got.ok()) << what;
    ++programs;
    expect_valid(pb, got->counts);
    const int irregularity = fills_irregularity(pb, got->counts, irr);
    const int start_irregularity = fills_irregularity(pb, start->counts, irr);
    EXPECT_EQ(got->irregularity, irregularity) << what;
    EXPECT_EQ(got->irregularity_start, start_irregularity) << what;
    EXPECT_NEAR(got->deviation, deviation_of(pb, got->counts), 1e-9) << what;
    if (pb.previous.empty() ||
        std::all_of(pb.previous.begin(), pb.previous.end(), [](int v) { return v == 0; })) {
      EXPECT_NEAR(got->objective, got->deviation + w * irregularity, 1e-5) << what;
      EXPECT_LE(got->objective, start->deviation + w * start_irregularity + 1e-5) << what;
    } else {
      // With previous counts the distance to them stays the exact minimum.
      EXPECT_EQ(got->distance, start->distance) << what;
      EXPECT_LE(got->deviation + w * irregularity, start->deviation + w * start_irregularity + 1e-5)
          << what;
    }
    EXPECT_LE(got->lower_bound, got->objective + 1e-5) << what;
    EXPECT_EQ(got->optimal, got->gap == 0) << what;
    if (got->irregularity < start_irregularity) ++improved;
    // The same program gives the same counts.
    auto again = solve_counts(pb);
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(again->counts, got->counts) << what;
  };
  for (unsigned seed = 0; seed < 60; ++seed) {
    const CountProblem pb =
        random_counts(2 + static_cast<int>(seed % 6), static_cast<int>(seed % 3), seed, 0.1);
    check(pb, seed % 2 ? 0.5 : 2.0, "random program " + std::to_string(seed));
  }
  for (unsigned seed = 200; seed < 240; ++seed) {
    // An earlier answer (the regularity-0 counts moved here and there) and a fix.
    CountProblem pb = random_counts(3 + static_cast<int>(seed % 5), 0, seed, 0.0);
    auto plain = solve_counts(pb);
    ASSERT_TRUE(plain.ok());
    pb.previous = plain->counts;
    for (std::size_t c = 0; c < pb.previous.size(); c += 3) pb.previous[c] += 1 + (c % 2);
    pb.fixed.assign(pb.targets.size(), 0);
    pb.fixed[seed % pb.targets.size()] = plain->counts[seed % pb.targets.size()] + 2;
    check(pb, 1000.0, "previous " + std::to_string(seed));
  }
  for (unsigned seed = 0; seed < 3; ++seed) {
    NetworkRequest r = grid_network(8, 6, 0.2, seed, 0.15, 0.1);
    r.edge_length = 0.3;
    auto graph = build_network(r);
    ASSERT_TRUE(graph.ok());
    check(graph->problem, 0.5, "tiling " + std::to_string(seed));
  }
  EXPECT_GT(programs, 40);
  EXPECT_GT(improved, 5);
}

// Exhaustive minimum of deviation + w * fills' irregularity over every count within one of
// the rounded target (fixed curves at their count): the lower bound must not exceed it.
struct ExhaustiveRegularity {
  const CountProblem& pb;
  const PatchIrregularity& irr;
  std::map<std::vector<int>, int> memo;
  std::vector<int> x;
  double best = std::numeric_limits<double>::infinity();

  ExhaustiveRegularity(const CountProblem& p, const PatchIrregularity& f) : pb(p), irr(f) {
    x.assign(pb.targets.size(), 0);
    search(0);
  }
  void search(std::size_t c) {
    if (c == x.size()) {
      double value = deviation_of(pb, x);
      for (const auto& list : pb.patch_curves) {
        long long total = 0;
        std::vector<int> sides;
        for (int k : list) {
          total += x[k];
          sides.push_back(x[k]);
        }
        if (total % 2 != 0 || total < 4) return;
        if (list.size() < 3 || list.size() > 6) continue;
        auto it = memo.find(sides);
        if (it == memo.end()) it = memo.emplace(sides, irr(sides)).first;
        if (it->second < 0) return;
        value += pb.regularity * it->second;
      }
      best = std::min(best, value);
      return;
    }
    const int r = std::max(1, static_cast<int>(std::lround(pb.targets[c])));
    int lo = std::max(1, r - 1), hi = r + 1;
    if (pb.fixed[c]) lo = hi = pb.fixed[c];
    for (int v = lo; v <= hi; ++v) {
      x[c] = v;
      search(c + 1);
    }
  }
};

TEST(NetworkRegularity, the_lower_bound_is_below_the_exhaustive_optimum) {
  const PatchIrregularity irr = fill_irregularity();
  int compared = 0;
  for (unsigned seed = 100; seed < 160; ++seed) {
    CountProblem pb = random_counts(1 + static_cast<int>(seed % 3), 0, seed, 0.1);
    if (pb.targets.size() > 10) continue;
    pb.regularity = 1.0;
    auto got = solve_counts(pb);
    if (!got.ok()) continue;
    ExhaustiveRegularity ref(pb, irr);
    if (!std::isfinite(ref.best)) continue;
    EXPECT_LE(got->lower_bound, ref.best + 1e-5) << "seed " << seed;
    ++compared;
  }
  EXPECT_GT(compared, 20);
}

}  // namespace
}  // namespace qp
