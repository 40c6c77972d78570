#include "qp/core/fill/quadrangulate.h"

#include <stdexcept>
#include <string>

#include "qp/core/choose/choose_layout.h"
#include "qp/core/geometry/continue_surface.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"

namespace qp {

std::optional<Error> check_choice(const std::vector<int>& sides, const PatternChoice& choice) {
  const int n = static_cast<int>(sides.size());
  const Pattern* p = find_pattern(n, choice.id);
  if (!p) {
    return make_error(
        ErrorCode::kInvalidField,
        "there is no pattern " + std::to_string(choice.id) + " for " + std::to_string(n) + " sides",
        "pattern.id");
  }
  if (choice.permutation < 0 || choice.permutation >= 2 * n) {
    return make_error(ErrorCode::kInvalidField,
                      "permutation must be between 0 and " + std::to_string(2 * n - 1),
                      "pattern.permutation");
  }
  if (static_cast<int>(choice.variables.size()) != p->num_params) {
    return make_error(
        ErrorCode::kInvalidField,
        "pattern " + p->key() + " has " + std::to_string(p->num_params) + " variables",
        "pattern.variables");
  }
  for (int j = 0; j < p->num_params; ++j) {
    if (choice.variables[j] < 0) {
      return make_error(
          ErrorCode::kInfeasibleChoice,
          "variable " + p->data.parameters[j] + " is negative; variables are non-negative integers",
          "pattern.variables." + p->data.parameters[j]);
    }
  }
  if (!satisfies_equations(*p, permute_sides(sides, choice.permutation), choice.variables)) {
    return make_error(ErrorCode::kInfeasibleChoice,
                      "these variables do not give the requested sides with pattern " + p->key() +
                          " and permutation " + std::to_string(choice.permutation),
                      "pattern.variables");
  }
  return std::nullopt;
}

namespace {

// Positions (or the origin when not wanted) plus the connectivity of `topo` into `out`; then
// the surface continuation when a ring is given, and the merge of an odd loop's added vertex.
std::optional<Error> fill_mesh(Quadrangulation& out, Topology topo, const std::vector<int>& sides,
                               const QuadrangulateOptions& options) {
  if (!options.boundary.ring.empty()) {
    long long total = 0;
    for (int l : options.odd_fill ? options.odd_fill->sides : sides) total += l;
    if (auto err = check_ring(options.boundary.ring, total)) return err;
  }
  const BoundarySpec* spec = &options.boundary;
  BoundarySpec extended;
  if (options.odd_fill) {
    auto e = extend_boundary(options.boundary, *options.odd_fill, options.geometry);
    if (!e) return e.error();
    extended = std::move(*e);
    spec = &extended;
  }
  if (options.positions) {
    auto boundary = boundary_positions(sides, *spec, options.geometry);
    if (!boundary) return boundary.error();
    PositionOptions position_options{options.geometry, options.position_threads, options.deadline};
    position_options.convex_boundary = spec->kind == BoundarySpec::Kind::kDefault;
    auto pos = place_vertices(topo, *boundary, position_options);
    if (!pos) return pos.error();
    out.mesh.vertices = std::move(*pos);
    if (!spec->ring.empty()) {
      auto lifted = continue_surface(topo, std::move(out.mesh.vertices), spec->ring,
                                     options.position_threads, options.deadline);
      if (!lifted) return lifted.error();
      out.mesh.vertices = std::move(*lifted);
    }
  } else {
    out.mesh.vertices.assign(topo.num_vertices, Vec3{0, 0, 0});
  }
  out.mesh.faces = std::move(topo.faces);
  out.mesh.corners = std::move(topo.corners);
  out.mesh.sides = std::move(topo.sides);
  out.singularities = std::move(topo.singularities);
  if (options.odd_fill) {
    out.triangles = {merge_added_vertex(out.mesh, *options.odd_fill)};
    out.sides = options.odd_fill->sides;
    out.extended_sides = options.odd_fill->extended;
    out.singularities = find_singularities(static_cast<int>(out.mesh.vertices.size()),
                                           out.mesh.faces, out.mesh.corners, out.mesh.sides);
    out.irregular_count = static_cast<int>(out.singularities.size());
  }
  if (options.positions) out.quality = measure_quality(out.mesh);
  return std::nullopt;
}

}  // namespace

Result<Quadrangulation> realise(const std::vector<int>& sides, const PatternChoice& choice,
                                const QuadrangulateOptions& options) {
  const int n = static_cast<int>(sides.size());
  Quadrangulation out;
  out.sides = sides;
  out.choice = choice;
  out.pattern = find_pattern(n, choice.id);
  out.layout.pattern = choice;
  out.irregular_count = out.pattern->irregular_count();
  if (auto err = fill_mesh(out, build_topology(*out.pattern, choice.variables, choice.permutation),
                           sides, options)) {
    return *err;
  }
  return out;
}

Result<Quadrangulation> realise(const std::vector<int>& sides, const Decomposition& decomposition,
                                const QuadrangulateOptions& options) {
  Quadrangulation out;
  out.sides = sides;
  out.irregular_count = decomposition.irregular_count;
  out.decomposition = decomposition.parts;
  out.chords = decomposition.chords;
  out.layout.decomposed = true;
  out.layout.decomposition = decomposition.layout;
  if (auto err = fill_mesh(out, decomposition.topology, sides, options)) return *err;
  return out;
}

Result<Quadrangulation> realise(const std::vector<int>& sides, const Layout& layout,
                                const QuadrangulateOptions& options) {
  if (!layout.decomposed) return realise(sides, layout.pattern, options);
  auto d = build_layout(sides, layout.decomposition, options.limits);
  if (!d) return d.error();
  return realise(sides, *d, options);
}

namespace {

// The sides to compute with and the options for realise(): an odd total with
// OddMode::kTriangle becomes its extended sides and an odd_fill.
std::pair<std::vector<int>, QuadrangulateOptions> odd_plan(const std::vector<int>& sides,
                                                           const QuadrangulateOptions& options) {
  QuadrangulateOptions opts = options;
  if (options.odd == OddMode::kTriangle && !options.odd_fill) {
    if (auto plan = plan_odd_fill(sides)) {
      std::vector<int> extended = plan->extended;
      opts.odd_fill = std::move(plan);
      return {std::move(extended), std::move(opts)};
    }
  }
  return {sides, std::move(opts)};
}

}  // namespace

Result<Quadrangulation> quadrangulate(const std::vector<int>& asked,
                                      const QuadrangulateOptions& options) {
  const auto [sides, opts] = odd_plan(asked, options);
  if (patterns_for(static_cast<int>(sides.size())).empty()) {
    DecomposeOptions dopts;
    dopts.boundary = opts.boundary;
    dopts.deadline = opts.deadline;
    dopts.geometry = opts.geometry;
    if (opts.odd_fill || !opts.boundary.ring.empty()) dopts.boundary = BoundarySpec{};
    auto ranked = ranked_decompositions(sides, opts.limits, dopts);
    if (!ranked) return ranked.error();
    if (ranked->empty()) {
      return make_error(ErrorCode::kNoPattern, "no decomposition found for these sides", "sides");
    }
    return realise(sides, ranked->front().decomposition, opts);
  }
  if (opts.prefer == Prefer::kPaper) {
    auto choice = select_default(sides, opts.limits, opts.selection_cache);
    if (!choice) return choice.error();
    auto q = realise(sides, *choice, opts);
    // The paper's layout can fold on a non-convex boundary whatever the positions do (an edge
    // of the layout across a notch); with the default geometry the ranking's first fold-free
    // layout is taken then. geometry laplacian keeps the paper's answer as it is.
    if (!q || !q->quality || q->quality->inverted_quads == 0 ||
        opts.geometry != Geometry::kSmooth || opts.boundary.kind == BoundarySpec::Kind::kDefault ||
        !opts.boundary.ring.empty() || opts.odd_fill) {
      return q;
    }
    auto ranked = ranked_layouts(sides, rank_options(opts));
    if (!ranked) return ranked.error();
    if (ranked->empty() || !ranked->front().quality ||
        ranked->front().quality->inverted_quads > 0) {
      return q;
    }
    const RankedLayout& best = ranked->front();
    return best.decomposition ? realise(sides, *best.decomposition, opts)
                              : realise(sides, best.layout.pattern, opts);
  }
  auto layout = preferred_layout(sides, opts);
  if (!layout) return layout.error();
  return realise(sides, *layout, opts);
}

Result<Quadrangulation> quadrangulate(const std::vector<int>& asked, const Layout& layout,
                                      const QuadrangulateOptions& options) {
  const auto [sides, opts] = odd_plan(asked, options);
  if (auto err = validate_sides(sides, opts.limits)) return *err;
  if (!layout.decomposed) {
    if (auto err = check_layout(sides, layout, opts.limits)) return *err;
    return realise(sides, layout.pattern, opts);
  }
  return realise(sides, layout, opts);  // build_layout checks the decomposition
}

Result<Quadrangulation> quadrangulate(const std::vector<int>& asked, const PatternChoice& choice,
                                      const QuadrangulateOptions& options) {
  const auto [sides, opts] = odd_plan(asked, options);
  if (auto err = validate_sides(sides, opts.limits)) return *err;
  if (auto err = check_choice(sides, choice)) return *err;
  return realise(sides, choice, opts);
}

}  // namespace qp
