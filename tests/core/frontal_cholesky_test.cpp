// The Cholesky solvers behind the positions stage (the multifrontal one, and the envelope one
// it hands small graphs to), on graphs the quad meshes do not all reach: several components,
// fronts on both sides of the small/blocked switch, random diagonals and weights, several
// right-hand sides, one and two threads; and a clear failure on a matrix that is not positive
// definite.
#include "geometry/frontal_cholesky.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

#include "geometry/envelope_cholesky.h"

namespace {

using qp::detail::FrontalCholesky;
using qp::detail::LaplacianGraph;

LaplacianGraph from_edges(int n, const std::set<std::pair<int, int>>& edges) {
  std::vector<std::vector<int>> nbr(n);
  for (auto [a, b] : edges) {
    nbr[a].push_back(b);
    nbr[b].push_back(a);
  }
  LaplacianGraph g;
  g.start.push_back(0);
  for (int u = 0; u < n; ++u) {
    g.adj.insert(g.adj.end(), nbr[u].begin(), nbr[u].end());
    g.start.push_back(static_cast<int>(g.adj.size()));
    g.diagonal.push_back(static_cast<double>(nbr[u].size()));
  }
  return g;
}

// A rows x cols grid without the cells `holes` says to drop; `cuts` removes whole columns so
// that the graph falls apart into components.
LaplacianGraph grid(int rows, int cols, int cut_every) {
  std::set<std::pair<int, int>> edges;
  auto id = [&](int r, int c) { return r * cols + c; };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const bool cut = cut_every > 0 && (c + 1) % cut_every == 0;
      if (c + 1 < cols && !cut) edges.insert({id(r, c), id(r, c + 1)});
      if (r + 1 < rows) edges.insert({id(r, c), id(r + 1, c)});
    }
  }
  return from_edges(rows * cols, edges);
}

// Worst |A x - b| over all entries and columns.
double residual(const LaplacianGraph& g, const std::vector<double>& x, const std::vector<double>& b,
                int k) {
  const int n = g.size();
  double worst = 0;
  for (int d = 0; d < k; ++d) {
    for (int u = 0; u < n; ++u) {
      double ax = g.diagonal[u] * x[d * n + u];
      for (int t = g.start[u]; t < g.start[u + 1]; ++t)
        ax += (g.weight.empty() ? -1.0 : g.weight[t]) * x[d * n + g.adj[t]];
      worst = std::max(worst, std::abs(ax - b[d * n + u]));
    }
  }
  return worst;
}

void expect_solves(LaplacianGraph g, int k, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> extra(0.05, 1.0), value(-1.0, 1.0);
  for (double& d : g.diagonal) d += extra(rng);  // strictly diagonally dominant: SPD
  std::vector<double> b(static_cast<size_t>(g.size()) * k);
  for (double& v : b) v = value(rng);
  FrontalCholesky chol;
  chol.factorize(g);
  std::vector<double> x = b;
  chol.solve(x.data(), k);
  EXPECT_LT(residual(g, x, b, k), 1e-9) << "n " << g.size() << " k " << k;
  // A second solve with the same factor gives the same answer, and so does the fused
  // factorise-and-solve.
  std::vector<double> again = b;
  chol.solve(again.data(), k);
  EXPECT_EQ(x, again);
  FrontalCholesky fused;
  std::vector<double> y = b;
  fused.factorize_and_solve(g, y.data(), k);
  EXPECT_EQ(x, y);
  // Two threads (used from a few thousand unknowns) give the very same numbers.
  FrontalCholesky threaded;
  threaded.set_threads(2);
  std::vector<double> z = b;
  threaded.factorize_and_solve(g, z.data(), k);
  EXPECT_EQ(x, z);
  z = b;
  threaded.solve(z.data(), k);
  EXPECT_EQ(x, z);
}

TEST(FrontalCholesky, solves_grids_of_every_size) {
  for (int side : {1, 2, 5, 7, 12, 30, 64, 130}) expect_solves(grid(side, side, 0), 2, side);
  expect_solves(grid(3, 400, 0), 3, 1);  // long and thin: deep dissection
  expect_solves(grid(200, 1, 0), 1, 2);  // a path
}

TEST(FrontalCholesky, solves_graphs_in_several_components) {
  expect_solves(grid(40, 60, 7), 2, 3);
  expect_solves(grid(10, 10, 1), 2, 4);  // every vertex its own column: many paths
}

TEST(FrontalCholesky, solves_random_sparse_graphs) {
  std::mt19937 rng(7);
  for (int n : {50, 300, 2000}) {
    std::uniform_int_distribution<int> pick(0, n - 1);
    std::set<std::pair<int, int>> edges;
    while (static_cast<int>(edges.size()) < 2 * n) {
      int a = pick(rng), b = pick(rng);
      if (a == b) continue;
      edges.insert({std::min(a, b), std::max(a, b)});
    }
    expect_solves(from_edges(n, edges), 3, n);
  }
}

// Random weights, the same in both directions, and a diagonal that dominates them.
LaplacianGraph weighted(LaplacianGraph g, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> w(-2.0, -0.1), extra(0.01, 0.5);
  const int n = g.size();
  g.weight.assign(g.adj.size(), 0.0);
  for (int u = 0; u < n; ++u) {
    for (int t = g.start[u]; t < g.start[u + 1]; ++t) {
      const int v = g.adj[t];
      if (v < u) continue;
      const double value = w(rng);
      g.weight[t] = value;
      for (int r = g.start[v]; r < g.start[v + 1]; ++r) {
        if (g.adj[r] == u) g.weight[r] = value;
      }
    }
  }
  for (int u = 0; u < n; ++u) {
    g.diagonal[u] = extra(rng);
    for (int t = g.start[u]; t < g.start[u + 1]; ++t) g.diagonal[u] -= g.weight[t];
  }
  return g;
}

TEST(EnvelopeCholesky, solves_weighted_graphs_and_orders_them_into_a_narrow_envelope) {
  for (int side : {1, 3, 9, 20, 45}) {
    const LaplacianGraph g = weighted(grid(side, side + 2, side > 3 ? 5 : 0), side);
    qp::detail::EnvelopeCholesky chol;
    const long long work = chol.order(g);
    // Reverse Cuthill-McKee keeps each row within about one grid row of the diagonal: far
    // below the dense n^3 / 6.
    const long long n = g.size();
    EXPECT_LE(work, n * (side + 3) * (side + 3)) << side;
    chol.factorize(g);
    std::mt19937 rng(side);
    std::uniform_real_distribution<double> value(-1.0, 1.0);
    std::vector<double> b(static_cast<size_t>(n) * 2);
    for (double& v : b) v = value(rng);
    std::vector<double> x = b;
    chol.solve(x.data(), 2);
    EXPECT_LT(residual(g, x, b, 2), 1e-9) << side;
    // Through FrontalCholesky (which takes the envelope for the small ones) the same solution.
    FrontalCholesky front;
    std::vector<double> y = b;
    front.factorize_and_solve(g, y.data(), 2);
    EXPECT_LT(residual(g, y, b, 2), 1e-9) << side;
  }
}

TEST(FrontalCholesky, refuses_a_matrix_that_is_not_positive_definite) {
  for (int side : {4, 40, 80}) {
    LaplacianGraph g = grid(side, side, 0);
    for (double& d : g.diagonal) d *= 0.5;  // an indefinite matrix
    for (int threads : {1, 2}) {
      FrontalCholesky chol;
      chol.set_threads(threads);
      EXPECT_THROW(chol.factorize(g), std::runtime_error) << side << " " << threads;
    }
  }
}

}  // namespace
