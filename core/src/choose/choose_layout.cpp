// Choosing among layouts: the ranked alternatives and the quality search (choose_layout.h).
#include "qp/core/choose/choose_layout.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <utility>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/explore/explore.h"
#include "qp/core/select/ilp.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"
#include "quality/layout_measure.h"

namespace qp {
namespace {

struct BaseSingularity {
  int valence = 0;
  int corner = -1;  // at corner C_i
  int side = -1;    // inside side s
};

// The irregular vertices of a pattern's base mesh (all parameters 0) and where they sit.
std::vector<BaseSingularity> base_singularities(const Pattern& p) {
  const Topology t = build_topology(p, std::vector<long long>(p.num_params, 0), 0);
  std::vector<BaseSingularity> out;
  for (const auto& s : t.singularities) {
    BaseSingularity b;
    b.valence = s.valence;
    for (int i = 0; i < p.num_sides; ++i) {
      if (t.corners[i] == s.vertex) b.corner = i;
      const auto& side = t.sides[i];
      if (std::find(side.begin() + 1, side.end() - 1, s.vertex) != side.end() - 1) b.side = i;
    }
    out.push_back(b);
  }
  return out;
}

// A pattern's irregular vertices, the same for every parameter value: their valences
// (ascending) and where they sit on the base mesh.
struct PatternSingularities {
  std::vector<int> valences;
  std::vector<BaseSingularity> on_base;
};

// Derived once for every catalogue pattern (thread-safe static initialisation).
const PatternSingularities& singularities_of(const Pattern& p) {
  static const std::vector<PatternSingularities> all = [] {
    std::vector<PatternSingularities> out;
    for (const Pattern& q : patterns()) {
      PatternSingularities f;
      f.on_base = base_singularities(q);
      for (const auto& s : f.on_base) f.valences.push_back(s.valence);
      std::sort(f.valences.begin(), f.valences.end());
      out.push_back(std::move(f));
    }
    return out;
  }();
  return all[&p - patterns().data()];
}

// Values for `pattern` on the permuted sides that satisfy its equations, with every padding
// in `pad` at least 1 and the recipe's objective optimised; nullopt when none exist.
std::optional<std::vector<long long>> padded_values(const Pattern& p,
                                                    const std::vector<int>& permuted,
                                                    const std::set<int>& pad) {
  IntegerProgram ip = IntegerProgram::with_vars(p.num_params);
  for (int s = 0; s < p.num_sides; ++s) {
    LinearConstraint row;
    row.relation = LinearConstraint::Relation::kEqual;
    row.rhs = permuted[s] - p.constant[s];
    if (row.rhs < 0) return std::nullopt;
    for (int j = 0; j < p.num_params; ++j) row.coeffs.push_back(p.columns[j][s]);
    ip.rows.push_back(std::move(row));
  }
  for (int side : pad) {
    bool found = false;
    for (int j = 0; j < p.num_params; ++j) {
      if (p.padding_side[j] == side) {
        ip.lower[j] = 1;
        found = true;
      }
    }
    if (!found) return std::nullopt;
  }
  const auto& obj = p.data.recipe.objective;
  for (int j = 0; j < p.num_params; ++j) {
    ip.objective[j] = j < static_cast<int>(obj.size()) ? obj[j] : 1.0;
  }
  ip.maximize = obj.empty() ? true : p.data.recipe.maximize;
  auto v = solve_integer_program(ip);
  if (!v || !satisfies_equations(p, permuted, *v)) return std::nullopt;
  return v;
}

// Boundary vertices that lie in one quad only and are not corners (straight corners).
int straight_corners(const Topology& t) {
  std::vector<int> faces_at(t.num_vertices, 0);
  for (const auto& q : t.faces) {
    for (int v : q) ++faces_at[v];
  }
  std::vector<char> corner(t.num_vertices, 0);
  for (int c : t.corners) corner[c] = 1;
  int count = 0;
  for (const auto& side : t.sides) {
    for (size_t k = 1; k + 1 < side.size(); ++k) count += faces_at[side[k]] == 1;
  }
  return count;
}

bool rank_entries_before(const RankedLayout& a, const RankedLayout& b) {
  return rank_before(a.rank, b.rank);
}

}  // namespace

const std::vector<int>& pattern_valences(const Pattern& pattern) {
  return singularities_of(pattern).valences;
}

int pattern_side_singularities(const Pattern& pattern, const std::vector<long long>& values) {
  // Padding side s pushes everything on it inward; the corner C_i (the start of side i) then
  // slides inside side i - 1 (side i padded) or side i (side i - 1 padded), and is inside the
  // patch when both are.
  const int n = pattern.num_sides;
  std::vector<char> padded(n, 0);
  for (int j = 0; j < pattern.num_params; ++j) {
    if (pattern.padding_side[j] >= 0 && values[j] > 0) padded[pattern.padding_side[j]] = 1;
  }
  int count = 0;
  for (const auto& s : singularities_of(pattern).on_base) {
    if (s.side >= 0) {
      count += !padded[s.side];
    } else if (s.corner >= 0) {
      count += padded[(s.corner + n - 1) % n] != padded[s.corner];
    }
  }
  return count;
}

RankKey pattern_rank_key(int num_sides, const PatternChoice& choice) {
  RankKey k;
  const Pattern* p = find_pattern(num_sides, choice.id);
  for (int v : pattern_valences(*p)) {
    k.max_valence = std::max(k.max_valence, v);
    k.valence_excess += std::abs(v - 4);
  }
  k.irregular = static_cast<int>(pattern_valences(*p).size());
  k.side_singularities = pattern_side_singularities(*p, choice.variables);
  k.order_by = choice.id;
  k.then_by = choice.permutation;
  return k;
}

namespace {

// The catalogue layouts of list_alternatives, as ranked entries (not yet sorted).
std::vector<RankedLayout> catalogue_entries(const std::vector<int>& sides) {
  const int n = static_cast<int>(sides.size());
  std::vector<RankedLayout> out;
  for (const auto& a : list_alternatives(sides)) {
    RankedLayout r;
    r.layout.pattern = a.choice;
    r.rank = pattern_rank_key(n, a.choice);
    r.face_count = a.face_count;
    r.vertex_count = a.vertex_count;
    r.relaxed = a.relaxed;
    out.push_back(std::move(r));
  }
  return out;
}

// Appends the decompositions of ranked_decompositions to `out`: beside catalogue entries only
// those that rank strictly better by valences than the best of them.
std::optional<Error> add_decompositions(const std::vector<int>& sides,
                                        const DecomposeOptions& options,
                                        std::vector<RankedLayout>& out) {
  auto decs = ranked_decompositions(sides, options);
  if (!decs) return decs.error();
  std::optional<RankKey> best_pattern;
  for (const auto& r : out) {
    if (!best_pattern || rank_before(r.rank, *best_pattern)) best_pattern = r.rank;
  }
  for (auto& d : *decs) {
    if (best_pattern &&
        !(rank_before(d.rank, *best_pattern) && !same_counts(d.rank, *best_pattern))) {
      continue;
    }
    RankedLayout r;
    r.layout.decomposed = true;
    r.layout.decomposition = d.decomposition.layout;
    r.rank = d.rank;
    r.quality = d.quality;
    r.face_count = static_cast<int>(d.decomposition.topology.faces.size());
    r.vertex_count = d.decomposition.topology.num_vertices;
    r.corner_fan = d.decomposition.corner_fan;
    r.decomposition = std::move(d.decomposition);
    out.push_back(std::move(r));
  }
  return std::nullopt;
}

// The quality criterion for N <= 6: positions for at most `measured` entries tied with the
// best by valences (on the requested boundary; none when it does not fit the sides), then
// sorted again, then the first fold-free entry first when the best folds.
std::optional<Error> measure_ties(const std::vector<int>& sides, const Context& context,
                                  int measured, std::vector<RankedLayout>& out) {
  const int n = static_cast<int>(sides.size());
  const auto boundary = boundary_positions(sides, context.boundary, context.geometry);
  const std::vector<Vec3> no_boundary;
  TieMeasure tie(boundary ? *boundary : no_boundary, context);
  // Places positions for entry k (if the budget allows); false when it cannot be measured.
  auto measure_entry = [&](size_t k) {
    if (!boundary || !tie.spend(out[k].face_count)) return false;
    Topology built;
    const auto& c = out[k].layout.pattern;
    const Topology& topology =
        out[k].decomposition
            ? out[k].decomposition->topology
            : (built = build_topology(*find_pattern(n, c.id), c.variables, c.permutation));
    return tie.measure(topology, out[k].quality, out[k].rank);
  };
  for (size_t k = 0; k < out.size() && static_cast<int>(k) < measured; ++k) {
    if (!same_counts(out[k].rank, out[0].rank)) break;
    if (context.deadline.expired()) return deadline_error("ranking the alternatives");
    const bool done = measure_entry(k);
    if (context.deadline.expired()) return deadline_error("ranking the alternatives");
    if (!done) break;
  }
  std::stable_sort(out.begin(), out.end(), rank_entries_before);
  move_first_fold_free_to_front(out, measure_entry);
  if (context.deadline.expired()) return deadline_error("ranking the alternatives");
  return std::nullopt;
}

}  // namespace

Result<std::vector<RankedLayout>> ranked_layouts(const std::vector<int>& sides,
                                                 const RankOptions& options) {
  const int n = static_cast<int>(sides.size());
  // Above six sides the decompositions come ranked (and measured) by ranked_decompositions,
  // fold-free first where it matters; below, they are measured with the patterns.
  const bool above = patterns_for(n).empty();
  DecomposeOptions decompose;
  decompose.context = options.context;
  decompose.measured = above ? options.measured : 0;
  std::vector<RankedLayout> out;
  if (!above) out = catalogue_entries(sides);
  if (n >= 3) {
    if (auto err = add_decompositions(sides, decompose, out)) return *err;
  }
  if (above) return out;
  std::stable_sort(out.begin(), out.end(), rank_entries_before);
  if (auto err = measure_ties(sides, options.context, options.measured, out)) return *err;
  return out;
}

namespace {

// Paddings that take every singular vertex of `p` (first set), or every valence-3 one
// (second), off the boundary: a vertex inside side s moves in with p_s, a corner C_i with
// p_{i-1} and p_i.
std::pair<std::set<int>, std::set<int>> inward_paddings(const Pattern& p) {
  const int n = p.num_sides;
  std::set<int> all_in, straight_in;
  for (const auto& s : singularities_of(p).on_base) {
    if (s.side >= 0) {
      all_in.insert(s.side);
      if (s.valence == 3) straight_in.insert(s.side);
    } else if (s.corner >= 0) {
      all_in.insert(s.corner);
      all_in.insert((s.corner + n - 1) % n);
    }
  }
  return {std::move(all_in), std::move(straight_in)};
}

// The quality search's candidates: the alternatives with the fewest irregular vertices, then
// every pattern and permutation with that count whose integer programs keep the singular
// vertices (or the valence-3 ones) off the boundary; each once, in that order.
Result<std::vector<PatternChoice>> quality_candidates(const std::vector<int>& sides,
                                                      const Context& context) {
  const int n = static_cast<int>(sides.size());
  const auto alts = list_alternatives(sides);
  if (alts.empty()) {
    return make_error(ErrorCode::kNoPattern, "no catalogue pattern fits these sides", "sides");
  }
  int fewest = alts.front().irregular_count;
  for (const auto& a : alts) fewest = std::min(fewest, a.irregular_count);
  std::vector<PatternChoice> out;
  auto add = [&](const PatternChoice& c) {
    if (std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  };
  for (const auto& a : alts) {
    if (a.irregular_count == fewest) add(a.choice);
  }
  for (const Pattern* p : patterns_for(n)) {
    if (p->irregular_count() != fewest) continue;
    const auto [all_in, straight_in] = inward_paddings(*p);
    std::vector<std::vector<int>> seen;
    for (int r = 0; r < 2 * n; ++r) {
      if (context.deadline.expired()) return deadline_error("the quality search");
      auto permuted = permute_sides(sides, r);
      if (std::find(seen.begin(), seen.end(), permuted) != seen.end()) continue;
      seen.push_back(permuted);
      std::vector<long long> b(n);
      for (int s = 0; s < n; ++s) b[s] = permuted[s] - p->constant[s];
      if (equalities_surely_infeasible(*p, b)) continue;
      for (const auto* pad : {&all_in, &straight_in}) {
        if (auto v = padded_values(*p, permuted, *pad)) {
          // Equal permuted presentations give the same values: record every permutation.
          for (int r2 = r; r2 < 2 * n; ++r2) {
            if (permute_sides(sides, r2) == permuted) add(PatternChoice{p->id(), r2, *v});
          }
        }
      }
    }
  }
  return out;
}

}  // namespace

Result<PatternChoice> quality_layout(const std::vector<int>& sides, const Context& context) {
  const int n = static_cast<int>(sides.size());
  auto candidates = quality_candidates(sides, context);
  if (!candidates) return candidates.error();
  // Positions on the requested boundary; on the default one when that does not fit these sides
  // (an odd loop's extended sides).
  auto boundary = boundary_positions(sides, context.boundary, context.geometry);
  if (!boundary) boundary = boundary_positions(sides, BoundarySpec{}, context.geometry);
  if (!boundary) return boundary.error();
  const PositionOptions positions{context};
  // Fold-free first, then fewer singularities on a side, then no straight corner, then the
  // larger min scaled Jacobian (1e-6 steps), then pattern id, permutation and search order.
  using Score = std::tuple<int, int, int, long long, int, int, size_t>;
  std::optional<Score> best;
  size_t best_index = 0;
  for (size_t k = 0; k < candidates->size(); ++k) {
    if (context.deadline.expired()) return deadline_error("the quality search");
    const auto& c = (*candidates)[k];
    const Topology t = build_topology(*find_pattern(n, c.id), c.variables, c.permutation);
    auto q = measure_layout(t, *boundary, positions);
    if (!q) return q.error();
    const Score score{q->inverted_quads > 0 ? 1 : 0,
                      side_singularities(t),
                      straight_corners(t) > 0 ? 1 : 0,
                      -std::llround(q->min_scaled_jacobian * 1e6),
                      c.id,
                      c.permutation,
                      k};
    if (!best || score < *best) {
      best = score;
      best_index = k;
    }
  }
  return (*candidates)[best_index];
}

}  // namespace qp
