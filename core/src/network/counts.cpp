// Edge counts of a patch network, exactly (counts.h).
#include "qp/core/network/counts.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <string>

#include "network/curve_cost.h"
#include "network/regularity.h"
#include "network/tjoin.h"

namespace qp {
namespace {

using detail::CurveCost;
using detail::kInf;
using detail::kUnit;

std::string patch_field(int p) { return "patches[" + std::to_string(p) + "]"; }

// A chain of two-sided patches: their curves in order (each consecutive pair is one patch),
// closed into a ring when `cycle`. Every curve of a chain has the same parity, and no
// two-sided patch may have both its curves at 1.
struct Chain {
  std::vector<int> curves;
  std::vector<int> patches;
  bool cycle = false;
  int end_a = -1, end_b = -1;  // the patches beyond the chain's ends (-1: the border)
};

// The cheapest counts of a chain with every curve of parity q: cost and counts.
std::pair<long long, std::vector<int>> chain_best(const Chain& chain,
                                                  const std::vector<CurveCost>& costs, int q) {
  const size_t k = chain.curves.size();
  // State 0: the curve is 1 (odd parity only); state 1: its best count >= 2 of parity q.
  std::vector<std::array<long long, 2>> cost(k);
  std::vector<long long> big(k);
  for (size_t i = 0; i < k; ++i) {
    const CurveCost& c = costs[chain.curves[i]];
    cost[i][0] = q == 1 ? c.value(1) : kInf;
    big[i] = c.best_with_parity(q, 2);
    cost[i][1] = big[i] == 0 ? kInf : c.value(big[i]);
  }
  long long best_total = kInf;
  std::vector<int> best_counts;
  const int first_states = chain.cycle ? 2 : 1;
  for (int first = 0; first < first_states; ++first) {
    // f[i][s]: cheapest curves 0..i with curve i in state s; from[i][s]: the state of i - 1.
    std::vector<std::array<long long, 2>> f(k);
    std::vector<std::array<int, 2>> from(k, {0, 0});
    for (int s = 0; s < 2; ++s) {
      f[0][s] = chain.cycle && s != first ? kInf : cost[0][s];
    }
    for (size_t i = 1; i < k; ++i) {
      for (int s = 0; s < 2; ++s) {
        f[i][s] = kInf;
        for (int t = 0; t < 2; ++t) {
          if (s == 0 && t == 0) continue;  // a two-sided patch of total 2
          if (f[i - 1][t] >= kInf || cost[i][s] >= kInf) continue;
          const long long v = f[i - 1][t] + cost[i][s];
          if (v < f[i][s]) {
            f[i][s] = v;
            from[i][s] = t;
          }
        }
      }
    }
    for (int s = 0; s < 2; ++s) {
      if (chain.cycle && s == 0 && first == 0) continue;  // the ring's closing patch
      if (f[k - 1][s] >= best_total) continue;
      best_total = f[k - 1][s];
      best_counts.assign(k, 0);
      int state = s;
      for (size_t i = k; i-- > 0;) {
        best_counts[i] = state == 0 ? 1 : static_cast<int>(big[i]);
        if (i > 0) state = from[i][state];
      }
    }
  }
  return {best_total, best_counts};
}

Error infeasible(int patch, const std::string& why) {
  return make_error(ErrorCode::kCountsInfeasible, patch_field(patch) + " " + why,
                    patch_field(patch));
}

}  // namespace

Result<CountsResult> solve_counts(const CountProblem& problem, const CountOptions& options) {
  const int num_curves = static_cast<int>(problem.targets.size());
  const int num_patches = static_cast<int>(problem.patch_curves.size());
  if (static_cast<int>(problem.fixed.size()) != num_curves ||
      static_cast<int>(problem.previous.size()) != num_curves) {
    return make_error(ErrorCode::kInvalidField, "fixed and previous need one entry per curve",
                      "fixed");
  }
  std::vector<std::array<int, 2>> curve_patches(num_curves, {-1, -1});
  for (int p = 0; p < num_patches; ++p) {
    const auto& list = problem.patch_curves[p];
    if (list.size() < 2) {
      return make_error(ErrorCode::kUnsupportedSides, patch_field(p) + " has fewer than 2 sides",
                        patch_field(p));
    }
    for (int c : list) {
      if (c < 0 || c >= num_curves) {
        return make_error(ErrorCode::kInvalidField, patch_field(p) + " names no curve",
                          patch_field(p));
      }
      auto& slots = curve_patches[c];
      if (slots[0] == p || slots[1] == p) {
        return make_error(ErrorCode::kInvalidField,
                          patch_field(p) + " uses curve " + std::to_string(c) + " twice",
                          patch_field(p));
      }
      if (slots[1] >= 0) {
        return make_error(ErrorCode::kInvalidField,
                          "curve " + std::to_string(c) + " bounds three or more patches",
                          patch_field(p));
      }
      (slots[0] < 0 ? slots[0] : slots[1]) = p;
    }
  }
  const bool anchored =
      std::any_of(problem.previous.begin(), problem.previous.end(), [](int v) { return v > 0; });
  std::vector<CurveCost> costs(num_curves);
  for (int c = 0; c < num_curves; ++c) {
    CurveCost& k = costs[c];
    k.target = std::llround(problem.targets[c] * static_cast<double>(kUnit));
    k.fixed = problem.fixed[c];
    if (anchored && problem.previous[c] > 0) {
      k.anchor = problem.previous[c];
      // Above any sum of target deviations the changes could trade: distance first.
      k.anchor_weight = kUnit * (2LL * num_curves + 2);
    }
  }

  // Nodes of the parity graph: every patch of three or more sides, then the border.
  std::vector<int> node_of(num_patches, -1), patch_of;
  for (int p = 0; p < num_patches; ++p) {
    if (problem.patch_curves[p].size() != 2) {
      node_of[p] = static_cast<int>(patch_of.size());
      patch_of.push_back(p);
    }
  }
  const int border = static_cast<int>(patch_of.size());
  const int num_nodes = border + 1;
  const auto node = [&](int patch) { return patch < 0 ? border : node_of[patch]; };

  CountsResult out;
  out.counts.assign(num_curves, 0);
  std::vector<char> parity(num_nodes, 0);
  // A parity-graph edge: a curve (chain -1) or a chain, its base choice and the cost of
  // switching its parity.
  struct Link {
    int curve = -1, chain = -1;
    long long toggle_to = 0;  // a curve's count of the other parity
  };
  std::vector<detail::JoinEdge> join_edges;
  std::vector<Link> links;
  std::vector<Chain> chains;
  std::vector<std::array<std::vector<int>, 2>> chain_counts;
  std::vector<int> chain_base;

  // Chains of two-sided patches.
  const auto is_two = [&](int p) { return p >= 0 && problem.patch_curves[p].size() == 2; };
  const auto other_patch = [&](int c, int p) {
    return curve_patches[c][0] == p ? curve_patches[c][1] : curve_patches[c][0];
  };
  const auto other_curve = [&](int p, int c) {
    const auto& l = problem.patch_curves[p];
    return l[0] == c ? l[1] : l[0];
  };
  std::vector<char> in_chain(num_patches, 0);
  for (int p0 = 0; p0 < num_patches; ++p0) {
    if (!is_two(p0) || in_chain[p0]) continue;
    // Walk back to the chain's first patch (or all round a ring).
    int p = p0, c = problem.patch_curves[p0][0];
    bool cycle = false;
    for (;;) {
      const int q = other_patch(c, p);
      if (!is_two(q)) break;
      if (q == p0) {
        cycle = true;
        break;
      }
      c = other_curve(q, c);
      p = q;
    }
    if (cycle) {
      p = p0;
      c = problem.patch_curves[p0][0];
    }
    Chain chain;
    chain.cycle = cycle;
    chain.end_a = cycle ? -1 : other_patch(c, p);
    chain.curves.push_back(c);
    for (;;) {
      chain.patches.push_back(p);
      in_chain[p] = 1;
      const int next = other_curve(p, c);
      const int q = other_patch(next, p);
      if (cycle && q == p0) break;
      chain.curves.push_back(next);
      if (!is_two(q)) {
        chain.end_b = q;
        break;
      }
      c = next;
      p = q;
    }
    auto [even_cost, even_counts] = chain_best(chain, costs, 0);
    auto [odd_cost, odd_counts] = chain_best(chain, costs, 1);
    if (even_cost >= kInf && odd_cost >= kInf) {
      return infeasible(chain.patches.front(),
                        "cannot get a valid total: a two-sided patch needs both curves of one "
                        "parity and a total of at least 4, which its fixed counts (or those of "
                        "the two-sided patches next to it) rule out");
    }
    const int base = even_cost <= odd_cost ? 0 : 1;
    const long long base_cost = base == 0 ? even_cost : odd_cost;
    const long long other_cost = base == 0 ? odd_cost : even_cost;
    const int index = static_cast<int>(chains.size());
    chain_counts.push_back({std::move(even_counts), std::move(odd_counts)});
    chain_base.push_back(base);
    const bool loop = cycle || node(chain.end_a) == node(chain.end_b);
    if (!loop) {
      parity[node(chain.end_a)] ^= base;
      parity[node(chain.end_b)] ^= base;
      if (other_cost < kInf) {
        join_edges.push_back({node(chain.end_a), node(chain.end_b), other_cost - base_cost});
        links.push_back({-1, index, 0});
      }
    }
    chains.push_back(std::move(chain));
  }

  // Curves between patches of three or more sides (or the border).
  for (int c = 0; c < num_curves; ++c) {
    const auto [pa, pb] = curve_patches[c];
    const CurveCost& k = costs[c];
    if (k.fixed < 0) {
      return make_error(ErrorCode::kInvalidField, "a fixed count must be at least 1", "fixed");
    }
    if (is_two(pa) || is_two(pb)) continue;  // in a chain
    const long long r = k.best();
    out.counts[c] = static_cast<int>(r);
    if (pa < 0 && pb < 0) continue;  // in no patch
    const int q = static_cast<int>(r % 2);
    parity[node(pa)] ^= q;
    parity[node(pb)] ^= q;
    const long long alt = k.best_with_parity(1 - q, 1);
    if (alt != 0) {
      join_edges.push_back({node(pa), node(pb), k.value(alt) - k.value(r)});
      links.push_back({c, -1, alt});
    }
  }

  // The border node takes whatever parity its component needs; any other component must
  // hold an even number of odd patches, or the fixed counts rule every choice out.
  {
    std::vector<int> comp(num_nodes);
    std::iota(comp.begin(), comp.end(), 0);
    const auto find = [&](int v) {
      while (comp[v] != v) v = comp[v] = comp[comp[v]];
      return v;
    };
    for (const auto& e : join_edges) comp[find(e.u)] = find(e.v);
    std::vector<int> odd(num_nodes, 0);
    for (int v = 0; v < border; ++v) odd[find(v)] += parity[v];
    const int border_root = find(border);
    parity[border] = static_cast<char>(odd[border_root] % 2);
    for (int v = 0; v < border; ++v) {
      const int r = find(v);
      if (r != border_root && odd[r] % 2 != 0 && parity[v]) {
        return infeasible(patch_of[v],
                          "cannot get an even total: the fixed counts leave it (or the patches "
                          "joined to it by curves that may change) with an odd number of edges; "
                          "change or remove a fixed count there");
      }
    }
  }
  const detail::JoinResult join = detail::min_t_join(num_nodes, join_edges, parity);
  if (!join.feasible) {
    return make_error(ErrorCode::kCountsInfeasible, "no valid counts exist", "fixed");
  }
  std::vector<char> toggled_chain(chains.size(), 0);
  for (int e : join.edges) {
    const Link& l = links[e];
    if (l.curve >= 0) {
      out.counts[l.curve] = static_cast<int>(l.toggle_to);
    } else {
      toggled_chain[l.chain] = 1;
    }
  }
  for (size_t k = 0; k < chains.size(); ++k) {
    const int q = chain_base[k] ^ toggled_chain[k];
    const auto& values = chain_counts[k][q];
    for (size_t i = 0; i < chains[k].curves.size(); ++i)
      out.counts[chains[k].curves[i]] = values[i];
  }

  if (problem.regularity > 0) {
    CountOptions search_options = options;
    if (!search_options.irregularity) search_options.irregularity = fill_irregularity();
    const detail::RegularityOutcome r =
        detail::improve_regularity(problem, costs, curve_patches, out.counts, search_options);
    out.counts = r.counts;
    const double unit = static_cast<double>(kUnit);
    out.objective = static_cast<double>(r.objective) / unit;
    out.lower_bound = static_cast<double>(r.lower_bound) / unit;
    out.irregularity = static_cast<double>(r.irregularity);
    out.irregularity_start = static_cast<double>(r.irregularity_start);
    out.optimal = r.objective <= r.lower_bound;
    out.gap = r.objective > 0 && !out.optimal ? static_cast<double>(r.objective - r.lower_bound) /
                                                    static_cast<double>(r.objective)
                                              : 0.0;
    out.moves = r.moves;
    out.stopped = r.stopped;
  }
  for (int c = 0; c < num_curves; ++c) {
    out.deviation += std::abs(out.counts[c] - problem.targets[c]);
    if (problem.previous[c] > 0 && out.counts[c] != problem.previous[c]) {
      ++out.changed;
      out.distance += std::llabs(static_cast<long long>(out.counts[c]) - problem.previous[c]);
    }
  }
  return out;
}

}  // namespace qp
