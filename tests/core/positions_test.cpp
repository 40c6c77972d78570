// Positions solve the uniform Laplacian exactly: every interior vertex is the average of its
// neighbours, the boundary stays where it was put, on small and large patches.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "qp/core/quadrangulate.h"

namespace {

double worst_laplacian_residual(const qp::QuadMesh& m) {
  const int nv = static_cast<int>(m.vertices.size());
  std::vector<std::set<int>> nbr(nv);
  for (const auto& q : m.faces) {
    for (int k = 0; k < 4; ++k) {
      nbr[q[k]].insert(q[(k + 1) % 4]);
      nbr[q[(k + 1) % 4]].insert(q[k]);
    }
  }
  std::vector<char> boundary(nv, 0);
  for (const auto& s : m.sides) {
    for (int v : s) boundary[v] = 1;
  }
  double worst = 0;
  for (int v = 0; v < nv; ++v) {
    if (boundary[v]) continue;
    for (int d = 0; d < 3; ++d) {
      double avg = 0;
      for (int w : nbr[v]) avg += m.vertices[w][d];
      avg /= static_cast<double>(nbr[v].size());
      worst = std::max(worst, std::abs(avg - m.vertices[v][d]));
    }
  }
  return worst;
}

TEST(Positions, interior_vertices_are_the_average_of_their_neighbours) {
  for (const std::vector<int>& sides : std::vector<std::vector<int>>{{8, 6, 4, 10},
                                                                     {4, 6, 8, 2, 6},
                                                                     {3, 5, 7, 9, 4, 2},
                                                                     {60, 40, 80, 20},
                                                                     {100, 100, 100, 100},
                                                                     {68, 44, 83, 68, 112, 117},
                                                                     {11, 5, 8},
                                                                     {9, 3}}) {
    auto q = qp::quadrangulate(sides);
    ASSERT_TRUE(q.ok());
    EXPECT_LT(worst_laplacian_residual(q->mesh), 1e-9) << ::testing::PrintToString(sides);
  }
}

TEST(Positions, boundary_points_are_kept_and_zero_coordinates_stay_zero) {
  const std::vector<int> sides{8, 6, 4, 10};
  qp::QuadrangulateOptions opts;
  opts.boundary.kind = qp::BoundarySpec::Kind::kCorners;
  opts.boundary.points = {{0, 0, 1}, {2, 0, 1}, {2, 2, 3}, {0, 2, 3}};
  auto q = qp::quadrangulate(sides, opts);
  ASSERT_TRUE(q.ok());
  const auto& m = q->mesh;
  EXPECT_EQ(m.vertices[m.corners[2]], (qp::Vec3{2, 2, 3}));
  EXPECT_LT(worst_laplacian_residual(m), 1e-9);
  bool z_varies = false;
  for (const auto& v : m.vertices) z_varies = z_varies || (v[2] > 1.0 + 1e-9 && v[2] < 3.0 - 1e-9);
  EXPECT_TRUE(z_varies);  // the third coordinate is solved when the boundary uses it
  auto flat = qp::quadrangulate(sides);
  for (const auto& v : flat->mesh.vertices) EXPECT_EQ(v[2], 0.0);
}

}  // namespace
