#pragma once
// Edge counts of a patch network: one integer per curve, shared by the (at most two) patches
// the curve bounds, every patch total even and fillable, chosen by one exact program.
//
// With regularity 0 the program is: minimise sum_c |x_c - t_c| (or, with previous counts,
// first the distance to them, then to the targets) over integers x_c >= 1, fixed curves
// kept, every patch total even, no two-sided patch of total 2 (every other even total of at
// least 4 is fillable for 2..16 sides). It is solved exactly in polynomial time:
//  - each curve's cost is convex, so its best count r_c is its own minimum, and the best count
//    of the other parity is r_c - 1 or r_c + 1 at a known extra cost w_c;
//  - the patches whose total at r is odd must be repaired by toggling the parity of a set of
//    curves in which each such patch meets an odd number and every other patch an even
//    number: a minimum T-join on the dual graph (patches as nodes, curves as edges, curves on
//    the border of the network to one free node), found as a minimum-weight perfect matching
//    of a gadget graph (LEMON's blossom algorithm);
//  - chains of two-sided patches (whose two curves must share a parity and must not both be
//    1) are folded by a small dynamic program into one edge between the chain's ends first.
// Costs are integers: one edge of deviation is 2^20 units (targets rounded to that), so the
// optimum is exact for targets rounded to about 1e-6 edges.
//
// With regularity > 0 the objective adds the weight times the irregularity of the patches'
// fills (the sum of |4 - valence| over the irregular vertices the fill of each patch of 3 to 6
// sides gets for its side counts), minimised by a local search from the regularity-0 optimum
// that keeps every constraint; CountsResult gives a proven lower bound beside it
// (network/regularity.h).

#include <functional>
#include <vector>

#include "qp/core/deadline.h"
#include "qp/core/options.h"
#include "qp/core/result.h"

namespace qp {

/// The integer program's data, per curve and per patch.
struct CountProblem {
  /// Per patch: its curves in side order (each curve in at most two patches, at most once in
  /// one; a patch of one side is not allowed). A curve in one patch is on the network border.
  std::vector<std::vector<int>> patch_curves;
  /// Per curve: its target count (length / edge length), > 0.
  std::vector<double> targets;
  /// Per curve: 0, or the count it must have (>= 1).
  std::vector<int> fixed;
  /// Per curve: 0, or the count of an earlier answer. When any curve has one, the distance to
  /// previous counts is minimised first (lexicographically), the deviation from the targets
  /// second: changing one curve moves as few others as possible.
  std::vector<int> previous;
  /// Weight of the regularity term against one edge of deviation (0: none).
  double regularity = 0;
};

/// The irregularity of the fill of a patch with these side counts (3 to 6 sides, valid): the
/// sum of |4 - valence| over its irregular vertices (paper valence, corners included), or -1
/// when it has no fill. It must not depend on the rotation or reflection of the sides.
using PatchIrregularity = std::function<int(const std::vector<int>& sides)>;

/// The fill that solve() gives the sides with this preference, topology only.
PatchIrregularity fill_irregularity(Prefer prefer = Prefer::kPaper);

/// How the regularity search runs.
struct CountOptions {
  /// A bound on the search's time (0: none); it normally ends well before, when no move
  /// improves (the answer is then the same on any machine). Reaching it keeps the best
  /// counts so far.
  int time_limit_ms = 1000;
  Deadline deadline;  ///< checked during the search
  /// The patches' fill irregularity (null: fill_irregularity()).
  PatchIrregularity irregularity;
};

/// The chosen counts.
struct CountsResult {
  std::vector<int> counts;  ///< per curve
  double deviation = 0;     ///< sum over curves of |count - target|
  /// With previous counts: curves whose count differs from theirs, and sum |count - previous|.
  int changed = 0;
  long long distance = 0;
  /// With regularity > 0: the irregularity of the counts' fills (sum over patches of 3..6
  /// sides), and that of the regularity-0 optimum the search started from.
  double irregularity = 0;
  double irregularity_start = 0;
  /// With regularity > 0: the objective (deviation + weight * irregularity, after the
  /// distance to previous counts when given) and a proven lower bound of it: the
  /// regularity-0 optimum's cost plus the weight times sum |N - 4| over those patches.
  double objective = 0;
  double lower_bound = 0;
  /// True when the counts are proven optimal for the program (always with regularity 0; with
  /// regularity > 0 when the objective meets the lower bound).
  bool optimal = true;
  /// (objective - lower_bound) / objective with regularity > 0 (0: proven optimal).
  double gap = 0;
  int moves = 0;         ///< the search's moves kept
  bool stopped = false;  ///< the search stopped at its time limit or the deadline
};

/// Solves the program. Errors (field "patches[i]" naming a patch the fixed counts leave without
/// a valid total, or "fixed" for a fixed count below 1): kCountsInfeasible, kInvalidField.
/// O(curves log curves) for the rounding plus the matching on the odd patches.
Result<CountsResult> solve_counts(const CountProblem& problem, const CountOptions& options = {});

}  // namespace qp
