// Minimum-weight perfect matching through LEMON (classic_matching.h).
#include "classic_matching.h"

#include <lemon/matching.h>
#include <lemon/smart_graph.h>

#include <stdexcept>

namespace qp::testing {

double min_perfect_matching_weight(const std::vector<std::vector<double>>& weights) {
  const int m = static_cast<int>(weights.size());
  if (m == 0) return 0;
  lemon::SmartGraph g;
  for (int i = 0; i < m; ++i) g.addNode();
  lemon::SmartGraph::EdgeMap<double> weight(g);
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      weight[g.addEdge(g.nodeFromId(i), g.nodeFromId(j))] = -weights[i][j];
    }
  }
  lemon::MaxWeightedPerfectMatching<lemon::SmartGraph, lemon::SmartGraph::EdgeMap<double>> mwpm(
      g, weight);
  if (!mwpm.run()) throw std::runtime_error("no perfect matching");
  return -mwpm.matchingWeight();
}

}  // namespace qp::testing
