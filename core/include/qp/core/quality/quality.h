#pragma once
// Mesh quality stage: how an artist would judge a filled patch. The scaled Jacobian of a quad
// corner is cross(e1, e2) . n / (|e1| |e2|), e1 and e2 the two edges leaving the corner and n
// the quad's unit Newell normal, oriented with the patch (so a quad folded over its neighbours
// gets negative corners). A quad's quality is its smallest corner value.

#include <vector>

#include "qp/core/types.h"

namespace qp {

/// Quads below this quality are "poor".
inline constexpr double kPoorQuality = 0.2;

/// Corner values within this of zero count as straight, not negative (a vertex on a straight
/// side, computed in floating point, is off the line by rounding only).
inline constexpr double kStraightTolerance = 1e-12;

/// What `measure_quality` reports.
struct QualityReport {
  double min_scaled_jacobian = 1.0;   ///< smallest corner value over all quads (1 for no quad)
  double mean_scaled_jacobian = 1.0;  ///< mean of the quads' qualities (smallest corner each)
  int poor_quads = 0;                 ///< quads with quality < kPoorQuality
  /// Poor quads with a corner below kPoorQuality that the positions control: not a corner
  /// whose three vertices all lie on the boundary (such as a straight corner, or a patch corner
  /// held by one quad), whose angle the boundary alone sets.
  int free_poor_quads = 0;
  /// Folds: quads with non-positive area, or with a negative corner that no reflex boundary
  /// angle forces.
  int inverted_quads = 0;
  /// Quads that are non-convex only because they alone fill a boundary vertex whose interior
  /// angle exceeds 180 degrees (unavoidable with this topology; not a fold). In 3D the angle is
  /// seen along the quad's own normal, so a slightly bent side can also make one.
  int forced_nonconvex_quads = 0;
  /// Boundary vertices that lie in one quad only and are not patch corners (a valence-3
  /// vertex on a side: the quad there has a straight, 180 degree corner on a straight side).
  int straight_corners = 0;
  int max_valence = 4;  ///< paper valence (interior = edges, +1 side, +2 corner)
  /// Triangles (an odd-loop fill has one); they take no part in the scaled Jacobians.
  int triangles = 0;
  std::vector<int> poor_faces;              ///< face ids of the poor quads, ascending
  std::vector<int> inverted_faces;          ///< face ids of the folds, ascending
  std::vector<int> forced_nonconvex_faces;  ///< face ids of the forced non-convex quads
};

/// Per-quad quality (smallest corner scaled Jacobian), oriented by `normal` (the patch
/// normal; see patch_normal). A quad with a zero-length edge gets -1.
double quad_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& normal);

/// The unit normal the patch is oriented by: the Newell normal of its boundary loop (faces are
/// counter-clockwise around it), or of all faces together when the loop is degenerate.
Vec3 patch_normal(const QuadMesh& mesh);

/// The quality report of a filled patch (positions, faces, corners and sides as the core
/// returns them). Faces are quads, except the one triangle of an odd-loop fill, which is counted
/// in `triangles` and left out of the scaled Jacobians; O(faces + vertices).
QualityReport measure_quality(const QuadMesh& mesh);

}  // namespace qp
