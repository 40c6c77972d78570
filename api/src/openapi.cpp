// The OpenAPI 3 document of the HTTP service. Kept next to the route table so that a change
// to one is a change to the other; tests/api checks that both list the same routes,
// tests/server that every path in it answers, and tests/integration validates every answer
// of its run (and the requests it sends) against these schemas with a JSON Schema validator.
// Every object schema is closed (additionalProperties false): a field the code adds without
// documenting it here fails that validation.
#include <nlohmann/json.hpp>

#include "qp/api/errors.h"
#include "qp/api/formats.h"
#include "qp/api/router.h"
#include "qp/core/network/network.h"

namespace qp::api {
namespace {

using ojson = nlohmann::ordered_json;

ojson schema_ref(const std::string& name) { return {{"$ref", "#/components/schemas/" + name}}; }

ojson json_content(const ojson& schema) { return {{"application/json", {{"schema", schema}}}}; }

// A closed object: these properties, these required, nothing else.
ojson object(ojson properties, std::vector<std::string> required = {},
             const std::string& description = {}) {
  ojson o = {{"type", "object"}};
  if (!description.empty()) o["description"] = description;
  if (!required.empty()) o["required"] = required;
  o["additionalProperties"] = false;
  o["properties"] = std::move(properties);
  return o;
}

ojson array_of(ojson items) { return {{"type", "array"}, {"items", std::move(items)}}; }
const ojson kInteger = {{"type", "integer"}};
const ojson kString = {{"type", "string"}};
const ojson kBoolean = {{"type", "boolean"}};
const ojson kNumber = {{"type", "number"}};

// The wire codes answered with this HTTP status.
std::vector<std::string> codes_of(int status) {
  std::vector<std::string> codes;
  for (auto* row = error_table_begin(); row != error_table_end(); ++row) {
    if (row->http_status == status) codes.emplace_back(row->wire);
  }
  return codes;
}

// The error body; `codes` empty = any code of the table.
ojson error_schema(std::vector<std::string> codes) {
  if (codes.empty()) {
    for (auto* row = error_table_begin(); row != error_table_end(); ++row)
      codes.emplace_back(row->wire);
  }
  ojson code = {{"type", "string"}, {"enum", codes}};
  return object({{"error", object({{"code", code}, {"message", kString}, {"field", kString}},
                                  {"code", "message"})}},
                {"error"});
}

std::string error_schema_name(int status) { return "Error" + std::to_string(status); }

ojson error_response(int status) {
  std::string codes;
  for (const auto& c : codes_of(status)) codes += (codes.empty() ? "" : ", ") + c;
  ojson r = {{"description", "error: " + codes},
             {"content", json_content(schema_ref(error_schema_name(status)))}};
  if (status == 503) {
    r["headers"]["Retry-After"] = {
        {"description", "seconds after which a retry may find the service freer"},
        {"required", true},
        {"schema", {{"type", "integer"}, {"minimum", 1}}}};
  }
  return r;
}

constexpr int kErrorStatuses[] = {400, 404, 405, 413, 415, 422, 500, 503};

// Adds the error responses of these statuses to `responses`.
void add_errors(ojson& responses, std::initializer_list<int> statuses) {
  for (int s : statuses) responses[std::to_string(s)] = error_response(s);
}

// What every compute (POST /v1/*) route may answer besides its result.
void add_compute_errors(ojson& responses) { add_errors(responses, {400, 413, 415, 500, 503}); }

ojson result_responses() {
  ojson r = {{"200",
              {{"description", "the result (JSON, or OBJ / SVG with ?format)"},
               {"content",
                {{"application/json", {{"schema", schema_ref("Result")}}},
                 {"text/plain", {{"schema", kString}}},
                 {"image/svg+xml", {{"schema", kString}}}}}}}};
  add_compute_errors(r);
  add_errors(r, {422});
  return r;
}

ojson format_parameter(bool result_route) {
  ojson values = result_route ? ojson::array({"json", "obj", "svg"}) : ojson::array({"json"});
  return ojson::array({{{"name", "format"},
                        {"in", "query"},
                        {"required", false},
                        {"schema", {{"type", "string"}, {"enum", values}, {"default", "json"}}}}});
}

ojson post_op(const std::string& summary, const std::string& request_schema, ojson responses,
              bool result_route) {
  return {
      {"summary", summary},
      {"parameters", format_parameter(result_route)},
      {"requestBody", {{"required", true}, {"content", json_content(schema_ref(request_schema))}}},
      {"responses", std::move(responses)}};
}

ojson get_op(const std::string& summary, ojson content, bool format_query = false) {
  ojson op = {{"summary", summary}};
  if (format_query) op["parameters"] = format_parameter(false);
  op["responses"] = {{"200", {{"description", "OK"}, {"content", std::move(content)}}}};
  if (format_query) add_errors(op["responses"], {400});
  return op;
}

// Schema fragments that several schemas share.
struct Fields {
  ojson int_array, point, point3, sides, variables, nullable_integer, deadline_ms, nullable_number,
      odd, prefer, geometry, ends;
};

Fields common_fields(const ApiConfig& config) {
  Fields f;
  f.int_array = array_of(kInteger);
  f.point = {{"type", "array"}, {"items", kNumber}, {"minItems", 2}, {"maxItems", 3}};
  f.point3 = {{"type", "array"}, {"items", kNumber}, {"minItems", 3}, {"maxItems", 3}};
  f.sides = {{"type", "array"},
             {"description", "edges per side; GET /v1/limits gives the caps"},
             {"items", {{"type", "integer"}, {"minimum", 1}}},
             {"minItems", config.limits.min_sides},
             {"maxItems", config.limits.max_sides},
             {"example", {8, 6, 4, 10}}};
  f.variables = {{"type", "object"},
                 {"additionalProperties", {{"type", "integer"}, {"minimum", 0}}}};
  f.nullable_integer = {{"type", "integer"}, {"nullable", true}};
  f.deadline_ms = {
      {"type", "integer"},
      {"minimum", 1},
      {"description",
       "milliseconds from the request's arrival within which it must be answered, else 503 "
       "deadline_exceeded; may only shorten the server's deadline (GET /v1/limits)"}};
  f.nullable_number = {{"type", "number"}, {"nullable", true}};
  f.odd = {{"type", "string"},
           {"enum", {"error", "triangle"}},
           {"description",
            "an odd edge total: error (odd_total, the default) or triangle (quads and "
            "one triangle; pattern, alternatives and controls are then those of "
            "extended_sides)"}};
  f.prefer = {
      {"type", "string"},
      {"enum", {"paper", "fewest_singularities", "quality"}},
      {"default", "paper"},
      {"description",
       "N <= 6: paper (the paper's default), fewest_singularities (the best-ranked layout), "
       "quality (fewest irregular vertices, no straight corner if possible, best minimum "
       "scaled Jacobian); above six sides the best-ranked decomposition whatever the value"}};
  f.geometry = {
      {"type", "string"},
      {"enum", {"smooth", "laplacian"}},
      {"default", "smooth"},
      {"description",
       "how positions are computed: smooth (the default: a default boundary with equal edges "
       "where the counts allow, then fold-free positions on any simple boundary the topology "
       "admits, with fewer slivers than the Laplacian) or laplacian (the paper's Eq. 1-2 "
       "positions on the regular N-gon, exactly)"}};
  f.ends = {{"type", "array"},
            {"items", {{"type", "integer"}, {"minimum", 0}}},
            {"minItems", 2},
            {"maxItems", 2}};
  return f;
}

// A chord's end in a layout.
ojson chord_end_schema() {
  return object(
      {{"boundary", {{"type", "integer"}, {"minimum", 0}}},
       {"chord", {{"type", "integer"}, {"minimum", 0}}},
       {"at", {{"type", "integer"}, {"minimum", 1}}},
       {"side", {{"type", "string"}, {"enum", {"left", "right"}}}}},
      {},
      "a boundary vertex {boundary: p} (p-th from corner 0, CCW), or vertex `at` (1..edges-1, "
      "from its from end) of another chord {chord, at, side}, this chord lying left or right of "
      "it");
}

// A layout: a catalogue pattern or a decomposition, enough to rebuild a mesh exactly.
ojson layout_schema(const Fields& f) {
  const ojson part_choice = object({{"id", {{"type", "integer"}, {"minimum", 0}}},
                                    {"permutation", {{"type", "integer"}, {"minimum", 0}}},
                                    {"variables", f.variables}},
                                   {"id", "permutation", "variables"});
  ojson chords = array_of(object({{"from", schema_ref("ChordEnd")},
                                  {"to", schema_ref("ChordEnd")},
                                  {"edges", {{"type", "integer"}, {"minimum", 1}}}},
                                 {"from", "to", "edges"}));
  chords["maxItems"] = 256;
  return object(
      {{"kind", {{"type", "string"}, {"enum", {"pattern", "decomposition"}}}},
       {"id", {{"type", "integer"}, {"minimum", 0}}},
       {"permutation", {{"type", "integer"}, {"minimum", 0}}},
       {"variables", f.variables},
       {"chords", chords},
       {"parts", array_of(part_choice)}},
      {"kind"},
      "everything that rebuilds a mesh exactly: a catalogue pattern {kind: pattern, id, "
      "permutation, variables}, or a decomposition {kind: decomposition, chords, parts} whose "
      "parts are the faces of the chord arrangement in canonical order (docs/layouts.md)");
}

// The pattern a request asks for.
ojson pattern_choice_schema(const Fields& f) {
  return object(
      {{"id", {{"type", "integer"}, {"minimum", 0}, {"nullable", true}}},
       {"key", kString},
       {"permutation", {{"type", "integer"}, {"minimum", 0}, {"nullable", true}}},
       {"variables", f.variables},
       {"irregular_vertices", kInteger},
       {"layout", schema_ref("Layout")}},
      {"id", "permutation", "variables"},
      "a catalogue pattern, its permutation (0..2N-1) and every variable (the pattern of a "
      "result can be sent back as it is; a decomposed result's pattern, id and permutation "
      "null, rebuilds its decomposition from its layout)");
}

// The boundary of a request: exactly one of corners, points or loop, and ring optionally.
ojson boundary_schema(const Fields& f) {
  ojson boundary = object(
      {{"corners", array_of(f.point)},
       {"points", array_of(f.point)},
       {"loop", array_of(f.point)},
       {"ring", array_of(f.point)}},
      {},
      "exactly one of corners (N points), points (every boundary vertex, from corner 0) or loop "
      "(a closed polyline, 2D or 3D, without sides: the server chooses the corners, so N and "
      "the sides; see corners and num_sides, and the answer's loop); optionally ring: one point "
      "per boundary vertex (per loop point, in loop order, with loop), the surface just outside "
      "the boundary, which the interior then continues with matching tangents");
  boundary["oneOf"] = ojson::array(
      {{{"required", {"corners"}},
        {"not", {{"anyOf", {{{"required", {"points"}}}, {{"required", {"loop"}}}}}}}},
       {{"required", {"points"}},
        {"not", {{"anyOf", {{{"required", {"corners"}}}, {{"required", {"loop"}}}}}}}},
       {{"required", {"loop"}},
        {"not", {{"anyOf", {{{"required", {"corners"}}}, {{"required", {"points"}}}}}}}}});
  return boundary;
}

// Layouts (requests and answers), the pattern choice and the boundary of a request.
void add_layout_schemas(ojson& s, const Fields& f) {
  s["ChordEnd"] = chord_end_schema();
  s["Layout"] = layout_schema(f);
  s["PatternChoice"] = pattern_choice_schema(f);
  s["Boundary"] = boundary_schema(f);
}

// The properties of a result route's request: the route's own (`own`, in front), then the
// fields every result route takes (ResultParams).
ojson result_request(ojson own, const Fields& f) {
  const ojson loop_corners = {
      {"type", "array"},
      {"items", {{"type", "integer"}, {"minimum", 0}}},
      {"description",
       "with boundary.loop: loop indices that must be corners; without num_sides exactly these "
       "(an answer's loop.corners or an alternative's corners sent back gives that fill)"}};
  const ojson num_sides = {
      {"oneOf", ojson::array({{{"type", "integer"}, {"minimum", 2}},
                              {{"type", "array"},
                               {"items", {{"type", "integer"}, {"minimum", 2}}},
                               {"minItems", 1}}})},
      {"description",
       "with boundary.loop: the allowed numbers of sides (default: any, or with corners their "
       "count)"}};
  for (auto& [name, schema] : std::initializer_list<std::pair<const char*, ojson>>{
           {"pattern", schema_ref("PatternChoice")},
           {"layout", schema_ref("Layout")},
           {"boundary", schema_ref("Boundary")},
           {"geometry", f.geometry},
           {"alternatives", kBoolean},
           {"controls", kBoolean},
           {"odd", f.odd},
           {"corners", loop_corners},
           {"num_sides", num_sides},
           {"deadline_ms", f.deadline_ms}}) {
    own[name] = schema;
  }
  return own;
}

// The request bodies of the result routes, the alternatives and the batch.
void add_request_schemas(ojson& s, const Fields& f, const ApiConfig& config) {
  // sides, or boundary.loop (whose corners the server chooses) instead.
  const ojson sides_or_loop =
      ojson::array({{{"required", {"sides"}}},
                    {{"required", {"boundary"}},
                     {"properties", {{"boundary", {{"required", {"loop"}}}}}},
                     {"not", {{"required", {"sides"}}}}}});
  s["QuadrangulateRequest"] = object(result_request({{"sides", f.sides}, {"prefer", f.prefer}}, f),
                                     {}, "sides, or boundary.loop without sides");
  s["QuadrangulateRequest"]["oneOf"] = sides_or_loop;
  s["AlternativesRequest"] =
      object({{"sides", f.sides}, {"deadline_ms", f.deadline_ms}}, {"sides"});
  s["AdjustRequest"] = object(
      result_request({{"sides", f.sides},
                      {"variable", kString},
                      {"direction", {{"type", "string"}, {"enum", {"increase", "decrease"}}}}},
                     f),
      {"variable", "direction"},
      "pattern or layout is required; sides, or boundary.loop with its corners fixed");
  s["AdjustRequest"]["oneOf"] = sides_or_loop;
  s["TransferRequest"] = object(
      result_request({{"sides", f.sides}, {"from", kString}, {"to", kString}}, f), {"from", "to"},
      "pattern or layout is required; sides, or boundary.loop with its corners fixed");
  s["TransferRequest"]["oneOf"] = sides_or_loop;
  ojson requests = array_of(schema_ref("QuadrangulateRequest"));
  requests["maxItems"] = config.max_batch;
  s["BatchRequest"] =
      object({{"requests", requests}, {"deadline_ms", f.deadline_ms}}, {"requests"});
}

// A non-negative count and what it counts.
ojson count_field(const char* what) {
  return ojson{{"type", "integer"}, {"minimum", 0}, {"description", what}};
}

// How good the positions are.
ojson quality_schema(const Fields& f) {
  ojson min_sj = f.nullable_number;
  min_sj["description"] = "smallest corner value over all quads (1: squares)";
  ojson mean_sj = f.nullable_number;
  mean_sj["description"] = "mean over the quads of their quality";
  ojson poor_faces = array_of(kInteger);
  poor_faces["description"] = "face ids of the poor quads, ascending";
  ojson inverted_faces = array_of(kInteger);
  inverted_faces["description"] = "face ids of the inverted quads (folds), ascending";
  ojson forced_faces = array_of(kInteger);
  forced_faces["description"] = "face ids of the forced non-convex quads, ascending";
  return object(
      {{"min_scaled_jacobian", min_sj},
       {"mean_scaled_jacobian", mean_sj},
       {"poor_quads", count_field("quads with quality below 0.2")},
       {"free_poor_quads",
        count_field(
            "poor quads with a corner below 0.2 that the positions control, i.e. not a corner "
            "whose three vertices are all on the boundary (a straight corner, or a patch "
            "corner held by one quad), whose angle the boundary alone sets")},
       {"inverted_quads",
        count_field(
            "folds: quads with non-positive area against the patch normal, or with a negative "
            "corner the boundary does not force")},
       {"forced_nonconvex_quads",
        count_field(
            "quads that are non-convex only because they alone hold a boundary vertex whose "
            "interior angle exceeds 180 degrees (seen along the quad's normal); unavoidable "
            "with this topology, not a fold")},
       {"straight_corners",
        count_field(
            "boundary vertices inside a side that lie in one quad only: that quad has a 180 "
            "degree corner (a valence-3 vertex on the side)")},
       {"max_valence",
        {{"type", "integer"},
         {"description",
          "largest vertex valence, paper convention (+1 on a side, +2 at a corner)"}}},
       {"triangles", count_field("triangles (the one of an odd fill; not measured)")},
       {"poor_faces", poor_faces},
       {"inverted_faces", inverted_faces},
       {"forced_nonconvex_faces", forced_faces}},
      {"min_scaled_jacobian", "mean_scaled_jacobian", "poor_quads", "free_poor_quads",
       "inverted_quads", "forced_nonconvex_quads", "straight_corners", "max_valence", "triangles",
       "poor_faces", "inverted_faces", "forced_nonconvex_faces"},
      "how good the positions are (present whenever positions are placed). A quad corner's "
      "scaled Jacobian is sin of its angle, signed: cross(e1, e2) . n / (|e1| |e2|), e1 and e2 "
      "the two edges leaving it, n the quad's own unit Newell normal oriented with the patch; a "
      "quad's quality is its smallest corner value");
}

// The pattern of a result, and the parts and chords of a decomposition.
void add_pattern_schemas(ojson& s, const Fields& f) {
  s["ChosenPattern"] = object({{"id", kInteger},
                               {"key", kString},
                               {"permutation", kInteger},
                               {"variables", f.variables},
                               {"irregular_vertices", kInteger}},
                              {"id", "key", "permutation", "variables", "irregular_vertices"});
  s["ResultPattern"] = object(
      {{"id", f.nullable_integer},
       {"key", kString},
       {"permutation", f.nullable_integer},
       {"variables", f.variables},
       {"irregular_vertices", kInteger},
       {"layout", schema_ref("Layout")}},
      {"id", "key", "permutation", "variables", "irregular_vertices"},
      "the pattern used; for a decomposition {id: null, key: \"decomposition\", permutation: "
      "null, variables: {}, layout} and the result carries decomposition and chords");
  s["SubPatch"] = object(
      {{"sides", f.int_array}, {"corners", f.int_array}, {"pattern", schema_ref("ChosenPattern")}},
      {"sides", "corners", "pattern"});
  s["Chord"] =
      object({{"from", kInteger}, {"to", kInteger}, {"edges", kInteger}}, {"from", "to", "edges"});
}

// The mesh, its singularities and how good its positions are.
void add_mesh_schemas(ojson& s, const Fields& f) {
  s["Mesh"] = object(
      {{"vertices", array_of(f.point3)},
       {"faces",
        {{"type", "array"},
         {"description", "quads (4 ids), and the one triangle (3 ids) of an odd fill"},
         {"items", {{"type", "array"}, {"items", kInteger}, {"minItems", 3}, {"maxItems", 4}}}}},
       {"corners", f.int_array},
       {"sides", array_of(f.int_array)}},
      {"vertices", "faces", "corners", "sides"});
  s["Singularity"] = object({{"vertex", kInteger}, {"valence", kInteger}}, {"vertex", "valence"});
  s["Quality"] = quality_schema(f);
}

// One layout of the ranking.
ojson alternative_schema(const Fields& f) {
  return object({{"id", f.nullable_integer},
                 {"key", kString},
                 {"permutation", f.nullable_integer},
                 {"variables", f.variables},
                 {"irregular_vertices", kInteger},
                 {"faces", kInteger},
                 {"vertices", kInteger},
                 {"relaxed", kBoolean},
                 {"plain", kBoolean},
                 {"decomposition", array_of(schema_ref("SubPatch"))},
                 {"chords", array_of(schema_ref("Chord"))},
                 {"max_valence", kInteger},
                 {"valence_excess", kInteger},
                 {"quality", schema_ref("Quality")},
                 {"layout", schema_ref("Layout")}},
                {"id", "key", "permutation", "variables", "irregular_vertices", "faces", "vertices",
                 "relaxed", "max_valence", "valence_excess", "layout"},
                "one layout, best first by the ranking (largest valence, sum of |valence - 4|, "
                "irregular count, quality, fixed order): a pattern layout, or (key decomposition, "
                "id null) a decomposition with its parts and chords; quality where positions were "
                "placed to rank it");
}

// The corner sets compared for a loop, and the one chosen.
void add_corner_schemas(ojson& s, const Fields& f) {
  ojson score_number = f.nullable_number;
  score_number["description"] = "null when the candidate was ranked by its topology only";
  s["CornerScore"] = object(
      {{"irregular",
        count_field("interior_irregular + loop_irregular: irregular as the hole sees them")},
       {"interior_irregular", count_field("new interior vertices of valence other than 4")},
       {"loop_irregular",
        count_field(
            "loop vertices whose new faces split the hole's angle badly (no face, or |angle / "
            "faces - 90 degrees| > 45, in the loop's best-fit plane)")},
       {"min_scaled_jacobian", score_number},
       {"mean_scaled_jacobian", score_number}},
      {"irregular", "interior_irregular", "loop_irregular", "min_scaled_jacobian",
       "mean_scaled_jacobian"},
      "how good a corner set's fill is: fewer irregular first, then the smallest scaled Jacobian "
      "over the quad corners the fill sets (within 0.05 of the best counts as equal), then "
      "fewer interior irregular, then the mean (docs/corners.md)");
  const ojson corner_set = object(
      {{"corners", f.int_array}, {"sides", f.int_array}, {"score", schema_ref("CornerScore")}},
      {"corners", "sides", "score"});
  s["CornerSet"] = corner_set;
  ojson loop_answer = corner_set;
  loop_answer["description"] =
      "the corners the server chose (loop indices, ascending; the mesh's corner 0 is loop point "
      "corners[0]), the sides between them, the score, the mesh vertex of every loop point, "
      "and the other corner sets compared, best first (each corners sendable back as corners)";
  loop_answer["required"] = {"corners", "sides", "score", "vertices", "alternatives"};
  loop_answer["properties"]["vertices"] = f.int_array;
  loop_answer["properties"]["alternatives"] = array_of(schema_ref("CornerSet"));
  s["LoopCorners"] = loop_answer;
}

// What may change in a result, for adjust and transfer.
ojson controls_schema() {
  return object(
      {{"variables",
        {{"type", "object"},
         {"additionalProperties",
          object({{"value", kInteger}, {"increase", kBoolean}, {"decrease", kBoolean}},
                 {"increase", "decrease"})}}},
       {"transfers", array_of(object({{"from", kString}, {"to", kString}}, {"from", "to"}))}},
      {"variables", "transfers"},
      "what may change: for a pattern its variables, for a decomposition the names part<i>.<v>, "
      "chord<c>, chord<c>.from, chord<c>.to, each with its value");
}

// The answer of a result route.
ojson result_schema(const Fields& f) {
  return object({{"sides", f.int_array},
                 {"pattern", schema_ref("ResultPattern")},
                 {"decomposition", array_of(schema_ref("SubPatch"))},
                 {"chords", array_of(schema_ref("Chord"))},
                 {"layout", schema_ref("Layout")},
                 {"mesh", schema_ref("Mesh")},
                 {"singularities", array_of(schema_ref("Singularity"))},
                 {"triangles",
                  {{"type", "array"},
                   {"description", "face ids of triangles (only with odd: triangle)"},
                   {"items", kInteger}}},
                 {"extended_sides",
                  {{"type", "array"},
                   {"description", "with odd: triangle, the even sides the layout is for"},
                   {"items", kInteger}}},
                 {"quality", schema_ref("Quality")},
                 {"side_singularities",
                  object({{"count", count_field("singular vertices inside a side (not corners)")},
                          {"forced",
                           {{"type", "boolean"},
                            {"description",
                             "when the ranking chose the layout (above six sides, prefer "
                             "fewest_singularities): true when no layout it compared with "
                             "no worse valences has fewer, i.e. the counts leave no other "
                             "way the search found"}}}},
                         {"count"},
                         "present when a singularity lies on a side of the patch (a "
                         "boundary vertex that is no corner, with other than two quads)")},
                 {"loop", schema_ref("LoopCorners")},
                 {"alternatives", array_of(schema_ref("Alternative"))},
                 {"controls", schema_ref("Controls")}},
                {"sides", "pattern", "mesh", "singularities"});
}

// A result and its parts.
void add_result_schemas(ojson& s, const Fields& f) {
  add_pattern_schemas(s, f);
  add_mesh_schemas(s, f);
  s["Alternative"] = alternative_schema(f);
  add_corner_schemas(s, f);
  s["Controls"] = controls_schema();
  s["Result"] = result_schema(f);
}

// A network's request.
void add_network_request_schemas(ojson& s, const Fields& f, const ApiConfig& config) {
  const ojson curve_count =
      object({{"ends", f.ends},
              {"curve", {{"type", "integer"}, {"minimum", 0}}},
              {"count", {{"type", "integer"}, {"minimum", 1}}},
              {"target", kNumber},
              {"patches", f.int_array},
              {"first_vertex", kInteger}},
             {"count"},
             "a curve's count, the curve named by its ends (or, where two curves share ends, by "
             "curve: its index in the answer's counts); an entry of an answer's counts may be sent "
             "back as it is");
  s["CurveCount"] = curve_count;
  ojson patch_entry = {
      {"oneOf",
       ojson::array(
           {{{"type", "array"}, {"items", {{"type", "integer"}, {"minimum", 0}}}},
            object({{"corners", array_of({{"type", "integer"}, {"minimum", 0}})},
                    {"curves", array_of({{"type", "integer"}, {"minimum", -1}})}},
                   {"corners"},
                   "corners, and per side the index in curves of its curve (-1: by its ends): "
                   "needed where two curves share both ends")})},
      {"description", "a patch: its corners (vertex indices) in order"}};
  ojson patches = array_of(patch_entry);
  patches["minItems"] = 1;
  patches["maxItems"] = config.max_patches;
  s["NetworkRequest"] = object(
      {{"vertices", array_of(f.point)},
       {"patches", patches},
       {"curves",
        array_of(object({{"ends", f.ends}, {"points", array_of(f.point)}}, {"ends"},
                        "a curve that is not straight: its polyline's points between its ends"))},
       {"edge_length",
        {{"type", "number"},
         {"description",
          "target length of a mesh edge (> 0): a curve's target count is its length "
          "divided by this"}}},
       {"fixed", array_of(schema_ref("CurveCount"))},
       {"previous", array_of(schema_ref("CurveCount"))},
       {"regularity",
        {{"type", "number"},
         {"minimum", 0},
         {"maximum", 1000},
         {"default", kDefaultRegularity},
         {"description",
          "weight of the regularity term (docs/network.md) against one edge of "
          "deviation; 0: the exact minimum of the deviation alone"}}},
       {"geometry", f.geometry},
       {"prefer", f.prefer},
       {"deadline_ms", f.deadline_ms},
       {"fill", {{"type", "boolean"}, {"default", true}, {"description", "false: counts only"}}}},
      {"vertices", "patches", "edge_length"});
}

// One curve's count in a network's answer.
ojson network_count_schema(const Fields& f) {
  return object({{"ends", f.ends},
                 {"count", kInteger},
                 {"target", kNumber},
                 {"patches", f.int_array},
                 {"first_vertex", kInteger}},
                {"ends", "count", "target", "patches", "first_vertex"},
                "one per curve: explicit curves first, then by first use; its interior "
                "mesh vertices are first_vertex .. first_vertex + count - 2, from "
                "ends[0]");
}

// How the counts' regularity term was solved.
ojson network_regularity_schema() {
  return object({{"weight", kNumber},
                 {"irregularity", kNumber},
                 {"start_irregularity", kNumber},
                 {"lower_bound", kNumber},
                 {"gap", kNumber},
                 {"time_limit_ms", kInteger},
                 {"stopped", kBoolean}},
                {"weight", "irregularity", "start_irregularity", "lower_bound", "gap",
                 "time_limit_ms", "stopped"});
}

// The one welded mesh of a network.
ojson network_mesh_schema(const Fields& f) {
  return object(
      {{"vertices", array_of(f.point3)},
       {"faces",
        array_of({{"type", "array"}, {"items", kInteger}, {"minItems", 4}, {"maxItems", 4}})}},
      {"vertices", "faces"},
      "one welded mesh: vertex i < len(request vertices) is network vertex i, then "
      "each curve's interior vertices, then each patch's own");
}

// One patch of a network's answer: its layout, its faces in the mesh and their quality.
ojson network_patch_schema(const Fields& f) {
  ojson patch_quality = object({{"min_scaled_jacobian", f.nullable_number},
                                {"mean_scaled_jacobian", f.nullable_number},
                                {"poor_quads", kInteger},
                                {"inverted_quads", kInteger},
                                {"max_valence", kInteger}},
                               {"min_scaled_jacobian", "mean_scaled_jacobian", "poor_quads",
                                "inverted_quads", "max_valence"});
  return object({{"sides", f.int_array},
                 {"layout", schema_ref("Layout")},
                 {"irregular_vertices", kInteger},
                 {"faces",
                  {{"type", "array"},
                   {"items", kInteger},
                   {"minItems", 2},
                   {"maxItems", 2},
                   {"description", "[first face, number of faces]"}}},
                 {"quality", patch_quality}},
                {"sides", "layout", "irregular_vertices", "faces"});
}

// The quality of a network's whole mesh.
ojson network_quality_schema(const Fields& f) {
  return object({{"min_scaled_jacobian", f.nullable_number},
                 {"mean_scaled_jacobian", f.nullable_number},
                 {"poor_quads", kInteger},
                 {"inverted_quads", kInteger},
                 {"irregular_vertices", kInteger},
                 {"max_valence", kInteger},
                 {"valences", f.int_array}},
                {"min_scaled_jacobian", "mean_scaled_jacobian", "poor_quads", "inverted_quads",
                 "irregular_vertices", "max_valence", "valences"},
                "the whole mesh; valences count vertices other than network vertices by "
                "valence (on a border curve: edges + 1), so 4 is regular everywhere");
}

// A network's answer.
void add_network_response_schemas(ojson& s, const Fields& f) {
  s["NetworkResponse"] =
      object({{"counts", array_of(network_count_schema(f))},
              {"deviation", kNumber},
              {"optimal", kBoolean},
              {"changed",
               {{"type", "integer"}, {"description", "curves whose count differs from previous"}}},
              {"regularity", network_regularity_schema()},
              {"mesh", network_mesh_schema(f)},
              {"patches", array_of(network_patch_schema(f))},
              {"quality", network_quality_schema(f)}},
             {"counts", "deviation", "optimal"});
}

// The other answers: alternatives, batch, patterns, limits, health.
void add_service_schemas(ojson& s, const Fields& f, const ApiConfig& config,
                         const RouteLimits& limits) {
  s["AlternativesResponse"] =
      object({{"sides", f.int_array}, {"alternatives", array_of(schema_ref("Alternative"))}},
             {"sides", "alternatives"});
  s["BatchResponse"] =
      object({{"results",
               array_of({{"oneOf", ojson::array({schema_ref("Result"), schema_ref("Error")})}})}},
             {"results"});
  s["Patterns"] =
      object({{"patterns", array_of(object({{"key", kString},
                                            {"sides", kInteger},
                                            {"id", kInteger},
                                            {"variables", array_of(kString)},
                                            {"columns", array_of(f.int_array)},
                                            {"constant", f.int_array},
                                            {"irregular_vertices", kInteger},
                                            {"default_order", f.nullable_integer}},
                                           {"key", "sides", "id", "variables", "columns",
                                            "constant", "irregular_vertices", "default_order"}))}},
             {"patterns"});
  s["Limits"] =
      object({{"max_sides", {{"type", "integer"}, {"example", config.limits.max_sides}}},
              {"max_total", {{"type", "integer"}, {"example", config.limits.max_total}}},
              {"max_batch", {{"type", "integer"}, {"example", config.max_batch}}},
              {"max_patches", {{"type", "integer"}, {"example", config.max_patches}}},
              {"max_quads", {{"type", "integer"}, {"example", config.max_quads}}},
              {"batch_budget", {{"type", "number"}, {"example", limits.batch_budget}}},
              {"max_body_bytes", {{"type", "integer"}, {"example", limits.max_body_bytes}}},
              {"max_network_body_bytes",
               {{"type", "integer"}, {"example", limits.max_network_body_bytes}}},
              {"deadline_seconds", {{"type", "number"}, {"example", limits.deadline_seconds}}}},
             {"max_sides", "max_total", "max_batch", "max_patches", "max_quads", "batch_budget",
              "max_body_bytes", "max_network_body_bytes", "deadline_seconds"},
             "the limits of this server: most sides, largest edge total (else too_large), most "
             "entries of a batch and its budget in largest requests, most patches and quads of a "
             "network, largest body in bytes (payload_too_large; a /v1/network body has its own "
             "limit), and the deadline of a request (deadline_exceeded)");
  s["Health"] =
      object({{"status", {{"type", "string"}, {"enum", {"ok"}}}}, {"limits", schema_ref("Limits")}},
             {"status", "limits"});
}

ojson schemas(const ApiConfig& config, const RouteLimits& limits) {
  const Fields f = common_fields(config);
  ojson s = ojson::object();
  s["Error"] = error_schema({});
  for (int status : kErrorStatuses) s[error_schema_name(status)] = error_schema(codes_of(status));

  add_layout_schemas(s, f);
  add_request_schemas(s, f, config);
  add_result_schemas(s, f);
  add_network_request_schemas(s, f, config);
  add_network_response_schemas(s, f);
  add_service_schemas(s, f, config, limits);
  return s;
}

// The compute routes (POST /v1/*).
void add_compute_paths(ojson& paths) {
  paths["/v1/quadrangulate"]["post"] =
      post_op("Fill a patch with quads", "QuadrangulateRequest", result_responses(), true);
  ojson alt_responses = {{"200",
                          {{"description", "every feasible layout"},
                           {"content", json_content(schema_ref("AlternativesResponse"))}}}};
  add_compute_errors(alt_responses);
  add_errors(alt_responses, {422});
  paths["/v1/alternatives"]["post"] =
      post_op("List the feasible layouts", "AlternativesRequest", alt_responses, false);
  paths["/v1/adjust"]["post"] =
      post_op("Increase or decrease one variable", "AdjustRequest", result_responses(), true);
  paths["/v1/transfer"]["post"] = post_op("Move a subdivision between two variables",
                                          "TransferRequest", result_responses(), true);
  ojson batch_responses = {{"200",
                            {{"description", "one result or error per request, in order"},
                             {"content", json_content(schema_ref("BatchResponse"))}}}};
  add_compute_errors(batch_responses);
  paths["/v1/batch"]["post"] = post_op("Many quadrangulations, computed in parallel",
                                       "BatchRequest", batch_responses, false);
  ojson network_responses = {
      {"200",
       {{"description", "the counts and the welded mesh (JSON, or OBJ with ?format=obj)"},
        {"content",
         {{"application/json", {{"schema", schema_ref("NetworkResponse")}}},
          {"text/plain", {{"schema", kString}}}}}}}};
  add_compute_errors(network_responses);
  add_errors(network_responses, {422});
  ojson network_op = post_op("Fill a patch network with one conforming quad mesh", "NetworkRequest",
                             network_responses, false);
  network_op["parameters"][0]["schema"]["enum"] = {"json", "obj"};
  paths["/v1/network"]["post"] = network_op;
}

// The read routes (GET): catalogue, limits, health, metrics, this document, the web editor.
void add_read_paths(ojson& paths) {
  paths["/v1/patterns"]["get"] =
      get_op("The pattern catalogue", json_content(schema_ref("Patterns")), true);
  paths["/v1/limits"]["get"] =
      get_op("The limits of this server", json_content(schema_ref("Limits")), true);
  paths["/healthz"]["get"] =
      get_op("Liveness, and the limits of this server", json_content(schema_ref("Health")));
  paths["/metrics"]["get"] = get_op("Prometheus metrics", {{"text/plain", {{"schema", kString}}}});
  paths["/openapi.json"]["get"] = get_op("This document", json_content({{"type", "object"}}));
  paths["/"]["get"] =
      get_op("The web editor (static files)", {{"text/html", {{"schema", kString}}}});
}

std::string build(const ApiConfig& config, const RouteLimits& limits) {
  ojson paths = ojson::object();
  add_compute_paths(paths);
  add_read_paths(paths);
  ojson doc = {{"openapi", "3.0.3"},
               {"info",
                {{"title", "quadpatch"},
                 {"version", "1"},
                 {"description",
                  "Pattern-based quadrangulation of N-sided patches (Takayama, Panozzo, "
                  "Sorkine-Hornung 2014). Every error is {\"error\": {code, message, field?}}; "
                  "docs/errors.md lists the codes. Any path answers 404 not_found when it has "
                  "no route or file, and 405 method_not_allowed for a method it does not take "
                  "(schemas Error404, Error405)."}}},
               {"paths", paths},
               {"components", {{"schemas", schemas(config, limits)}}}};
  return dump(doc);
}

}  // namespace

std::string openapi_document(const ApiConfig& config, const RouteLimits& limits) {
  return build(config, limits);
}

const std::string& openapi_document() {
  static const std::string doc = build(ApiConfig{}, RouteLimits{});
  return doc;
}

}  // namespace qp::api
