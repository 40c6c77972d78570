// Fill stage (fill_patch.h): topology, positions, surface continuation, odd-loop merge.
#include "qp/core/fill/fill_patch.h"

#include <utility>

#include "qp/core/geometry/continue_surface.h"
#include "qp/core/geometry/place_vertices.h"
#include "qp/core/topology/build_topology.h"

namespace qp {

namespace {

// Positions (or the origin when not wanted) plus the connectivity of `topo` into `out`; then
// the surface continuation when a ring is given, and the merge of an odd loop's added vertex.
std::optional<Error> fill_mesh(Quadrangulation& out, Topology topo, const std::vector<int>& sides,
                               const FillOptions& options) {
  const Context& context = options.context;
  if (!context.boundary.ring.empty()) {
    long long total = 0;
    for (int l : options.odd_fill ? options.odd_fill->sides : sides) total += l;
    if (auto err = check_ring(context.boundary.ring, total)) return err;
  }
  const BoundarySpec* spec = &context.boundary;
  BoundarySpec extended;
  if (options.odd_fill) {
    auto e = extend_boundary(context.boundary, *options.odd_fill, context.geometry);
    if (!e) return e.error();
    extended = std::move(*e);
    spec = &extended;
  }
  if (options.positions) {
    auto boundary = boundary_positions(sides, *spec, context.geometry);
    if (!boundary) return boundary.error();
    PositionOptions position_options{context, spec->kind == BoundarySpec::Kind::kDefault};
    auto pos = place_vertices(topo, *boundary, position_options);
    if (!pos) return pos.error();
    out.mesh.vertices = std::move(*pos);
    if (!spec->ring.empty()) {
      auto lifted = continue_surface(topo, std::move(out.mesh.vertices), spec->ring,
                                     context.threads, context.deadline);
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

Result<Quadrangulation> fill_patch(const std::vector<int>& sides, const PatternChoice& choice,
                                   const FillOptions& options) {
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

Result<Quadrangulation> fill_patch(const std::vector<int>& sides,
                                   const Decomposition& decomposition, const FillOptions& options) {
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

Result<Quadrangulation> fill_patch(const std::vector<int>& sides, const Layout& layout,
                                   const FillOptions& options) {
  if (!layout.decomposed) return fill_patch(sides, layout.pattern, options);
  auto d = build_layout(sides, layout.decomposition, options.context.limits);
  if (!d) return d.error();
  return fill_patch(sides, *d, options);
}

}  // namespace qp
