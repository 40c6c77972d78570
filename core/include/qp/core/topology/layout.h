#pragma once
// Layouts a client can send back: a value that fixes every vertex and face of a filled patch.
// A layout is either one catalogue pattern {id, permutation, variables} or a decomposition:
// chords drawn inside the N-gon (between boundary points, or from a point of another chord:
// an interior T-junction; two chords leaving the same chord vertex on opposite sides cross
// there) and one catalogue choice per part (a face of the chord arrangement).
//
// Numbering, so that the same layout always rebuilds the same mesh:
//  - boundary vertex p is the p-th boundary vertex from corner 0, counter-clockwise;
//  - chord c's interior vertices follow, chord by chord, from its `from` end to its `to` end;
//  - parts are the faces of the arrangement, each started at its corner with the smallest
//    vertex id and listed by (that corner, the next corner counter-clockwise); a part's sides
//    run counter-clockwise from its start corner and its choice is read in that order;
//  - each part's own interior vertices follow, part by part, in the pattern's vertex order;
//    faces are listed part by part in the pattern's face order.

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "qp/core/result.h"
#include "qp/core/types.h"

namespace qp {

/// Where a chord ends: a boundary vertex, or an interior vertex of another chord.
struct ChordEnd {
  enum class Kind { kBoundary, kChord };
  Kind kind = Kind::kBoundary;
  int vertex = 0;    ///< kBoundary: the boundary vertex (0..sum(sides)-1)
  int chord = -1;    ///< kChord: the chord this one lands on
  int at = 0;        ///< kChord: that chord's vertex, 1..edges-1 counted from its `from` end
  bool left = true;  ///< kChord: this chord lies left of that one (walked from -> to)
  bool operator==(const ChordEnd&) const = default;

