#include "qp/core/quadrangulate.h"

#include <stdexcept>
#include <string>

#include "qp/core/build_topology.h"
#include "qp/core/select_pattern.h"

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

// Positions (or the origin when not wanted) plus the connectivity of `topo` into `out`.
std::optional<Error> fill_mesh(Quadrangulation& out, Topology topo, const std::vector<int>& sides,
                               const QuadrangulateOptions& options) {
  if (options.positions) {
    auto boundary = boundary_positions(sides, options.boundary, options.geometry);
    if (!boundary) return boundary.error();
    auto pos = place_vertices(
        topo, *boundary,
        PositionOptions{options.geometry, options.position_threads, options.deadline});
    if (!pos) return pos.error();
    out.mesh.vertices = std::move(*pos);
  } else {
    out.mesh.vertices.assign(topo.num_vertices, Vec3{0, 0, 0});
  }
  out.mesh.faces = std::move(topo.faces);
  out.mesh.corners = std::move(topo.corners);
  out.mesh.sides = std::move(topo.sides);
  out.singularities = std::move(topo.singularities);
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
  if (auto err = fill_mesh(out, decomposition.topology, sides, options)) return *err;
  return out;
}

Result<Quadrangulation> quadrangulate(const std::vector<int>& sides,
                                      const QuadrangulateOptions& options) {
  if (patterns_for(static_cast<int>(sides.size())).empty()) {
    auto d = decompose(sides, options.limits);
    if (!d) return d.error();
    return realise(sides, *d, options);
  }
  auto choice = select_default(sides, options.limits, options.selection_cache);
  if (!choice) return choice.error();
  return realise(sides, *choice, options);
}

Result<Quadrangulation> quadrangulate(const std::vector<int>& sides, const PatternChoice& choice,
                                      const QuadrangulateOptions& options) {
  if (auto err = validate_sides(sides, options.limits)) return *err;
  if (auto err = check_choice(sides, choice)) return *err;
  return realise(sides, choice, options);
}

}  // namespace qp
