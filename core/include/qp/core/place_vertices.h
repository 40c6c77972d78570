#pragma once
// Positions stage: boundary positions, then interior vertices by uniform Laplacian smoothing
// with the boundary fixed (paper Eq. 1-2), solved with a sparse direct solver (Eigen).

#include <vector>

#include "qp/core/result.h"
#include "qp/core/types.h"

namespace qp {

/// Where the boundary goes.
struct BoundarySpec {
  enum class Kind {
    kDefault,  ///< the regular N-gon (lens for N = 2) of the catalogue README section 10
    kCorners,  ///< `points` holds the N corners; sides straight, equally spaced
    kPoints,   ///< `points` holds every boundary vertex in order from corner 0 (sum of sides)
  };
  Kind kind = Kind::kDefault;
  std::vector<Vec3> points;
  /// Optional (empty: none): the surface just outside the boundary, one point per boundary
  /// vertex in order from corner 0 (as `points`); the interior then continues that surface
  /// with matching tangents (continue_surface.h) instead of spanning the loop flat.
  std::vector<Vec3> ring;
};

/// Positions of all boundary vertices in order from corner 0 (CCW), `sum(sides)` of them.
/// Errors: kInvalidField (field "boundary") when the point count does not match.
Result<std::vector<Vec3>> boundary_positions(const std::vector<int>& sides,
                                             const BoundarySpec& spec);

/// Positions of all vertices: boundary fixed at `boundary` (in order from corner 0 along the
/// topology's sides), interior from the uniform Laplacian. `threads` > 1 lets a large patch
/// (a few thousand interior vertices and up) use a second thread; the result is the same.
std::vector<Vec3> place_vertices(const Topology& topology, const std::vector<Vec3>& boundary,
                                 int threads = 1);

}  // namespace qp