  static ChordEnd boundary(int vertex) { return ChordEnd{Kind::kBoundary, vertex, -1, 0, true}; }
  static ChordEnd on_chord(int chord, int at, bool left) {
    return ChordEnd{Kind::kChord, 0, chord, at, left};
  }
};

/// One chord of a decomposition layout, with `edges` edges.
struct LayoutChord {
  ChordEnd from;
  ChordEnd to;
  int edges = 1;
  bool operator==(const LayoutChord&) const = default;
};

/// The chords and, per part in the canonical order (see above), its catalogue choice.
struct DecompositionLayout {
  std::vector<LayoutChord> chords;
  std::vector<PatternChoice> parts;
  bool operator==(const DecompositionLayout&) const = default;
};

/// Everything needed to rebuild a filled patch exactly.
struct Layout {
  bool decomposed = false;
  PatternChoice pattern;              ///< when !decomposed
  DecompositionLayout decomposition;  ///< when decomposed
  bool operator==(const Layout&) const = default;
};

/// A chord as the merged mesh sees it: its end vertices (mesh vertex ids) and edge count.
struct Chord {
  int from = 0;
  int to = 0;
  int edges = 1;
  auto operator<=>(const Chord&) const = default;
};

/// One filled part of a decomposition.
struct SubPatch {
  std::vector<int> sides;                  ///< edge counts in the part's own CCW corner order
  PatternChoice choice;                    ///< catalogue pattern for `sides`
  int irregular_count = 0;                 ///< of the part on its own (catalogue count)
  std::vector<std::vector<int>> boundary;  ///< per side: merged-mesh vertex ids, corner to corner
};

/// A decomposed patch: its layout, the parts, the chords and the merged connectivity.
struct Decomposition {
  std::vector<int> sides;
  DecompositionLayout layout;
  std::vector<Chord> chords;  ///< parallel to layout.chords, ends as mesh vertex ids
  std::vector<SubPatch> parts;
  Topology topology;        ///< merged, welded; singularities recomputed from connectivity
  int irregular_count = 0;  ///< topology.singularities.size()
  bool corner_fan = false;  ///< the fan of chords from corner 0 (corner_fan_decomposition)
};

/// The structure of a decomposition layout before any part is filled: the arrangement's
/// parts in canonical order, each with its side counts and its corner vertex ids.
struct LayoutParts {
  struct Part {
    std::vector<int> sides;
    std::vector<std::vector<int>> boundary;  ///< per side: vertex ids, corner to corner
    std::vector<int> chord;     ///< per side: the chord it runs along, -1 on the boundary
    std::vector<char> forward;  ///< per side on a chord: walked from its `from` end to `to`
  };
  std::vector<Part> parts;
  int num_vertices = 0;  ///< boundary plus chord vertices
};

/// Picks a part's catalogue choice when the layout names none: given the part's sides and its
/// corner vertex ids (in the part's order). Used by the searches.
using PartChooser =
    std::function<PatternChoice(const std::vector<int>& sides, const std::vector<int>& corners)>;

/// Traces the arrangement of `chords` inside the N-gon. Errors (field "layout.chords..."):
/// kInvalidField for an end out of range, a chord ending on itself or on an end of the chord
/// it lands on, two chords leaving the same chord vertex on the same side, chords that share
/// a boundary vertex unless both run boundary to boundary to different points, edge counts
/// out of range (1..4 * limits.max_total, at most 256 chords), and chords that cross without
/// a shared vertex or attach inconsistently (the arrangement is not a planar subdivision of
/// the disk); kInfeasibleChoice for a part with fewer than 2 or more than 6 sides or an odd
/// total (no catalogue pattern fills it). \pre sides valid.
Result<LayoutParts> trace_layout(const std::vector<int>& sides,
                                 const std::vector<LayoutChord>& chords, const Limits& limits = {});

/// Builds the merged mesh of a decomposition layout. With `chooser`, `layout.parts` may be
/// empty and the chooser fills every part (the result's layout then holds its choices).
/// Errors: those of trace_layout; kInvalidField "layout.parts" when the number of choices
/// differs from the number of parts; check_choice's errors with fields renamed to
/// "layout.parts[i].id" etc.; kTooLarge when the mesh would exceed about (max_total/2)^2 quads.
/// \pre sides valid.
Result<Decomposition> build_layout(const std::vector<int>& sides, const DecompositionLayout& layout,
                                   const Limits& limits = {}, const PartChooser* chooser = nullptr);

/// A catalogue choice as a client writes it: its variables by name, in the order given.
/// resolve_layout turns it into a PatternChoice.
struct NamedChoice {
  int id = -1;
  int permutation = 0;
  std::vector<std::pair<std::string, long long>> variables;
};

/// A layout as a client writes it: one named catalogue choice, or chords and one named choice
/// per part (in the canonical part order).
struct NamedLayout {
  bool decomposed = false;
  NamedChoice pattern;              ///< when !decomposed
  std::vector<LayoutChord> chords;  ///< when decomposed
  std::vector<NamedChoice> parts;   ///< when decomposed
};

/// The layout `named` writes, its variables by position: the pattern of each choice is looked
/// up (for a decomposition, on the parts the traced chords cut) and its variables are read by
/// name. The choices' equations and the parts' shapes are left to check_choice and build_layout.
/// Errors (fields "layout..."; a part's "layout.parts[i]..."): kInvalidField for no pattern of
/// that id for the part's side count, a value out of 0..1e9, a missing variable or a number of
/// parts that differs from what the chords cut; kUnknownVariable for a name the pattern does not
/// have; those of trace_layout. \pre sides valid.
Result<Layout> resolve_layout(const std::vector<int>& sides, const NamedLayout& named,
                              const Limits& limits = {});

/// Checks a layout for these sides: a pattern layout with check_choice (fields "layout.id",
/// "layout.permutation", "layout.variables..."), a decomposition with build_layout.
std::optional<Error> check_layout(const std::vector<int>& sides, const Layout& layout,
                                  const Limits& limits = {});

/// Number of quads the pattern builds with these values (no mesh is built).
long long pattern_face_count(int num_sides, const PatternChoice& choice);

}  // namespace qp
