// Decomposition stage: the pool of candidates (the chord search, chord_search.cpp; the chain
// search and the corner fan, chain_search.cpp, when the chord search did not reach N - 4
// valence-5 vertices), distinct meshes, ranked by rank.h with the quality of positions for the
// few best.
#include "qp/core/decompose/decompose.h"

#include <algorithm>
#include <limits>
#include <optional>
#include <string>

#include "decompose/chain_search.h"
#include "decompose/chord_search.h"
#include "decompose/distinct_meshes.h"
#include "qp/core/geometry/place_vertices.h"
#include "quality/layout_measure.h"

namespace qp {

Decomposition build_decomposition(const std::vector<int>& sides, const std::vector<Chord>& chords) {
  return detail::weld_chords(sides, chords);
}

Decomposition corner_fan_decomposition(const std::vector<int>& sides) {
  Decomposition d = detail::weld_chords(sides, detail::corner_fan_chords(sides));
  d.corner_fan = true;
  return d;
}

namespace {

bool index_optimal(const RankKey& k, int n) {
  return n >= 5 && k.max_valence <= 5 && k.irregular == n - 4 && k.valence_excess == n - 4;
}

bool ranks_before(const RankedDecomposition& a, const RankedDecomposition& b) {
  return rank_before(a.rank, b.rank);
}

// Appends `d` with its key (valences, singularities on a side); its fixed order is its face count,
// then the order found.
void add_ranked(Decomposition d, std::vector<RankedDecomposition>& out) {
  RankedDecomposition r;
  r.rank = rank_key(d.topology);
  r.rank.decomposed = true;
  r.rank.order_by = static_cast<int>(d.topology.faces.size());
  r.rank.then_by = static_cast<int>(out.size());
  r.decomposition = std::move(d);
  out.push_back(std::move(r));
}

// Appends the chain search's decompositions.
std::optional<Error> add_chains(const std::vector<int>& sides, const DecomposeOptions& options,
                                std::vector<RankedDecomposition>& out) {
  auto chains = detail::chain_search(sides, options.candidates, options.context.deadline);
  if (!chains) return chains.error();
  for (auto& d : *chains) add_ranked(std::move(d), out);
  return std::nullopt;
}

// The pool in the order found: the chord search (N >= 5); the chains when it reached no
// layout at the index bound, else the corner fan above six sides. `searched` is the number of
// first entries from the chord search, distinct meshes already.
Result<std::vector<RankedDecomposition>> candidate_pool(const std::vector<int>& sides,
                                                        const DecomposeOptions& options,
                                                        size_t& searched) {
  const Context& context = options.context;
  const int n = static_cast<int>(sides.size());
  std::vector<RankedDecomposition> out;
  if (n >= 5) {
    detail::ChordSearchOptions search;
    search.deadline = context.deadline;
    auto found = detail::chord_search(sides, context.limits, search);
    if (!found) return found.error();
    for (auto& d : *found) add_ranked(std::move(d), out);
  }
  searched = out.size();
  bool optimal = false, off_sides = false;
  auto reached = [&] {
    for (const auto& r : out) {
      optimal = optimal || index_optimal(r.rank, n);
      off_sides = off_sides || (index_optimal(r.rank, n) && r.rank.side_singularities == 0);
    }
  };
  reached();
  if (!optimal || !off_sides) {
    // At the bound but never off the sides: the chord search's further templates (other first
    // splits). Not with a side of one edge: its two corners lie in one quad, which with
    // regular vertices beside it repeats as a strip across the patch until it meets a corner,
    // so only a singular corner keeps the sides clear, and the chains' corner chords make
    // those (further templates found one for 6 of 49 such inputs of a random set, after about
    // a hundred programs each).
    bool unit_side = false;
    for (int l : sides) unit_side = unit_side || l == 1;
    if (n >= 5 && optimal && !unit_side) {
      detail::ChordSearchOptions search;
      search.deadline = context.deadline;
      search.extra = true;
      auto found = detail::chord_search(sides, context.limits, search);
      if (!found) return found.error();
      for (auto& d : *found) add_ranked(std::move(d), out);
      reached();
    }
    // Nothing reached N - 4 vertices of valence 5 with every one off the sides: the chains
    // with corner chords may win.
    if (!optimal || !off_sides) {
      if (auto err = add_chains(sides, options, out)) return *err;
    }
  } else if (n >= 7) {
    add_ranked(corner_fan_decomposition(sides), out);
  }
  return out;
}

// Distinct meshes only (the searches may meet); the first of equal ones stays. The first
// `searched` entries are distinct already: they are recorded without comparison.
std::vector<RankedDecomposition> distinct(std::vector<RankedDecomposition> pool, size_t searched) {
  std::vector<RankedDecomposition> out;
  detail::DistinctMeshes seen;
  for (size_t k = 0; k < pool.size(); ++k) {
    RankedDecomposition& r = pool[k];
    const int id = static_cast<int>(out.size());
    if (k < searched) {
      seen.add_distinct(r.decomposition.topology, id);
    } else if (!seen.add(r.decomposition.topology, id,
                         [&](int e) -> const Topology& { return out[e].decomposition.topology; })) {
      continue;
    }
    out.push_back(std::move(r));
  }
  return out;
}

// Quality breaks ties among the few best (positions cost time): the first found of those tied
// with the best by valences (the search found them in the order of its geometric score), at
// most `measured`, on the requested boundary (none when it does not fit the sides); then
// sorted again, and the first fold-free one first when the best folds.
std::optional<Error> measure_ties(const std::vector<int>& sides, const DecomposeOptions& options,
                                  std::vector<RankedDecomposition>& out) {
  const Context& context = options.context;
  if (out.empty() || options.measured <= 0) return std::nullopt;
  const auto boundary = boundary_positions(sides, context.boundary, context.geometry);
  if (!boundary) return std::nullopt;
  std::vector<size_t> tied;
  for (size_t k = 0; k < out.size() && same_counts(out[k].rank, out[0].rank); ++k) {
    tied.push_back(k);
  }
  std::stable_sort(tied.begin(), tied.end(),
                   [&](size_t a, size_t b) { return out[a].rank.then_by < out[b].rank.then_by; });
  if (tied.size() > static_cast<size_t>(options.measured)) tied.resize(options.measured);
  TieMeasure tie(*boundary, context);
  // Measures entry k while the budget lasts (large patches: the fixed order decides).
  auto measure = [&](size_t k) {
    const Topology& t = out[k].decomposition.topology;
    return !context.deadline.expired() && tie.spend(static_cast<long long>(t.faces.size())) &&
           tie.measure(t, out[k].quality, out[k].rank);
  };
  for (size_t k : tied) {
    if (!measure(k)) break;
  }
  if (context.deadline.expired()) return deadline_error("decomposition search");
  std::stable_sort(out.begin(), out.end(), ranks_before);
  move_first_fold_free_to_front(out, measure);
  if (context.deadline.expired()) return deadline_error("decomposition search");
  return std::nullopt;
}

}  // namespace

Result<std::vector<RankedDecomposition>> ranked_decompositions(const std::vector<int>& sides,
                                                               const DecomposeOptions& options) {
  std::vector<RankedDecomposition> out;
  if (sides.size() < 3) return out;
  if (options.chain_search_only) {
    if (auto err = add_chains(sides, options, out)) return *err;
    return out;  // in the chain search's own order
  }
  size_t searched = 0;
  auto pool = candidate_pool(sides, options, searched);
  if (!pool) return pool.error();
  if (options.context.deadline.expired()) return deadline_error("decomposition search");
  out = distinct(std::move(*pool), searched);
  std::stable_sort(out.begin(), out.end(), ranks_before);
  if (auto err = measure_ties(sides, options, out)) return *err;
  return out;
}

std::vector<Decomposition> decomposition_candidates(const std::vector<int>& sides,
                                                    const DecomposeOptions& options) {
  std::vector<Decomposition> out;
  DecomposeOptions unlimited = options;
  unlimited.context.limits.max_total = std::numeric_limits<int>::max() / 16;
  auto ranked = ranked_decompositions(sides, unlimited);
  if (!ranked) return out;
  for (auto& r : *ranked) out.push_back(std::move(r.decomposition));
  return out;
}

Result<Decomposition> decompose(const std::vector<int>& sides, const DecomposeOptions& options) {
  if (sides.size() < 3) {
    return make_error(ErrorCode::kUnsupportedSides, "a decomposition needs at least 3 sides",
                      "sides");
  }
  auto all = ranked_decompositions(sides, options);
  if (!all) return all.error();
  if (all->empty()) {
    return make_error(ErrorCode::kNoPattern, "no decomposition found for these sides", "sides");
  }
  return std::move(all->front().decomposition);
}

}  // namespace qp
