#pragma once
// Minimum-weight T-join: a set J of edges such that exactly the nodes of T meet an odd number
// of them, of least total weight. The only seam to LEMON (its weighted perfect matching).

#include <vector>

namespace qp::detail {

/// An edge u-v of weight w >= 0 (integer units).
struct JoinEdge {
  int u = 0;
  int v = 0;
  long long w = 0;
};

/// The edges of a minimum-weight T-join of the graph (indices into `edges`), or an empty
/// optional-like flag `feasible` false when some connected component holds an odd number of
/// T nodes. `in_t` has one entry per node. Exact: zero-weight edges are contracted, parallel
/// edges reduced to the lightest, and the rest solved as a minimum-weight perfect matching of
/// a gadget graph (every edge two ports; each node's ports, and one more when it is in T,
/// joined by a clique whose edges charge each port's edge half its weight; nodes of high
/// degree split into chains of cliques joined by zero-weight edges).
struct JoinResult {
  bool feasible = true;
  std::vector<int> edges;
};
JoinResult min_t_join(int num_nodes, const std::vector<JoinEdge>& edges,
                      const std::vector<char>& in_t);

}  // namespace qp::detail
