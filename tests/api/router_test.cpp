// The route table: 404/405/415, formats, HEAD/OPTIONS, and the OpenAPI document.
#include "qp/api/router.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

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
  if (path == "/v1/network") {
    return R"({"vertices":[[0,0],[1,0],[1,1],[0,1]],"patches":[[0,1,2,3]],"edge_length":0.25})";
  }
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
  EXPECT_EQ(json::parse(r.dispatch(get("/healthz")).body)["status"], "ok");
}

TEST(Router, precheck_answers_routing_errors_without_the_body) {
  // A body that would not parse: precheck never looks at it.
  EXPECT_FALSE(router().precheck(post("/v1/quadrangulate", "{not json")).has_value());
  EXPECT_FALSE(router().precheck(get("/healthz")).has_value());
  const auto media = router().precheck(post("/v1/batch", "{}", "multipart/form-data; boundary=x"));
  ASSERT_TRUE(media.has_value());
  EXPECT_EQ(media->status, 415);
  EXPECT_EQ(code_of(*media), "unsupported_media_type");
  const auto missing = router().precheck(post("/v2/nothing", "{}"));
  ASSERT_TRUE(missing.has_value());
  EXPECT_EQ(missing->status, 404);
  const auto method = router().precheck(get("/v1/adjust"));
  ASSERT_TRUE(method.has_value());
  EXPECT_EQ(method->status, 405);
  HttpRequest options = get("/v1/adjust");
  options.method = "OPTIONS";
  EXPECT_EQ(router().precheck(options)->status, 204);
  // dispatch gives the same answers.
  EXPECT_EQ(router().dispatch(post("/v1/batch", "{}", "multipart/form-data; boundary=x")).body,
            media->body);
}

TEST(Router, limits_route_and_health_state_the_configured_limits) {
  qp::api::ApiConfig config;
  config.limits.max_sides = 12;
  config.limits.max_total = 900;
  config.max_batch = 17;
  config.max_patches = 300;
  config.max_quads = 5000;
  qp::api::RouteLimits limits;
  limits.batch_budget = 2.5;
  limits.max_body_bytes = 4096;
  limits.max_network_body_bytes = 8192;
  limits.deadline_seconds = 1.5;
  const qp::api::Router r = qp::api::make_api_router(config, limits);
  const json expected = {{"max_sides", 12},        {"max_total", 900},
                         {"max_batch", 17},        {"max_patches", 300},
                         {"max_quads", 5000},      {"batch_budget", 2.5},
                         {"max_body_bytes", 4096}, {"max_network_body_bytes", 8192},
                         {"deadline_seconds", 1.5}};
  const Response answer = r.dispatch(get("/v1/limits"));
  ASSERT_EQ(answer.status, 200);
  EXPECT_EQ(json::parse(answer.body), expected);
  const json health = json::parse(r.dispatch(get("/healthz")).body);
  EXPECT_EQ(health["status"], "ok");
  EXPECT_EQ(health["limits"], expected);
  // The document carries the configured side cap.
  const json doc = json::parse(r.dispatch(get("/openapi.json")).body);
  EXPECT_EQ(doc["components"]["schemas"]["QuadrangulateRequest"]["properties"]["sides"]["maxItems"],
            12);
}

