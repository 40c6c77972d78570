#pragma once
// The whole pipeline: validate -> select (or check an explicit choice) -> build topology ->
// place vertices.

#include <optional>
#include <vector>

#include "qp/core/catalogue.h"
#include "qp/core/deadline.h"
#include "qp/core/decompose.h"
#include "qp/core/place_vertices.h"
#include "qp/core/quality.h"
#include "qp/core/result.h"
#include "qp/core/selection_cache.h"
#include "qp/core/types.h"

namespace qp {

struct QuadrangulateOptions {
  Limits limits;
  BoundarySpec boundary;
  bool positions = true;  ///< false leaves every vertex at the origin (topology only)
  SelectionCache* selection_cache = nullptr;  ///< used by the default selection when set
  /// Threads the positions solve of a large patch may use (1: the calling thread only).
  int position_threads = 2;
  /// Work past this stops cooperatively with kDeadlineExceeded (default: never).
  Deadline deadline;
};

/// A filled patch: one catalogue pattern, or (pattern null, choice.id -1) a decomposition.
struct Quadrangulation {
  std::vector<int> sides;
  PatternChoice choice;
  const Pattern* pattern = nullptr;
  std::vector<SubPatch> decomposition;  ///< sub-patches when decomposed, else empty
  std::vector<Chord> chords;            ///< chords of the decomposition
  int irregular_count = 0;
  QuadMesh mesh;
  std::vector<Singularity> singularities;
  /// Quality of the positions (measure_quality); std::nullopt when positions were not placed.
  std::optional<QualityReport> quality;
};

/// Checks an explicit choice for the input. Errors: kInvalidField (unknown pattern id for N,
/// permutation out of 0..2N-1, wrong number of values; field "pattern.id" etc.),
/// kInfeasibleChoice (negative values, or the pattern's equations fail for these sides).
std::optional<Error> check_choice(const std::vector<int>& sides, const PatternChoice& choice);

/// Builds the mesh of an already valid choice (no checks beyond the boundary spec).
Result<Quadrangulation> realise(const std::vector<int>& sides, const PatternChoice& choice,
                                const QuadrangulateOptions& options = {});

/// Positions for a decomposition: the same Laplacian over the merged mesh.
/// Errors: those of boundary_positions.
Result<Quadrangulation> realise(const std::vector<int>& sides, const Decomposition& decomposition,
                                const QuadrangulateOptions& options = {});

/// Default selection then mesh; above six sides (no catalogue pattern) the best decomposition
/// (decompose.h). Errors: those of validate_sides and boundary_positions.
Result<Quadrangulation> quadrangulate(const std::vector<int>& sides,
                                      const QuadrangulateOptions& options = {});

/// Explicit choice then mesh. Errors: those of validate_sides, check_choice, boundary_positions.
Result<Quadrangulation> quadrangulate(const std::vector<int>& sides, const PatternChoice& choice,
                                      const QuadrangulateOptions& options = {});

}  // namespace qp
