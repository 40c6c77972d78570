// Surface continuation (boundary.ring): planes are filled exactly, a spherical cap comes back
// close to the sphere, the boundary and the planar layout stay, bad rings are typed errors, and
// without a ring nothing changes.
#include "qp/core/geometry/continue_surface.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>

#include "qp/core/fill/fill_patch.h"
#include "solve_patch.h"

namespace {

using qp::Vec3;

// A loop of `count` points on the circle of polar angle `theta` of the unit sphere (seen from
// +z, counter-clockwise), and the ring one step `step` further from the pole.
void sphere_loop(int count, double theta, double step, std::vector<Vec3>& points,
                 std::vector<Vec3>& ring) {
  for (int i = 0; i < count; ++i) {
    const double a = 2 * std::numbers::pi * i / count;
    points.push_back(
        {std::sin(theta) * std::cos(a), std::sin(theta) * std::sin(a), std::cos(theta)});
    ring.push_back({std::sin(theta + step) * std::cos(a), std::sin(theta + step) * std::sin(a),
                    std::cos(theta + step)});
  }
}

double worst_sphere_distance(const qp::QuadMesh& m) {
  double worst = 0;
  for (const auto& p : m.vertices)
    worst = std::max(worst, std::abs(std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - 1));
  return worst;
}

qp::PatchRequest with_points(std::vector<Vec3> points, std::vector<Vec3> ring = {}) {
  qp::PatchRequest opts;
  opts.context.boundary.kind = qp::BoundarySpec::Kind::kPoints;
  opts.context.boundary.points = std::move(points);
  opts.context.boundary.ring = std::move(ring);
  return opts;
}

TEST(ContinueSurface, a_spherical_cap_comes_back_within_a_percent_of_the_radius) {
  for (double theta : {std::numbers::pi / 8, 3 * std::numbers::pi / 16}) {
    std::vector<Vec3> points, ring;
    sphere_loop(32, theta, std::numbers::pi / 16, points, ring);
    auto flat = qp::testing::solve_patch({8, 8, 8, 8}, with_points(points));
    auto round = qp::testing::solve_patch({8, 8, 8, 8}, with_points(points, ring));
    ASSERT_TRUE(flat.ok() && round.ok());
    const double flat_error = worst_sphere_distance(flat->mesh);
    const double round_error = worst_sphere_distance(round->mesh);
    EXPECT_GT(flat_error, 0.05) << theta;
    EXPECT_LT(round_error, 0.01) << theta;
    EXPECT_EQ(round->quality->inverted_quads, 0);
  }
}

TEST(ContinueSurface, a_finer_or_coarser_ring_still_follows_the_sphere) {
  // The ring half or twice as far out along the same sphere. One ring gives the slope of the
  // secant to it (the tangent half a step out), so a far ring tilts the rim a little more.
  for (double step : {std::numbers::pi / 32, std::numbers::pi / 8}) {
    std::vector<Vec3> points, ring;
    sphere_loop(32, std::numbers::pi / 8, step, points, ring);
    auto q = qp::testing::solve_patch({8, 8, 8, 8}, with_points(points, ring));
    ASSERT_TRUE(q.ok());
    EXPECT_LT(worst_sphere_distance(q->mesh), step < 0.2 ? 0.01 : 0.025) << step;
  }
}

TEST(ContinueSurface, a_tilted_plane_is_filled_exactly_flat) {
  // Boundary and ring on the plane z = 0.3 x - 0.2 y + 1, on a non-convex loop.
  const std::vector<int> sides{4, 2, 3, 1, 3, 2, 4, 1};
  const std::vector<Vec3> corners{{0, 0, 0}, {3, 0, 0}, {3, 1, 0}, {1, 1, 0},
                                  {1, 2, 0}, {3, 2, 0}, {3, 3, 0}, {0, 3, 0}};
  auto plane = [](Vec3 p) {
    p[2] = 0.3 * p[0] - 0.2 * p[1] + 1;
    return p;
  };
  std::vector<Vec3> points, ring;
  for (int i = 0; i < 8; ++i) {
    const Vec3 &a = corners[i], &b = corners[(i + 1) % 8];
    for (int j = 0; j < sides[i]; ++j) {
      const double t = static_cast<double>(j) / sides[i];
      points.push_back(plane({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), 0}));
    }
  }
  const int nb = static_cast<int>(points.size());
  for (int i = 0; i < nb; ++i) {  // a point outside: the loop runs counter-clockwise
    const Vec3 &p = points[(i + nb - 1) % nb], &n = points[(i + 1) % nb];
    const double tx = n[0] - p[0], ty = n[1] - p[1], l = std::hypot(tx, ty);
    ring.push_back(plane({points[i][0] + 0.3 * ty / l, points[i][1] - 0.3 * tx / l, 0}));
  }
  auto q = qp::testing::solve_patch(sides, with_points(points, ring));
  ASSERT_TRUE(q.ok()) << q.error().message;
  for (const auto& v : q->mesh.vertices) EXPECT_NEAR(v[2], plane(v)[2], 1e-9);
}

