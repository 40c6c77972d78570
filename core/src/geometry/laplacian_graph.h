// Internal to qp_core: the sparse symmetric matrices the positions stage's Cholesky solvers
// factorise, given by their graphs.
#pragma once

#include <vector>

namespace qp::detail {

/// A symmetric matrix given by its graph: the off-diagonal entries couple u with the neighbours
/// adj[start[u] .. start[u+1]) (each neighbour once, symmetric) and are -1, or weight[k] for
/// adj[k] when `weight` is not empty (then the same value in both directions); the diagonal is
/// diagonal[u]. The matrix must be positive definite.
struct LaplacianGraph {
  std::vector<int> start;
  std::vector<int> adj;
  std::vector<double> diagonal;
  std::vector<double> weight;  ///< empty (every off-diagonal -1) or parallel to adj
  int size() const { return static_cast<int>(diagonal.size()); }
};

}  // namespace qp::detail
