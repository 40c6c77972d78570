#pragma once
// Internal: the chain search of the decomposition stage (decompose.h), used by decompose.cpp.

#include <vector>

#include "qp/core/deadline.h"
#include "qp/core/result.h"
#include "qp/core/topology/layout.h"

namespace qp::detail {

/// The corner fan's chords: from corner 0 to corners 3, 5, 7, ... (corner_fan_decomposition).
std::vector<Chord> corner_fan_chords(const std::vector<int>& sides);

/// build_decomposition: the chords as a layout, each part filled by its paper default or a
/// lower-count pattern that fits. Throws std::logic_error for invalid chords.
Decomposition weld_chords(const std::vector<int>& sides, const std::vector<Chord>& chords);

/// Chains of chords between corners and side midpoints, and the corner fan (N >= 5), in the
/// chain search's own order: irregular count, then faces, then evenness of the quad areas;
/// distinct meshes. At most `candidates` chains per rounding of odd sides. Errors:
/// kDeadlineExceeded ("decomposition search").
Result<std::vector<Decomposition>> chain_search(const std::vector<int>& sides, int candidates,
                                                const Deadline& deadline);

}  // namespace qp::detail
