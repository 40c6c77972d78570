// Odd loops with OddMode::kTriangle: exactly one triangle, on the boundary, every other face a
// quad, the sides as asked, and everything downstream (singularities, quality, canonical key)
// aware of the triangle.
#include "qp/core/geometry/odd_loops.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mesh_checks.h"
#include "qp/core/explore/explore.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/quality/quality.h"
#include "qp/core/topology/build_topology.h"
#include "side_box.h"
#include "solve_patch.h"

namespace {

// Quads folded by more than rounding (quality below -1e-9 against the patch normal).
int folded_quads(const qp::QuadMesh& m) {
  const qp::Vec3 n = qp::patch_normal(m);
  int folded = 0;
  for (const auto& q : m.faces) {
    if (qp::face_size(q) != 4) continue;
    folded += qp::quad_quality(m.vertices[q[0]], m.vertices[q[1]], m.vertices[q[2]],
                               m.vertices[q[3]], n) < -1e-9;
  }
  return folded;
}

qp::PatchRequest triangle_options() {
  qp::PatchRequest opts;
  opts.odd = qp::OddMode::kTriangle;
  return opts;
}

// Checks an odd-loop answer: a valid patch with the asked sides and one triangle at the
// boundary (one of its vertices is the vertex the merge kept, on the longest side); quality
// counts it, and the merge folded nothing that the even patch it came from did not have.
void expect_one_boundary_triangle(const std::vector<int>& sides, const qp::Quadrangulation& q,
                                  const qp::PatchRequest& opts = triangle_options()) {
  const auto& m = q.mesh;
  const std::string why = qp::testing::check_patch(sides, static_cast<int>(m.vertices.size()),
                                                   m.faces, m.corners, m.sides, q.singularities, 1);
  ASSERT_EQ(why, "") << ::testing::PrintToString(sides);
  EXPECT_EQ(q.sides, sides);
  ASSERT_EQ(q.triangles.size(), 1u);
  const qp::Quad& t = m.faces[q.triangles[0]];
  ASSERT_EQ(qp::face_size(t), 3);
  const auto plan = qp::plan_odd_fill(sides);
  ASSERT_TRUE(plan.has_value());
  const auto& longest = m.sides[plan->side];
  const int m_index = sides[plan->side] / 2;  // the split edge ran from m_index to m_index + 1
  bool at_split = false;
  for (int k = 0; k < 3; ++k) {
    at_split = at_split || t[k] == longest[m_index] || t[k] == longest[m_index + 1];
  }
  EXPECT_TRUE(at_split) << ::testing::PrintToString(sides);
  EXPECT_EQ(q.singularities, qp::find_singularities(static_cast<int>(m.vertices.size()), m.faces,
                                                    m.corners, m.sides));
  EXPECT_EQ(q.irregular_count, static_cast<int>(q.singularities.size()));
  ASSERT_TRUE(q.quality.has_value());
  EXPECT_EQ(q.quality->triangles, 1);
  qp::PatchRequest even_opts = opts;
  even_opts.odd = qp::OddMode::kError;
  even_opts.context.boundary = *qp::extend_boundary(opts.context.boundary, *plan);
  auto even = q.pattern ? qp::testing::solve_patch(plan->extended, q.choice, even_opts)
                        : qp::testing::solve_patch(plan->extended, even_opts);
  ASSERT_TRUE(even.ok());
  EXPECT_LE(folded_quads(m), folded_quads(even->mesh)) << ::testing::PrintToString(sides);
  EXPECT_FALSE(q.extended_sides.empty());
}

TEST(OddLoops, plan_adds_an_edge_in_the_middle_of_the_first_longest_side) {
  EXPECT_FALSE(qp::plan_odd_fill({3, 5, 2, 4}).has_value());
  auto p = qp::plan_odd_fill({3, 5, 2, 5});
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->side, 1);
  EXPECT_EQ(p->extended, (std::vector<int>{3, 6, 2, 5}));
  EXPECT_EQ(p->added, 3 + 5 / 2 + 1);
  auto one = qp::plan_odd_fill({1, 1, 1});
  ASSERT_TRUE(one.has_value());
  EXPECT_EQ(one->extended, (std::vector<int>{2, 1, 1}));
  EXPECT_EQ(one->added, 1);
}

TEST(OddLoops, the_default_still_refuses_an_odd_total) {
  auto q = qp::testing::solve_patch({3, 5, 2, 3});
  ASSERT_FALSE(q.ok());
  EXPECT_EQ(q.error().code, qp::ErrorCode::kOddTotal);
  EXPECT_NE(q.error().message.find("\"odd\": \"triangle\""), std::string::npos);
}

