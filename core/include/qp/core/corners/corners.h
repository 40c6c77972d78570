#pragma once
// Corner search stage: a closed loop of points in (a hole's boundary, 2D or 3D), the loop
// vertices that become the patch's corners out, and with them N and the side counts (the loop's
// edges between consecutive corners). Which vertices are corners is the most consequential
// choice of a fill: an octagon's eight 45-degree turns as corners force N - 4 = 4 valence-5
// vertices, four of them give a plain grid.
//
// Candidates: the vertices whose turn stands out, at several thresholds and window widths
// (with and without the notches); for loops with many similar corners, evenly spread subsets of
// them (four of an octagon's eight); and points evenly spread by arc length (two to six points
// of a circle). Each candidate is fitted to the allowed N and the pinned corners.
//
// The objective (one, in this order; CornerScore, rank_corner_sets):
//  1. irregular vertices as the hole sees them: new interior vertices of valence != 4, plus
//     loop vertices whose new faces split the hole's interior angle badly (no face, or
//     |angle / faces - 90 degrees| > 45 degrees), the angle measured in the loop's best-fit
//     (Newell) plane; fewer first;
//  2. the smallest scaled Jacobian over all quad corners (the quality block's, quality.h),
//     larger first: a quad corner on three loop vertices has the loop's own angle, and which
//     loop vertex becomes a patch corner sets it. Values within 0.05 of the best count as equal
//     (the positions' noise: moving a corner by one vertex changes it by up to 0.04), and among
//     those
//  3. fewer irregular vertices inside (a pole shows more than an odd angle at the loop: a
//     circle's grid before its three-sided fill, a rounded triangle's three corners before two),
//  4. the larger mean of the quads' qualities (quality.h).
// Cheap first: every candidate gets an estimate from the loop's angles alone (each corner one
// face, every other loop vertex two, |N - 4| singularities inside); the best by estimate get
// the first key from their layout's topology (no positions); only the few best of those are
// filled with positions and scored in full.

#include <functional>
#include <optional>
#include <vector>

#include "qp/core/fill/fill_patch.h"
#include "qp/core/options.h"
#include "qp/core/result.h"
#include "qp/core/types.h"

