// Per pattern: random parameter values give side counts equal to the derived matrix times the
// parameters plus the constant, for every permutation, and a valid mesh.
#include <gtest/gtest.h>

#include <random>

#include "mesh_checks.h"
#include "qp/core/catalogue/catalogue.h"
#include "qp/core/topology/build_topology.h"

namespace {

TEST(PatternBuild, random_parameters_give_the_matrix_side_counts_for_every_permutation) {
  std::mt19937 rng(20141201);
  for (const auto& p : qp::patterns()) {
    const int n = p.num_sides;
    for (int trial = 0; trial < 25; ++trial) {
      std::uniform_int_distribution<int> value(0, trial < 5 ? 1 : 6);
      std::vector<long long> v(p.num_params);
      for (auto& x : v) x = value(rng);
      const auto counts = qp::pattern_side_counts(p, v);
      for (int r = 0; r < 2 * n; ++r) {
        // Pattern side i plays input side pi(i): the input is counts read back through pi.
        std::vector<int> input(n);
        for (int i = 0; i < n; ++i) input[qp::permuted_side(i, r, n)] = static_cast<int>(counts[i]);
        ASSERT_EQ(qp::permute_sides(input, r), std::vector<int>(counts.begin(), counts.end()));
        const auto topo = qp::build_topology(p, v, r);
        const std::string why = qp::testing::check_patch(
            input, topo.num_vertices, topo.faces, topo.corners, topo.sides, topo.singularities);
        ASSERT_EQ(why, "") << p.key() << " permutation " << r << " trial " << trial;
        ASSERT_EQ(static_cast<int>(topo.singularities.size()), p.irregular_count()) << p.key();
      }
    }
  }
}

TEST(PatternBuild, face_count_follows_euler_relation) {
  // V - F = 1 + total / 2 for every all-quad disk (catalogue README 3.5).
  for (const auto& p : qp::patterns()) {
    std::vector<long long> v(p.num_params, 2);
    const auto topo = qp::build_topology(p, v, 0);
    long long total = 0;
    for (long long l : qp::pattern_side_counts(p, v)) total += l;
    EXPECT_EQ(topo.num_vertices - static_cast<long long>(topo.faces.size()), 1 + total / 2)
        << p.key();
  }
}

}  // namespace
