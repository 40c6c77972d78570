#pragma once
// The regularity term of the counts program (counts.h): a local search from the regularity-0
// optimum that trades deviation against the irregular vertices the patches' fills get.
//
// The objective is sum_c cost_c(x_c) + w * sum_p irr_p(x), where irr_p is the irregularity of
// the fill of patch p for its side counts (CountOptions::irregularity: sum of |4 - valence|
// over its irregular vertices), counted for patches of 3 to 6 sides. By Euler's formula the
// valence defects of any quad fill of an N-gon (corners counted as the paper does) add up to
// 4 - N, so irr_p >= |N - 4|: with the exact regularity-0 cost that gives a proven lower
// bound, and the search's answer is optimal when it reaches it.
//
// Moves keep every patch total even: a patch above its bound takes a new side vector
// (two of its curves by up to 3, or one by 2) whose fill is less irregular; each curve
// changed by an odd amount leaves the patch across it odd, and those are repaired in pairs
// (or with the border) by a shortest path in the dual graph whose steps are +-1 on one curve,
// priced by the curve's cost and the irregularity the step gives the patch it crosses. A
// move is kept when the whole objective, evaluated exactly, decreases.

#include <array>
#include <vector>

#include "network/curve_cost.h"
#include "qp/core/network/counts.h"

namespace qp::detail {

struct RegularityOutcome {
  std::vector<int> counts;
  long long objective = 0;     ///< cost units: deviation (kUnit an edge) + weight * irregularity
  long long lower_bound = 0;   ///< a proven lower bound of the objective
  long long irregularity = 0;  ///< of `counts`
  long long irregularity_start = 0;  ///< of the regularity-0 optimum
  int moves = 0;                     ///< moves kept
  bool stopped = false;              ///< by the time limit or the deadline
};

/// The search from `start` (the regularity-0 optimum of `costs`). `curve_patches` gives each
/// curve's one or two patches (-1: none). \pre problem.regularity > 0, options.irregularity set.
RegularityOutcome improve_regularity(const CountProblem& problem,
                                     const std::vector<CurveCost>& costs,
                                     const std::vector<std::array<int, 2>>& curve_patches,
                                     const std::vector<int>& start, const CountOptions& options);

}  // namespace qp::detail