TEST(ContinueSurface, keeps_the_boundary_and_the_planar_layout) {
  std::vector<Vec3> points, ring;
  sphere_loop(24, std::numbers::pi / 6, std::numbers::pi / 12, points, ring);
  auto flat = qp::testing::solve_patch({4, 8, 4, 8}, with_points(points));
  auto round = qp::testing::solve_patch({4, 8, 4, 8}, with_points(points, ring));
  ASSERT_TRUE(flat.ok() && round.ok());
  ASSERT_EQ(flat->mesh.vertices.size(), round->mesh.vertices.size());
  EXPECT_EQ(flat->mesh.faces, round->mesh.faces);
  for (size_t v = 0; v < flat->mesh.vertices.size(); ++v) {
    EXPECT_NEAR(flat->mesh.vertices[v][0], round->mesh.vertices[v][0], 1e-12);
    EXPECT_NEAR(flat->mesh.vertices[v][1], round->mesh.vertices[v][1], 1e-12);
  }
  for (const auto& side : round->mesh.sides) {
    for (int v : side) EXPECT_EQ(round->mesh.vertices[v], flat->mesh.vertices[v]);
  }
}

TEST(ContinueSurface, a_ring_straight_below_the_loop_gives_a_finite_answer) {
  // A cylinder's rim: the ring has no outward run, so the fill starts flat there.
  std::vector<Vec3> points, ring;
  for (int i = 0; i < 16; ++i) {
    const double a = 2 * std::numbers::pi * i / 16;
    points.push_back({std::cos(a), std::sin(a), 1});
    ring.push_back({std::cos(a), std::sin(a), -1});
  }
  auto q = qp::testing::solve_patch({4, 4, 4, 4}, with_points(points, ring));
  ASSERT_TRUE(q.ok());
  for (const auto& v : q->mesh.vertices) EXPECT_NEAR(v[2], 1.0, 1e-9);
}

TEST(ContinueSurface, a_ring_of_the_wrong_size_or_with_a_non_finite_point_is_an_error) {
  std::vector<Vec3> points, ring;
  sphere_loop(16, std::numbers::pi / 6, std::numbers::pi / 12, points, ring);
  std::vector<Vec3> short_ring(ring.begin(), ring.end() - 1);
  auto q = qp::testing::solve_patch({4, 4, 4, 4}, with_points(points, short_ring));
  ASSERT_FALSE(q.ok());
  EXPECT_EQ(q.error().code, qp::ErrorCode::kInvalidField);
  EXPECT_EQ(q.error().field, "boundary.ring");
  ring[3][1] = std::nan("");
  q = qp::testing::solve_patch({4, 4, 4, 4}, with_points(points, ring));
  ASSERT_FALSE(q.ok());
  EXPECT_EQ(q.error().field, "boundary.ring");
  EXPECT_TRUE(qp::check_ring(short_ring, 15) == std::nullopt);
}

TEST(ContinueSurface, an_odd_loop_with_a_ring_still_gets_one_triangle) {
  std::vector<Vec3> points, ring;
  sphere_loop(31, std::numbers::pi / 8, std::numbers::pi / 16, points, ring);
  qp::PatchRequest opts = with_points(points, ring);
  opts.odd = qp::OddMode::kTriangle;
  auto q = qp::testing::solve_patch({8, 8, 8, 7}, opts);
  ASSERT_TRUE(q.ok()) << q.error().message;
  EXPECT_EQ(q->triangles.size(), 1u);
  EXPECT_LT(worst_sphere_distance(q->mesh), 0.01);
}

TEST(ContinueSurface, a_large_cap_converges_and_an_expired_deadline_stops_it) {
  std::vector<Vec3> points, ring;
  sphere_loop(400, std::numbers::pi / 8, std::numbers::pi / 160, points, ring);
  auto q = qp::testing::solve_patch({100, 100, 100, 100}, with_points(points, ring));
  ASSERT_TRUE(q.ok());
  EXPECT_LT(worst_sphere_distance(q->mesh), 0.01);
  qp::PatchRequest late = with_points(points, ring);
  late.context.deadline = qp::Deadline(qp::Deadline::Clock::now() - std::chrono::seconds(1));
  auto stopped = qp::testing::solve_patch({100, 100, 100, 100}, late);
  ASSERT_FALSE(stopped.ok());
  EXPECT_EQ(stopped.error().code, qp::ErrorCode::kDeadlineExceeded);
}

TEST(ContinueSurface, corners_with_a_ring_work_too) {
  qp::PatchRequest opts;
  opts.context.boundary.kind = qp::BoundarySpec::Kind::kCorners;
  opts.context.boundary.points = {{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}};
  // Each boundary vertex's ring point one unit outward and one unit up: a bowl.
  auto base = qp::testing::solve_patch({4, 4, 4, 4}, opts);
  ASSERT_TRUE(base.ok());
  for (const auto& side : base->mesh.sides) {
    for (size_t k = 0; k + 1 < side.size(); ++k) {
      Vec3 p = base->mesh.vertices[side[k]];
      const double dx = p[0] - 2, dy = p[1] - 2, l = std::hypot(dx, dy);
      opts.context.boundary.ring.push_back({p[0] + dx / l, p[1] + dy / l, 1});
    }
  }
  auto bowl = qp::testing::solve_patch({4, 4, 4, 4}, opts);
  ASSERT_TRUE(bowl.ok());
  double lowest = 0;
  for (const auto& v : bowl->mesh.vertices) lowest = std::min(lowest, v[2]);
  EXPECT_LT(lowest, -0.2);  // the fill dips: it continues the slope down into the hole
}

}  // namespace
