#pragma once
// Exploring the solution space (paper sections 2.4, 2.5): alternatives, adjusting one
// parameter with the least change to the others, and moving singularities by transferring a
// unit between parameters with identical constraint columns.

#include <string>
#include <vector>

#include "qp/core/result.h"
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
/// corner 0) are listed once. Errors: those of validate_sides.
Result<std::vector<Alternative>> list_alternatives(const std::vector<int>& sides,
                                                   const Limits& limits = {});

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

/// Canonical form of a quad disk (a triangle allowed: it takes four slots, the last -1): faces
/// renumbered by a walk from corner 0 along side 0, flattened, followed by the renumbered
/// corners. Equal keys = identical meshes.
std::vector<int> canonical_key(int num_vertices, const std::vector<Quad>& faces,
                               const std::vector<int>& corners,
                               const std::vector<std::vector<int>>& sides);

}  // namespace qp
