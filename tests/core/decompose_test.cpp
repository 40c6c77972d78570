// Decomposition beyond six sides: exhaustive sweeps (N = 7 with sides up to 5, N = 8 up to
// 4), random inputs up to N = 16, and unit tests of the chord welding. Every result passes
// the same independent validity check as the core sweep (mesh_checks.h), rebuilds from its
// layout, and never ranks below the plain corner-to-corner fan (rank.h).
#include "qp/core/decompose/decompose.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <tuple>

#include "mesh_checks.h"
#include "qp/core/catalogue/catalogue.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/quality/rank.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"
#include "qp/core/topology/layout.h"
#include "side_box.h"
#include "solve_patch.h"

namespace {

std::string check(const std::vector<int>& sides, const qp::Decomposition& d) {
  const auto& t = d.topology;
  std::string why =
      qp::testing::check_patch(sides, t.num_vertices, t.faces, t.corners, t.sides, t.singularities);
  if (!why.empty()) return why;
  if (d.irregular_count != static_cast<int>(t.singularities.size())) return "irregular count";
  for (const auto& part : d.parts) {
    const int m = static_cast<int>(part.sides.size());
    if (m < 2 || m > 6) return "sub-patch with " + std::to_string(m) + " sides";
    int total = 0;
    for (int l : part.sides) total += l;
    if (total % 2 != 0) return "sub-patch with an odd total";
    const qp::Pattern* p = qp::find_pattern(m, part.choice.id);
    if (!p) return "sub-patch without a catalogue pattern";
    if (!qp::satisfies_equations(*p, qp::permute_sides(part.sides, part.choice.permutation),
                                 part.choice.variables)) {
      return "sub-patch pattern does not give its sides";
    }
    for (int s = 0; s < m; ++s) {
      if (static_cast<int>(part.boundary[s].size()) != part.sides[s] + 1) return "boundary size";
    }
  }
  for (const auto& c : d.chords) {
    if (c.edges < 1) return "chord without edges";
  }
  // The layout rebuilds exactly this mesh.
  qp::Limits limits;
  limits.max_total = 1 << 20;
  auto again = qp::build_layout(sides, d.layout, limits);
  if (!again) return "layout does not rebuild: " + again.error().message;
  if (again->topology.faces != t.faces || again->topology.num_vertices != t.num_vertices) {
    return "layout rebuilds a different mesh";
  }
  return {};
}

// (largest valence, sum |valence - 4|, irregular count): the first three ranking criteria.
std::tuple<int, int, int> valences(const qp::Topology& t) {
  const auto k = qp::rank_key(t.singularities);
  return {k.max_valence, k.valence_excess, k.irregular};
}

// Checks one valid input; returns whether the best layout reaches the bound of N - 4
// valence-5 vertices, and its irregular count.
std::pair<bool, int> check_input(const std::vector<int>& sides) {
  auto ranked = qp::ranked_decompositions(sides);
  EXPECT_TRUE(ranked.ok() && !ranked->empty()) << ::testing::PrintToString(sides);
  if (!ranked.ok() || ranked->empty()) return {false, 0};
  const auto& best = ranked->front().decomposition;
  const qp::Decomposition plain = qp::corner_fan_decomposition(sides);
  EXPECT_EQ(check(sides, best), "") << ::testing::PrintToString(sides);
  EXPECT_EQ(check(sides, plain), "") << "plain " << ::testing::PrintToString(sides);
  EXPECT_LE(valences(best.topology), valences(plain.topology)) << ::testing::PrintToString(sides);
  for (size_t i = 1; i < ranked->size(); ++i) {
    EXPECT_FALSE(qp::rank_before((*ranked)[i].rank, (*ranked)[i - 1].rank))
        << "candidates out of order";
  }
  const int n = static_cast<int>(sides.size());
  const auto [max_valence, excess, irregular] = valences(best.topology);
  return {max_valence <= 5 && irregular == n - 4, irregular};
}

// Every input with N sides in 1..max_side whose first side is `first`.
void sweep(int n, int max_side, int first) {
  std::vector<int> l(n, 1);
  l[0] = first;
  long long valid = 0, at_bound = 0, irregular = 0;
  while (true) {
    int total = 0;
    for (int x : l) total += x;
    if (total % 2 == 0) {
      auto [bound, count] = check_input(l);
      ++valid;
      at_bound += bound;
      irregular += count;
      if (::testing::Test::HasFailure()) return;
    }
    if (!qp::testing::next_in_box(l, max_side, 1)) break;
  }
  std::cout << "N=" << n << " sides<=" << max_side << " first=" << first << ": " << valid
            << " valid, " << at_bound << " at N - 4 valence-5 vertices, mean irregular "
            << double(irregular) / valid << "\n";
  EXPECT_GT(valid, 0);
}

class SevenSides : public ::testing::TestWithParam<int> {};
TEST_P(SevenSides, every_input_up_to_5_is_valid_and_ranks_no_worse_than_plain) {
  sweep(7, 5, GetParam());
}
INSTANTIATE_TEST_SUITE_P(Decompose, SevenSides, ::testing::Range(1, 6));

class EightSides : public ::testing::TestWithParam<int> {};
TEST_P(EightSides, every_input_up_to_4_is_valid_and_ranks_no_worse_than_plain) {
  sweep(8, 4, GetParam());
}
INSTANTIATE_TEST_SUITE_P(Decompose, EightSides, ::testing::Range(1, 5));

TEST(Decompose, random_inputs_up_to_sixteen_sides) {
  std::mt19937 rng(20140801);
  for (int n = 7; n <= 16; ++n) {
    for (int it = 0; it < 12; ++it) {
      std::vector<int> l(n);
      int total = 0;
      const int max_side = it % 2 == 0 ? 12 : 50;
      for (auto& x : l) {
        x = 1 + static_cast<int>(rng() % max_side);
        total += x;
      }
      if (total % 2 != 0) ++l[rng() % n];
      check_input(l);
      if (HasFailure()) return;
    }
  }
}

TEST(Decompose, quadrangulate_fills_seven_to_sixteen_sides_with_positions) {
  std::mt19937 rng(7);
  for (int n = 7; n <= 16; ++n) {
    std::vector<int> l(n);
    int total = 0;
    for (auto& x : l) {
      x = 1 + static_cast<int>(rng() % 8);
      total += x;
    }
    if (total % 2 != 0) ++l[0];
    // The paper's geometry (regular N-gon, Laplacian); the default's is tested in positions_test.
    qp::PatchRequest opts;
    opts.context.geometry = qp::Geometry::kLaplacian;
    auto q = qp::testing::solve_patch(l, opts);
    ASSERT_TRUE(q.ok()) << q.error().message;
    EXPECT_EQ(q->pattern, nullptr);
    EXPECT_EQ(q->choice.id, -1);
    EXPECT_FALSE(q->decomposition.empty());
    const auto& m = q->mesh;
    EXPECT_EQ(qp::testing::check_patch(l, static_cast<int>(m.vertices.size()), m.faces, m.corners,
                                       m.sides, q->singularities),
              "");
    EXPECT_EQ(q->irregular_count, static_cast<int>(q->singularities.size()));
    for (const auto& v : m.vertices) {
      for (double c : v) EXPECT_TRUE(std::isfinite(c));
    }
    // The Laplacian over the merged mesh keeps every quad counter-clockwise (positive area).
    for (const auto& f : m.faces) {
      double area = 0;
      for (int k = 0; k < 4; ++k) {
        const auto& a = m.vertices[f[k]];
        const auto& b = m.vertices[f[(k + 1) % 4]];
        area += a[0] * b[1] - b[0] * a[1];
      }
      EXPECT_GT(area, 0) << ::testing::PrintToString(l);
    }
    // The boundary sits on the regular N-gon: corner i at angle 2 pi i / N - pi/2 - pi/N.
    const double theta = -std::numbers::pi / 2 - std::numbers::pi / n;
    EXPECT_NEAR(m.vertices[m.corners[0]][0], std::cos(theta), 1e-12);
    EXPECT_NEAR(m.vertices[m.corners[0]][1], std::sin(theta), 1e-12);
  }
}

TEST(Decompose, side_cap_is_configurable) {
  EXPECT_EQ(qp::Limits{}.max_sides, 16);
  auto too_many = qp::testing::solve_patch(std::vector<int>(17, 2));
  ASSERT_FALSE(too_many.ok());
  EXPECT_EQ(too_many.error().code, qp::ErrorCode::kUnsupportedSides);
  qp::PatchRequest opts;
  opts.context.limits.max_sides = 8;
  auto capped = qp::testing::solve_patch(std::vector<int>(9, 2), opts);
  ASSERT_FALSE(capped.ok());
  EXPECT_EQ(capped.error().code, qp::ErrorCode::kUnsupportedSides);
  opts.context.limits.max_sides = 20;
  opts.positions = false;
  EXPECT_TRUE(qp::testing::solve_patch(std::vector<int>(20, 3), opts).ok());
}

TEST(Decompose, invalid_inputs_get_their_codes) {
  auto code = [](const std::vector<int>& l) {
    qp::PatchRequest topology_only;
    topology_only.positions = false;
    auto d = qp::testing::solve_patch(l, topology_only);
    return d.ok() ? std::string("ok") : std::to_string(static_cast<int>(d.error().code));
  };
  auto c = [](qp::ErrorCode e) { return std::to_string(static_cast<int>(e)); };
  EXPECT_EQ(code({1, 1, 1, 1, 1, 1, 1}), c(qp::ErrorCode::kOddTotal));
  EXPECT_EQ(code({1, 1, 1, 0, 1, 1, 1, 2}), c(qp::ErrorCode::kSideTooSmall));
  EXPECT_EQ(code(std::vector<int>(17, 2)), c(qp::ErrorCode::kUnsupportedSides));
  EXPECT_EQ(code({1000, 1000, 1, 1, 1, 1, 2}), c(qp::ErrorCode::kTooLarge));
  EXPECT_EQ(code({1, 1, 1, 1, 1, 1, 2}), "ok");
}

TEST(Decompose, plain_fan_cuts_four_gons_from_corner_zero) {
  const std::vector<int> l = {3, 4, 3, 2, 5, 2, 3, 2};  // N = 8: a 4-gon and a 6-gon
  auto d = qp::corner_fan_decomposition(l);
  EXPECT_TRUE(d.corner_fan);
  ASSERT_EQ(d.chords.size(), 1u);
  EXPECT_EQ(d.chords[0].from, 0);
  EXPECT_EQ(d.chords[0].to, 3 + 4 + 3);  // corner 3
  EXPECT_EQ(d.chords[0].edges, 4);       // opposite side l1 = 4, parity already even
  ASSERT_EQ(d.parts.size(), 2u);
  std::vector<size_t> sizes = {d.parts[0].sides.size(), d.parts[1].sides.size()};
  std::sort(sizes.begin(), sizes.end());
  EXPECT_EQ(sizes, (std::vector<size_t>{4, 6}));
  EXPECT_EQ(check(l, d), "");
  // N = 16 leaves 4-gons until six sides remain: five chords, all from corner 0.
  auto big = qp::corner_fan_decomposition(std::vector<int>(16, 3));
  EXPECT_EQ(big.chords.size(), 5u);
  for (const auto& ch : big.chords) EXPECT_EQ(ch.from, 0);
  EXPECT_EQ(check(std::vector<int>(16, 3), big), "");
}

TEST(Decompose, chords_are_welded_without_duplicates) {
  // An 8-gon with sides of 2, cut between the midpoints of sides 0 and 4 by a 4-edge chord:
  // two 6-gons [1,2,2,2,1,4] sharing the chord's 5 vertices.
  const std::vector<int> l(8, 2);
  auto d = qp::build_decomposition(l, {{1, 9, 4}});
  ASSERT_EQ(d.parts.size(), 2u);
  for (const auto& part : d.parts) {
    EXPECT_EQ(part.sides.size(), 6u);
    int total = 0;
    for (int s : part.sides) total += s;
    EXPECT_EQ(total, 12);
  }
  EXPECT_EQ(check(l, d), "");
  // Vertices: each sub-mesh on its own, minus the shared chord vertices.
  int separate = 0;
  for (const auto& part : d.parts) {
    const qp::Pattern* p = qp::find_pattern(6, part.choice.id);
    separate += qp::build_topology(*p, part.choice.variables, part.choice.permutation).num_vertices;
  }
  EXPECT_EQ(d.topology.num_vertices, separate - 5);
  // Midpoint chord ends with one face on each side stay regular; both 6_0 halves bring two.
  EXPECT_EQ(d.irregular_count, 4);
}

TEST(Decompose, fan_of_chords_sharing_a_corner) {
  const std::vector<int> l(8, 1);
  auto d = qp::build_decomposition(l, {{0, 3, 1}, {0, 5, 1}});  // 4-gon, 4-gon, 4-gon
  ASSERT_EQ(d.parts.size(), 3u);
  for (const auto& part : d.parts) EXPECT_EQ(part.sides.size(), 4u);
  EXPECT_EQ(check(l, d), "");
}

TEST(Decompose, crossing_or_bad_chords_are_rejected) {
  const std::vector<int> l(8, 1);
  EXPECT_THROW(qp::build_decomposition(l, {{0, 4, 2}, {2, 6, 2}}), std::logic_error);
  EXPECT_THROW(qp::build_decomposition(l, {{0, 0, 2}}), std::logic_error);
  EXPECT_THROW(qp::build_decomposition(l, {{0, 3, 2}}), std::logic_error);  // odd regions
  EXPECT_THROW(qp::build_decomposition(l, {{0, 9, 1}}), std::logic_error);
}

TEST(Decompose, some_six_gons_decompose_with_fewer_irregular_vertices) {
  // Where the paper's best six-sided pattern needs many irregular vertices, a decomposition
  // can need fewer; the API offers those as marked alternatives (the default stays the
  // paper's). Count how often over a small box.
  int better = 0, inputs = 0;
  std::vector<int> l(6, 1);
  while (true) {
    int total = 0;
    for (int x : l) total += x;
    if (total % 2 == 0) {
      ++inputs;
      auto choice = qp::select_default(l);
      ASSERT_TRUE(choice.ok());
      const int single = qp::find_pattern(6, choice->id)->irregular_count();
      auto all = qp::decomposition_candidates(l);
      ASSERT_FALSE(all.empty());
      EXPECT_EQ(check(l, all.front()), "");
      int fewest = all.front().irregular_count;
      for (const auto& d : all) fewest = std::min(fewest, d.irregular_count);
      if (fewest < single) ++better;
    }
    if (!qp::testing::next_in_box(l, 4)) break;
  }
  std::cout << "N=6 sides<=4: " << better << " of " << inputs
            << " inputs have a strictly better decomposition\n";
  EXPECT_GT(better, 0);
}

}  // namespace
