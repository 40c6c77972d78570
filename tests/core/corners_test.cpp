// The corner search (corners.h) through qp::solve on real loops: the octagon's loop gets four
// of its corners and no interior singularity, a circle's loop a four-sided grid, a rounded
// triangle its three corners; pinned corners, num_sides, odd loops, 3D loops, the alternatives
// sent back, the objective's pieces and the errors.
#include "qp/core/corners/corners.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "loop_shapes.h"
#include "mesh_checks.h"
#include "qp/core/solve.h"

namespace {

using qp::testing::circle_loop;
using qp::testing::l_loop;
using qp::testing::regular_loop;
using qp::testing::rounded_loop;

qp::Result<qp::PatchSolution> solve_loop(std::vector<qp::Vec3> points,
                                         std::vector<int> corners = {},
                                         std::vector<int> num_sides = {},
                                         qp::OddMode odd = qp::OddMode::kError) {
  qp::PatchRequest r;
  r.loop = qp::Loop{std::move(points), std::move(corners), std::move(num_sides)};
  r.odd = odd;
  return qp::solve(r);
}

// Interior vertices of the answer's mesh whose valence is not 4, counted from its faces.
int interior_singularities(const qp::QuadMesh& m) {
  std::set<int> boundary;
  for (const auto& side : m.sides) boundary.insert(side.begin(), side.end());
  std::vector<int> faces(m.vertices.size(), 0);
  for (const auto& f : m.faces) {
    for (int k = 0; k < qp::face_size(f); ++k) ++faces[f[k]];
  }
  int count = 0;
  for (size_t v = 0; v < m.vertices.size(); ++v) count += !boundary.count(v) && faces[v] != 4;
  return count;
}

// The answer is a valid patch of its sides whose boundary is the loop from corners[0] on.
void expect_fills_loop(const qp::PatchSolution& s, const std::vector<qp::Vec3>& loop) {
  ASSERT_TRUE(s.corners);
  const auto& c = s.corners->chosen;
  const auto& m = s.patch.mesh;
  EXPECT_EQ(c.sides, qp::sides_of(c.corners, static_cast<int>(loop.size())));
  EXPECT_EQ(s.patch.sides, c.sides);
  EXPECT_TRUE(std::is_sorted(c.corners.begin(), c.corners.end()));
  const std::string why = qp::testing::check_patch(
      c.sides, static_cast<int>(m.vertices.size()), m.faces, m.corners, m.sides,
      s.patch.singularities, static_cast<int>(s.patch.triangles.size()));
  EXPECT_EQ(why, "");
  int p = 0;
  for (const auto& side : m.sides) {
    for (size_t k = 0; k + 1 < side.size(); ++k, ++p) {
      const qp::Vec3& want = loop[(c.corners[0] + p) % loop.size()];
      const qp::Vec3& got = m.vertices[side[k]];
      for (int d = 0; d < 3; ++d) EXPECT_NEAR(got[d], want[d], 1e-9) << "boundary vertex " << p;
    }
  }
  EXPECT_EQ(p, static_cast<int>(loop.size()));
}

TEST(CornerSearch, octagon_gets_four_corners_and_no_interior_singularity) {
  for (int per : {2, 4, 8}) {
    const auto loop = regular_loop(8, per);
    auto s = solve_loop(loop);
    ASSERT_TRUE(s) << s.error().message;
    expect_fills_loop(*s, loop);
    const auto& c = s->corners->chosen;
    ASSERT_EQ(c.corners.size(), 4u) << per;
    for (int k : c.corners) EXPECT_EQ(k % per, 0) << "corner " << k << " is no octagon corner";
    EXPECT_EQ(c.sides, std::vector<int>(4, 2 * per));
    EXPECT_EQ(interior_singularities(s->patch.mesh), 0);
    EXPECT_TRUE(s->patch.singularities.empty());
    EXPECT_EQ(c.score.irregular, 0);
    ASSERT_TRUE(c.score.min_scaled_jacobian);
    // The octagon's corners are 135 degrees: a plain grid keeps every quad near square.
    EXPECT_GT(*c.score.min_scaled_jacobian, 0.7);
  }
}

TEST(CornerSearch, circle_gets_a_four_sided_grid) {
  for (int count : {16, 32, 64}) {
    const auto loop = circle_loop(count);
    auto s = solve_loop(loop);
    ASSERT_TRUE(s) << s.error().message;
    expect_fills_loop(*s, loop);
    const auto& c = s->corners->chosen;
    ASSERT_EQ(c.corners.size(), 4u) << count;
    EXPECT_EQ(c.sides, std::vector<int>(4, count / 4));
    EXPECT_TRUE(s->patch.singularities.empty());
    EXPECT_EQ(static_cast<int>(s->patch.mesh.faces.size()), (count / 4) * (count / 4));
    // Four corners of about 180 - 360 / count degrees on one face each: four irregular as the
    // hole sees them, none inside (two corners would need two poles, three corners one).
    EXPECT_EQ(c.score.interior_irregular, 0);
    EXPECT_EQ(c.score.loop_irregular, 4);
  }
}

TEST(CornerSearch, rounded_triangle_gets_three_corners) {
  struct Case {
    double radius;
    int count;
  };
  for (const Case& k : {Case{0.15, 24}, Case{0.2, 36}, Case{0.25, 48}, Case{0.2, 64}}) {
    const auto loop = rounded_loop(3, k.radius, k.count);
    auto s = solve_loop(loop);
    ASSERT_TRUE(s) << s.error().message;
    expect_fills_loop(*s, loop);
    const auto& c = s->corners->chosen;
    ASSERT_EQ(c.corners.size(), 3u) << k.count;
    // One corner on each rounded corner: within 25 degrees of the corner's direction.
    std::set<int> fillets;
    for (int i : c.corners) {
      const double a = std::atan2(loop[i][1], loop[i][0]) - std::numbers::pi / 2;
      const double turns = a / (2 * std::numbers::pi / 3);
      const int fillet = static_cast<int>(std::lround(turns) % 3 + 3) % 3;
      EXPECT_LT(std::abs(turns - std::round(turns)) * 120, 25) << "corner " << i;
      fillets.insert(fillet);
    }
    EXPECT_EQ(fillets.size(), 3u);
    EXPECT_EQ(c.score.interior_irregular, 1);  // the valence-3 centre
  }
}

TEST(CornerSearch, l_gets_its_five_convex_corners_and_no_irregular_vertex) {
  const auto loop = l_loop();
  auto s = solve_loop(loop);
  ASSERT_TRUE(s) << s.error().message;
  expect_fills_loop(*s, loop);
  EXPECT_EQ(s->corners->chosen.corners, (std::vector<int>{0, 4, 6, 10, 12}));
  EXPECT_EQ(s->corners->chosen.score.irregular, 0);
  EXPECT_EQ(s->patch.mesh.faces.size(), 12u);
}

TEST(CornerSearch, lifted_pentagon_keeps_its_corners) {
  const auto loop = regular_loop(5, 4, 0.3);
  auto s = solve_loop(loop);
  ASSERT_TRUE(s) << s.error().message;
  expect_fills_loop(*s, loop);
  EXPECT_EQ(s->corners->chosen.corners, (std::vector<int>{0, 4, 8, 12, 16}));
  EXPECT_EQ(s->corners->chosen.score.irregular, 1);
}

TEST(CornerSearch, pinned_corners_are_the_corners) {
  const auto loop = circle_loop(32);
  auto s = solve_loop(loop, {20, 3, 11});
  ASSERT_TRUE(s) << s.error().message;
  expect_fills_loop(*s, loop);
  EXPECT_EQ(s->corners->chosen.corners, (std::vector<int>{3, 11, 20}));
  EXPECT_EQ(s->corners->chosen.sides, (std::vector<int>{8, 9, 15}));
  EXPECT_TRUE(s->corners->alternatives.empty());
}

TEST(CornerSearch, num_sides_restricts_n_and_keeps_the_pins) {
  const auto loop = circle_loop(32);
  for (int n : {2, 3, 5, 6, 8}) {
    auto s = solve_loop(loop, {}, {n});
    ASSERT_TRUE(s) << s.error().message;
    expect_fills_loop(*s, loop);
    EXPECT_EQ(static_cast<int>(s->corners->chosen.corners.size()), n);
    for (const auto& a : s->corners->alternatives) EXPECT_EQ(static_cast<int>(a.corners.size()), n);
  }
  auto s = solve_loop(loop, {5}, {3, 4});
  ASSERT_TRUE(s) << s.error().message;
  const auto& c = s->corners->chosen.corners;
  EXPECT_TRUE(c.size() == 3 || c.size() == 4);
  EXPECT_TRUE(std::binary_search(c.begin(), c.end(), 5));
  for (const auto& a : s->corners->alternatives) {
    EXPECT_TRUE(std::binary_search(a.corners.begin(), a.corners.end(), 5));
  }
}

TEST(CornerSearch, an_alternative_sent_back_gives_its_fill) {
  const auto loop = regular_loop(10, 3);
  auto s = solve_loop(loop);
  ASSERT_TRUE(s) << s.error().message;
  ASSERT_FALSE(s->corners->alternatives.empty());
  for (size_t k = 0; k < std::min<size_t>(3, s->corners->alternatives.size()); ++k) {
    const auto& alt = s->corners->alternatives[k];
    auto back = solve_loop(loop, alt.corners);
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->corners->chosen.corners, alt.corners);
    EXPECT_EQ(back->corners->chosen.sides, alt.sides);
    EXPECT_EQ(back->corners->chosen.score.irregular, alt.score.irregular);
    if (alt.score.min_scaled_jacobian) {
      EXPECT_NEAR(*back->corners->chosen.score.min_scaled_jacobian, *alt.score.min_scaled_jacobian,
                  1e-9);
    }
  }
  // The chosen set is the best by the objective among everything it was compared with.
  std::vector<qp::CornerSet> all = s->corners->alternatives;
  all.insert(all.begin(), s->corners->chosen);
  qp::rank_corner_sets(all);
  EXPECT_EQ(all.front().corners, s->corners->chosen.corners);
}

