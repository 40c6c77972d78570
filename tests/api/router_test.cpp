// The route table: 404/405/415, formats, HEAD/OPTIONS, and the OpenAPI document.
#include "qp/api/router.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "qp/api/errors.h"

namespace {

using nlohmann::json;
using qp::api::HttpRequest;
using qp::api::Response;

const qp::api::Router& router() {
  static const qp::api::Router r = qp::api::make_api_router(qp::api::ApiConfig{});
  return r;
}

HttpRequest post(const std::string& path, std::string_view body,
                 std::string content_type = "application/json") {
  HttpRequest r;
  r.method = "POST";
  r.path = path;
  r.content_type = std::move(content_type);
  r.body = body;
  return r;
}

HttpRequest get(const std::string& path) {
  HttpRequest r;
  r.method = "GET";
  r.path = path;
  return r;
}

std::string code_of(const Response& r) {
  const json j = json::parse(r.body, nullptr, false);
  if (j.is_discarded() || !j.contains("error")) return {};
  return j["error"]["code"];
}

// A valid body for every POST route.
std::string valid_body(const std::string& path) {
  const std::string choice =
      R"("pattern":{"id":1,"permutation":3,"variables":{"p0":1,"p1":2,"p2":2,"p3":3,"x":3}})";
  if (path == "/v1/adjust") {
    return R"({"sides":[8,6,4,10],)" + choice + R"(,"variable":"p0","direction":"increase"})";
  }
  if (path == "/v1/transfer")
    return R"({"sides":[8,6,4,10],)" + choice + R"(,"from":"p0","to":"p2"})";
  if (path == "/v1/batch") return R"({"requests":[{"sides":[8,6,4,10]}]})";
  return R"({"sides":[8,6,4,10]})";
}

TEST(Router, every_route_answers_a_valid_request) {
  for (const auto& route : router().routes()) {
    SCOPED_TRACE(route.method + " " + route.path);
    std::string body = valid_body(route.path);
    HttpRequest r = route.method == "POST" ? post(route.path, body) : get(route.path);
    Response out = router().dispatch(r);
    EXPECT_EQ(out.status, 200) << out.body.substr(0, 300);
  }
}

TEST(Router, unknown_paths_are_not_found) {
  Response r = router().dispatch(get("/v2/quadrangulate"));
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(code_of(r), "not_found");
  EXPECT_EQ(router().dispatch(post("/", "{}")).status, 404);
  EXPECT_EQ(router().dispatch(get("/v1/quadrangulate/")).status, 404);
}

TEST(Router, wrong_methods_are_not_allowed) {
  Response r = router().dispatch(get("/v1/quadrangulate"));
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(code_of(r), "method_not_allowed");
  HttpRequest put = post("/healthz", "");
  put.method = "PUT";
  EXPECT_EQ(code_of(router().dispatch(put)), "method_not_allowed");
  EXPECT_EQ(router().allowed_methods("/v1/batch"), (std::vector<std::string>{"POST", "OPTIONS"}));
  EXPECT_EQ(router().allowed_methods("/healthz"),
            (std::vector<std::string>{"GET", "HEAD", "OPTIONS"}));
  EXPECT_TRUE(router().allowed_methods("/nope").empty());
}

TEST(Router, head_is_get_and_options_is_empty) {
  HttpRequest head = get("/healthz");
  head.method = "HEAD";
  EXPECT_EQ(router().dispatch(head).status, 200);
  HttpRequest options = get("/v1/quadrangulate");
  options.method = "OPTIONS";
  Response r = router().dispatch(options);
  EXPECT_EQ(r.status, 204);
  EXPECT_TRUE(r.body.empty());
  options.path = "/nope";
  EXPECT_EQ(router().dispatch(options).status, 404);
}

TEST(Router, json_routes_need_a_json_content_type) {
  const std::string body = valid_body("/v1/quadrangulate");
  for (const char* type : {"", "text/plain", "application/x-www-form-urlencoded",
                           "multipart/form-data; boundary=x", "application/jsonx", "json"}) {
    SCOPED_TRACE(type);
    Response r = router().dispatch(post("/v1/quadrangulate", body, type));
    EXPECT_EQ(r.status, 415);
    EXPECT_EQ(code_of(r), "unsupported_media_type");
  }
  for (const char* type : {"application/json", "application/json; charset=utf-8",
                           "Application/JSON", "application/merge-patch+json"}) {
    SCOPED_TRACE(type);
    EXPECT_EQ(router().dispatch(post("/v1/quadrangulate", body, type)).status, 200);
  }
  // The media type is checked before the body: a bad body with a bad type is 415.
  EXPECT_EQ(router().dispatch(post("/v1/batch", "not json", "text/plain")).status, 415);
}

TEST(Router, result_routes_render_formats) {
  const std::string body = valid_body("/v1/quadrangulate");
  HttpRequest r = post("/v1/quadrangulate", body);
  r.query.emplace("format", "obj");
  Response obj = router().dispatch(r);
  EXPECT_EQ(obj.status, 200);
  EXPECT_EQ(obj.content_type.rfind("text/plain", 0), 0u);
  EXPECT_NE(obj.body.find("\nv "), std::string::npos);
  r.query = {{"format", "svg"}};
  Response svg = router().dispatch(r);
  EXPECT_EQ(svg.content_type, "image/svg+xml");
  r.query = {{"format", "png"}};
  Response bad = router().dispatch(r);
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(code_of(bad), "invalid_field");
  r.query = {{"format", "obj"}, {"format", "svg"}};
  EXPECT_EQ(router().dispatch(r).status, 400);
  // Non-result routes answer JSON only.
  const std::string alt_body = valid_body("/v1/alternatives");
  HttpRequest alt = post("/v1/alternatives", alt_body);
  alt.query = {{"format", "obj"}};
  EXPECT_EQ(router().dispatch(alt).status, 400);
  alt.query = {{"format", "json"}};
  EXPECT_EQ(router().dispatch(alt).status, 200);
}

TEST(Router, labels_are_bounded) {
  EXPECT_EQ(router().label("POST", "/v1/batch"), "/v1/batch");
  EXPECT_EQ(router().label("OPTIONS", "/v1/batch"), "/v1/batch");
  EXPECT_EQ(router().label("GET", "/v1/zzz"), "unmatched");
  EXPECT_EQ(router().label("GET", "/v1/batch"), "unmatched");
}

TEST(Router, fallback_serves_unmatched_gets_only) {
  qp::api::Router r = qp::api::make_api_router(qp::api::ApiConfig{});
  r.set_fallback([](const HttpRequest& req) {
    Response out;
    out.body = "file " + req.path;
    out.content_type = "text/plain";
    return out;
  });
  EXPECT_EQ(r.dispatch(get("/index.html")).body, "file /index.html");
  EXPECT_EQ(r.label("GET", "/index.html"), "static");
  EXPECT_EQ(r.dispatch(post("/index.html", "{}")).status, 404);
  EXPECT_EQ(r.dispatch(get("/healthz")).body, R"({"status":"ok"})");
}

TEST(BatchBudget, counts_squared_totals_in_units_of_the_largest_request) {
  EXPECT_DOUBLE_EQ(qp::api::batch_cost(R"({"requests":[{"sides":[1000,1000]}]})", 2000, 32), 1.0);
  EXPECT_DOUBLE_EQ(
      qp::api::batch_cost(R"({"requests":[{"sides":[500,500]},{"sides":[500,500]}]})", 2000, 32),
      0.5);
  // Entries over the cap count at the cap; other fields and shapes are ignored.
  // A number too large for an integer is a float: not counted (the handler rejects it).
  EXPECT_LT(qp::api::batch_cost(R"({"requests":[{"sides":[99999999999999999999,1]}]})", 2000, 32),
            1e-6);
  EXPECT_DOUBLE_EQ(
      qp::api::batch_cost(R"({"requests":[{"sides":[9000000000,1]},{"pattern":{"sides":[9]}}]})",
                          2000, 32),
      1.0);
  EXPECT_DOUBLE_EQ(qp::api::batch_cost(R"({"sides":[1000,1000]})", 2000, 32), 0.0);
  EXPECT_DOUBLE_EQ(qp::api::batch_cost("not json", 2000, 32), 0.0);
  EXPECT_DOUBLE_EQ(qp::api::batch_cost(std::string(100000, '['), 2000, 32), 0.0);
}

TEST(BatchBudget, refuses_batches_over_budget) {
  json requests = json::array();
  for (int i = 0; i < 5; ++i) requests.push_back({{"sides", {1000, 1000}}});
  const std::string body = json{{"requests", requests}}.dump();
  Response r = router().dispatch(post("/v1/batch", body));
  EXPECT_EQ(r.status, 413);
  EXPECT_EQ(code_of(r), "too_large");
  // Many small requests are nowhere near the budget.
  json small = json::array();
  for (int i = 0; i < 200; ++i) small.push_back({{"sides", {2, 2}}});
  const std::string small_body = json{{"requests", small}}.dump();
  EXPECT_EQ(router().dispatch(post("/v1/batch", small_body)).status, 200);
}

TEST(MediaType, recognises_json) {
  EXPECT_TRUE(qp::api::is_json_media_type("application/json"));
  EXPECT_TRUE(qp::api::is_json_media_type(" application/json ;charset=UTF-8"));
  EXPECT_TRUE(qp::api::is_json_media_type("application/vnd.api+json"));
  EXPECT_FALSE(qp::api::is_json_media_type("application/+json"));
  EXPECT_FALSE(qp::api::is_json_media_type("text/json"));
  EXPECT_FALSE(qp::api::is_json_media_type(""));
}

TEST(OpenApi, documents_exactly_the_routes) {
  const json doc = json::parse(qp::api::openapi_document(), nullptr, false);
  ASSERT_FALSE(doc.is_discarded());
  EXPECT_EQ(doc["openapi"].get<std::string>().rfind("3.", 0), 0u);
  std::set<std::string> documented, routed;
  for (const auto& [path, ops] : doc["paths"].items()) {
    for (const auto& [method, op] : ops.items()) {
      std::string m = method;
      for (auto& c : m) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      documented.insert(m + " " + path);
      EXPECT_TRUE(op.contains("responses")) << method << " " << path;
    }
  }
  for (const auto& r : router().routes()) routed.insert(r.method + " " + r.path);
  // The server adds these two to the API router.
  routed.insert("GET /metrics");
  routed.insert("GET /");
  EXPECT_EQ(documented, routed);
  // Every $ref resolves.
  std::function<void(const json&)> check_refs = [&](const json& j) {
    if (j.is_object()) {
      if (j.contains("$ref")) {
        const std::string ref = j["$ref"];
        const std::string prefix = "#/components/schemas/";
        ASSERT_EQ(ref.rfind(prefix, 0), 0u) << ref;
        EXPECT_TRUE(doc["components"]["schemas"].contains(ref.substr(prefix.size()))) << ref;
      }
      for (const auto& item : j.items()) check_refs(item.value());
    } else if (j.is_array()) {
      for (const auto& item : j) check_refs(item);
    }
  };
  check_refs(doc);
}

}  // namespace
