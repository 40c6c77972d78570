#pragma once
// The whole pipeline: validate -> select (or check an explicit choice) -> build topology ->
// place vertices.

#include <optional>
#include <vector>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/deadline.h"
#include "qp/core/decompose/decompose.h"
#include "qp/core/geometry/odd_loops.h"
#include "qp/core/geometry/place_vertices.h"
#include "qp/core/options.h"
#include "qp/core/quality/quality.h"
#include "qp/core/result.h"
#include "qp/core/select/selection_cache.h"
#include "qp/core/topology/layout.h"
#include "qp/core/types.h"

namespace qp {

struct QuadrangulateOptions {
  Limits limits;
  BoundarySpec boundary;
  bool positions = true;  ///< false leaves every vertex at the origin (topology only)
  SelectionCache* selection_cache = nullptr;  ///< used by the default selection when set
  /// Threads the positions solve of a large patch may use (1: the calling thread only).
  int position_threads = 2;
  /// How positions are computed (place_vertices.h); kLaplacian is the paper's.
  Geometry geometry = Geometry::kSmooth;
  /// Above six sides every preference takes the best-ranked decomposition (rank.h).
  Prefer prefer = Prefer::kPaper;
  /// Work past this stops cooperatively with kDeadlineExceeded (default: never); checked by the
  /// decomposition search, the preference searches and the positions optimiser too.
  Deadline deadline;
  /// An odd edge total: kOddTotal, or quads and one triangle (used by quadrangulate()).
  OddMode odd = OddMode::kError;
  /// Set when realise() builds an odd loop: its `sides` and choice are then those of
  /// odd_fill->extended, `boundary` is given for odd_fill->sides, and the answer is merged
  /// back to odd_fill->sides (merge_added_vertex). quadrangulate() sets it itself.
  std::optional<OddFill> odd_fill;
};

/// A filled patch: one catalogue pattern, or (pattern null, choice.id -1) a decomposition.
struct Quadrangulation {
  std::vector<int> sides;
  PatternChoice choice;
  const Pattern* pattern = nullptr;
  std::vector<SubPatch> decomposition;  ///< sub-patches when decomposed, else empty
  std::vector<Chord> chords;            ///< chords of the decomposition
  Layout layout;                        ///< what rebuilds exactly this mesh (realise)
  int irregular_count = 0;
  QuadMesh mesh;
  std::vector<Singularity> singularities;
  /// Face ids of triangles (only an odd-loop fill has one; see OddMode::kTriangle).
  std::vector<int> triangles;
  /// An odd-loop fill: the sides its layout (choice, decomposition) was computed for; empty
  /// otherwise.
  std::vector<int> extended_sides;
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

/// Builds the mesh of a layout checked by check_layout (pattern or decomposition).
/// Errors: those of build_layout and boundary_positions.
Result<Quadrangulation> realise(const std::vector<int>& sides, const Layout& layout,
                                const QuadrangulateOptions& options = {});

/// Default selection then mesh: for N <= 6 by `options.prefer` (the paper's default unless
/// asked otherwise); above six sides (no catalogue pattern) the best-ranked decomposition
/// (decompose.h). With options.odd == OddMode::kTriangle an odd total is filled as
/// plan_odd_fill(sides) says (selection for the extended sides, one triangle in the answer).
/// Errors: those of validate_sides, boundary_positions and continue_surface (boundary.ring);
/// kDeadlineExceeded.
Result<Quadrangulation> quadrangulate(const std::vector<int>& sides,
                                      const QuadrangulateOptions& options = {});

/// Explicit layout then mesh (the same vertices and faces every time; with OddMode::kTriangle
/// and an odd total, the layout is for the extended sides). Errors: those of validate_sides,
/// check_layout (fields "layout...") and boundary_positions.
Result<Quadrangulation> quadrangulate(const std::vector<int>& sides, const Layout& layout,
                                      const QuadrangulateOptions& options = {});

/// Explicit choice then mesh (with OddMode::kTriangle and an odd total, `choice` is for the
/// extended sides). Errors: those of validate_sides, check_choice, boundary_positions and
/// continue_surface.
Result<Quadrangulation> quadrangulate(const std::vector<int>& sides, const PatternChoice& choice,
                                      const QuadrangulateOptions& options = {});

}  // namespace qp
