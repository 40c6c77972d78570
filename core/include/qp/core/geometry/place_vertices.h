#pragma once
// Positions stage: boundary positions, then the interior. Two geometries: the paper's (regular
// N-gon boundary, uniform Laplacian with the boundary fixed, Eq. 1-2, solved by the multifrontal
// Cholesky of core/src/geometry/frontal_cholesky.h) and the default "smooth" one (a boundary whose
// edges have equal length where the counts allow, then fold-free, shape-improving positions started
// from the Laplacian: untangle.h; 3D boundaries laid out in a plane first).

#include <vector>

#include "qp/core/options.h"
#include "qp/core/result.h"
#include "qp/core/types.h"

namespace qp {

/// Options of the positions stage.
struct PositionOptions {
  /// Read: geometry; threads (the Laplacian solve of a large patch may use them, the result is
  /// the same); deadline (checked between optimiser iterations). The boundary spec is not read:
  /// place_vertices takes the boundary positions themselves.
  Context context;
  /// The caller knows the boundary is a convex, counter-clockwise polygon in the plane z = 0
  /// (the default boundary): the simplicity test is skipped. The positions are the same.
  bool convex_boundary = false;
};

/// Positions of all boundary vertices in order from corner 0 (CCW), `sum(sides)` of them, for
/// `geometry` (only the default boundary depends on it).
/// Errors: kInvalidField (field "boundary...") when the point count does not match or a
/// coordinate is not finite.
Result<std::vector<Vec3>> boundary_positions(const std::vector<int>& sides,
                                             const BoundarySpec& spec, Geometry geometry);

/// The paper's boundary: boundary_positions(sides, spec, Geometry::kLaplacian).
Result<std::vector<Vec3>> boundary_positions(const std::vector<int>& sides,
                                             const BoundarySpec& spec);

/// Positions of all vertices: boundary fixed at `boundary` (in order from corner 0 along the
/// topology's sides), interior by `options.context.geometry`. kSmooth: a boundary whose projection
/// to its best-fit (Newell) plane is simple is laid out there, a non-simple one on a circle by arc
/// length; the planar layout is untangled and smoothed, then carried to 3D (heights over the
/// plane, or harmonic interpolation over the circle layout). Deterministic for any thread count.
/// Errors: kDeadlineExceeded when options.deadline passes during the optimisation.
Result<std::vector<Vec3>> place_vertices(const Topology& topology,
                                         const std::vector<Vec3>& boundary,
                                         const PositionOptions& options);

/// The paper's positions (Geometry::kLaplacian): the uniform Laplacian with the boundary fixed.
/// `threads` > 1 lets a large patch (a few thousand interior vertices and up) use a second
/// thread; the result is the same.
std::vector<Vec3> place_vertices(const Topology& topology, const std::vector<Vec3>& boundary,
                                 int threads = 1);

}  // namespace qp
