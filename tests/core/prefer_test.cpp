// Preferences for N <= 6 (PatchRequest::prefer) and the ranked alternatives: the
// paper's default stays bit-identical, fewest_singularities never ranks below it, quality
// keeps singularities off straight sides where a layout with as few irregular vertices can.
#include <gtest/gtest.h>

#include "mesh_checks.h"
#include "qp/core/catalogue/catalogue.h"
#include "qp/core/choose/choose_layout.h"
#include "qp/core/explore/explore.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/quality/rank.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"
#include "side_box.h"
#include "solve_patch.h"

namespace {

qp::PatchRequest with(qp::Prefer p) {
  qp::PatchRequest o;
  o.prefer = p;
  return o;
}

std::tuple<int, int, int> valences(const std::vector<qp::Singularity>& s) {
  const auto k = qp::rank_key(s);
  return {k.max_valence, k.valence_excess, k.irregular};
}

// Each valid input of N sides in 1..max_side.
template <class F>
void for_box(int n, int max_side, F f) {
  std::vector<int> l(n, 1);
  while (true) {
    int total = 0;
    for (int x : l) total += x;
    if (total % 2 == 0 && !(n == 2 && l == std::vector<int>{1, 1})) f(l);
    if (!qp::testing::next_in_box(l, max_side, 1)) break;
  }
}

TEST(Prefer, paper_is_the_default_selection_bit_for_bit) {
  for (int n = 2; n <= 6; ++n) {
    for_box(n, n <= 4 ? 5 : 3, [&](const std::vector<int>& l) {
      auto plain = qp::testing::solve_patch(l);
      auto paper = qp::testing::solve_patch(l, with(qp::Prefer::kPaper));
      ASSERT_TRUE(plain.ok() && paper.ok());
      EXPECT_EQ(paper->choice, *qp::select_default(l));
      EXPECT_EQ(paper->mesh.faces, plain->mesh.faces);
      EXPECT_EQ(paper->mesh.vertices, plain->mesh.vertices);
      EXPECT_FALSE(paper->layout.decomposed);
    });
  }
}

TEST(Prefer, fewest_singularities_never_ranks_below_the_paper) {
  int better = 0;
  for (int n = 3; n <= 6; ++n) {
    for_box(n, n <= 4 ? 5 : 3, [&](const std::vector<int>& l) {
      auto paper = qp::testing::solve_patch(l);
      auto fewest = qp::testing::solve_patch(l, with(qp::Prefer::kFewestSingularities));
      ASSERT_TRUE(paper.ok() && fewest.ok()) << ::testing::PrintToString(l);
      const auto& m = fewest->mesh;
      EXPECT_EQ(qp::testing::check_patch(l, static_cast<int>(m.vertices.size()), m.faces, m.corners,
                                         m.sides, fewest->singularities),
                "");
      EXPECT_LE(valences(fewest->singularities), valences(paper->singularities))
          << ::testing::PrintToString(l);
      better += valences(fewest->singularities) < valences(paper->singularities);
    });
  }
  EXPECT_GT(better, 0);
  // 5_2 has five irregular vertices here; a layout with three exists.
  auto q = qp::testing::solve_patch({2, 4, 10, 2, 4}, with(qp::Prefer::kFewestSingularities));
  ASSERT_TRUE(q.ok());
  EXPECT_LE(q->singularities.size(), 3u);
}

TEST(Prefer, alternatives_are_ranked_best_first_and_every_layout_rebuilds) {
  for (const auto& l : std::vector<std::vector<int>>{
           std::vector<int>{3, 5, 7, 9, 4, 2}, std::vector<int>{2, 4, 10, 2, 4},
           std::vector<int>{3, 5, 2, 4}, std::vector<int>{3, 3, 3, 3, 3, 3, 2}}) {
    auto ranked = qp::ranked_layouts(l);
    ASSERT_TRUE(ranked.ok());
    ASSERT_FALSE(ranked->empty());
    for (size_t i = 1; i < ranked->size(); ++i) {
      EXPECT_FALSE(qp::rank_before((*ranked)[i].rank, (*ranked)[i - 1].rank));
    }
    for (const auto& r : *ranked) {
      auto q = qp::testing::solve_patch(l, r.layout);
      ASSERT_TRUE(q.ok()) << q.error().message;
      EXPECT_EQ(q->layout, r.layout);
      EXPECT_EQ(static_cast<int>(q->mesh.faces.size()), r.face_count);
      EXPECT_EQ(qp::rank_key(q->singularities).irregular, r.rank.irregular);
    }
  }
  // (3,5,7,9,4,2): the decompositions with few irregular vertices come before the
  // 8-irregular 6_3 layouts: the list is best first.
  auto ranked = qp::ranked_layouts({3, 5, 7, 9, 4, 2});
  ASSERT_TRUE(ranked.ok());
  EXPECT_LE(ranked->front().rank.max_valence, 5);
  EXPECT_LE(ranked->front().rank.irregular, 4);
  bool seen_eight = false;
  for (const auto& r : *ranked) {
    if (r.rank.irregular == 8) seen_eight = true;
    if (seen_eight) {
      EXPECT_FALSE(r.layout.decomposed && r.rank.irregular < 8);
    }
  }
}

int straight_corners(const qp::Quadrangulation& q) {
  return q.quality ? q.quality->straight_corners : -1;
}

TEST(Prefer, quality_keeps_the_fewest_irregular_vertices_and_avoids_straight_corners) {
  int paper_straight = 0, quality_straight = 0;
  for (int n = 3; n <= 6; ++n) {
    for_box(n, n <= 4 ? 6 : 3, [&](const std::vector<int>& l) {
      auto paper = qp::testing::solve_patch(l);
      auto best = qp::testing::solve_patch(l, with(qp::Prefer::kQuality));
      ASSERT_TRUE(paper.ok() && best.ok()) << ::testing::PrintToString(l);
      ASSERT_FALSE(best->layout.decomposed);
      EXPECT_EQ(qp::check_choice(l, best->choice), std::nullopt);
      auto alts = qp::list_alternatives(l);
      int fewest = 1 << 20;
      for (const auto& a : alts) fewest = std::min(fewest, a.irregular_count);
      EXPECT_EQ(best->irregular_count, fewest) << ::testing::PrintToString(l);
      // A paper default with as few irregular vertices and no straight corner is a
      // candidate, so quality never has one then.
      if (paper->irregular_count == fewest && straight_corners(*paper) == 0) {
        EXPECT_EQ(straight_corners(*best), 0) << ::testing::PrintToString(l);
      }
      paper_straight += straight_corners(*paper) > 0;
      quality_straight += straight_corners(*best) > 0;
    });
  }
  std::cout << "inputs with a straight corner: paper " << paper_straight << ", quality "
            << quality_straight << "\n";
  EXPECT_LT(quality_straight, paper_straight);
}

TEST(Prefer, above_six_sides_every_preference_takes_the_ranked_decomposition) {
  const std::vector<int> l = {4, 5, 4, 7, 3, 8, 7};
  auto a = qp::testing::solve_patch(l);
  ASSERT_TRUE(a.ok());
  for (auto p : {qp::Prefer::kFewestSingularities, qp::Prefer::kQuality}) {
    auto b = qp::testing::solve_patch(l, with(p));
    ASSERT_TRUE(b.ok());
    EXPECT_EQ(a->layout, b->layout);
  }
}

}  // namespace
