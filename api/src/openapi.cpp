// The OpenAPI 3 document of the HTTP service. Kept next to the route table so that a change
// to one is a change to the other; tests/api checks that both list the same routes and
// tests/server that every path in it answers.
#include <nlohmann/json.hpp>

#include "qp/api/errors.h"
#include "qp/api/formats.h"
#include "qp/api/router.h"

namespace qp::api {
namespace {

using ojson = nlohmann::ordered_json;

ojson ref(const std::string& name) { return {{"$ref", "#/components/schemas/" + name}}; }

ojson json_content(const ojson& schema) { return {{"application/json", {{"schema", schema}}}}; }

ojson error_responses(std::initializer_list<int> statuses) {
  ojson out = ojson::object();
  for (int s : statuses) {
    std::string codes;
    for (auto* row = error_table_begin(); row != error_table_end(); ++row) {
      if (row->http_status == s) codes += (codes.empty() ? "" : ", ") + std::string(row->wire);
    }
    out[std::to_string(s)] = {{"description", "error: " + codes},
                              {"content", json_content(ref("Error"))}};
  }
  return out;
}

// Adds the error responses of these statuses to `responses`.
void add_errors(ojson& responses, std::initializer_list<int> statuses) {
  const ojson errors = error_responses(statuses);
  for (const auto& item : errors.items()) responses[item.key()] = item.value();
}

ojson result_responses() {
  ojson r = {{"200",
              {{"description", "the result (JSON, or OBJ / SVG with ?format)"},
               {"content",
                {{"application/json", {{"schema", ref("Result")}}},
                 {"text/plain", {{"schema", {{"type", "string"}}}}},
                 {"image/svg+xml", {{"schema", {{"type", "string"}}}}}}}}}};
  add_errors(r, {400, 413, 415, 422});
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
  return {{"summary", summary},
          {"parameters", format_parameter(result_route)},
          {"requestBody", {{"required", true}, {"content", json_content(ref(request_schema))}}},
          {"responses", std::move(responses)}};
}

ojson get_op(const std::string& summary, ojson content) {
  return {{"summary", summary},
          {"responses", {{"200", {{"description", "OK"}, {"content", std::move(content)}}}}}};
}

ojson schemas() {
  const ojson int_array = {{"type", "array"}, {"items", {{"type", "integer"}}}};
  const ojson point = {
      {"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 2}, {"maxItems", 3}};
  const ojson sides = {{"type", "array"},
                       {"items", {{"type", "integer"}, {"minimum", 1}}},
                       {"minItems", 2},
                       {"maxItems", 6},
                       {"example", {8, 6, 4, 10}}};
  ojson s = ojson::object();
  s["Error"] = {{"type", "object"},
                {"required", {"error"}},
                {"properties",
                 {{"error",
                   {{"type", "object"},
                    {"required", {"code", "message"}},
                    {"properties",
                     {{"code", {{"type", "string"}}},
                      {"message", {{"type", "string"}}},
                      {"field", {{"type", "string"}}}}}}}}}};
  const ojson variables = {{"type", "object"},
                           {"additionalProperties", {{"type", "integer"}, {"minimum", 0}}}};
  s["PatternChoice"] = {
      {"type", "object"},
      {"description",
       "a catalogue choice; in a decomposed result id and permutation are null, key is "
       "\"decomposition\" and layout holds the decomposition (sent back, it rebuilds it)"},
      {"required", {"id", "permutation", "variables"}},
      {"properties",
       {{"id", {{"type", "integer"}, {"nullable", true}}},
        {"key", {{"type", "string"}}},
        {"permutation", {{"type", "integer"}, {"minimum", 0}, {"nullable", true}}},
        {"variables", variables},
        {"irregular_vertices", {{"type", "integer"}}},
        {"layout", ref("Layout")}}}};
  s["ChordEnd"] = {
      {"type", "object"},
      {"description",
       "a boundary vertex {boundary: p} (p-th from corner 0, CCW), or vertex `at` (1..edges-1, "
       "from its from end) of another chord, this chord lying left or right of it"},
      {"properties",
       {{"boundary", {{"type", "integer"}, {"minimum", 0}}},
        {"chord", {{"type", "integer"}, {"minimum", 0}}},
        {"at", {{"type", "integer"}, {"minimum", 1}}},
        {"side", {{"type", "string"}, {"enum", {"left", "right"}}}}}}};
  s["Layout"] = {
      {"type", "object"},
      {"description",
       "everything that rebuilds a mesh exactly: a catalogue pattern {kind: pattern, id, "
       "permutation, variables}, or a decomposition {kind: decomposition, chords, parts} whose "
       "parts are the faces of the chord arrangement in canonical order (README, Layouts)"},
      {"properties",
       {{"kind", {{"type", "string"}, {"enum", {"pattern", "decomposition"}}}},
        {"id", {{"type", "integer"}}},
        {"permutation", {{"type", "integer"}, {"minimum", 0}}},
        {"variables", variables},
        {"chords",
         {{"type", "array"},
          {"maxItems", 256},
          {"items",
           {{"type", "object"},
            {"required", {"from", "to", "edges"}},
            {"properties",
             {{"from", ref("ChordEnd")},
              {"to", ref("ChordEnd")},
              {"edges", {{"type", "integer"}, {"minimum", 1}}}}}}}}},
        {"parts",
         {{"type", "array"},
          {"items",
           {{"type", "object"},
            {"required", {"id", "permutation", "variables"}},
            {"properties",
             {{"id", {{"type", "integer"}}},
              {"permutation", {{"type", "integer"}, {"minimum", 0}}},
              {"variables", variables}}}}}}}}}};
  const ojson prefer = {
      {"type", "string"},
      {"enum", {"paper", "fewest_singularities", "quality"}},
      {"default", "paper"},
      {"description",
       "N <= 6: paper (the paper's default), fewest_singularities (the best-ranked layout), "
       "quality (fewest irregular vertices, no straight corner if possible, best minimum "
       "scaled Jacobian); above six sides the best-ranked decomposition whatever the value"}};
  s["Alternative"] = {
      {"type", "object"},
      {"description",
       "one layout, best first by the ranking (largest valence, sum of |valence - 4|, "
       "irregular count, quality, fixed order); id null for a decomposition"},
      {"properties",
       {{"id", {{"type", "integer"}, {"nullable", true}}},
        {"key", {{"type", "string"}}},
        {"permutation", {{"type", "integer"}, {"nullable", true}}},
        {"variables", variables},
        {"irregular_vertices", {{"type", "integer"}}},
        {"faces", {{"type", "integer"}}},
        {"vertices", {{"type", "integer"}}},
        {"relaxed", {{"type", "boolean"}}},
        {"plain", {{"type", "boolean"}}},
        {"decomposition", {{"type", "array"}, {"items", {{"type", "object"}}}}},
        {"chords", {{"type", "array"}, {"items", {{"type", "object"}}}}},
        {"max_valence", {{"type", "integer"}}},
        {"valence_excess", {{"type", "integer"}}},
        {"quality",
         {{"type", "object"}, {"description", "present where positions were placed to rank it"}}},
        {"layout", ref("Layout")}}}};
  s["Boundary"] = {
      {"type", "object"},
      {"description",
       "exactly one of corners (N points) or points (every boundary vertex); optionally ring: "
       "one point per boundary vertex, in order from corner 0, the surface just outside the "
       "boundary, which the interior then continues with matching tangents"},
      {"properties",
       {{"corners", {{"type", "array"}, {"items", point}}},
        {"points", {{"type", "array"}, {"items", point}}},
        {"ring", {{"type", "array"}, {"items", point}}}}}};
  const ojson odd = {{"type", "string"},
                     {"enum", {"error", "triangle"}},
                     {"description",
                      "an odd edge total: error (odd_total, the default) or triangle (quads and "
                      "one triangle; pattern, alternatives and controls are then those of "
                      "extended_sides)"}};
  s["QuadrangulateRequest"] = {{"type", "object"},
                               {"required", {"sides"}},
                               {"additionalProperties", false},
                               {"properties",
                                {{"sides", sides},
                                 {"pattern", ref("PatternChoice")},
                                 {"layout", ref("Layout")},
                                 {"prefer", prefer},
                                 {"boundary", ref("Boundary")},
                                 {"alternatives", {{"type", "boolean"}}},
                                 {"controls", {{"type", "boolean"}}},
                                 {"odd", odd}}}};
  s["AlternativesRequest"] = {{"type", "object"},
                              {"required", {"sides"}},
                              {"additionalProperties", false},
                              {"properties", {{"sides", sides}}}};
  s["AdjustRequest"] = {{"type", "object"},
                        {"description", "pattern or layout is required"},
                        {"required", {"sides", "variable", "direction"}},
                        {"properties",
                         {{"sides", sides},
                          {"pattern", ref("PatternChoice")},
                          {"layout", ref("Layout")},
                          {"variable", {{"type", "string"}}},
                          {"direction", {{"type", "string"}, {"enum", {"increase", "decrease"}}}},
                          {"boundary", ref("Boundary")},
                          {"alternatives", {{"type", "boolean"}}},
                          {"controls", {{"type", "boolean"}}},
                          {"odd", odd}}}};
  s["TransferRequest"] = {{"type", "object"},
                          {"description", "pattern or layout is required"},
                          {"required", {"sides", "from", "to"}},
                          {"properties",
                           {{"sides", sides},
                            {"pattern", ref("PatternChoice")},
                            {"layout", ref("Layout")},
                            {"from", {{"type", "string"}}},
                            {"to", {{"type", "string"}}},
                            {"boundary", ref("Boundary")},
                            {"alternatives", {{"type", "boolean"}}},
                            {"controls", {{"type", "boolean"}}},
                            {"odd", odd}}}};
  s["BatchRequest"] = {
      {"type", "object"},
      {"required", {"requests"}},
      {"properties", {{"requests", {{"type", "array"}, {"items", ref("QuadrangulateRequest")}}}}}};
  s["Result"] = {
      {"type", "object"},
      {"required", {"sides", "pattern", "mesh", "singularities"}},
      {"properties",
       {{"sides", int_array},
        {"pattern", ref("PatternChoice")},
        {"decomposition",
         {{"type", "array"},
          {"description", "decomposed results: the parts {sides, corners, pattern}"},
          {"items", {{"type", "object"}}}}},
        {"chords",
         {{"type", "array"},
          {"description", "decomposed results: {from, to, edges}, ends as mesh vertex ids"},
          {"items", {{"type", "object"}}}}},
        {"layout", ref("Layout")},
        {"mesh",
         {{"type", "object"},
          {"properties",
           {{"vertices", {{"type", "array"}, {"items", point}}},
            {"faces",
             {{"type", "array"},
              {"description", "quads (4 ids), and the one triangle (3 ids) of an odd fill"},
              {"items", int_array}}},
            {"corners", int_array},
            {"sides", {{"type", "array"}, {"items", int_array}}}}}}},
        {"singularities",
         {{"type", "array"},
          {"items",
           {{"type", "object"},
            {"properties",
             {{"vertex", {{"type", "integer"}}}, {"valence", {{"type", "integer"}}}}}}}}},
        {"triangles",
         {{"description", "face ids of triangles (only with odd: triangle)"},
          {"type", "array"},
          {"items", {{"type", "integer"}}}}},
        {"extended_sides",
         {{"description", "with odd: triangle, the even sides the layout is for"},
          {"type", "array"},
          {"items", {{"type", "integer"}}}}},
        {"alternatives", {{"type", "array"}, {"items", ref("Alternative")}}},
        {"controls",
         {{"type", "object"},
          {"description",
           "{variables: {name: {increase, decrease}}, transfers: [{from, to}]}; for a "
           "decomposition the names are part<i>.<v>, chord<c>, chord<c>.from, chord<c>.to and "
           "each entry also has its value"}}}}}};
  s["AlternativesResponse"] = {
      {"type", "object"},
      {"properties",
       {{"sides", int_array},
        {"alternatives", {{"type", "array"}, {"items", ref("Alternative")}}}}}};
  s["BatchResponse"] = {
      {"type", "object"},
      {"properties",
       {{"results",
         {{"type", "array"},
          {"items", {{"oneOf", ojson::array({ref("Result"), ref("Error")})}}}}}}}};
  s["Patterns"] = {{"type", "object"},
                   {"properties",
                    {{"patterns",
                      {{"type", "array"},
                       {"items",
                        {{"type", "object"},
                         {"properties",
                          {{"key", {{"type", "string"}}},
                           {"sides", {{"type", "integer"}}},
                           {"id", {{"type", "integer"}}},
                           {"variables", {{"type", "array"}, {"items", {{"type", "string"}}}}},
                           {"columns", {{"type", "array"}, {"items", int_array}}},
                           {"constant", int_array},
                           {"irregular_vertices", {{"type", "integer"}}},
                           {"default_order", {{"type", "integer"}, {"nullable", true}}}}}}}}}}}};
  return s;
}

std::string build() {
  ojson paths = ojson::object();
  paths["/v1/quadrangulate"]["post"] =
      post_op("Fill a patch with quads", "QuadrangulateRequest", result_responses(), true);
  ojson alt_responses = {{"200",
                          {{"description", "every feasible layout"},
                           {"content", json_content(ref("AlternativesResponse"))}}}};
  add_errors(alt_responses, {400, 413, 415, 422});
  paths["/v1/alternatives"]["post"] =
      post_op("List the feasible layouts", "AlternativesRequest", alt_responses, false);
  paths["/v1/adjust"]["post"] =
      post_op("Increase or decrease one variable", "AdjustRequest", result_responses(), true);
  paths["/v1/transfer"]["post"] = post_op("Move a subdivision between two variables",
                                          "TransferRequest", result_responses(), true);
  ojson batch_responses = {{"200",
                            {{"description", "one result or error per request, in order"},
                             {"content", json_content(ref("BatchResponse"))}}}};
  add_errors(batch_responses, {400, 413, 415});
  paths["/v1/batch"]["post"] = post_op("Many quadrangulations, computed in parallel",
                                       "BatchRequest", batch_responses, false);
  paths["/v1/patterns"]["get"] = get_op("The pattern catalogue", json_content(ref("Patterns")));
  paths["/healthz"]["get"] = get_op(
      "Liveness",
      json_content({{"type", "object"}, {"properties", {{"status", {{"type", "string"}}}}}}));
  paths["/metrics"]["get"] =
      get_op("Prometheus metrics", {{"text/plain", {{"schema", {{"type", "string"}}}}}});
  paths["/openapi.json"]["get"] = get_op("This document", json_content({{"type", "object"}}));
  paths["/"]["get"] =
      get_op("The web editor (static files)", {{"text/html", {{"schema", {{"type", "string"}}}}}});
  ojson doc = {{"openapi", "3.0.3"},
               {"info",
                {{"title", "quadpatch"},
                 {"version", "1"},
                 {"description",
                  "Pattern-based quadrangulation of N-sided patches (Takayama, Panozzo, "
                  "Sorkine-Hornung 2014). Every error is {\"error\": {code, message, field?}}; "
                  "docs/errors.md lists the codes."}}},
               {"paths", paths},
               {"components", {{"schemas", schemas()}}}};
  return dump(doc);
}

}  // namespace

const std::string& openapi_document() {
  static const std::string doc = build();
  return doc;
}

}  // namespace qp::api
