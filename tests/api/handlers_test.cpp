// The API layer without sockets: every endpoint, every error code, and hostile bodies.
#include "qp/api/handlers.h"

#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>

#include "qp/api/errors.h"
#include "qp/core/catalogue/catalogue.h"

namespace {

using nlohmann::json;
using qp::api::ApiConfig;
using qp::api::Format;
using qp::api::Response;

const ApiConfig kConfig{};

// A choice that is valid for (8, 6, 4, 10): the default selection's.
const char* kChoice = R"({"id":1,"permutation":3,"variables":{"p0":1,"p1":2,"p2":2,"p3":3,"x":3}})";

std::string with_choice(const std::string& fields) {
  return std::string(R"({"sides":[8,6,4,10],"pattern":)") + kChoice + "," + fields + "}";
}

json body_of(const Response& r) {
  json j = json::parse(r.body, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.body;
  return j;
}

// Asserts an error response: status from the table, and the documented body shape.
void expect_error(const Response& r, const std::string& code, const std::string& field = {}) {
  const json j = body_of(r);
  ASSERT_TRUE(j.contains("error")) << r.body;
  EXPECT_EQ(j["error"]["code"], code) << r.body;
  EXPECT_TRUE(j["error"]["message"].is_string() &&
              !j["error"]["message"].get<std::string>().empty());
  auto parsed = qp::api::error_from_name(code);
  ASSERT_TRUE(parsed.has_value());
  EXPECT_EQ(r.status, qp::api::error_info(*parsed).http_status) << r.body;
  if (!field.empty()) {
    EXPECT_EQ(j["error"].value("field", ""), field) << r.body;
  }
  EXPECT_EQ(r.content_type, "application/json");
}

// A request whose transport deadline passed before it was handled (e.g. while queued).
qp::api::RequestContext expired_context() {
  qp::api::RequestContext context;
  context.deadline = qp::Deadline(qp::Deadline::Clock::now() - std::chrono::seconds(1));
  return context;
}

void expect_mesh_fits(const json& result, const std::vector<int>& sides) {
  ASSERT_TRUE(result.contains("mesh")) << result.dump();
  const auto& mesh = result["mesh"];
  ASSERT_EQ(mesh["sides"].size(), sides.size());
  for (size_t i = 0; i < sides.size(); ++i) {
    EXPECT_EQ(mesh["sides"][i].size(), static_cast<size_t>(sides[i] + 1)) << "side " << i;
  }
  const auto nv = mesh["vertices"].size();
  ASSERT_GT(mesh["faces"].size(), 0u);
  for (const auto& f : mesh["faces"]) {
    ASSERT_EQ(f.size(), 4u);
    for (const auto& v : f) EXPECT_LT(v.get<size_t>(), nv);
  }
  EXPECT_EQ(result["singularities"].size(), result["pattern"]["irregular_vertices"].get<size_t>());
}

TEST(Quadrangulate, answers_the_result_body) {
  Response r = qp::api::handle_quadrangulate(R"({"sides":[8,6,4,10]})", kConfig);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.content_type, "application/json");
  const json j = body_of(r);
  EXPECT_EQ(j["sides"], json({8, 6, 4, 10}));
  EXPECT_EQ(j["pattern"]["key"], "4_1");
  expect_mesh_fits(j, {8, 6, 4, 10});
  EXPECT_FALSE(j.contains("alternatives"));
  EXPECT_FALSE(j.contains("controls"));
}

// A body that is only {"sides": [...]} is read without a JSON tree: its answer (result or
// error) is the one the same request gets through the tree, here by a default field added.
TEST(Quadrangulate, a_plain_sides_body_answers_as_through_the_tree) {
  for (const std::string sides :
       {"[8,6,4,10]", " [ 3 , 5 ,2, 4 ] ", "[1,1,1,1,1,1,2]", "[2,2,2]", "[3,5,2,5]", "[1]",
        "[0,4,4,4]", "[-3,5,2,4]", "[999999999,1,1,1]", "[1000000000,1,1,1]", "[03,5,2,4]",
        "[-0,4,4,4]", "[]", "[3.0,5,2,4]", "[1e1,2,3,4]", "[3,5,2,4,]", "[3 5]"}) {
    for (const std::string& space : {std::string(), std::string("\r\n\t ")}) {
      const std::string plain = space + "{ \"sides\" :" + sides + "}" + space;
      const std::string tree = "{\"sides\":" + sides + ",\"prefer\":\"paper\"}";
      const Response a = qp::api::handle_quadrangulate(plain, kConfig);
      const Response b = qp::api::handle_quadrangulate(tree, kConfig);
      EXPECT_EQ(a.status, b.status) << plain;
      EXPECT_EQ(a.body, b.body) << plain;
    }
  }
  // Not a plain body: trailing text, another field, another key.
  EXPECT_EQ(qp::api::handle_quadrangulate(R"({"sides":[3,5,2,4]} x)", kConfig).status, 400);
  EXPECT_EQ(qp::api::handle_quadrangulate(R"({"sides":[3,5,2,4]})", kConfig).body,
            qp::api::handle_quadrangulate(R"({"sides":[3,5,2,4],"odd":"error"})", kConfig).body);
  EXPECT_EQ(qp::api::handle_quadrangulate(R"({"side":[3,5,2,4]})", kConfig).status, 400);
}

TEST(Quadrangulate, adds_alternatives_and_controls_on_request) {
  Response r = qp::api::handle_quadrangulate(
      R"({"sides":[8,6,4,10],"alternatives":true,"controls":true})", kConfig);
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = body_of(r);
  ASSERT_TRUE(j["alternatives"].is_array());
  EXPECT_GE(j["alternatives"].size(), 1u);
  ASSERT_TRUE(j["controls"]["variables"].is_object());
  EXPECT_EQ(j["controls"]["variables"].size(), j["pattern"]["variables"].size());
}

TEST(Quadrangulate, uses_an_explicit_pattern_and_boundary) {
  Response r = qp::api::handle_quadrangulate(
      with_choice(R"("boundary":{"corners":[[0,0,0],[2,0,0],[2,1,0],[0,1,0]]})"), kConfig);
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = body_of(r);
  EXPECT_EQ(j["pattern"]["variables"], json::parse(kChoice)["variables"]);
  expect_mesh_fits(j, {8, 6, 4, 10});
  const auto& corner0 = j["mesh"]["vertices"][j["mesh"]["corners"][0].get<size_t>()];
  EXPECT_NEAR(corner0[0].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(corner0[1].get<double>(), 0.0, 1e-9);
}

TEST(Quadrangulate, renders_obj_and_svg) {
  Response obj = qp::api::handle_quadrangulate(R"({"sides":[3,5,2,4]})", kConfig, Format::kObj);
  ASSERT_EQ(obj.status, 200);
  EXPECT_EQ(obj.content_type.rfind("text/plain", 0), 0u);
  const json j = body_of(qp::api::handle_quadrangulate(R"({"sides":[3,5,2,4]})", kConfig));
  size_t v = 0, f = 0;
  for (size_t pos = 0; pos < obj.body.size();) {
    const size_t end = obj.body.find('\n', pos);
    const std::string line = obj.body.substr(pos, end - pos);
    if (line.rfind("v ", 0) == 0) ++v;
    if (line.rfind("f ", 0) == 0) ++f;
    pos = end == std::string::npos ? obj.body.size() : end + 1;
  }
  EXPECT_EQ(v, j["mesh"]["vertices"].size());
  EXPECT_EQ(f, j["mesh"]["faces"].size());

  Response svg = qp::api::handle_quadrangulate(R"({"sides":[3,5,2,4]})", kConfig, Format::kSvg);
  ASSERT_EQ(svg.status, 200);
  EXPECT_EQ(svg.content_type, "image/svg+xml");
  EXPECT_NE(svg.body.find("<svg"), std::string::npos);
  // One marker per singularity, valence 3 and 5 in distinct colours.
  EXPECT_NE(svg.body.find("data-valence=\"3\""), std::string::npos);
  EXPECT_NE(svg.body.find("data-valence=\"5\""), std::string::npos);
}

TEST(Alternatives, lists_feasible_layouts) {
  Response r = qp::api::handle_alternatives(R"({"sides":[3,5,2,4]})", kConfig);
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = body_of(r);
  EXPECT_EQ(j["sides"], json({3, 5, 2, 4}));
  ASSERT_GE(j["alternatives"].size(), 1u);
  for (const auto& a : j["alternatives"]) {
    // Each alternative, sent back as a choice, must be accepted.
    json req = {
        {"sides", {3, 5, 2, 4}},
        {"pattern",
         {{"id", a["id"]}, {"permutation", a["permutation"]}, {"variables", a["variables"]}}}};
    EXPECT_EQ(qp::api::handle_quadrangulate(req.dump(), kConfig).status, 200) << a.dump();
  }
}

TEST(Adjust, increases_one_variable) {
  Response r =
      qp::api::handle_adjust(with_choice(R"("variable":"p0","direction":"increase")"), kConfig);
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = body_of(r);
  EXPECT_EQ(j["pattern"]["variables"]["p0"], 2);
  expect_mesh_fits(j, {8, 6, 4, 10});
}

TEST(Adjust, decreases_and_renders_obj) {
  Response r = qp::api::handle_adjust(with_choice(R"("variable":"p1","direction":"decrease")"),
                                      kConfig, Format::kObj);
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_NE(r.body.find("\nf "), std::string::npos);
}

TEST(Transfer, moves_one_unit) {
  Response r = qp::api::handle_transfer(with_choice(R"("from":"p0","to":"p2")"), kConfig);
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = body_of(r);
  EXPECT_EQ(j["pattern"]["variables"]["p0"], 0);
  EXPECT_EQ(j["pattern"]["variables"]["p2"], 3);
  expect_mesh_fits(j, {8, 6, 4, 10});
}

TEST(Batch, keeps_order_and_reports_errors_per_entry) {
  const std::string body =
      R"({"requests":[{"sides":[8,6,4,10]},{"sides":[3,5,2,3]},7,{"sides":[3,5,2,4]},{"sides":[2,2]}]})";
  ApiConfig config;
  config.batch_threads = 3;
  Response r = qp::api::handle_batch(body, config);
  ASSERT_EQ(r.status, 200) << r.body;
  const json j = body_of(r);
  ASSERT_EQ(j["results"].size(), 5u);
  EXPECT_EQ(j["results"][0]["sides"], json({8, 6, 4, 10}));
  EXPECT_EQ(j["results"][1]["error"]["code"], "odd_total");
  EXPECT_EQ(j["results"][2]["error"]["code"], "invalid_field");
  EXPECT_EQ(j["results"][3]["sides"], json({3, 5, 2, 4}));
  EXPECT_EQ(j["results"][4]["sides"], json({2, 2}));
}

TEST(Batch, matches_single_requests) {
  json requests = json::array();
  for (int a = 1; a <= 4; ++a) {
    for (int b = 1; b <= 4; ++b) requests.push_back({{"sides", {a, b, a + 1, b + 1}}});
  }
  Response r = qp::api::handle_batch(json{{"requests", requests}}.dump(), kConfig);
  ASSERT_EQ(r.status, 200);
  const json j = body_of(r);
  for (size_t i = 0; i < requests.size(); ++i) {
    EXPECT_EQ(j["results"][i], body_of(qp::api::handle_quadrangulate(requests[i].dump(), kConfig)))
        << requests[i].dump();
  }
}

TEST(Batch, refuses_too_many_requests) {
  ApiConfig config;
  config.max_batch = 2;
  expect_error(qp::api::handle_batch(
                   R"({"requests":[{"sides":[2,2]},{"sides":[2,2]},{"sides":[2,2]}]})", config),
               "too_large", "requests");
}

TEST(Deadline, deadline_ms_is_a_positive_integer) {
  for (const char* bad : {R"("deadline_ms":0)", R"("deadline_ms":-5)", R"("deadline_ms":2.5)",
                          R"("deadline_ms":"10")"}) {
    SCOPED_TRACE(bad);
    expect_error(
        qp::api::handle_quadrangulate(std::string(R"({"sides":[8,6,4,10],)") + bad + "}", kConfig),
        "invalid_field", "deadline_ms");
    expect_error(
        qp::api::handle_adjust(
            with_choice(std::string(R"("variable":"p0","direction":"increase",)") + bad), kConfig),
        "invalid_field", "deadline_ms");
  }
  const Response ok =
      qp::api::handle_quadrangulate(R"({"sides":[8,6,4,10],"deadline_ms":60000})", kConfig);
  EXPECT_EQ(ok.status, 200) << ok.body;
}

TEST(Deadline, a_passed_deadline_stops_every_route_with_503) {
  const auto context = expired_context();
  expect_error(
      qp::api::handle_quadrangulate(R"({"sides":[3,5,2,4]})", kConfig, Format::kJson, context),
      "deadline_exceeded");
  expect_error(
      qp::api::handle_quadrangulate(R"({"sides":[3,5,2,4,6,3,1]})", kConfig, Format::kObj, context),
      "deadline_exceeded");
  expect_error(qp::api::handle_alternatives(R"({"sides":[8,6,4,10]})", kConfig, context),
               "deadline_exceeded");
  expect_error(qp::api::handle_adjust(with_choice(R"("variable":"p0","direction":"increase")"),
                                      kConfig, Format::kJson, context),
               "deadline_exceeded");
  expect_error(qp::api::handle_transfer(with_choice(R"("from":"p0","to":"p2")"), kConfig,
                                        Format::kJson, context),
               "deadline_exceeded");
  // In a batch each entry fails alone, in its place; the batch itself answers 200.
  const Response batch = qp::api::handle_batch(
      R"({"requests":[{"sides":[3,5,2,4]},{"sides":[1,1]}]})", kConfig, context);
  ASSERT_EQ(batch.status, 200);
  const json results = body_of(batch)["results"];
  EXPECT_EQ(results[0]["error"]["code"], "deadline_exceeded");
  EXPECT_EQ(results[1]["error"]["code"], "too_few_edges");  // input errors still come first
}

TEST(Deadline, deadline_ms_shortens_the_transport_deadline_from_arrival) {
  // Arrived two seconds ago with no transport deadline: a 1 s deadline_ms has passed, a
  // 60 s one has not.
  qp::api::RequestContext context;
  context.received = qp::Deadline::Clock::now() - std::chrono::seconds(2);
  expect_error(qp::api::handle_quadrangulate(R"({"sides":[8,6,4,10],"deadline_ms":1000})", kConfig,
                                             Format::kJson, context),
               "deadline_exceeded");
  EXPECT_EQ(qp::api::handle_quadrangulate(R"({"sides":[8,6,4,10],"deadline_ms":60000})", kConfig,
                                          Format::kJson, context)
                .status,
            200);
  // deadline_ms never lengthens a transport deadline that has passed.
  auto expired = expired_context();
  expired.received = qp::Deadline::Clock::now();
  expect_error(qp::api::handle_quadrangulate(R"({"sides":[8,6,4,10],"deadline_ms":60000})", kConfig,
                                             Format::kJson, expired),
               "deadline_exceeded");
}

TEST(Patterns, summarises_the_catalogue) {
  Response r = qp::api::handle_patterns();
  ASSERT_EQ(r.status, 200);
  const json j = body_of(r);
  ASSERT_EQ(j["patterns"].size(), qp::patterns().size());
  for (const auto& p : j["patterns"]) {
    for (const char* k :
         {"sides", "id", "variables", "columns", "constant", "irregular_vertices"}) {
      EXPECT_TRUE(p.contains(k)) << k << " in " << p.dump();
    }
    EXPECT_EQ(p["columns"].size(), p["variables"].size()) << p.dump();
    EXPECT_EQ(p["constant"].size(), p["sides"].get<size_t>()) << p.dump();
  }
}

// One request per error code. The covered set must be the whole table except the codes that
// only the transport produces (tests/server) and no_pattern, which no valid input reaches.
TEST(Errors, every_code_is_produced_with_its_status) {
  struct Case {
    std::string code, field;
    Response response;
  };
  ApiConfig small;
  small.limits.max_total = 30;
  const std::vector<Case> cases = {
      {"odd_total", "sides", qp::api::handle_quadrangulate(R"({"sides":[3,5,2,3]})", kConfig)},
      {"unsupported_sides", "sides", qp::api::handle_quadrangulate(R"({"sides":[4]})", kConfig)},
      {"side_too_small", "sides", qp::api::handle_quadrangulate(R"({"sides":[2,0,2]})", kConfig)},
      {"too_few_edges", "", qp::api::handle_quadrangulate(R"({"sides":[1,1]})", kConfig)},
      {"too_large", "sides", qp::api::handle_quadrangulate(R"({"sides":[20,20]})", small)},
      {"invalid_field", "sides", qp::api::handle_quadrangulate(R"({"sides":"8,6"})", kConfig)},
      {"malformed_json", "", qp::api::handle_quadrangulate(R"({"sides":[8,6)", kConfig)},
      {"infeasible_choice", "",
       qp::api::handle_quadrangulate(
           R"({"sides":[8,6,4,10],"pattern":{"id":1,"permutation":3,"variables":{"p0":1,"p1":2,"p2":2,"p3":3,"x":4}}})",
           kConfig)},
      {"unknown_variable", "",
       qp::api::handle_adjust(with_choice(R"("variable":"q","direction":"increase")"), kConfig)},
      {"adjustment_infeasible", "",
       qp::api::handle_adjust(with_choice(R"("variable":"x","direction":"increase")"), kConfig)},
      {"transfer_infeasible", "",
       qp::api::handle_transfer(with_choice(R"("from":"p0","to":"x")"), kConfig)},
      {"not_found", "", qp::api::error_response(qp::ErrorCode::kNotFound, "x")},
      {"counts_infeasible", "patches[0]",
       qp::api::handle_network(
           R"({"vertices":[[0,0],[1,0],[1,1],[0,1]],"patches":[[0,1,2,3]],"edge_length":0.5,)"
           R"("fixed":[{"ends":[0,1],"count":1},{"ends":[1,2],"count":1},)"
           R"({"ends":[2,3],"count":1},{"ends":[3,0],"count":2}]})",
           kConfig)},
      {"deadline_exceeded", "",
       qp::api::handle_quadrangulate(R"({"sides":[8,6,4,10]})", kConfig, Format::kJson,
                                     expired_context())},
  };
  std::set<std::string> covered;
  for (const auto& c : cases) {
    SCOPED_TRACE(c.code);
    expect_error(c.response, c.code, c.field);
    covered.insert(c.code);
  }
  // Routing errors (404 from the router, 405, 415) are covered in router_test.cpp.
  for (const char* routed : {"method_not_allowed", "unsupported_media_type"})
    covered.insert(routed);
  for (const char* transport : {"payload_too_large", "internal", "no_pattern"}) {
    covered.insert(transport);
  }
  for (auto* row = qp::api::error_table_begin(); row != qp::api::error_table_end(); ++row) {
    EXPECT_TRUE(covered.count(std::string(row->wire))) << row->wire << " has no test";
  }
}

TEST(Errors, wire_names_are_unique_and_round_trip) {
  std::set<std::string> names;
  for (auto* row = qp::api::error_table_begin(); row != qp::api::error_table_end(); ++row) {
    EXPECT_TRUE(names.insert(std::string(row->wire)).second) << row->wire;
    EXPECT_EQ(qp::api::error_from_name(row->wire), row->code);
    EXPECT_GE(row->http_status, 400);
  }
  EXPECT_FALSE(qp::api::error_from_name("no_such_code").has_value());
}

TEST(Errors, fields_are_named) {
  expect_error(qp::api::handle_quadrangulate(R"({"sides":[2,2],"colour":1})", kConfig),
               "invalid_field", "colour");
  expect_error(qp::api::handle_quadrangulate(R"({"sides":[2,2],"alternatives":"yes"})", kConfig),
               "invalid_field", "alternatives");
  expect_error(
      qp::api::handle_quadrangulate(R"({"sides":[2,2],"boundary":{"corners":[[0]]}})", kConfig),
      "invalid_field", "boundary.corners[0]");
  expect_error(qp::api::handle_adjust(with_choice(R"("variable":"p0","direction":"up")"), kConfig),
               "invalid_field", "direction");
  expect_error(
      qp::api::handle_adjust(R"({"sides":[8,6,4,10],"variable":"p0","direction":"up"})", kConfig),
      "invalid_field", "pattern");
  expect_error(
      qp::api::handle_quadrangulate(
          R"({"sides":[8,6,4,10],"pattern":{"id":99,"permutation":0,"variables":{}}})", kConfig),
      "invalid_field", "pattern.id");
  expect_error(qp::api::handle_batch(R"({"requests":{}})", kConfig), "invalid_field", "requests");
}

// Hostile bodies: each gets its 4xx with the documented shape, never a 5xx.
TEST(HostileInput, deep_nesting_huge_numbers_wrong_types_and_empty_bodies) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "malformed_json"},
      {"   \n\t", "malformed_json"},
      {std::string(100000, '['), "malformed_json"},
      {R"({"sides":)" + std::string(5000, '[') + std::string(5000, ']') + "}", "malformed_json"},
      {std::string(200000, '{'), "malformed_json"},
      {R"({"sides":[1e400,2]})", "malformed_json"},  // number overflow is a parse error
      {R"({"sides":[99999999999999999999999,1]})", "invalid_field"},
      {R"({"sides":[18446744073709551615,1]})", "invalid_field"},
      {R"({"sides":[9223372036854775807,1]})", "too_large"},
      {R"({"sides":[-9223372036854775808,2]})", "side_too_small"},
      {R"({"sides":[2.5,2]})", "invalid_field"},
      {R"({"sides":[2.0,2]})", "invalid_field"},
      {R"({"sides":[true,2]})", "invalid_field"},
      {R"({"sides":["2",2]})", "invalid_field"},
      {R"({"sides":[null,2]})", "invalid_field"},
      {R"({"sides":{}})", "invalid_field"},
      {R"({"sides":null})", "invalid_field"},
      {R"({})", "invalid_field"},
      {R"([])", "invalid_field"},
      {R"(42)", "invalid_field"},
      {R"("sides")", "invalid_field"},
      {R"(null)", "invalid_field"},
      {R"({"sides":[2,2]} trailing)", "malformed_json"},
      {R"({"sides":[2,2],})", "malformed_json"},
      {R"({"sides":[NaN,2]})", "malformed_json"},
      {"{\"sides\":[2,2],\"\xff\xfe\":1}", "malformed_json"},
      {"{\"sides\":[2,2]\0}", "malformed_json"},
      {R"({"sides":[2,2],"pattern":5})", "invalid_field"},
      {R"({"sides":[2,2],"pattern":{"id":1e999,"permutation":0,"variables":{}}})",
       "malformed_json"},
      {R"({"sides":[2,2],"boundary":{"points":[[1e308,1e308,1e308]]}})", "invalid_field"},
      {R"({"sides":[2,2],"boundary":[]})", "invalid_field"},
  };
  for (const auto& [body, code] : cases) {
    SCOPED_TRACE(body.substr(0, 80));
    expect_error(qp::api::handle_quadrangulate(body, kConfig), code);
  }
}

