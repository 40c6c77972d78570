#pragma once
// Fill stage: a layout that solve() has checked becomes a mesh with positions (build the
// topology, place the boundary and the interior, continue a surface ring, merge an odd loop's
// added vertex, measure the quality). Nothing here checks the layout against the sides; solve()
// (solve.h) is the entry that checks.

#include <optional>
#include <vector>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/geometry/odd_loops.h"
#include "qp/core/options.h"
#include "qp/core/quality/quality.h"
#include "qp/core/result.h"
#include "qp/core/topology/layout.h"
#include "qp/core/types.h"

namespace qp {

/// Options of the fill stage.
struct FillOptions {
  /// Read: boundary (and its ring), geometry, threads and deadline of the positions solve.
  Context context;
  bool positions = true;  ///< false leaves every vertex at the origin (topology only)
  /// Set for an odd loop: `sides` and the layout are then those of odd_fill->extended,
  /// context.boundary is given for odd_fill->sides, and the answer is merged back to
  /// odd_fill->sides (merge_added_vertex).
  std::optional<OddFill> odd_fill{};
};

/// A filled patch: one catalogue pattern, or (pattern null, choice.id -1) a decomposition.
struct Quadrangulation {
  std::vector<int> sides;
  PatternChoice choice;
  const Pattern* pattern = nullptr;
  std::vector<SubPatch> decomposition;  ///< sub-patches when decomposed, else empty
  std::vector<Chord> chords;            ///< chords of the decomposition
  Layout layout;                        ///< what rebuilds exactly this mesh (fill_patch)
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

/// The mesh of a catalogue choice. \pre check_choice(sides, choice) passed.
/// Errors: those of boundary_positions, continue_surface and check_ring (boundary.ring).
Result<Quadrangulation> fill_patch(const std::vector<int>& sides, const PatternChoice& choice,
                                   const FillOptions& options = {});

/// The mesh of a built decomposition (positions over the merged mesh). Errors: as above.
Result<Quadrangulation> fill_patch(const std::vector<int>& sides,
                                   const Decomposition& decomposition,
                                   const FillOptions& options = {});

/// The mesh of a layout (a decomposition is built first). \pre check_layout(sides, layout)
/// passed. Errors: those of build_layout and as above.
Result<Quadrangulation> fill_patch(const std::vector<int>& sides, const Layout& layout,
                                   const FillOptions& options = {});

}  // namespace qp
