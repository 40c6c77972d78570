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
// With regularity > 0 a term per patch is added that counts the side inequalities its
// singularity-free (four sides) or fewest-singularity layout (three, five, six sides) would
// need and are missed; that program runs in GLPK from the regularity-0 optimum under a time
// and gap limit (CountsResult says whether it was proven optimal).

#include <vector>

#include "qp/core/deadline.h"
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

/// How the regularity program may stop short of its optimum.
struct CountOptions {
  int time_limit_ms = 2000;   ///< GLPK's time for the regularity program
  double relative_gap = 0.0;  ///< stop once within this gap of GLPK's bound
  Deadline deadline;          ///< checked before the regularity program
  /// Patches in the regularity program at most (larger networks keep the regularity-0 counts,
  /// optimal false).
  int regularity_max_patches = 4000;
};

/// The chosen counts.
struct CountsResult {
  std::vector<int> counts;  ///< per curve
  double deviation = 0;     ///< sum over curves of |count - target|
  /// With previous counts: curves whose count differs from theirs, and sum |count - previous|.
  int changed = 0;
  long long distance = 0;
  /// Irregularity measure of the regularity term (sum over patches, 0 when regularity is 0).
  double irregularity = 0;
  /// True when the counts are proven optimal for the program (always with regularity 0).
  bool optimal = true;
  /// The regularity program's relative gap when it stopped early (0 when proven or not run).
  double gap = 0;
};

/// Solves the program. Errors (field "patches[i]" naming a patch the fixed counts leave without
/// a valid total, or "fixed" for a fixed count below 1): kCountsInfeasible, kInvalidField.
/// O(curves log curves) for the rounding plus the matching on the odd patches.
Result<CountsResult> solve_counts(const CountProblem& problem, const CountOptions& options = {});

}  // namespace qp
