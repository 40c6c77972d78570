// Minimum-weight T-join through a weighted perfect matching (tjoin.h).
#include "network/tjoin.h"

#include <lemon/matching.h>
#include <lemon/smart_graph.h>

#include <algorithm>
#include <array>
#include <numeric>

namespace qp::detail {
namespace {

class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int v) {
    while (parent_[v] != v) v = parent_[v] = parent_[parent_[v]];
    return v;
  }
  bool unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    parent_[b] = a;
    return true;
  }

 private:
  std::vector<int> parent_;
};

// An edge of the contracted graph: contracted ends a < b, weight, index into the input.
struct Reduced {
  int a, b;
  long long w;
  int index;
};

// Ports per clique: a node with more ports is split into a chain of cliques.
constexpr int kCliquePorts = 8;

}  // namespace

JoinResult min_t_join(int num_nodes, const std::vector<JoinEdge>& edges,
                      const std::vector<char>& in_t) {
  JoinResult out;
  // Zero-weight edges: contract (a spanning forest of them lifts the answer back).
  DisjointSets zero(num_nodes);
  std::vector<int> forest;
  for (int i = 0; i < static_cast<int>(edges.size()); ++i) {
    const JoinEdge& e = edges[i];
    if (e.w == 0 && e.u != e.v && zero.unite(e.u, e.v)) forest.push_back(i);
  }
  std::vector<int> id(num_nodes, -1);
  int m = 0;
  for (int v = 0; v < num_nodes; ++v) {
    const int r = zero.find(v);
    if (id[r] < 0) id[r] = m++;
    id[v] = id[r];
  }
  std::vector<char> odd(m, 0);
  for (int v = 0; v < num_nodes; ++v) odd[id[v]] ^= in_t[v] ? 1 : 0;
  std::vector<Reduced> reduced;
  reduced.reserve(edges.size());
  for (int i = 0; i < static_cast<int>(edges.size()); ++i) {
    const JoinEdge& e = edges[i];
    int a = id[e.u], b = id[e.v];
    if (e.w == 0 || a == b) continue;
    if (a > b) std::swap(a, b);
    reduced.push_back({a, b, e.w, i});
  }
  // Of parallel edges only the lightest can be in a minimum join.
  std::sort(reduced.begin(), reduced.end(), [](const Reduced& x, const Reduced& y) {
    return x.a != y.a   ? x.a < y.a
           : x.b != y.b ? x.b < y.b
           : x.w != y.w ? x.w < y.w
                        : x.index < y.index;
  });
  reduced.erase(
      std::unique(reduced.begin(), reduced.end(),
                  [](const Reduced& x, const Reduced& y) { return x.a == y.a && x.b == y.b; }),
      reduced.end());

  // Components: each needs an even number of odd nodes; those without any need no edge.
  DisjointSets comp(m);
  for (const Reduced& r : reduced) comp.unite(r.a, r.b);
  std::vector<int> odd_count(m, 0);
  for (int a = 0; a < m; ++a) odd_count[comp.find(a)] += odd[a];
  for (int a = 0; a < m; ++a) {
    if (odd_count[comp.find(a)] % 2 != 0) {
      out.feasible = false;
      return out;
    }
  }
  std::vector<char> active(m, 0);
  for (int a = 0; a < m; ++a) active[a] = odd_count[comp.find(a)] > 0;

  std::vector<char> chosen(reduced.size(), 0);
  if (std::any_of(active.begin(), active.end(), [](char c) { return c != 0; })) {
    // Ports: two per edge, one per odd node, two per link of a split node's chain.
    std::vector<std::vector<std::pair<int, long long>>> node_ports(m);  // (port, weight)
    int ports = 0;
    std::vector<std::pair<int, int>> edge_ports(reduced.size(), {-1, -1});
    for (size_t i = 0; i < reduced.size(); ++i) {
      const Reduced& r = reduced[i];
      if (!active[r.a]) continue;
      edge_ports[i] = {ports, ports + 1};
      node_ports[r.a].push_back({ports++, r.w});
      node_ports[r.b].push_back({ports++, r.w});
    }
    std::vector<std::array<int, 2>> links;  // zero-weight port pairs (edge ports and chains)
    for (size_t i = 0; i < reduced.size(); ++i) {
      if (edge_ports[i].first >= 0) links.push_back({edge_ports[i].first, edge_ports[i].second});
    }
    std::vector<std::array<long long, 3>> clique_edges;  // port, port, cost
    // Every pair of a clique's ports: matched together, each charges its edge half its weight
    // (weights are doubled throughout).
    const auto add_clique = [&](const std::vector<std::pair<int, long long>>& group) {
      for (size_t x = 0; x < group.size(); ++x) {
        for (size_t y = x + 1; y < group.size(); ++y) {
          clique_edges.push_back(
              {group[x].first, group[y].first, group[x].second + group[y].second});
        }
      }
    };
    for (int a = 0; a < m; ++a) {
      if (!active[a]) continue;
      auto& list = node_ports[a];
      if (odd[a]) list.push_back({ports++, 0});
      size_t at = 0;
      std::vector<std::pair<int, long long>> group;
      while (at < list.size()) {
        const size_t room = kCliquePorts - group.size();
        if (list.size() - at <= room) {
          group.insert(group.end(), list.begin() + static_cast<long>(at), list.end());
          break;
        }
        for (size_t k = 0; k + 1 < room; ++k) group.push_back(list[at++]);
        // Chain on: a zero-weight link to the next clique.
        const int out_port = ports++, in_port = ports++;
        group.push_back({out_port, 0});
        links.push_back({out_port, in_port});
        add_clique(group);
        group.assign(1, {in_port, 0});
      }
      add_clique(group);
    }
    lemon::SmartGraph g;
    g.reserveNode(ports);
    g.reserveEdge(static_cast<int>(links.size() + clique_edges.size()));
    for (int p = 0; p < ports; ++p) g.addNode();
    lemon::SmartGraph::EdgeMap<long long> weight(g);
    for (const auto& l : links) {
      weight[g.addEdge(g.nodeFromId(l[0]), g.nodeFromId(l[1]))] = 0;
    }
    for (const auto& c : clique_edges) {
      weight[g.addEdge(g.nodeFromId(static_cast<int>(c[0])),
                       g.nodeFromId(static_cast<int>(c[1])))] = -c[2];
    }
    lemon::MaxWeightedPerfectMatching<lemon::SmartGraph, lemon::SmartGraph::EdgeMap<long long>>
        matching(g, weight);
    if (!matching.run()) {
      out.feasible = false;  // cannot happen when every component is even
      return out;
    }
    for (size_t i = 0; i < reduced.size(); ++i) {
      const auto [pa, pb] = edge_ports[i];
      if (pa < 0) continue;
      chosen[i] = matching.mate(g.nodeFromId(pa)) != g.nodeFromId(pb);
    }
  }

  // Lift to the input graph: the forest of zero-weight edges fixes every node's parity.
  std::vector<char> need(num_nodes, 0);
  for (int v = 0; v < num_nodes; ++v) need[v] = in_t[v] ? 1 : 0;
  for (size_t i = 0; i < reduced.size(); ++i) {
    if (!chosen[i]) continue;
    const JoinEdge& e = edges[reduced[i].index];
    out.edges.push_back(reduced[i].index);
    need[e.u] ^= 1;
    need[e.v] ^= 1;
  }
  if (!forest.empty()) {
    std::vector<std::vector<std::pair<int, int>>> adjacent(num_nodes);  // (node, edge)
    for (int i : forest) {
      adjacent[edges[i].u].push_back({edges[i].v, i});
      adjacent[edges[i].v].push_back({edges[i].u, i});
    }
    std::vector<char> seen(num_nodes, 0);
    std::vector<int> order, parent_edge(num_nodes, -1), parent(num_nodes, -1);
    for (int root = 0; root < num_nodes; ++root) {
      if (seen[root] || adjacent[root].empty()) continue;
      order.clear();
      std::vector<int> stack{root};
      seen[root] = 1;
      while (!stack.empty()) {
        const int v = stack.back();
        stack.pop_back();
        order.push_back(v);
        for (const auto& [w, e] : adjacent[v]) {
          if (seen[w]) continue;
          seen[w] = 1;
          parent[w] = v;
          parent_edge[w] = e;
          stack.push_back(w);
        }
      }
      for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const int v = *it;
        if (v == root || !need[v]) continue;
        out.edges.push_back(parent_edge[v]);
        need[v] = 0;
        need[parent[v]] ^= 1;
      }
    }
  }
  std::sort(out.edges.begin(), out.edges.end());
  return out;
}

}  // namespace qp::detail