TEST(CornerSearch, odd_loop_with_triangle_joins_the_search) {
  const auto loop = circle_loop(31);
  auto refused = solve_loop(loop);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, qp::ErrorCode::kOddTotal);
  auto s = solve_loop(loop, {}, {}, qp::OddMode::kTriangle);
  ASSERT_TRUE(s) << s.error().message;
  expect_fills_loop(*s, loop);
  EXPECT_EQ(s->patch.triangles.size(), 1u);
  // Four corners would leave sides like 8, 7, 8, 8: no grid (two poles inside); three corners
  // keep one pole and the hole's four in all.
  EXPECT_EQ(s->corners->chosen.corners.size(), 3u);
  EXPECT_EQ(s->corners->chosen.score.irregular, 4);
}

TEST(CornerSearch, a_ring_follows_the_rotation) {
  const auto loop = regular_loop(8, 2);
  std::vector<qp::Vec3> ring;
  for (const auto& p : loop) ring.push_back({1.3 * p[0], 1.3 * p[1], 0.2});
  qp::PatchRequest r;
  r.loop = qp::Loop{loop, {}, {}};
  r.context.boundary.ring = ring;
  auto s = qp::solve(r);
  ASSERT_TRUE(s) << s.error().message;
  expect_fills_loop(*s, loop);
  // The interior leaves the loop's plane to continue the surface outside (it rises outward).
  double off = 0;
  for (const auto& v : s->patch.mesh.vertices) off = std::max(off, std::abs(v[2]));
  EXPECT_GT(off, 1e-3);
}

