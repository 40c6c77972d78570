#pragma once
// Choosing among layouts: every alternative ranked by rank.h (catalogue patterns and
// decompositions), and the layout a preference (QuadrangulateOptions::prefer) picks.

#include <optional>
#include <vector>

#include "qp/core/deadline.h"
#include "qp/core/decompose/decompose.h"
#include "qp/core/fill/quadrangulate.h"
#include "qp/core/geometry/place_vertices.h"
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
  bool relaxed = false;  ///< a pattern whose recipe had to drop its extra constraints to fit
  bool plain = false;    ///< the plain corner-to-corner fan
  std::optional<Decomposition> decomposition;  ///< decomposed entries
};

struct RankOptions {
  Limits limits;
  BoundarySpec boundary;  ///< where positions go when quality breaks a tie
  int measured = 5;       ///< positions placed for at most this many entries tied with the best
  int position_threads = 1;
  Geometry geometry = Geometry::kSmooth;  ///< the positions measured layouts are ranked by
  Deadline deadline;
};

/// The ranking options of a quadrangulation's: its limits, boundary, geometry and deadline, one
/// position thread.
RankOptions rank_options(const QuadrangulateOptions& options);

/// Every alternative, best first (rank.h). For N <= 6: the catalogue layouts of
/// list_alternatives (every feasible pattern and permutation with its recipe values, distinct
/// meshes), then the decompositions that rank strictly better by valences and singularities on
/// a side than the best of them; above six sides the decompositions of ranked_decompositions.
/// Errors: those of validate_sides; kDeadlineExceeded.
Result<std::vector<RankedLayout>> ranked_layouts(const std::vector<int>& sides,
                                                 const RankOptions& options = {});

/// The layout the options' preference picks: for N <= 6, kPaper = select_default,
/// kFewestSingularities = the first of ranked_layouts, kQuality = quality_layout; above six
/// sides the best-ranked decomposition whatever the preference. Errors: those of
/// validate_sides and of the searches; kNoPattern (never for valid input).
Result<Layout> preferred_layout(const std::vector<int>& sides, const QuadrangulateOptions& options);

/// `prefer: quality` for N <= 6: among the catalogue layouts with the fewest irregular
/// vertices (every pattern and permutation with that count; variable values from its recipe,
/// and from integer programs over the equations alone that keep every singular vertex, or at
/// least every valence-3 one, off the boundary, with the recipe's objective as tie-break), the
/// ones whose positions (options.geometry, on `options.boundary`) do not fold when any exist,
/// then fewer singularities on a side (rank.h), then those without straight corners, then the
/// largest minimum scaled Jacobian of those
/// positions, then pattern id, permutation and search order.
/// Errors: those of validate_sides and boundary_positions; kDeadlineExceeded.
Result<PatternChoice> quality_layout(const std::vector<int>& sides,
                                     const QuadrangulateOptions& options);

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