// Random byte edits of valid bodies: any answer must be a 200 result or a table error, never
// a 5xx or an exception.
TEST(HostileInput, mutated_bodies_never_reach_internal) {
  const std::vector<std::string> seeds = {
      R"({"sides":[8,6,4,10],"alternatives":true,"controls":true})",
      with_choice(R"("variable":"p0","direction":"increase")"),
      with_choice(R"("from":"p0","to":"p2")"),
      R"({"sides":[3,5,2,4],"boundary":{"corners":[[0,0],[1,0],[1,1],[0,1]]}})",
  };
  const std::string alphabet = "{}[]\",:0123456789-+.eE \\tnulfasxp";
  std::mt19937 rng(12345);
  int answered = 0;
  for (int i = 0; i < 1500; ++i) {
    std::string body = seeds[i % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !body.empty(); ++e) {
      const size_t pos = rng() % body.size();
      switch (rng() % 3) {
        case 0:
          body[pos] = alphabet[rng() % alphabet.size()];
          break;
        case 1:
          body.erase(pos, 1);
          break;
        default:
          body.insert(pos, 1, alphabet[rng() % alphabet.size()]);
          break;
      }
    }
    Response r;
    switch (i % 4) {
      case 0:
        r = qp::api::handle_quadrangulate(body, kConfig);
        break;
      case 1:
        r = qp::api::handle_adjust(body, kConfig);
        break;
      case 2:
        r = qp::api::handle_transfer(body, kConfig);
        break;
      default:
        r = qp::api::handle_quadrangulate(body, kConfig, Format::kSvg);
        break;
    }
    ASSERT_LT(r.status, 500) << body << " -> " << r.body;
    if (r.status >= 400) {
      const json j = json::parse(r.body, nullptr, false);
      ASSERT_FALSE(j.is_discarded()) << r.body;
      ASSERT_TRUE(qp::api::error_from_name(j["error"]["code"].get<std::string>()).has_value());
    }
    ++answered;
  }
  EXPECT_EQ(answered, 1500);
}

}  // namespace
