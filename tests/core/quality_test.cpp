// The quality report on hand-built meshes whose values are known.
#include "qp/core/quality/quality.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

namespace {

qp::QuadMesh one_quad(std::vector<qp::Vec3> v, std::vector<int> corners,
                      std::vector<std::vector<int>> sides, qp::Quad face = {0, 1, 2, 3}) {
  qp::QuadMesh m;
  m.vertices = std::move(v);
  m.faces = {face};
  m.corners = std::move(corners);
  m.sides = std::move(sides);
  return m;
}

qp::QuadMesh square() {
  return one_quad({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {0, 1, 2, 3},
                  {{0, 1}, {1, 2}, {2, 3}, {3, 0}});
}

// A 2 x 2 grid on [0,2]^2 with the centre vertex (id 4) at `centre`.
qp::QuadMesh grid2(qp::Vec3 centre) {
  qp::QuadMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, centre,
                {2, 2, 0}, {1, 2, 0}, {0, 2, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 4, 8}, {1, 2, 3, 4}, {4, 3, 5, 6}, {8, 4, 6, 7}};
  m.corners = {0, 2, 5, 7};
  m.sides = {{0, 1, 2}, {2, 3, 5}, {5, 6, 7}, {7, 8, 0}};
  return m;
}

TEST(Quality, unit_square_is_perfect) {
  const auto r = qp::measure_quality(square());
  EXPECT_DOUBLE_EQ(r.min_scaled_jacobian, 1.0);
  EXPECT_DOUBLE_EQ(r.mean_scaled_jacobian, 1.0);
  EXPECT_EQ(r.poor_quads, 0);
  EXPECT_EQ(r.inverted_quads, 0);
  EXPECT_EQ(r.forced_nonconvex_quads, 0);
  EXPECT_EQ(r.straight_corners, 0);
  EXPECT_EQ(r.max_valence, 4);
}

TEST(Quality, a_face_against_the_boundary_orientation_is_inverted) {
  auto m = square();
  m.faces = {{0, 3, 2, 1}};
  const auto r = qp::measure_quality(m);
  EXPECT_EQ(r.inverted_quads, 1);
  EXPECT_EQ(r.inverted_faces, std::vector<int>{0});
  EXPECT_LT(r.min_scaled_jacobian, 0);
}

TEST(Quality, a_dart_at_a_reflex_patch_corner_is_forced_not_folded) {
  // CCW dart with its reflex vertex (2) a patch corner held by this quad alone.
  const auto r = qp::measure_quality(one_quad({{0, 0, 0}, {2, -1, 0}, {1, 0, 0}, {2, 1, 0}},
                                              {0, 1, 2, 3}, {{0, 1}, {1, 2}, {2, 3}, {3, 0}}));
  EXPECT_EQ(r.inverted_quads, 0);
  EXPECT_TRUE(r.inverted_faces.empty());
  EXPECT_EQ(r.forced_nonconvex_quads, 1);
  EXPECT_EQ(r.forced_nonconvex_faces, std::vector<int>{0});
  EXPECT_EQ(r.poor_quads, 1);
  EXPECT_LT(r.min_scaled_jacobian, 0);
}

TEST(Quality, moving_the_centre_out_folds_the_grid) {
  const auto good = qp::measure_quality(grid2({1, 1, 0}));
  EXPECT_EQ(good.inverted_quads, 0);
  EXPECT_DOUBLE_EQ(good.min_scaled_jacobian, 1.0);
  EXPECT_EQ(good.max_valence, 4);
  const auto bad = qp::measure_quality(grid2({2.5, 1, 0}));
  EXPECT_GE(bad.inverted_quads, 1);
  EXPECT_LT(bad.min_scaled_jacobian, 0);
  // Towards corner 5 the far quad's corner at the centre opens to nearly 180 degrees:
  // edges (0.55, -0.45) and (-0.45, 0.55) give 0.1 / 0.505.
  const auto skewed = qp::measure_quality(grid2({1.45, 1.45, 0}));
  EXPECT_EQ(skewed.inverted_quads, 0);
  EXPECT_EQ(skewed.poor_faces, std::vector<int>{2});
  EXPECT_NEAR(skewed.min_scaled_jacobian, 0.1 / 0.505, 1e-12);
}

TEST(Quality, a_side_vertex_in_one_quad_is_a_straight_corner_of_valence_3) {
  // Three-sided patch of one quad: vertex 3 is inside side 2.
  const auto r =
      qp::measure_quality(square().vertices.empty() ? qp::QuadMesh{}
                                                    : one_quad(square().vertices, {0, 1, 2},
                                                               {{0, 1}, {1, 2}, {2, 3, 0}}));
  EXPECT_EQ(r.straight_corners, 1);
  EXPECT_EQ(r.max_valence, 4);
  EXPECT_EQ(r.inverted_quads, 0);
}

TEST(Quality, three_d_quads_are_measured_against_their_own_normal) {
  // The unit square rotated out of the plane, and a bent 2 x 2 grid (a roof).
  auto m = square();
  for (auto& p : m.vertices) p = {p[0], p[1] * 0.6, p[1] * 0.8};
  const auto r = qp::measure_quality(m);
  EXPECT_NEAR(r.min_scaled_jacobian, 1.0, 1e-12);
  EXPECT_EQ(r.inverted_quads, 0);
  auto roof = grid2({1, 1, 0});
  for (auto& p : roof.vertices) p[2] = 1.0 - std::abs(p[0] - 1.0);
  const auto rr = qp::measure_quality(roof);
  EXPECT_NEAR(rr.min_scaled_jacobian, 1.0, 1e-12);
  EXPECT_EQ(rr.inverted_quads, 0);
}

TEST(Quality, valence_counts_faces_plus_the_boundary_allowance) {
  // Corner 0 of a 2 x 2 grid held by one face: 1 + 3 = 4. Cut the grid's left column off as a
  // three-sided patch whose corner 2 is held by two faces: valence 2 + 3 = 5.
  EXPECT_EQ(qp::measure_quality(grid2({1, 1, 0})).max_valence, 4);
  auto m = grid2({1, 1, 0});
  m.corners = {0, 2, 7};
  m.sides = {{0, 1, 2}, {2, 3, 5, 6, 7}, {7, 8, 0}};
  const auto r = qp::measure_quality(m);
  EXPECT_EQ(r.max_valence, 4);  // corner 5 becomes a side vertex in one face: 1 + 2 = 3
  EXPECT_EQ(r.straight_corners, 1);
  m.corners = {0, 3, 7};
  m.sides = {{0, 1, 2, 3}, {3, 5, 6, 7}, {7, 8, 0}};
  // Vertex 3 (two faces) is now a corner: 2 + 3 = 5.
  EXPECT_EQ(qp::measure_quality(m).max_valence, 5);
}

TEST(Quality, free_poor_quads_leave_out_corners_the_boundary_sets) {
  // Corner 0 of the 2 x 2 grid pulled far out to (-6, -6): the one quad there gets a corner of
  // cross((7, 6), (6, 7)) / 85 = 13 / 85 between two boundary edges. The boundary sets it, so
  // the quad is poor but not free; its other corners are fine.
  auto m = grid2({1, 1, 0});
  m.vertices[0] = {-6, -6, 0};
  const auto sharp = qp::measure_quality(m);
  EXPECT_EQ(sharp.poor_quads, 1);
  EXPECT_EQ(sharp.free_poor_quads, 0);
  EXPECT_EQ(sharp.inverted_quads, 0);
  EXPECT_NEAR(sharp.min_scaled_jacobian, 13.0 / 85.0, 1e-12);
  // The grid with its centre pushed towards corner 5: the poor corner is at the free centre.
  const auto skewed = qp::measure_quality(grid2({1.45, 1.45, 0}));
  EXPECT_EQ(skewed.poor_quads, 1);
  EXPECT_EQ(skewed.free_poor_quads, 1);
}

TEST(Quality, a_straight_corner_off_by_rounding_is_neither_fold_nor_forced) {
  // Vertex 1 lies on the straight side from 0 to 2 but for 1e-17 inwards: the corner there
  // reads -2e-17, within kStraightTolerance of straight.
  const auto r = qp::measure_quality(one_quad({{0, 0, 0}, {1, 1e-17, 0}, {2, 0, 0}, {0, 1, 0}},
                                              {0, 2, 3}, {{0, 1, 2}, {2, 3}, {3, 0}}));
  EXPECT_EQ(r.inverted_quads, 0);
  EXPECT_EQ(r.forced_nonconvex_quads, 0);
  EXPECT_EQ(r.straight_corners, 1);
  EXPECT_LT(r.min_scaled_jacobian, 0);
  EXPECT_GT(r.min_scaled_jacobian, -1e-15);
}

TEST(Quality, a_side_bent_against_the_quad_makes_a_forced_corner_not_a_fold) {
  // Vertex 1 is inside side 0, convex seen from above (y = -0.02) but raised (z = 0.3) while
  // the far corner rises to z = 1: seen along the quad's own normal the boundary turns the
  // wrong way at vertex 1. The quad alone holds it, so the boundary forces that corner.
  const auto r = qp::measure_quality(one_quad({{0, 0, 0}, {1, -0.02, 0.3}, {2, 0, 0}, {1, 1, 1}},
                                              {0, 2, 3}, {{0, 1, 2}, {2, 3}, {3, 0}}));
  EXPECT_EQ(r.inverted_quads, 0);
  EXPECT_EQ(r.forced_nonconvex_quads, 1);
  EXPECT_EQ(r.straight_corners, 1);
  EXPECT_LT(r.min_scaled_jacobian, 0);
}

// The report's figures bit for bit as quad_quality (the 3D arithmetic) gives them quad by quad:
// min and mean over the quads, and the poor quads.
void expect_quad_by_quad(const qp::QuadMesh& m) {
  const auto r = qp::measure_quality(m);
  const qp::Vec3 normal = qp::patch_normal(m);
  double lowest = 1.0, sum = 0;
  std::vector<int> poor;
  for (size_t f = 0; f < m.faces.size(); ++f) {
    const auto& q = m.faces[f];
    const double v = qp::quad_quality(m.vertices[q[0]], m.vertices[q[1]], m.vertices[q[2]],
                                      m.vertices[q[3]], normal);
    lowest = std::min(lowest, v);
    sum += v;
    if (v < qp::kPoorQuality) poor.push_back(static_cast<int>(f));
  }
  EXPECT_EQ(std::bit_cast<std::uint64_t>(r.min_scaled_jacobian),
            std::bit_cast<std::uint64_t>(lowest));
  const double mean = sum / static_cast<double>(m.faces.size());
  EXPECT_EQ(std::bit_cast<std::uint64_t>(r.mean_scaled_jacobian),
            std::bit_cast<std::uint64_t>(mean));
  EXPECT_EQ(r.poor_faces, poor);
}

TEST(Quality, a_mesh_in_the_plane_reads_as_quad_quality_does_including_zeros_and_degenerate_edges) {
  // Plane meshes take a 2D path; these centres give ordinary quads, a straight (exactly zero)
  // corner, zero-length edges, folds and a negative zero z, where it must agree with the 3D one.
  const std::vector<qp::Vec3> centres = {{1, 1, 0},    {0.3, 1.7, 0}, {1.45, 1.45, 0},
                                         {2, 0, 0},    {1, 0, 0},     {2.5, 1, 0},
                                         {1, 1, -0.0}, {0, 0, 0},     {1e-300, 1e-300, 0}};
  for (const auto& c : centres) {
    SCOPED_TRACE(testing::Message() << "centre " << c[0] << ", " << c[1]);
    expect_quad_by_quad(grid2(c));
    auto mirrored = grid2(c);  // clockwise: the patch normal points down
    for (auto& p : mirrored.vertices) p[1] = -p[1];
    expect_quad_by_quad(mirrored);
  }
  // One quad whose smallest corner is exactly straight, either way round.
  for (double y : {1.0, -1.0}) {
    expect_quad_by_quad(one_quad({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, y, 0}}, {0, 2, 3},
                                 {{0, 1, 2}, {2, 3}, {3, 0}}));
  }
  // Scaled far down (products underflow to zero) and far up, and lifted out of z = 0.
  for (double scale : {1e-160, 1e-3, 1e40, 1e60}) {
    auto m = grid2({0.7, 1.2, 0});
    for (auto& p : m.vertices) p = {p[0] * scale, p[1] * scale, 0.0};
    SCOPED_TRACE(testing::Message() << "scale " << scale);
    expect_quad_by_quad(m);
  }
  auto lifted = grid2({0.7, 1.2, 0});
  for (auto& p : lifted.vertices) p[2] = 1.0;
  expect_quad_by_quad(lifted);
}

}  // namespace
