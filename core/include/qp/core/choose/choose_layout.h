#pragma once
// Choosing among layouts: every alternative ranked by rank.h (catalogue patterns and
// decompositions), and the quality search of `prefer: quality`. Which of them a request takes
// is decided in solve() (solve.h).

#include <optional>
#include <vector>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/decompose/decompose.h"
#include "qp/core/options.h"
#include "qp/core/quality/quality.h"
#include "qp/core/quality/rank.h"
#include "qp/core/result.h"
#include "qp/core/topology/layout.h"

namespace qp {

/// One ranked alternative.
struct RankedLayout {
  Layout layout;
  RankKey rank;
  std::optional<QualityReport> quality;  ///< when positions were placed to rank it
  int face_count = 0;
  int vertex_count = 0;
  bool relaxed = false;     ///< a pattern whose recipe had to drop its extra constraints to fit
  bool corner_fan = false;  ///< the fan of chords from corner 0 (corner_fan_decomposition)
  std::optional<Decomposition> decomposition;  ///< decomposed entries
};

struct RankOptions {
  /// Read: limits; boundary, geometry and threads of the positions that break ties (those the
  /// result will have); deadline.
  Context context;
  int measured = 5;  ///< positions placed for at most this many entries tied with the best
};

/// Every alternative, best first (rank.h). For N <= 6: the catalogue layouts of
/// list_alternatives (every feasible pattern and permutation with its recipe values, distinct
/// meshes), then the decompositions that rank strictly better by valences and singularities
/// on a side than the best of them; above six sides the decompositions of ranked_decompositions.
/// \pre sides valid (validate_sides). Errors: kDeadlineExceeded.
Result<std::vector<RankedLayout>> ranked_layouts(const std::vector<int>& sides,
                                                 const RankOptions& options = {});

/// `prefer: quality` for N <= 6: among the catalogue layouts with the fewest irregular
/// vertices (every pattern and permutation with that count; variable values from its recipe,
/// and from integer programs over the equations alone that keep every singular vertex, or at
/// least every valence-3 one, off the boundary, with the recipe's objective as tie-break), the
/// ones whose positions (context.geometry, on context.boundary, or on the default boundary when
/// that does not fit these sides) do not fold when any exist, then fewer singularities on a
/// side (rank.h), then those without straight corners, then the largest minimum scaled Jacobian of
/// those positions, then pattern id, permutation and search order. \pre sides valid. Errors: those
/// of boundary_positions; kNoPattern (never for valid N <= 6); kDeadlineExceeded.
Result<PatternChoice> quality_layout(const std::vector<int>& sides, const Context& context);

/// The valences of a pattern's irregular vertices, ascending (the same for every parameter
/// value: new vertices are regular and padding keeps valences).
const std::vector<int>& pattern_valences(const Pattern& pattern);

/// The rank key of a catalogue choice (its pattern's valences, its singularities on a side for
/// these values; order = id, permutation).
RankKey pattern_rank_key(int num_sides, const PatternChoice& choice);

/// Singularities on a side (rank.h) of `pattern` built with `values`, without building it
/// (the same for every permutation).
int pattern_side_singularities(const Pattern& pattern, const std::vector<long long>& values);

}  // namespace qp
