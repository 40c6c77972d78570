#pragma once
// A minimum-weight perfect matching of a complete graph (LEMON), for the network tests'
// independent T-join reference. Compiled as C++17 (LEMON 1.3 does not build as C++20).

#include <vector>

namespace qp::testing {

/// The least total weight of a perfect matching of the complete graph on
/// weights.size() nodes (weights[i][j], symmetric, an even number of nodes).
double min_perfect_matching_weight(const std::vector<std::vector<double>>& weights);

}  // namespace qp::testing