namespace qp {

/// A closed loop whose corners the server chooses.
struct Loop {
  /// The loop's points in order (the last joins the first); 2D points have z = 0.
  std::vector<Vec3> points;
  /// Loop indices that must be corners (any order). Without `num_sides`, exactly these.
  std::vector<int> corners;
  /// The allowed numbers of sides; empty: any in limits (with `corners`: their count only).
  std::vector<int> num_sides;
};

/// How good a corner set's fill is (see the objective above).
struct CornerScore {
  int irregular = 0;           ///< interior_irregular + loop_irregular
  int interior_irregular = 0;  ///< new interior vertices of valence != 4
  int loop_irregular = 0;      ///< loop vertices whose faces split the angle badly
  /// Set when the candidate was filled with positions; else only the counts are known.
  std::optional<double> min_scaled_jacobian;
  std::optional<double> mean_scaled_jacobian;
};

/// One corner set.
struct CornerSet {
  std::vector<int> corners;  ///< loop indices, ascending; corners[0] is the patch's corner 0
  std::vector<int> sides;    ///< loop edges from corners[k] to corners[k + 1]
  CornerScore score;
};

/// Orders `sets` best first by the objective: fewer irregular vertices; measured before
/// unmeasured; then, among the measured of the same count whose smallest scaled Jacobian is
/// within 0.05 of the best of them, fewer interior irregular vertices, then the larger mean
/// (then the larger smallest); the others after them by the larger smallest, then mean. Stable.
void rank_corner_sets(std::vector<CornerSet>& sets);

/// The loop's geometry as the search sees it.
struct LoopGeometry {
  Vec3 normal{0, 0, 1};            ///< unit Newell normal: the loop runs counter-clockwise
  std::vector<double> turn;        ///< signed turn at each vertex, radians (convex > 0)
  std::vector<double> angle;       ///< interior angle at each vertex, radians (pi - turn)
  std::vector<double> arc_length;  ///< from vertex 0 to each vertex along the loop
  double perimeter = 0;
};

/// Turns and angles of `points` in their best-fit plane. \pre at least three points.
LoopGeometry loop_geometry(const std::vector<Vec3>& points);

/// True when `faces` new faces at a loop vertex of interior angle `angle` (radians) split it
/// badly: no face, or |angle / faces - 90 degrees| > 45 degrees (with 1e-9 of slack, so that a
/// regular octagon's 135-degree corner on one face is not bad by rounding).
bool splits_badly(double angle, int faces);

/// The score of a fill of the loop: `mesh` as the core returns it (boundary vertex p is loop
/// vertex (first + p) mod L), `measured` when its positions are real.
CornerScore score_fill(const QuadMesh& mesh, const LoopGeometry& loop, int first, bool measured);

/// The candidate corner sets, each ascending, fitted to the allowed N and containing every
/// pinned corner, without repeats, best estimate first. \pre loop valid (validate_loop).
std::vector<std::vector<int>> corner_candidates(const Loop& loop, const LoopGeometry& geometry,
                                                const Limits& limits);

/// The estimate of a corner set from the angles alone: |N - 4| plus the corners on one face and
/// the other loop vertices on two faces that would split their angle badly.
int estimate_irregular(const LoopGeometry& geometry, const std::vector<int>& corners);

/// Side counts of a corner set (ascending loop indices) on a loop of `size` vertices.
std::vector<int> sides_of(const std::vector<int>& corners, int size);

/// Checks a loop request. Errors: kInvalidField for fewer than three points or a non-finite
/// coordinate (field "boundary.loop"), a pinned corner out of range or repeated (field
/// "corners"), a ring whose size differs from the loop's (field "boundary.ring"), a pinned set
/// that no allowed N holds (field "num_sides"); kUnsupportedSides for an allowed N outside the
/// limits or above the loop's size, or a pinned set alone of fewer than two or more than
/// max_sides corners; kTooFewEdges below four edges; kTooLarge above limits.max_total; kOddTotal
/// for an odd loop unless `odd` is kTriangle.
std::optional<Error> validate_loop(const Loop& loop, const Limits& limits, OddMode odd,
                                   const BoundarySpec& boundary);

/// What the search needs from the pipeline: the fill of side counts `sides` on `boundary` (the
/// loop's points from the candidate's corner 0, as kPoints). `positions` false asks for the
/// topology only (the paper's default layout, vertices at the origin): used to rank the
/// candidates of at most six sides before any is filled.
using CornerFill = std::function<Result<Quadrangulation>(
    const std::vector<int>& sides, const BoundarySpec& boundary, bool positions)>;

/// How many candidates each phase takes.
struct CornerSearchOptions {
  int topology = 32;  ///< candidates of at most six sides ranked by their layout's topology
  /// The best of those filled with positions: the best of each N among the best count first.
  int filled = 6;
  /// Candidates of more than six sides (whose layout search is costly) filled at most, and only
  /// when their estimate is no worse than the best count found.
  int filled_large = 2;
};

/// The corners chosen and the other candidates.
struct CornerChoice {
  CornerSet chosen;
  /// The other candidates, best first; each one's `corners` sent back as the loop's pinned
  /// corners (without num_sides) gives that fill.
  std::vector<CornerSet> alternatives;
};

/// What the search found.
struct CornerSearch {
  CornerChoice choice;
  Quadrangulation patch;  ///< the chosen corner set's fill
};

/// The best corner set of `loop` and its fill (at most `max_alternatives` alternatives).
/// `context.boundary` may hold a ring (one point per loop vertex, in loop order); its points are
/// ignored. Errors: those of validate_loop; the fill's
/// kDeadlineExceeded; kNoPattern when no candidate could be filled (never for a valid loop);
/// with a single candidate (pinned corners), the fill's own error.
Result<CornerSearch> search_corners(const Loop& loop, const Context& context, OddMode odd,
                                    const CornerFill& fill, const CornerSearchOptions& options = {},
                                    int max_alternatives = 8);

}  // namespace qp
