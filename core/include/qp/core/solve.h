#pragma once
// One request, one pipeline: the entry every route and the command line call for a patch.
// solve() plans an odd loop, checks the sides once, checks and edits a given layout, decides
// the layout (an explicit one, or the preference's: the paper's default with its fold
// fallback, the ranking, the quality search, a decomposition above six sides) in one place,
// fills it (fill/fill_patch.h: topology and positions), and adds the alternatives and controls
// the request asks for. The stage functions below it (select, decompose, choose, fill, ...)
// expect what solve() has checked.

#include <optional>
#include <string>
#include <vector>

#include "qp/core/choose/choose_layout.h"
#include "qp/core/corners/corners.h"
#include "qp/core/explore/explore.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/options.h"
#include "qp/core/result.h"
#include "qp/core/topology/layout.h"

namespace qp {

/// An edit of the request's layout, made before it is built (paper sections 2.4 and 2.5).
struct Edit {
  enum class Kind { kNone, kAdjust, kTransfer };
  Kind kind = Kind::kNone;
  /// kAdjust: the variable to move (a pattern parameter's name, or a decomposition layout's
  /// variable as explore.h names them).
  std::string variable;
  Direction direction = Direction::kIncrease;
  /// kTransfer: move one unit from `from` to `to`.
  std::string from, to;
};

/// What one patch request asks for.
struct PatchRequest {
  /// The edge counts as asked (an odd total is allowed with OddMode::kTriangle). Empty with a
  /// loop.
  std::vector<int> sides;
  /// A closed loop whose corners the corner search chooses (corners.h), instead of `sides` and
  /// boundary points; `context.boundary` then holds at most a ring, in loop order. A layout or
  /// an edit needs the corners fixed (pinned, without num_sides).
  std::optional<Loop> loop;
  /// An explicit layout (checked against the sides); none: the preference decides. With an odd
  /// loop it is a layout of the extended sides (an odd-loop answer's `layout`).
  std::optional<Layout> layout;
  /// The same as a client writes it (variables by name: resolve_layout); at most one of
  /// `layout` and `named_layout`.
  std::optional<NamedLayout> named_layout;
  /// Applied to the explicit layout before it is built; needs one.
  Edit edit;
  Context context;
  Prefer prefer = Prefer::kPaper;
  OddMode odd = OddMode::kError;
  bool positions = true;      ///< false leaves every vertex at the origin (topology only)
  bool alternatives = false;  ///< also rank every alternative layout
  bool controls = false;      ///< also say which variables can move
};

/// Singularities on a side of an answer (rank.h): how many, and whether the counts leave no
/// other way.
struct SideSingularities {
  int count = 0;
  /// Set when the ranking chose the layout (above six sides, prefer fewest_singularities):
  /// true when no layout it compared with no worse valences has fewer.
  std::optional<bool> forced;
};

/// The answer to a PatchRequest.
struct PatchSolution {
  Quadrangulation patch;
  /// Set when the mesh has a singularity on a side.
  std::optional<SideSingularities> side_singularities;
  /// With a loop: the corners chosen (patch boundary vertex p is loop vertex
  /// (corners[0] + p) mod L), the sides, the score and the other corner sets.
  std::optional<CornerChoice> corners;
  /// Every alternative, best first (choose_layout.h), when asked for.
  std::optional<std::vector<RankedLayout>> alternatives;
  /// When asked for: the controls of the pattern, or of the decomposition layout.
  std::optional<Controls> pattern_controls;
  std::optional<LayoutControls> layout_controls;
};

/// Solves one patch request. Errors: those of validate_sides (field "sides"), of
/// resolve_layout, check_choice and build_layout (fields "layout..."), kUnknownVariable (fields
/// "variable", "from", "to"),
/// kAdjustmentInfeasible, kTransferInfeasible, kInvalidField for an edit without a layout or
/// for both layout forms,
/// those of boundary_positions and continue_surface (fields "boundary..."), kNoPattern (never
/// for valid input), kDeadlineExceeded; with a loop, those of search_corners, and
/// kInvalidField (field "layout") for a layout or edit whose corners are not fixed.
Result<PatchSolution> solve(const PatchRequest& request);

/// The alternatives of `sides` alone, best first (route /v1/alternatives): the sides checked
/// once, then ranked_layouts with `context`. Errors: those of validate_sides (field "sides"),
/// kDeadlineExceeded.
Result<std::vector<RankedLayout>> rank_alternatives(const std::vector<int>& sides,
                                                    const Context& context);

}  // namespace qp