TEST(OddLoops, every_small_odd_input_gets_one_boundary_triangle) {
  int checked = 0;
  for (int n = 2; n <= 6; ++n) {
    const int top = n <= 3 ? 7 : (n == 4 ? 5 : 3);
    std::vector<int> sides(n, 1);
    do {
      long long total = 0;
      for (int l : sides) total += l;
      if (total % 2 == 0 || total < 3) continue;
      auto q = qp::testing::solve_patch(sides, triangle_options());
      ASSERT_TRUE(q.ok()) << ::testing::PrintToString(sides) << " " << q.error().message;
      expect_one_boundary_triangle(sides, *q);
      ++checked;
    } while (qp::testing::next_in_box(sides, top));
  }
  EXPECT_GT(checked, 300);
}

TEST(OddLoops, decompositions_above_six_sides_too) {
  for (const std::vector<int>& sides : std::vector<std::vector<int>>{
           {3, 3, 3, 3, 3, 3, 3, 2}, {1, 1, 1, 1, 1, 1, 1}, {5, 2, 7, 3, 4, 2, 6, 1, 3}}) {
    auto q = qp::testing::solve_patch(sides, triangle_options());
    ASSERT_TRUE(q.ok()) << ::testing::PrintToString(sides);
    expect_one_boundary_triangle(sides, *q);
  }
}

TEST(OddLoops, an_even_total_is_untouched_by_the_option) {
  auto plain = qp::testing::solve_patch({8, 6, 4, 10});
  auto with = qp::testing::solve_patch({8, 6, 4, 10}, triangle_options());
  ASSERT_TRUE(plain.ok() && with.ok());
  EXPECT_EQ(plain->mesh.vertices, with->mesh.vertices);
  EXPECT_EQ(plain->mesh.faces, with->mesh.faces);
  EXPECT_TRUE(with->triangles.empty());
  EXPECT_TRUE(with->extended_sides.empty());
}

TEST(OddLoops, given_points_are_kept_and_the_merged_vertex_disappears) {
  // A 13-edge loop on a circle: every asked boundary point is a boundary vertex of the answer.
  const std::vector<int> sides{3, 4, 3, 3};
  qp::PatchRequest opts = triangle_options();
  opts.context.boundary.kind = qp::BoundarySpec::Kind::kPoints;
  for (int i = 0; i < 13; ++i) {
    const double a = 2 * std::numbers::pi * i / 13;
    opts.context.boundary.points.push_back({std::cos(a), std::sin(a), 0.1 * i});
  }
  auto q = qp::testing::solve_patch(sides, opts);
  ASSERT_TRUE(q.ok());
  expect_one_boundary_triangle(sides, *q, opts);
  std::vector<qp::Vec3> boundary;
  for (const auto& side : q->mesh.sides) {
    for (size_t k = 0; k + 1 < side.size(); ++k) boundary.push_back(q->mesh.vertices[side[k]]);
  }
  EXPECT_EQ(boundary, opts.context.boundary.points);
}

TEST(OddLoops, an_explicit_choice_is_for_the_extended_sides) {
  const std::vector<int> sides{3, 5, 2, 3};
  auto plan = qp::plan_odd_fill(sides);
  ASSERT_TRUE(plan.has_value());
  auto alts = qp::list_alternatives(plan->extended);
  ASSERT_FALSE(alts.empty());
  for (const auto& a : alts) {
    auto q = qp::testing::solve_patch(sides, a.choice, triangle_options());
    ASSERT_TRUE(q.ok()) << q.error().message;
    expect_one_boundary_triangle(sides, *q);
    EXPECT_EQ(q->choice, a.choice);
  }
}

TEST(OddLoops, topology_only_answers_merge_too) {
  qp::PatchRequest opts = triangle_options();
  opts.positions = false;
  auto q = qp::testing::solve_patch({7, 5, 6, 3}, opts);
  ASSERT_TRUE(q.ok());
  const auto& m = q->mesh;
  EXPECT_EQ(qp::testing::check_patch({7, 5, 6, 3}, static_cast<int>(m.vertices.size()), m.faces,
                                     m.corners, m.sides, q->singularities, 1),
            "");
  EXPECT_FALSE(q->quality.has_value());
}

TEST(OddLoops, canonical_keys_tell_a_triangle_from_a_quad) {
  auto q = qp::testing::solve_patch({3, 5, 2, 3}, triangle_options());
  ASSERT_TRUE(q.ok());
  const auto& m = q->mesh;
  const auto key =
      qp::canonical_key(static_cast<int>(m.vertices.size()), m.faces, m.corners, m.sides);
  EXPECT_EQ(key.size(), m.faces.size() * 4 + m.corners.size());
  EXPECT_EQ(std::count(key.begin(), key.end(), -1), 1);
  EXPECT_EQ(key,
            qp::canonical_key(static_cast<int>(m.vertices.size()), m.faces, m.corners, m.sides));
}

}  // namespace