TEST(CornerSearch, layout_alternatives_and_controls_are_the_chosen_sides) {
  qp::PatchRequest r;
  r.loop = qp::Loop{regular_loop(8, 4), {}, {}};
  r.alternatives = true;
  r.controls = true;
  auto s = qp::solve(r);
  ASSERT_TRUE(s) << s.error().message;
  ASSERT_TRUE(s->alternatives);
  EXPECT_FALSE(s->alternatives->empty());
  EXPECT_TRUE(s->pattern_controls.has_value());
  EXPECT_EQ(s->patch.sides, (std::vector<int>{8, 8, 8, 8}));
  // A layout needs fixed corners.
  r.alternatives = r.controls = false;
  r.layout = s->patch.layout;
  auto refused = qp::solve(r);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().field, "layout");
  r.loop->corners = s->corners->chosen.corners;
  auto again = qp::solve(r);
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_EQ(again->patch.mesh.faces, s->patch.mesh.faces);
}

TEST(CornerSearch, splits_badly_is_the_holes_rule) {
  const double deg = std::numbers::pi / 180;
  EXPECT_FALSE(qp::splits_badly(135 * deg, 1));  // a regular octagon's corner on one quad
  EXPECT_TRUE(qp::splits_badly(136 * deg, 1));
  EXPECT_FALSE(qp::splits_badly(45 * deg, 1));
  EXPECT_TRUE(qp::splits_badly(44 * deg, 1));
  EXPECT_FALSE(qp::splits_badly(180 * deg, 2));
  EXPECT_FALSE(qp::splits_badly(270 * deg, 3));
  EXPECT_TRUE(qp::splits_badly(270 * deg, 1));
  EXPECT_TRUE(qp::splits_badly(90 * deg, 0));
}

