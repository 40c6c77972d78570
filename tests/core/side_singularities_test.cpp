// Singularities on a side (rank.h): the ranking key between the irregular count and quality,
// its count for catalogue choices without building them, the ranking chain (patterns up to
// six sides under fewest_singularities and quality, decompositions above), the paper's default
// untouched, and the answer's verdict when the counts leave no other way.
#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/choose/choose_layout.h"
#include "qp/core/decompose/decompose.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/quality/rank.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/solve.h"
#include "qp/core/topology/build_topology.h"
#include "side_box.h"

namespace {

// The count recomputed from an answer's mesh.
int on_sides(const qp::Quadrangulation& q) {
  qp::Topology t;
  t.num_vertices = static_cast<int>(q.mesh.vertices.size());
  t.corners = q.mesh.corners;
  t.sides = q.mesh.sides;
  t.singularities = q.singularities;
  return qp::side_singularities(t);
}

// The answer of solve() for `sides` under `prefer` (default boundary and positions).
qp::Result<qp::Quadrangulation> fill(const std::vector<int>& sides, qp::Prefer prefer) {
  qp::PatchRequest r;
  r.sides = sides;
  r.prefer = prefer;
  auto s = qp::solve(r);
  if (!s) return s.error();
  return std::move(s->patch);
}

std::tuple<int, int, int> valences(const qp::RankKey& k) {
  return {k.max_valence, k.valence_excess, k.irregular};
}

TEST(SideSingularities, count_inside_sides_only) {
  qp::Topology t;
  t.num_vertices = 9;
  t.corners = {0, 2, 4, 6};
  t.sides = {{0, 1, 2}, {2, 3, 4}, {4, 5, 6}, {6, 7, 0}};
  t.singularities = {{0, 3}, {3, 5}, {5, 3}, {8, 5}};  // a corner, two inside sides, interior
  EXPECT_EQ(qp::side_singularities(t), 2);
  EXPECT_EQ(qp::rank_key(t).side_singularities, 2);
  EXPECT_EQ(qp::rank_key(t).irregular, 4);
}

TEST(SideSingularities, rank_after_the_irregular_count_and_before_quality) {
  qp::RankKey a, b;
  a.max_valence = b.max_valence = 5;
  a.valence_excess = b.valence_excess = a.irregular = b.irregular = 3;
  a.side_singularities = 0;
  b.side_singularities = 1;
  b.min_scaled_jacobian = 0.9;  // better positions do not outweigh a singularity on a side
  EXPECT_TRUE(qp::rank_before(a, b));
  EXPECT_FALSE(qp::rank_before(b, a));
  EXPECT_TRUE(qp::same_valences(a, b));
  EXPECT_FALSE(qp::same_counts(a, b));
  b.irregular = 2;  // fewer irregular vertices still come first
  b.valence_excess = 2;
  EXPECT_TRUE(qp::rank_before(b, a));
}

TEST(SideSingularities, a_catalogue_choice_counts_without_being_built) {
  std::mt19937 rng(7);
  int checked = 0, nonzero = 0;
  for (const qp::Pattern& p : qp::patterns()) {
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<long long> v(p.num_params);
      // Many zeros: they leave singular vertices on the sides.
      for (auto& x : v) x = rng() % 3 == 0 ? 0 : static_cast<long long>(rng() % 4);
      for (int perm : {0, p.num_sides + 1}) {
        const qp::Topology t = qp::build_topology(p, v, perm % (2 * p.num_sides));
        const int want = qp::side_singularities(t);
        EXPECT_EQ(qp::pattern_side_singularities(p, v), want)
            << p.key() << " " << ::testing::PrintToString(v);
        nonzero += want > 0;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(nonzero, 100);
}

template <class F>
void for_box(int n, int max_side, F f) {
  std::vector<int> l(n, 1);
  while (true) {
    int total = 0;
    for (int x : l) total += x;
    if (total % 2 == 0) f(l);
    if (!qp::testing::next_in_box(l, max_side, 1)) break;
  }
}

TEST(SideSingularities, up_to_six_sides_the_ranking_and_quality_take_the_key) {
  int paper_with = 0, fewest_with = 0, quality_with = 0;
  for (int n = 3; n <= 6; ++n) {
    for_box(n, n <= 4 ? 5 : 3, [&](const std::vector<int>& l) {
      auto paper = fill(l, qp::Prefer::kPaper);
      auto f = fill(l, qp::Prefer::kFewestSingularities);
      auto q = fill(l, qp::Prefer::kQuality);
      ASSERT_TRUE(paper && f && q) << ::testing::PrintToString(l);
      // The paper's default is the selection itself, whatever the key.
      EXPECT_EQ(paper->choice, *qp::select_default(l));
      auto ranked = qp::ranked_layouts(l);
      ASSERT_TRUE(ranked);
      // Ranked best first with the key; the first's count is that of the mesh it builds.
      for (size_t i = 1; i < ranked->size(); ++i) {
        EXPECT_FALSE(qp::rank_before((*ranked)[i].rank, (*ranked)[i - 1].rank));
      }
      const auto& first = ranked->front();
      EXPECT_EQ(first.rank.side_singularities, on_sides(*f)) << ::testing::PrintToString(l);
      // Nothing with valences as good has fewer on the sides.
      for (const auto& r : *ranked) {
        if (valences(r.rank) <= valences(first.rank)) {
          EXPECT_GE(r.rank.side_singularities, first.rank.side_singularities);
        }
      }
      // quality: the paper's default is one of its candidates when it has the fewest
      // irregular vertices; unless it folds, quality puts no more on the sides.
      if (paper->irregular_count == q->irregular_count && paper->quality &&
          paper->quality->inverted_quads == 0) {
        EXPECT_LE(on_sides(*q), on_sides(*paper)) << ::testing::PrintToString(l);
      }
      paper_with += on_sides(*paper) > 0;
      fewest_with += on_sides(*f) > 0;
      quality_with += on_sides(*q) > 0;
    });
  }
  std::cout << "inputs with a singularity on a side: paper " << paper_with << ", fewest "
            << fewest_with << ", quality " << quality_with << "\n";
  EXPECT_LT(fewest_with, paper_with);
  EXPECT_LT(quality_with, paper_with);
}

TEST(SideSingularities, above_six_sides_the_default_keeps_them_off_where_the_search_can) {
  // Each had one on a side before the key; the search finds layouts at the index bound with
  // none (more templates when the first sixteen have none).
  for (const auto& l : std::vector<std::vector<int>>{
           {2, 6, 3, 4, 2, 6, 7}, {8, 6, 5, 4, 4, 3, 2}, {3, 8, 7, 2, 2, 8, 2, 2}}) {
    auto ranked = qp::ranked_decompositions(l);
    ASSERT_TRUE(ranked);
    const auto& best = ranked->front();
    EXPECT_EQ(best.rank.max_valence, 5);
    EXPECT_EQ(best.rank.irregular, static_cast<int>(l.size()) - 4);
    EXPECT_EQ(best.rank.side_singularities, 0) << ::testing::PrintToString(l);
    EXPECT_EQ(qp::side_singularities(best.decomposition.topology), 0);
    for (size_t i = 1; i < ranked->size(); ++i) {
      EXPECT_FALSE(qp::rank_before((*ranked)[i].rank, (*ranked)[i - 1].rank));
    }
    qp::PatchRequest r;
    r.sides = l;
    auto s = qp::solve(r);
    ASSERT_TRUE(s);
    EXPECT_FALSE(s->side_singularities.has_value());
    EXPECT_EQ(on_sides(s->patch), 0);
  }
}

TEST(SideSingularities, the_answer_says_when_the_counts_leave_no_other_way) {
  for (const auto& l : std::vector<std::vector<int>>{{1, 1, 1, 3}, {1, 2, 1, 2, 2}}) {
    qp::PatchRequest r;
    r.sides = l;
    r.prefer = qp::Prefer::kFewestSingularities;
    auto s = qp::solve(r);
    ASSERT_TRUE(s);
    ASSERT_TRUE(s->side_singularities) << ::testing::PrintToString(l);
    EXPECT_EQ(s->side_singularities->count, on_sides(s->patch));
    ASSERT_TRUE(s->side_singularities->forced);
    EXPECT_TRUE(*s->side_singularities->forced);
    // The paper's default is not the ranking's choice: the count, no verdict.
    r.prefer = qp::Prefer::kPaper;
    auto paper = qp::solve(r);
    ASSERT_TRUE(paper && paper->side_singularities);
    EXPECT_FALSE(paper->side_singularities->forced.has_value());
  }
  // Where the paper's layout has one and the ranking none, the ranking's answer has no block.
  int avoided = 0;
  for_box(5, 3, [&](const std::vector<int>& l) {
    qp::PatchRequest r;
    r.sides = l;
    auto paper = qp::solve(r);
    r.prefer = qp::Prefer::kFewestSingularities;
    auto fewest = qp::solve(r);
    ASSERT_TRUE(paper && fewest);
    if (paper->side_singularities && !fewest->side_singularities) ++avoided;
    if (fewest->side_singularities) {
      EXPECT_EQ(fewest->side_singularities->count, on_sides(fewest->patch));
    }
  });
  EXPECT_GT(avoided, 0);
}

}  // namespace
