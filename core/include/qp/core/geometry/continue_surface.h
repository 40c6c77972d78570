#pragma once
// Surface continuation stage (after the positions stage, when a request gives boundary.ring):
// the interior of a patch that fills a hole in a curved surface is lifted along the patch
// normal so that it continues the surrounding surface with matching tangents, instead of
// spanning the hole as a flat membrane.
//
// The planar layout of the positions stage is kept: each interior vertex keeps its position in
// the plane of the boundary loop (Newell normal n) and only its height h = p . n changes.
// The heights minimise a discrete thin-plate (bi-Laplacian) energy, the sum over the interior
// and the loop vertices of their squared Laplacians, with the loop's heights fixed. Each loop
// vertex's Laplacian has one extra neighbour outside the loop, a ghost standing for its ring
// point: the surface's slope from the loop vertex out to its ring point (outward in the plane,
// after taking off the part the loop's own slope explains) carried to the spacing of the fill's
// own first row, so a coarse or fine surrounding mesh gives the same tangent. Laplacian weights are
// mean value coordinates in the plane (linear functions are reproduced, so a plane, tilted or not,
// is filled exactly flat), or uniform at a vertex whose neighbours do not surround it.

#include <optional>
#include <vector>

#include "qp/core/deadline.h"
#include "qp/core/result.h"
#include "qp/core/types.h"

namespace qp {

/// Steepest slope (rise over outward run, about 84 degrees) a ring point may give; a steeper one
/// is read as a crease (a ring point straight below its loop vertex, on a cylinder's wall) and
/// the fill starts flat there, as it does where the ring point is not outward of the loop.
inline constexpr double kMaxRingSlope = 10.0;

/// Checks a ring against a patch with `total` boundary vertices.
/// Errors: kInvalidField (field "boundary.ring") when the count differs from `total` or a
/// coordinate is not finite.
std::optional<Error> check_ring(const std::vector<Vec3>& ring, long long total);

/// The positions of an all-quad patch with the interior heights re-solved to continue the
/// surface given by `ring` (one point per boundary vertex, in order from corner 0, the same
/// order as boundary.points). `positions` are the positions stage's answer (boundary fixed);
/// boundary vertices and in-plane coordinates are returned unchanged. `threads` > 1 lets a
/// large patch's solves use a second thread (as place_vertices). The heights are solved by
/// conjugate gradients to a relative residual of 1e-8, preconditioned with the positions stage's
/// multifrontal Cholesky of the interior's graph Laplacian (6 iterations for 100 unknowns, 15
/// for 250,000).
/// Errors: those of check_ring; kDeadlineExceeded when `deadline` passes (checked between
/// iterations).
Result<std::vector<Vec3>> continue_surface(const Topology& topology, std::vector<Vec3> positions,
                                           const std::vector<Vec3>& ring, int threads = 1,
                                           const Deadline& deadline = {});

}  // namespace qp