TEST(CornerSearch, estimate_counts_from_the_angles) {
  const auto g = qp::loop_geometry(regular_loop(8, 4));
  EXPECT_EQ(qp::estimate_irregular(g, {0, 8, 16, 24}), 0);
  EXPECT_EQ(qp::estimate_irregular(g, {0, 4, 8, 12, 16, 20, 24, 28}), 4);
  // Two corners inside straight sides (180 degrees on one face) are bad, and N = 3 needs a
  // pole.
  EXPECT_EQ(qp::estimate_irregular(g, {2, 12, 22}), 3);
  // Turns of a counter-clockwise loop add up to one full turn.
  double sum = 0;
  for (double t : g.turn) sum += t;
  EXPECT_NEAR(sum, 2 * std::numbers::pi, 1e-9);
  EXPECT_NEAR(g.normal[2], 1, 1e-12);
}

TEST(CornerSearch, clockwise_loop_is_seen_from_the_other_side) {
  auto loop = regular_loop(8, 2);
  std::reverse(loop.begin(), loop.end());
  const auto g = qp::loop_geometry(loop);
  EXPECT_NEAR(g.normal[2], -1, 1e-12);
  auto s = solve_loop(loop);
  ASSERT_TRUE(s) << s.error().message;
  expect_fills_loop(*s, loop);
  EXPECT_EQ(s->corners->chosen.corners.size(), 4u);
  EXPECT_EQ(s->corners->chosen.score.irregular, 0);
}

TEST(CornerSearch, rank_orders_by_the_objective) {
  auto set = [](int irregular, int interior, std::optional<double> smallest, double mean) {
    qp::CornerSet c;
    c.corners = {irregular, interior};
    c.score.irregular = irregular;
    c.score.interior_irregular = interior;
    c.score.min_scaled_jacobian = smallest;
    if (smallest) c.score.mean_scaled_jacobian = mean;
    return c;
  };
  std::vector<qp::CornerSet> sets = {
      set(4, 2, 0.60, 0.96),  // best smallest of count 4, but two poles
      set(4, 1, 0.56, 0.97),  // within 0.05 of it, one pole: first
      set(4, 0, 0.20, 0.80),  // no pole, far below: after those within the band
      set(4, 0, std::nullopt, 0), set(2, 2, 0.10, 0.50),  // fewer irregular: before all
  };
  qp::rank_corner_sets(sets);
  EXPECT_EQ(sets[0].score.irregular, 2);
  EXPECT_EQ(sets[1].score.interior_irregular, 1);
  EXPECT_EQ(sets[2].score.interior_irregular, 2);
  EXPECT_EQ(*sets[3].score.min_scaled_jacobian, 0.20);
  EXPECT_FALSE(sets[4].score.min_scaled_jacobian);
}

