#pragma once
// Ranking of layouts by what a modeller judges first. One comparator orders the default above
// six sides, `prefer: fewest_singularities`, and every alternatives list (best first):
//   1. the largest valence (paper convention: interior = edges, corner = edges + 2, other
//      boundary vertex = edges + 1; 4 when there is no vertex above 4), smaller first;
//   2. the sum of |valence - 4| over all vertices, smaller first;
//   3. the number of irregular vertices, fewer first;
//   4. the number of singularities on a side (side_singularities: a boundary vertex that is not
//      a corner, with other than two quads), fewer first: a modeller wants them inside;
//   5. the quality of the positions: the smallest corner scaled Jacobian (quality.h), then
//      the mean of the quads' qualities, larger first, each compared to 1e-6 (the smallest is
//      often a corner of the patch itself, the same for every layout); a layout whose
//      positions were measured ranks before an equal one whose were not (positions are only
//      placed for the few best that tie, at most five and 60,000 quads in all);
//   6. a fixed order: catalogue patterns before decompositions; patterns by id, then
//      permutation; decompositions by face count, then the order the search found them in.
// By the index theorem the sum of (valence - 4) is N - 4 for every quad disk with N corners,
// so for N >= 5 no layout beats N - 4 vertices of valence 5.

#include <optional>
#include <vector>

#include "qp/core/types.h"

namespace qp {

/// What the ranking compares; build it with rank_key.
struct RankKey {
  int max_valence = 4;
  int valence_excess = 0;  ///< sum of |valence - 4|
  int irregular = 0;
  int side_singularities = 0;  ///< singular vertices inside a side (see side_singularities)
  std::optional<double> min_scaled_jacobian;  ///< set once positions were measured
  double mean_scaled_jacobian = 0;            ///< with min_scaled_jacobian
  bool decomposed = false;
  /// Criterion 5, the fixed order, by `order_by` then `then_by`: a pattern's id then its
  /// permutation; a decomposition's face count then the order the search found it in.
  int order_by = 0;
  int then_by = 0;
};

/// The valence part of a key (order fields and quality left for the caller).
RankKey rank_key(const std::vector<Singularity>& singularities);

/// The valences and the singularities on a side of a topology.
RankKey rank_key(const Topology& topology);

/// Singularities on a side: boundary vertices strictly inside a side (not corners) whose
/// valence is not 4, e.g. three quads on a straight side.
int side_singularities(const Topology& topology);

/// The same from a topology's parts (a filled mesh's vertex count, sides and singularities).
int side_singularities(int num_vertices, const std::vector<std::vector<int>>& sides,
                       const std::vector<Singularity>& singularities);

/// Strict weak order: true when `a` ranks before (is better than) `b`.
bool rank_before(const RankKey& a, const RankKey& b);

/// True when the first three criteria (valences) tie.
bool same_valences(const RankKey& a, const RankKey& b);

/// True when the first four criteria (valences, singularities on a side) tie: the entries whose
/// quality decides between them.
bool same_counts(const RankKey& a, const RankKey& b);

}  // namespace qp
