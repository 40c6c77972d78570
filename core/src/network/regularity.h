#pragma once
// The regularity term of the counts program (counts.h): per patch, how far its side counts
// are from those its layout without avoidable singularities needs. Four sides: |x0 - x2| +
// |x1 - x3| (opposite sides equal give a regular grid, no singularity); three sides:
// sum_i max(0, x_i - (x_j + x_k)) (no side longer than the other two together lets the
// single valence-3 vertex sit inside). Other side counts carry no term.

#include <optional>
#include <vector>

#include "qp/core/network/counts.h"

namespace qp::detail {

/// The regularity measure of these counts (0 when every three- and four-sided patch meets
/// its conditions).
double irregularity(const CountProblem& problem, const std::vector<int>& counts);

struct RegularityCounts {
  std::vector<int> counts;
  bool optimal = false;
  double gap = 0;
};

/// The counts minimising deviation (after the distance to previous counts, when given) plus
/// problem.regularity times irregularity, every count within 2 of `start` (the regularity-0
/// optimum), by GLPK from `start` within options' time and gap. nullopt when the network is
/// above options.regularity_max_patches or the deadline has passed (`start` stays).
std::optional<RegularityCounts> improve_regularity(const CountProblem& problem,
                                                   const std::vector<int>& start,
                                                   const CountOptions& options);

}  // namespace qp::detail