TEST(CornerSearch, bad_loops_are_typed_errors) {
  const qp::Limits limits;
  const qp::BoundarySpec none;
  auto code = [&](qp::Loop loop, qp::OddMode odd = qp::OddMode::kError,
                  const qp::BoundarySpec& b = qp::BoundarySpec{}) {
    auto e = qp::validate_loop(loop, limits, odd, b);
    return e ? e->code : qp::ErrorCode::kInternal;
  };
  const auto loop = circle_loop(12);
  EXPECT_EQ(code({{{0, 0, 0}, {1, 0, 0}}, {}, {}}), qp::ErrorCode::kInvalidField);
  EXPECT_EQ(code({circle_loop(11), {}, {}}), qp::ErrorCode::kOddTotal);
  EXPECT_EQ(code({circle_loop(3), {}, {}}, qp::OddMode::kTriangle), qp::ErrorCode::kInternal);
  EXPECT_EQ(code({circle_loop(2001), {}, {}}), qp::ErrorCode::kTooLarge);
  EXPECT_EQ(code({loop, {12}, {}}), qp::ErrorCode::kInvalidField);
  EXPECT_EQ(code({loop, {1, 1}, {}}), qp::ErrorCode::kInvalidField);
  EXPECT_EQ(code({loop, {3}, {}}), qp::ErrorCode::kUnsupportedSides);
  EXPECT_EQ(code({loop, {3}, {4}}), qp::ErrorCode::kInternal);
  EXPECT_EQ(code({loop, {}, {1}}), qp::ErrorCode::kUnsupportedSides);
  EXPECT_EQ(code({loop, {}, {17}}), qp::ErrorCode::kUnsupportedSides);
  EXPECT_EQ(code({circle_loop(6), {}, {8}}), qp::ErrorCode::kUnsupportedSides);
  EXPECT_EQ(code({loop, {0, 2, 4, 6}, {3}}), qp::ErrorCode::kInvalidField);
  qp::BoundarySpec ring;
  ring.ring = circle_loop(10);
  EXPECT_EQ(code({loop, {}, {}}, qp::OddMode::kError, ring), qp::ErrorCode::kInvalidField);
  auto nan = loop;
  nan[3][1] = std::nan("");
  EXPECT_EQ(code({nan, {}, {}}), qp::ErrorCode::kInvalidField);
  // Through solve: the same codes; an expired deadline stops the search.
  qp::PatchRequest r;
  r.loop = qp::Loop{loop, {}, {}};
  r.context.deadline = qp::Deadline(qp::Deadline::Clock::now() - std::chrono::seconds(1));
  auto late = qp::solve(r);
  ASSERT_FALSE(late);
  EXPECT_EQ(late.error().code, qp::ErrorCode::kDeadlineExceeded);
}

TEST(CornerSearch, degenerate_loops_are_filled_or_refused_never_thrown) {
  // Collinear points (no area), repeated points, a figure eight: an answer or a typed error.
  std::vector<std::vector<qp::Vec3>> loops = {
      {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}},
      {{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {1, 1, 0}, {0, 1, 0}},
      {{0, 0, 0}, {1, 1, 0}, {2, 0, 0}, {2, 1, 0}, {1, 0, 0}, {0, 1, 0}},
  };
  for (const auto& loop : loops) {
    auto s = solve_loop(loop);
    if (s) {
      EXPECT_EQ(s->patch.mesh.vertices.size() >= loop.size(), true);
    } else {
      EXPECT_NE(s.error().code, qp::ErrorCode::kInternal);
    }
  }
}

}  // namespace
