#pragma once
// Result encodings: JSON body, Wavefront OBJ and an SVG picture.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "qp/core/choose/choose_layout.h"
#include "qp/core/corners/corners.h"
#include "qp/core/decompose/decompose.h"
#include "qp/core/explore/explore.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/topology/layout.h"

namespace qp::api {

/// `{"id", "key", "permutation", "variables": {name: value}, "irregular_vertices"}`.
nlohmann::ordered_json choice_json(int num_sides, const PatternChoice& choice);
/// The result body: sides, pattern, (decomposition, chords when decomposed,) mesh,
/// singularities, quality (when positions were placed).
nlohmann::ordered_json result_json(const Quadrangulation& q);
/// The JSON of result_json(q) with `extra_fields` appended, written straight into one string
/// (no JSON tree): the fields and their order of dump(result_json(q)), the numbers as
/// append_json_number writes them (the same values).
std::string result_json_text(const Quadrangulation& q,
                             const nlohmann::ordered_json* extra_fields = nullptr);
/// The "pattern" of a decomposed result: `{"id": null, "key": "decomposition",
/// "permutation": null, "variables": {}, "irregular_vertices", "layout"}` (a client that sends
/// it back as "pattern" gets the same mesh).
nlohmann::ordered_json decomposition_pattern_json(int irregular_count,
                                                  const nlohmann::ordered_json& layout);
/// A layout: `{"kind": "pattern", "id", "permutation", "variables"}` or `{"kind":
/// "decomposition", "chords": [{"from", "to", "edges"}], "parts": [{"id", "permutation",
/// "variables"}]}`, a chord end being `{"boundary": p}` or `{"chord", "at", "side":
/// "left"|"right"}`. `parts` gives the decomposition's parts (their side counts name the
/// variables).
nlohmann::ordered_json layout_json(int num_sides, const Layout& layout,
                                   const std::vector<SubPatch>& parts = {});
/// One alternatives entry of a ranked list: the pattern's (or decomposition's) fields, then
/// "layout", "max_valence", "valence_excess" and, where positions were placed to rank it,
/// "quality".
nlohmann::ordered_json ranked_alternative_json(int num_sides, const RankedLayout& r);
/// Controls of a decomposition layout: `{"variables": {name: {"value", "increase",
/// "decrease"}}, "transfers": [{"from", "to"}]}`.
nlohmann::ordered_json layout_controls_json(const LayoutControls& c);
/// `[{"sides", "corners", "pattern": choice_json}]`, one entry per sub-patch.
nlohmann::ordered_json decomposition_json(const std::vector<SubPatch>& parts);
/// `[{"from", "to", "edges"}]`: chord ends are boundary vertex ids (= mesh vertex ids).
nlohmann::ordered_json chords_json(const std::vector<Chord>& chords);
/// One alternatives entry for a decomposition: the pattern fields above plus "faces",
/// "vertices", "relaxed": false, "plain", "decomposition" and "chords".
nlohmann::ordered_json decomposition_alternative_json(const Decomposition& d);
/// `{"min_scaled_jacobian", "mean_scaled_jacobian", "poor_quads", "inverted_quads",
/// "forced_nonconvex_quads", "straight_corners", "max_valence", "poor_faces"}`.
nlohmann::ordered_json quality_json(const QualityReport& quality);
/// One alternatives entry.
nlohmann::ordered_json alternative_json(int num_sides, const Alternative& a);
/// `{"variables": {name: {"increase", "decrease"}}, "transfers": [{"from","to"}]}`.
nlohmann::ordered_json controls_json(int num_sides, const PatternChoice& choice, const Controls& c);

/// `{"irregular", "interior_irregular", "loop_irregular", "min_scaled_jacobian",
/// "mean_scaled_jacobian"}`, the two scaled Jacobians null when the candidate was ranked by its
/// topology only.
nlohmann::ordered_json corner_score_json(const CornerScore& score);
/// The loop block of a result: `{"corners", "sides", "score", "vertices", "alternatives":
/// [{"corners", "sides", "score"}]}`; `vertices` holds the mesh vertex of each loop point of
/// `mesh` (the chosen fill).
nlohmann::ordered_json corner_choice_json(const CornerChoice& choice, const QuadMesh& mesh);

/// Wavefront OBJ text (1-based indices, faces CCW).
std::string to_obj(const QuadMesh& mesh);
/// An SVG picture of the mesh (x, y of the positions): faces, edges, corners, and the
/// irregular vertices coloured by valence (3 blue, 5 yellow, others distinct).
std::string to_svg(const Quadrangulation& q);

/// Appends `v` as a JSON number: the shortest digits that read back as exactly `v`, the
/// closest to `v` of those (the digits of std::to_chars), laid out as nlohmann's dump lays out
/// numbers (fixed notation from 1e-4 to below 1e15, a ".0" on whole numbers, d.ddde+XX
/// otherwise); non-finite values as null.
void append_json_number(std::string& out, double v);
/// The most characters write_json_number writes (a sign, 17 digits and the layout's extras).
inline constexpr int kMaxJsonNumber = 32;
/// Writes `v` at `p` as append_json_number appends it; returns the end of the text.
char* write_json_number(char* p, double v);

/// Serialises with invalid UTF-8 replaced (never throws on user-supplied strings).
std::string dump(const nlohmann::ordered_json& j);

}  // namespace qp::api
