#pragma once
// Decomposition stage (beyond the paper, which stops at six sides): an N-gon is cut along
// internal chords into sub-patches of at most six sides, each sub-patch is filled by the
// catalogue, and the sub-meshes are welded along the chords into one conforming quad mesh.
//
// A chord runs between two points of the original boundary (a corner or a point inside a
// side) and carries its own edge count, chosen so that every sub-patch has an even total.
// The search is a dynamic programme over chains of chords (each sub-patch touches at most
// two chords; consecutive chords may share a corner, a fan), scored by a fast estimate; the best
// few chains and the plain corner-to-corner fan are then built and ranked by the irregular count
// recomputed from the merged mesh.

#include <compare>
#include <vector>

#include "qp/core/deadline.h"
#include "qp/core/result.h"
#include "qp/core/types.h"

namespace qp {

/// A chord between boundary points `from` and `to` (vertex ids of the merged mesh; boundary
/// vertex p is the p-th boundary vertex from corner 0, CCW) with `edges` edges.
struct Chord {
  int from = 0;
  int to = 0;
  int edges = 1;
  auto operator<=>(const Chord&) const = default;
};

/// One filled sub-patch of a decomposition.
struct SubPatch {
  std::vector<int> sides;                  ///< edge counts in the sub-patch's own CCW corner order
  PatternChoice choice;                    ///< catalogue pattern for `sides`
  int irregular_count = 0;                 ///< of the sub-patch on its own (catalogue count)
  std::vector<std::vector<int>> boundary;  ///< per side: merged-mesh vertex ids, corner to corner
};

/// A decomposed patch: its sub-patches, the chords and the merged connectivity.
struct Decomposition {
  std::vector<int> sides;
  std::vector<Chord> chords;
  std::vector<SubPatch> parts;
  Topology topology;        ///< merged, welded; singularities recomputed from connectivity
  int irregular_count = 0;  ///< topology.singularities.size()
  bool plain = false;       ///< the corner-to-corner fan from corner 0
};

/// How the search runs.
struct DecomposeOptions {
  int candidates = 6;  ///< chains built and ranked exactly per search run (besides the plain fan)
  /// The search stops with kDeadlineExceeded past this (default: never).
  Deadline deadline;
};

/// The plain decomposition: chords from corner 0 to corners 3, 5, 7, ... cut off 4-gons until
/// at most six sides remain; each chord's count is the side opposite it in its 4-gon (plus one
/// for parity). For N <= 6 there is no chord (one region). \pre sides valid (validate_sides).
Decomposition plain_decomposition(const std::vector<int>& sides);

/// Every decomposition the search built, best first: irregular count of the merged mesh,
/// then fewer faces, then more even quad areas. Holds the plain fan for N >= 7 (so the first
/// entry is never worse than it); distinct meshes only. For N <= 6 only chains (possibly
/// none, always none for N < 3). \pre sides valid.
std::vector<Decomposition> decomposition_candidates(const std::vector<int>& sides,
                                                    const DecomposeOptions& options = {});

/// The best decomposition. Errors: those of validate_sides; kUnsupportedSides for N < 3;
/// kNoPattern when the search finds none (never for N >= 7).
Result<Decomposition> decompose(const std::vector<int>& sides, const Limits& limits = {},
                                const DecomposeOptions& options = {});

/// Builds the merged mesh of an explicit set of non-crossing chords (the sub-patches are the
/// faces of the chord arrangement). Used by the search and by tests. \pre sides valid, chords
/// between distinct boundary vertices, non-crossing, every region of 2..6 sides with an even
/// total. Throws std::logic_error when the preconditions fail.
Decomposition build_decomposition(const std::vector<int>& sides, const std::vector<Chord>& chords);

}  // namespace qp
