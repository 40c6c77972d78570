#pragma once
// Exploring the solution space (paper sections 2.4, 2.5): alternatives, adjusting one
// parameter with the least change to the others, and moving singularities by transferring a
// unit between parameters with identical constraint columns.

#include <string>
#include <vector>

#include "qp/core/result.h"
#include "qp/core/topology/layout.h"
#include "qp/core/types.h"

namespace qp {

/// One feasible layout for the input.
struct Alternative {
  PatternChoice choice;
  int irregular_count = 0;
  int face_count = 0;
  int vertex_count = 0;
  bool relaxed = false;  ///< the recipe's extra constraints / window were dropped to fit
};

/// Every feasible (pattern, permutation) over all patterns for N, each with its recipe's
/// parameters (relaxed to the equalities where the recipe alone fails), sorted by irregular
/// count, pattern id, permutation; entries giving the same mesh (canonical renumbering from
/// corner 0) are listed once. \pre sides valid (validate_sides).
std::vector<Alternative> list_alternatives(const std::vector<int>& sides);

enum class Direction { kIncrease, kDecrease };

/// Paper Eq. 7-11: force `variable` up (>= +1) or down (<= -1), minimise the L1 change of all
/// variables. \pre the choice is valid for the sides (check_choice). Errors: kAdjustmentInfeasible.
Result<PatternChoice> adjust(const std::vector<int>& sides, const PatternChoice& choice,
                             int variable, Direction direction);

/// Moves one unit from `from` to `to`. \pre the choice is valid. Errors: kTransferInfeasible
/// (same variable, columns differ, or `from` is 0).
Result<PatternChoice> transfer(const std::vector<int>& sides, const PatternChoice& choice, int from,
                               int to);

/// A possible transfer between two variables.
struct TransferOption {
  int from = 0;
  int to = 0;
};

/// What a UI needs to draw controls for a choice.
struct Controls {
  std::vector<bool> can_increase;  ///< per variable
  std::vector<bool> can_decrease;  ///< per variable
  std::vector<TransferOption> transfers;
};

/// Feasibility of every adjustment and the available transfers. \pre the choice is valid.
Controls controls(const std::vector<int>& sides, const PatternChoice& choice);

// ---------------------------------------------------------------------------------------
// Decomposition layouts. Their variables (names on the wire):
//   "part<i>.<v>"   variable v of part i's pattern (parts in the layout's canonical order);
//   "chord<c>"      the edge count of chord c;
//   "chord<c>.from", "chord<c>.to"
//                   where that end of chord c lies along its side (boundary vertex offset from
//                   the side's start corner) or along the chord it lands on (its vertex index);
//                   present for ends that are not corners; ends that share a vertex share the
//                   variable.
// adjust solves one min-L1 integer program over all of them at once (paper Eq. 7-11 with every
// part's equations, the parts' sides written in the chord ends and counts, ends kept in their
// order along every side and chord): the requested variable moves by at least one, the rest
// as little as possible. Pattern ids and permutations stay (a part's permutation is re-expressed
// when the move changes which of its corners comes first).

/// The variables of a decomposition layout, in the order parts, then chords (edges, from, to).
/// \pre the layout builds (build_layout).
std::vector<std::string> layout_variables(const std::vector<int>& sides,
                                          const DecompositionLayout& layout);

/// Moves `variable` up or down with the least L1 change of all variables. Errors:
/// kUnknownVariable (field "variable"), kAdjustmentInfeasible. \pre the layout builds.
Result<DecompositionLayout> adjust(const std::vector<int>& sides, const DecompositionLayout& layout,
                                   const std::string& variable, Direction direction);

/// Moves one unit between two variables of the same part with identical constraint columns.
/// Errors: kUnknownVariable, kTransferInfeasible. \pre the layout builds.
Result<DecompositionLayout> transfer(const std::vector<int>& sides,
                                     const DecompositionLayout& layout, const std::string& from,
                                     const std::string& to);

/// Controls of a decomposition layout: per variable (layout_variables order) whether it can
/// increase or decrease, and the possible transfers.
struct LayoutControls {
  std::vector<std::string> names;
  std::vector<long long> values;
  std::vector<bool> can_increase;
  std::vector<bool> can_decrease;
  std::vector<std::pair<std::string, std::string>> transfers;
};

/// \pre the layout builds.
LayoutControls controls(const std::vector<int>& sides, const DecompositionLayout& layout);

}  // namespace qp
