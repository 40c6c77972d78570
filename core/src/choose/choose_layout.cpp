// Choosing a layout: ranked alternatives and the preferences of QuadrangulateOptions::prefer.
#include "qp/core/choose/choose_layout.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <tuple>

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

struct PatternFacts {
  std::vector<int> valences;
  std::vector<BaseSingularity> singular;
};

const PatternFacts& facts(const Pattern& p) {
  static const std::vector<PatternFacts> all = [] {
    std::vector<PatternFacts> out;
    for (const Pattern& q : patterns()) {
      PatternFacts f;
      f.singular = base_singularities(q);
      for (const auto& s : f.singular) f.valences.push_back(s.valence);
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

}  // namespace

const std::vector<int>& pattern_valences(const Pattern& pattern) { return facts(pattern).valences; }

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
  for (const auto& s : facts(pattern).singular) {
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
  k.order0 = choice.id;
  k.order1 = choice.permutation;
  return k;
}

RankOptions rank_options(const QuadrangulateOptions& options) {
  RankOptions ro;
  ro.limits = options.limits;
  ro.boundary = options.boundary;
  ro.geometry = options.geometry;
  ro.deadline = options.deadline;
  ro.position_threads = 1;
  return ro;
}

Result<std::vector<RankedLayout>> ranked_layouts(const std::vector<int>& sides,
                                                 const RankOptions& options) {
  if (auto err = validate_sides(sides, options.limits)) return *err;
  const int n = static_cast<int>(sides.size());
  std::vector<RankedLayout> out;
  DecomposeOptions dopts;
  dopts.boundary = options.boundary;
  // Above six sides the decompositions are ranked (and measured) exactly as quadrangulate
  // ranks them; below, they are measured with the patterns.
  const bool above = patterns_for(n).empty();
  dopts.measured = above ? options.measured : 0;
  dopts.position_threads = options.position_threads;
  dopts.geometry = options.geometry;
  dopts.deadline = options.deadline;
  if (!patterns_for(n).empty()) {
    auto alts = list_alternatives(sides, options.limits);
    if (!alts) return alts.error();
    for (const auto& a : *alts) {
      RankedLayout r;
      r.layout.pattern = a.choice;
      r.rank = pattern_rank_key(n, a.choice);
      r.face_count = a.face_count;
      r.vertex_count = a.vertex_count;
      r.relaxed = a.relaxed;
      out.push_back(std::move(r));
    }
  }
  if (n >= 3) {
    auto decs = ranked_decompositions(sides, options.limits, dopts);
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
      r.plain = d.decomposition.plain;
      r.decomposition = std::move(d.decomposition);
      out.push_back(std::move(r));
    }
  }
  auto by_rank = [](const RankedLayout& a, const RankedLayout& b) {
    return rank_before(a.rank, b.rank);
  };
  if (above) return out;  // in ranked_decompositions' order (fold-free first where it matters)
  std::stable_sort(out.begin(), out.end(), by_rank);
  long long budget = 60000;  // quads: positions of large patches cost time (as decompose.cpp)
  // Positions on the requested boundary; none are measured when it does not fit the sides.
  const auto boundary = boundary_positions(sides, options.boundary, options.geometry);
  // Places positions for entry k (if the budget allows); false when it cannot be measured.
  auto measure_entry = [&](size_t k) {
    budget -= out[k].face_count;
    if (!boundary || budget < 0) return false;
    Topology built;
    const auto& c = out[k].layout.pattern;
    const Topology& topology =
        out[k].decomposition
            ? out[k].decomposition->topology
            : (built = build_topology(*find_pattern(n, c.id), c.variables, c.permutation));
    auto q = measure_layout(topology, *boundary, options.geometry, options.position_threads,
                            options.deadline);
    if (!q) return false;
    out[k].quality = *q;
    out[k].rank.min_scaled_jacobian = q->min_scaled_jacobian;
    out[k].rank.mean_scaled_jacobian = q->mean_scaled_jacobian;
    return true;
  };
  for (size_t k = 0; k < out.size() && static_cast<int>(k) < options.measured; ++k) {
    if (!same_counts(out[k].rank, out[0].rank)) break;
    if (options.deadline.expired()) return deadline_error("ranking the alternatives");
    const bool measured = measure_entry(k);
    if (options.deadline.expired()) return deadline_error("ranking the alternatives");
    if (!measured) break;
  }
  std::stable_sort(out.begin(), out.end(), by_rank);
  move_first_fold_free_to_front(out, measure_entry);
  if (options.deadline.expired()) return deadline_error("ranking the alternatives");
  return out;
}

Result<PatternChoice> quality_layout(const std::vector<int>& sides,
                                     const QuadrangulateOptions& options) {
  if (auto err = validate_sides(sides, options.limits)) return *err;
  const int n = static_cast<int>(sides.size());
  auto alts = list_alternatives(sides, options.limits);
  if (!alts) return alts.error();
  if (alts->empty()) {
    return make_error(ErrorCode::kNoPattern, "no catalogue pattern fits these sides", "sides");
  }
  int fewest = alts->front().irregular_count;
  for (const auto& a : *alts) fewest = std::min(fewest, a.irregular_count);
  std::vector<PatternChoice> candidates;
  auto add = [&](const PatternChoice& c) {
    if (std::find(candidates.begin(), candidates.end(), c) == candidates.end()) {
      candidates.push_back(c);
    }
  };
  for (const auto& a : *alts) {
    if (a.irregular_count == fewest) add(a.choice);
  }
  for (const Pattern* p : patterns_for(n)) {
    if (p->irregular_count() != fewest) continue;
    const auto& singular = facts(*p).singular;
    // Paddings that take every singular vertex (first set), or every valence-3 one (second),
    // off the boundary: a vertex inside side s moves in with p_s, a corner C_i with p_{i-1}
    // and p_i.
    std::set<int> all_in, straight_in;
    for (const auto& s : singular) {
      if (s.side >= 0) {
        all_in.insert(s.side);
        if (s.valence == 3) straight_in.insert(s.side);
      } else if (s.corner >= 0) {
        all_in.insert(s.corner);
        all_in.insert((s.corner + n - 1) % n);
      }
    }
    std::vector<std::vector<int>> seen;
    for (int r = 0; r < 2 * n; ++r) {
      if (options.deadline.expired()) return deadline_error("the quality search");
      auto permuted = permute_sides(sides, r);
      if (std::find(seen.begin(), seen.end(), permuted) != seen.end()) continue;
      seen.push_back(permuted);
      if (equalities_surely_infeasible(*p, [&] {
            std::vector<long long> b(n);
            for (int s = 0; s < n; ++s) b[s] = permuted[s] - p->constant[s];
            return b;
          }())) {
        continue;
      }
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
  struct Scored {
    int folded;    // inverted quads on this boundary
    int on_sides;  // singularities on a side
    int straight;
    long long quality;  // min scaled Jacobian * 1e6
    int id, permutation, index;
  };
  std::optional<Scored> best;
  int best_index = -1;
  // Positions on the requested boundary; on the default one when that does not fit these sides
  // (an odd loop's extended sides).
  auto boundary = boundary_positions(sides, options.boundary, options.geometry);
  if (!boundary) boundary = boundary_positions(sides, BoundarySpec{}, options.geometry);
  if (!boundary) return boundary.error();
  for (size_t k = 0; k < candidates.size(); ++k) {
    if (options.deadline.expired()) return deadline_error("the quality search");
    const auto& c = candidates[k];
    const Topology t = build_topology(*find_pattern(n, c.id), c.variables, c.permutation);
    auto q =
        measure_layout(t, *boundary, options.geometry, options.position_threads, options.deadline);
    if (!q) return q.error();
    Scored s{q->inverted_quads > 0 ? 1 : 0,
             side_singularities(t),
             straight_corners(t) > 0 ? 1 : 0,
             std::llround(q->min_scaled_jacobian * 1e6),
             c.id,
             c.permutation,
             static_cast<int>(k)};
    auto key = [](const Scored& x) {
      return std::make_tuple(x.folded, x.on_sides, x.straight, -x.quality, x.id, x.permutation,
                             x.index);
    };
    if (!best || key(s) < key(*best)) {
      best = s;
      best_index = static_cast<int>(k);
    }
  }
  return candidates[best_index];
}

Result<Layout> preferred_layout(const std::vector<int>& sides,
                                const QuadrangulateOptions& options) {
  const int n = static_cast<int>(sides.size());
  Layout layout;
  if (!patterns_for(n).empty() && options.prefer == Prefer::kPaper) {
    auto c = select_default(sides, options.limits, options.selection_cache);
    if (!c) return c.error();
    layout.pattern = *c;
    return layout;
  }
  if (!patterns_for(n).empty() && options.prefer == Prefer::kQuality) {
    auto c = quality_layout(sides, options);
    if (!c) return c.error();
    layout.pattern = *c;
    return layout;
  }
  auto ranked = ranked_layouts(sides, rank_options(options));
  if (!ranked) return ranked.error();
  if (ranked->empty()) {
    return make_error(ErrorCode::kNoPattern, "no layout found for these sides", "sides");
  }
  return std::move(ranked->front().layout);
}

}  // namespace qp
