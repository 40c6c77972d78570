#pragma once
// Internal: the decomposition search with interior structure (chords between points inside
// sides and from points on earlier chords), used by decompose.cpp.

#include <vector>

#include "qp/core/deadline.h"
#include "qp/core/result.h"
#include "qp/core/topology/layout.h"
#include "qp/core/types.h"

namespace qp::detail {

/// How the search runs.
struct ChordSearchOptions {
  int templates = 16;  ///< chord layouts (templates) solved at most
  /// With `extra`: the templates of this larger set (other first splits) that are not among
  /// the first `templates` are solved instead, until the first layout at the bound with every
  /// singularity off the sides.
  int more_templates = 128;
  bool extra = false;
  /// Stop after this many layouts with N - 4 valence-5 vertices, once one of them has none on a
  /// side.
  int wanted = 6;
  Deadline deadline;
};

/// Decompositions whose chords end inside sides or on other chords (never on a corner), with
/// chord counts, end points and part parameters from one integer program per template so that
/// every part takes its minimal pattern (4_0, 5_0 or 6_0). Distinct meshes, in the order the
/// templates were solved (best geometric score first). N >= 5; for N = 5, 6 the patch is
/// always cut (the uncut patch is a single pattern). Errors: kDeadlineExceeded.
Result<std::vector<Decomposition>> chord_search(const std::vector<int>& sides, const Limits& limits,
                                                const ChordSearchOptions& options);

}  // namespace qp::detail