TEST(RequestCost, prices_patches_decompositions_alternatives_and_batches) {
  const qp::api::ApiConfig config;
  auto cost = [&](const char* path, const char* body) {
    return qp::api::request_cost(path, body, config);
  };
  const auto small = cost("/v1/quadrangulate", R"({"sides":[8,6,4,10]})");
  EXPECT_LT(small.work_us, 1000);
  EXPECT_EQ(small.threads, 1u);
  EXPECT_EQ(small.deadline_ms, 0);
  // Cost grows with the square of the total; a large patch is solved on two threads.
  const auto large = cost("/v1/quadrangulate", R"({"sides":[100,100,100,100]})");
  EXPECT_GT(large.work_us, 100 * small.work_us);
  EXPECT_EQ(large.threads, 2u);
  // A decomposition (seven sides and more) costs more than one pattern of the same total.
  const auto seven = cost("/v1/quadrangulate", R"({"sides":[4,4,4,4,4,4,4]})");
  const auto four = cost("/v1/quadrangulate", R"({"sides":[7,7,7,7]})");
  EXPECT_GT(seven.work_us, 10 * four.work_us);
  // The alternatives list doubles a result's cost.
  EXPECT_DOUBLE_EQ(
      cost("/v1/quadrangulate", R"({"sides":[100,100,100,100],"alternatives":true})").work_us,
      2 * large.work_us);
  // A batch is the sum of its entries, with one thread per entry up to batch_threads.
  const auto batch = cost(
      "/v1/batch",
      R"({"requests":[{"sides":[100,100,100,100]},{"sides":[8,6,4,10]},{"sides":[8,6,4,10],"alternatives":true}]})");
  EXPECT_DOUBLE_EQ(batch.work_us, large.work_us + 3 * small.work_us);
  EXPECT_EQ(batch.threads, config.batch_threads);
  EXPECT_EQ(cost("/v1/batch", R"({"requests":[{"sides":[8,6,4,10]}]})").threads, 1u);
  // A network costs per patch (lists or objects), on the batch's threads.
  const auto network =
      cost("/v1/network", R"({"vertices":[[0,0],[1,0],[1,1],[0,1]],"patches":[[0,1,2],)"
                          R"({"corners":[0,2,3]}],"edge_length":0.5})");
  EXPECT_DOUBLE_EQ(network.work_us, 80);
  EXPECT_EQ(network.threads, 2u);
  // The heaviest request the default limits allow is thousands of times a small one.
  const auto heavy = cost("/v1/quadrangulate",
                          R"({"sides":[125,125,125,125,125,125,125,125,125,125,125,125,125,125,)"
                          R"(125,125]})");
  EXPECT_GT(heavy.work_us, 500'000);
  // Sides over the cap count at the cap.
  EXPECT_DOUBLE_EQ(cost("/v1/quadrangulate", R"({"sides":[99999999,1]})").work_us,
                   cost("/v1/quadrangulate", R"({"sides":[2000,1]})").work_us);
  // A loop (the server chooses its corners) costs several fills of its points' patch, more
  // with more points, and a large one runs on two threads.
  std::string loop = R"({"boundary":{"loop":[)", big = loop;
  for (int i = 0; i < 16; ++i) loop += std::string(i ? "," : "") + "[" + std::to_string(i) + ",0]";
  for (int i = 0; i < 400; ++i) big += std::string(i ? "," : "") + "[" + std::to_string(i) + ",0]";
  loop += "]}}";
  big += "]}}";
  const auto loop_cost = cost("/v1/quadrangulate", loop.c_str());
  EXPECT_GT(loop_cost.work_us, small.work_us);
  EXPECT_GT(cost("/v1/quadrangulate", big.c_str()).work_us, 10 * loop_cost.work_us);
  EXPECT_EQ(cost("/v1/quadrangulate", big.c_str()).threads, 2u);
}

// A body of only {"sides": [...]} (read without the scan) costs what the scan gives it.
TEST(RequestCost, a_plain_sides_body_costs_as_scanned) {
  const qp::api::ApiConfig config;
  for (const std::string sides :
       {"[8,6,4,10]", "[100,100,100,100]", "[4,4,4,4,4,4,4]", "[999999999,1]", "[-5,3,3]",
        "[2000,2000,1]", "[125,125,125,125,125,125,125,125,125,125,125,125,125,125,125,125]"}) {
    for (const char* path : {"/v1/quadrangulate", "/v1/alternatives", "/v1/adjust"}) {
      const auto plain = qp::api::request_cost(path, "{\"sides\":" + sides + "}", config);
      const auto scanned =
          qp::api::request_cost(path, "{\"sides\":" + sides + ",\"odd\":\"error\"}", config);
      EXPECT_DOUBLE_EQ(plain.work_us, scanned.work_us) << sides << " " << path;
      EXPECT_EQ(plain.threads, scanned.threads) << sides << " " << path;
      EXPECT_EQ(plain.deadline_ms, scanned.deadline_ms) << sides << " " << path;
    }
  }
}

TEST(RequestCost, reads_a_positive_top_level_deadline_only) {
  const qp::api::ApiConfig config;
  auto deadline = [&](const char* body) {
    return qp::api::request_cost("/v1/quadrangulate", body, config).deadline_ms;
  };
  EXPECT_EQ(deadline(R"({"sides":[8,6,4,10],"deadline_ms":250})"), 250);
  EXPECT_EQ(deadline(R"({"deadline_ms":12.5,"sides":[8,6,4,10]})"), 12.5);
  EXPECT_EQ(deadline(R"({"sides":[8,6,4,10],"deadline_ms":0})"), 0);
  EXPECT_EQ(deadline(R"({"sides":[8,6,4,10],"deadline_ms":-3})"), 0);
  EXPECT_EQ(deadline(R"({"sides":[8,6,4,10],"deadline_ms":"250"})"), 0);
  EXPECT_EQ(deadline(R"({"sides":[8,6,4,10],"pattern":{"deadline_ms":250}})"), 0);
  EXPECT_EQ(
      qp::api::request_cost(
          "/v1/batch", R"({"requests":[{"sides":[2,2],"deadline_ms":5}],"deadline_ms":40})", config)
          .deadline_ms,
      40);
  // A body that does not scan costs the minimum and has no deadline.
  const auto broken = qp::api::request_cost("/v1/quadrangulate", R"({"sides":[8,6)", config);
  EXPECT_EQ(broken.deadline_ms, 0);
  EXPECT_EQ(broken.threads, 1u);
  EXPECT_LT(broken.work_us, 100);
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
