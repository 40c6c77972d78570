#pragma once
// Decomposition stage (beyond the paper, which stops at six sides): an N-gon is cut along
// internal chords into parts of at most six sides, each part is filled by the catalogue, and
// the part meshes are welded along the chords into one conforming quad mesh (layout.h).
//
// Two searches fill the pool of candidates:
//  - the chord search with interior structure (chord_search.cpp): chords between points
//    inside sides and from points on earlier chords, counts from one integer program per
//    layout so that every part takes its minimal pattern; it reaches the index bound of
//    N - 4 valence-5 vertices on most inputs;
//  - the chain search (chain_search.cpp: chords between corners and side midpoints, fans
//    around corners, scored by a fast estimate) and the corner fan from corner 0; they run
//    when the chord search found nothing at the bound with every singularity off the sides,
//    and keep every valid N <= 16 input fillable.
// When the chord search's first templates reach the bound only with a singularity on a side,
// its further templates (other first splits) are tried before the chains, up to the first
// that keeps them off (not with a side of one edge: decompose.cpp says why).
// The pool is ranked by rank.h (valences, singularities on a side, then the quality of
// positions for the few best).

#include <compare>
#include <optional>
#include <vector>

#include "qp/core/options.h"
#include "qp/core/quality/quality.h"
#include "qp/core/quality/rank.h"
#include "qp/core/result.h"
#include "qp/core/topology/layout.h"
#include "qp/core/types.h"

namespace qp {

/// How the search runs.
struct DecomposeOptions {
  /// Read: limits; boundary, geometry and threads of the positions that break ties among the
  /// best (those the result will have); deadline (checked between templates, chains and
  /// position solves).
  Context context;
  int candidates = 6;  ///< chains built per run of the chain search (besides the corner fan)
  int measured = 5;    ///< positions placed for at most this many layouts tied with the best
  /// The chain search alone, in its own order (irregular count, faces, evenness of quad
  /// areas), without the chord search: for comparison benchmarks and tests.
  bool chain_search_only = false;
};

/// A candidate with its rank key (and its quality when positions were placed to rank it).
struct RankedDecomposition {
  Decomposition decomposition;
  RankKey rank;
  std::optional<QualityReport> quality;
};

/// The corner fan: chords from corner 0 to corners 3, 5, 7, ... cut off 4-gons until
/// at most six sides remain; each chord's count is the side opposite it in its 4-gon (plus one
/// for parity). For N <= 6 there is no chord (one region). \pre sides valid (validate_sides).
Decomposition corner_fan_decomposition(const std::vector<int>& sides);

/// Every decomposition found, best first by rank.h; distinct meshes only. For N >= 7 it holds
/// the corner fan or the chains, so it is never empty. For N <= 6 only cut patches (possibly
/// none, always none for N < 3). \pre sides valid (validate_sides). Errors: kDeadlineExceeded
/// ("decomposition search").
Result<std::vector<RankedDecomposition>> ranked_decompositions(
    const std::vector<int>& sides, const DecomposeOptions& options = {});

/// The decompositions of ranked_decompositions without their keys (empty on an error), with
/// the size limits lifted. \pre sides valid but for the limits.
std::vector<Decomposition> decomposition_candidates(const std::vector<int>& sides,
                                                    const DecomposeOptions& options = {});

/// The best decomposition. \pre sides valid. Errors: kUnsupportedSides for N < 3; kNoPattern
/// when the search finds none (never for N >= 7); kDeadlineExceeded.
Result<Decomposition> decompose(const std::vector<int>& sides,
                                const DecomposeOptions& options = {});

/// Builds the merged mesh of an explicit set of non-crossing boundary-to-boundary chords (the
/// parts are the faces of the chord arrangement, each filled by its paper default or a
/// lower-count pattern that fits). Used by the chain search and by tests. \pre sides valid,
/// chords between distinct boundary vertices, non-crossing, every region of 2..6 sides with
/// an even total. Throws std::logic_error when the preconditions fail.
Decomposition build_decomposition(const std::vector<int>& sides, const std::vector<Chord>& chords);

}  // namespace qp
