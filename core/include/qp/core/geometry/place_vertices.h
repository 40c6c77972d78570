#pragma once
// Positions stage: boundary positions, then the interior. Two geometries: the paper's (regular
// N-gon boundary, uniform Laplacian with the boundary fixed, Eq. 1-2, solved by the multifrontal
// Cholesky of core/src/geometry/frontal_cholesky.h) and the default "smooth" one (a boundary whose
// edges have equal length where the counts allow, then fold-free, shape-improving positions started
// from the Laplacian: untangle.h; 3D boundaries laid out in a plane first).

#include <vector>

#include "qp/core/deadline.h"
#include "qp/core/result.h"
#include "qp/core/types.h"

namespace qp {

/// How positions are computed.
enum class Geometry {
  /// Default boundary: the convex polygon inscribed in a circle whose sides are proportional
  /// to the counts (equal edges) when it exists and has no corner sharper than about 17 degrees
  /// or flatter than about 163 degrees (sine of every interior angle >= 0.3), else the regular
  /// N-gon. Interior: fold-free on every simple boundary the topology admits, fewer slivers.
  kSmooth,
  /// The paper: regular N-gon (lens for N = 2) and the uniform Laplacian (Eq. 1-2).
  kLaplacian,
};

/// Where the boundary goes.
struct BoundarySpec {
  enum class Kind {
    kDefault,  ///< computed from the counts (see Geometry)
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

/// Options of the positions stage.
struct PositionOptions {
  Geometry geometry = Geometry::kSmooth;
  /// Threads the Laplacian solve of a large patch may use (the result is the same).
  int threads = 1;
  /// Checked between optimiser iterations.
  Deadline deadline;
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
/// topology's sides), interior by `options.geometry`. kSmooth: a boundary whose projection to
/// its best-fit (Newell) plane is simple is laid out there, a non-simple one on a circle by arc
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
