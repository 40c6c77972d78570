#pragma once
// The options one request carries through every stage of the pipeline: how positions are
// computed, where the boundary goes, which layout a preference picks, what an odd total gets,
// and the Context that the ranking, decomposition and positions stages share.

#include <vector>

#include "qp/core/deadline.h"
#include "qp/core/types.h"

namespace qp {

class SelectionCache;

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

/// Which layout the default selection returns (wire "prefer").
enum class Prefer {
  kPaper,                ///< the paper's default pattern (N <= 6), bit-identical to the paper
  kFewestSingularities,  ///< the best-ranked layout (rank.h) among patterns and decompositions
  kQuality,              ///< fewest irregular vertices, no straight corner if any, best min SJ
};

/// What an odd edge total gets.
enum class OddMode {
  kError,     ///< kOddTotal (the paper's behaviour; the default)
  kTriangle,  ///< quads and exactly one triangle on the longest side
};

/// What every stage of one request reads. The ranking, decomposition and positions options
/// hold one of these instead of copies of its fields.
struct Context {
  Limits limits;
  /// Where the boundary goes (and, with a ring, the surface around it).
  BoundarySpec boundary;
  Geometry geometry = Geometry::kSmooth;
  /// Work past this stops cooperatively with kDeadlineExceeded (default: never).
  Deadline deadline;
  /// Threads a large patch's positions solve may use (1: the calling thread only).
  int threads = 2;
  /// Default selections are looked up and stored here when set (the answer is the same).
  SelectionCache* selection_cache = nullptr;
};

}  // namespace qp
