// One request, one pipeline (solve.h).
#include "qp/core/solve.h"

#include <algorithm>
#include <tuple>
#include <utility>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/select/select_pattern.h"

namespace qp {
namespace {

// The parameter index of a pattern variable named `name` (kUnknownVariable naming `field`).
Result<int> pattern_variable(const Pattern& pattern, const std::string& name, const char* field) {
  const auto& names = pattern.data.parameters;
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    return make_error(ErrorCode::kUnknownVariable,
                      "pattern " + pattern.key() + " has no variable '" + name + "'", field);
  }
  return static_cast<int>(it - names.begin());
}

// `layout` after the request's edit (adjust or transfer), or as it is without one.
Result<Layout> apply_edit(const std::vector<int>& sides, Layout layout, const Edit& edit) {
  if (edit.kind == Edit::Kind::kNone) return layout;
  if (layout.decomposed) {
    auto next = edit.kind == Edit::Kind::kAdjust
                    ? adjust(sides, layout.decomposition, edit.variable, edit.direction)
                    : transfer(sides, layout.decomposition, edit.from, edit.to);
    if (!next) return next.error();
    layout.decomposition = std::move(*next);
    return layout;
  }
  const Pattern& pattern = *find_pattern(static_cast<int>(sides.size()), layout.pattern.id);
  Result<PatternChoice> next = layout.pattern;
  if (edit.kind == Edit::Kind::kAdjust) {
    auto v = pattern_variable(pattern, edit.variable, "variable");
    if (!v) return v.error();
    next = adjust(sides, layout.pattern, *v, edit.direction);
  } else {
    auto from = pattern_variable(pattern, edit.from, "from");
    if (!from) return from.error();
    auto to = pattern_variable(pattern, edit.to, "to");
    if (!to) return to.error();
    next = transfer(sides, layout.pattern, *from, *to);
  }
  if (!next) return next.error();
  layout.pattern = std::move(*next);
  return layout;
}

// The request's own layout (as written, or by name), checked once, edited, then filled: a
// pattern by its equations (check_layout), a decomposition by building it (its parts'
// equations and the mesh size); an edited decomposition is built again.
Result<Quadrangulation> fill_explicit(const std::vector<int>& sides, const PatchRequest& request,
                                      const FillOptions& fill) {
  const Limits& limits = request.context.limits;
  Layout layout;
  if (request.named_layout) {
    auto resolved = resolve_layout(sides, *request.named_layout, limits);
    if (!resolved) return resolved.error();
    layout = std::move(*resolved);
  } else {
    layout = *request.layout;
  }
  std::optional<Decomposition> built;
  auto build = [&]() -> std::optional<Error> {
    auto d = build_layout(sides, layout.decomposition, limits);
    if (!d) return d.error();
    built = std::move(*d);
    return std::nullopt;
  };
  if (!layout.decomposed) {
    if (auto err = check_layout(sides, layout, limits)) return *err;
  } else if (auto err = build()) {
    return *err;
  }
  if (request.edit.kind != Edit::Kind::kNone) {
    auto edited = apply_edit(sides, std::move(layout), request.edit);
    if (!edited) return edited.error();
    layout = std::move(*edited);
    if (layout.decomposed) {
      if (auto err = build()) return *err;
    }
  }
  return built ? fill_patch(sides, *built, fill) : fill_patch(sides, layout.pattern, fill);
}

// The ranking of the request's alternatives, computed once: `ranked` keeps it.
std::optional<Error> rank_once(const std::vector<int>& sides, const Context& context,
                               std::optional<std::vector<RankedLayout>>& ranked) {
  if (ranked) return std::nullopt;
  auto r = ranked_layouts(sides, RankOptions{context});
  if (!r) return r.error();
  ranked = std::move(*r);
  return std::nullopt;
}

// The best-ranked layout of `ranked`, filled.
Result<Quadrangulation> fill_best(const std::vector<int>& sides,
                                  const std::vector<RankedLayout>& ranked,
                                  const FillOptions& fill) {
  if (ranked.empty()) {
    return make_error(ErrorCode::kNoPattern, "no layout found for these sides", "sides");
  }
  const RankedLayout& best = ranked.front();
  return best.decomposition ? fill_patch(sides, *best.decomposition, fill)
                            : fill_patch(sides, best.layout.pattern, fill);
}

// True when the paper's layout `q` folds where the ranking may find one that does not: a
// custom flat boundary with the default geometry (an edge of the layout across a notch folds
// whatever the positions do). geometry laplacian, a ring and an odd loop keep the paper's
// answer as it is.
bool fold_fallback_applies(const Quadrangulation& q, const FillOptions& fill) {
  const Context& context = fill.context;
  return q.quality && q.quality->inverted_quads > 0 && context.geometry == Geometry::kSmooth &&
         context.boundary.kind != BoundarySpec::Kind::kDefault && context.boundary.ring.empty() &&
         !fill.odd_fill;
}

// The layout the request's preference picks, filled: above six sides and for
// fewest_singularities the best-ranked; quality: the quality search; paper: the paper's default
// choice, or the ranking's first fold-free layout where that one folds (fold_fallback_applies).
// `ranked` receives the ranking when it was computed (the alternatives list reuses it).
Result<Quadrangulation> decide_and_fill(const std::vector<int>& sides, const PatchRequest& request,
                                        const FillOptions& fill,
                                        std::optional<std::vector<RankedLayout>>& ranked) {
  const Context& context = request.context;
  const bool catalogue = !patterns_for(static_cast<int>(sides.size())).empty();
  if (!catalogue || request.prefer == Prefer::kFewestSingularities) {
    if (auto err = rank_once(sides, context, ranked)) return *err;
    if (context.deadline.expired()) return deadline_error("the decomposition search");
    return fill_best(sides, *ranked, fill);
  }
  if (request.prefer == Prefer::kQuality) {
    auto chosen = quality_layout(sides, context);
    if (!chosen) return chosen.error();
    return fill_patch(sides, *chosen, fill);
  }
  auto choice = select_default(sides, context.selection_cache);
  if (!choice) return choice.error();
  auto q = fill_patch(sides, *choice, fill);
  if (!q || !fold_fallback_applies(*q, fill)) return q;
  if (auto err = rank_once(sides, context, ranked)) return *err;
  if (ranked->empty() || !ranked->front().quality || ranked->front().quality->inverted_quads > 0) {
    return q;
  }
  return fill_best(sides, *ranked, fill);
}

// The singularities on a side of `q`, when it has any; `ranked`, when the ranking was computed
// for this answer, says whether one it compared (no worse by valences) has fewer.
std::optional<SideSingularities> side_singularities_of(
    const Quadrangulation& q, const std::optional<std::vector<RankedLayout>>* ranked) {
  SideSingularities s;
  s.count =
      side_singularities(static_cast<int>(q.mesh.vertices.size()), q.mesh.sides, q.singularities);
  if (s.count == 0) return std::nullopt;
  if (ranked && *ranked) {
    const RankKey mine = rank_key(q.singularities);
    s.forced = std::none_of((*ranked)->begin(), (*ranked)->end(), [&](const RankedLayout& r) {
      return std::tie(r.rank.max_valence, r.rank.valence_excess, r.rank.irregular) <=
                 std::tie(mine.max_valence, mine.valence_excess, mine.irregular) &&
             r.rank.side_singularities < s.count;
    });
  }
  return s;
}

// One patch of given sides (the whole request without a loop).
Result<PatchSolution> solve_sides(const PatchRequest& request) {
  const Context& context = request.context;
  // The sides to compute with: an odd loop is filled as its extended sides. Input errors come
  // before a passed deadline.
  FillOptions fill{context, request.positions, std::nullopt};
  if (request.odd == OddMode::kTriangle) fill.odd_fill = plan_odd_fill(request.sides);
  const std::vector<int>& sides = fill.odd_fill ? fill.odd_fill->extended : request.sides;
  if (auto err = validate_sides(sides, context.limits)) return *err;
  if (context.deadline.expired()) return deadline_error("the queue");

  const bool explicit_layout = request.layout || request.named_layout;
  if (request.layout && request.named_layout) {
    return make_error(ErrorCode::kInvalidField, "give pattern or layout, not both", "layout");
  }
  if (!explicit_layout && request.edit.kind != Edit::Kind::kNone) {
    return make_error(ErrorCode::kInvalidField,
                      "an adjust or transfer needs the layout it edits: send the result's layout",
                      "layout");
  }

  PatchSolution out;
  auto q = explicit_layout ? fill_explicit(sides, request, fill)
                           : decide_and_fill(sides, request, fill, out.alternatives);
  if (!q) return q.error();
  out.patch = std::move(*q);
  // The ranking of an odd loop saw the extended sides, not the merged vertex: no verdict then.
  const bool ranked_here = !explicit_layout && !fill.odd_fill;
  out.side_singularities =
      side_singularities_of(out.patch, ranked_here ? &out.alternatives : nullptr);
  if (request.alternatives) {
    if (auto err = rank_once(sides, context, out.alternatives)) return *err;
    if (context.deadline.expired()) return deadline_error("the alternatives list");
  } else {
    out.alternatives.reset();
  }
  if (request.controls) {
    if (out.patch.layout.decomposed) {
      out.layout_controls = controls(sides, out.patch.layout.decomposition);
    } else {
      out.pattern_controls = controls(sides, out.patch.choice);
    }
  }
  if (context.deadline.expired()) return deadline_error("the result");
  return out;
}

// What a loop's filled candidates said about their singularities on a side, by sides and
// first loop point (the answer's verdict for the chosen one).
using SideVerdicts =
    std::vector<std::tuple<std::vector<int>, Vec3, std::optional<SideSingularities>>>;

// The corner search's fill of one candidate: the request with the candidate's sides and
// boundary, through solve_sides (the same decision as for given sides); the topology pass
// ranks by the paper's default layout (no positions needed).
CornerFill candidate_fill(const PatchRequest& request, SideVerdicts& said) {
  return [&request, &said](const std::vector<int>& sides, const BoundarySpec& boundary,
                           bool positions) -> Result<Quadrangulation> {
    PatchRequest r = request;
    r.loop.reset();
    r.sides = sides;
    r.context.boundary = boundary;
    r.positions = positions && request.positions;
    r.alternatives = false;
    r.controls = false;
    if (!positions && !r.layout && !r.named_layout && sides.size() <= 6) {
      r.prefer = Prefer::kPaper;
    }
    auto s = solve_sides(r);
    if (!s) return s.error();
    if (positions) said.emplace_back(sides, boundary.points.front(), s->side_singularities);
    return std::move(s->patch);
  };
}

// The chosen corner set's fill again, by its layout (the same mesh), now with the
// alternatives and controls the request asks for.
Result<PatchSolution> refill_chosen(const PatchRequest& request, const CornerSet& chosen,
                                    const Layout& layout) {
  const Loop& loop = *request.loop;
  const int size = static_cast<int>(loop.points.size());
  PatchRequest r = request;
  r.loop.reset();
  r.sides = chosen.sides;
  r.context.boundary.kind = BoundarySpec::Kind::kPoints;
  r.context.boundary.points.clear();
  for (int p = 0; p < size; ++p) {
    r.context.boundary.points.push_back(loop.points[(chosen.corners[0] + p) % size]);
  }
  if (!request.context.boundary.ring.empty()) {
    r.context.boundary.ring.clear();
    for (int p = 0; p < size; ++p) {
      r.context.boundary.ring.push_back(
          request.context.boundary.ring[(chosen.corners[0] + p) % size]);
    }
  }
  r.layout = layout;
  r.named_layout.reset();
  r.edit = Edit{};
  return solve_sides(r);
}

// A loop: the corner search chooses the corners, filling each candidate through
// candidate_fill; the winner then gets the alternatives and controls asked for.
Result<PatchSolution> solve_loop(const PatchRequest& request) {
  const Loop& loop = *request.loop;
  const bool fixed = !loop.corners.empty() && loop.num_sides.empty();
  if ((request.layout || request.named_layout || request.edit.kind != Edit::Kind::kNone) &&
      !fixed) {
    return make_error(ErrorCode::kInvalidField,
                      "a layout or an edit of a loop needs its corners: send the answer's "
                      "loop.corners as corners",
                      "layout");
  }
  SideVerdicts said;
  auto search = search_corners(loop, request.context, request.odd, candidate_fill(request, said));
  if (!search) return search.error();
  const CornerSet& chosen = search->choice.chosen;
  PatchSolution out;
  if (request.alternatives || request.controls) {
    auto s = refill_chosen(request, chosen, search->patch.layout);
    if (!s) return s.error();
    out = std::move(*s);
  } else {
    out.patch = std::move(search->patch);
    for (const auto& [sides, first, side] : said) {
      if (sides == chosen.sides && first == loop.points[chosen.corners[0]]) {
        out.side_singularities = side;
      }
    }
  }
  out.corners = std::move(search->choice);
  return out;
}

}  // namespace

Result<PatchSolution> solve(const PatchRequest& request) {
  return request.loop ? solve_loop(request) : solve_sides(request);
}

Result<std::vector<RankedLayout>> rank_alternatives(const std::vector<int>& sides,
                                                    const Context& context) {
  if (auto err = validate_sides(sides, context.limits)) return *err;
  auto ranked = ranked_layouts(sides, RankOptions{context});
  if (!ranked) return ranked.error();
  if (context.deadline.expired()) return deadline_error("the alternatives list");
  return std::move(*ranked);
}

}  // namespace qp
