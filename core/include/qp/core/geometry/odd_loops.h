#pragma once
// Odd loops. A quad mesh of a disk always has an even boundary, so a loop with an odd number
// of edges cannot be filled with quads alone. With OddMode::kTriangle the patch is filled as if
// its longest side had one edge more (a boundary vertex added in the middle of that side), and
// the two vertices of that extra boundary edge are then merged: the answer has exactly one
// triangle, on the boundary, and every other face a quad.

#include <optional>
#include <vector>

#include "qp/core/geometry/place_vertices.h"
#include "qp/core/options.h"
#include "qp/core/result.h"
#include "qp/core/types.h"

namespace qp {

/// How an odd loop is filled: as the even patch `extended`, whose added boundary vertex is
/// merged with a neighbour afterwards.
struct OddFill {
  std::vector<int> sides;     ///< the sides asked for (odd total)
  std::vector<int> extended;  ///< `sides` with one edge more on side `side`
  int side = 0;               ///< the longest side (the first of equals)
  /// Boundary index (from corner 0) of the added vertex in the extended patch: it splits the
  /// middle edge of `side` (edge sides[side] / 2, rounded down, counted from the side's start).
  int added = 0;
};

/// The plan for `sides`, or std::nullopt when their total is even.
std::optional<OddFill> plan_odd_fill(const std::vector<int>& sides);

/// `spec` (given for the asked sides) for the extended sides: every boundary position of the
/// asked sides (points as given; corners and the default laid out as they would be) with the
/// midpoint of the split edge inserted, as a kPoints spec; a ring gets the midpoint of the two
/// ring points beside it. `geometry` lays out the default boundary (place_vertices.h).
/// Errors: those of boundary_positions for the asked sides.
Result<BoundarySpec> extend_boundary(const BoundarySpec& spec, const OddFill& plan,
                                     Geometry geometry = Geometry::kLaplacian);

/// Merges the added vertex of `plan` into the neighbour along its side that leaves the better
/// shaped faces (the start of the side on ties): the face on the merged edge becomes the one
/// triangle (stored with kNoVertex as its fourth id), vertex ids above the added one move
/// down by one, and `mesh.sides` become the asked sides. Returns the triangle's face id.
/// \pre `mesh` is the all-quad patch of plan.extended (any positions).
int merge_added_vertex(QuadMesh& mesh, const OddFill& plan);

}  // namespace qp
