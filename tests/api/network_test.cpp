// POST /v1/network through the handler: the wire format, OBJ, the typed errors naming patches
// and curves, previous counts, and the answer's counts sent back as fixed and previous.
#include "qp/core/network/network.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>

#include "qp/api/handlers.h"
#include "qp/api/router.h"

namespace {

using nlohmann::json;
using qp::api::ApiConfig;
using qp::api::Format;
using qp::api::handle_network;

const ApiConfig kConfig;

// Two rows of three unit quads, the middle row's right quad split into two triangles.
json grid_body() {
  return json::parse(R"({
    "vertices": [[0,0,0],[1,0,0],[2,0,0],[3,0,0],[0,1,0],[1,1,0],[2,1,0],[3,1,0],
                 [0,2,0],[1,2,0],[2,2,0],[3,2,0]],
    "patches": [[0,1,5,4],[1,2,6,5],[2,3,7],[2,7,6],[4,5,9,8],[5,6,10,9],[6,7,11,10]],
    "edge_length": 0.3})");
}

json answer(const std::string& body, Format format = Format::kJson) {
  auto r = handle_network(body, kConfig, format);
  EXPECT_EQ(r.status, 200) << r.body;
  return json::parse(r.body, nullptr, false);
}

void expect_error(const std::string& body, const std::string& code, const std::string& field) {
  auto r = handle_network(body, kConfig);
  const json j = json::parse(r.body, nullptr, false);
  ASSERT_TRUE(j.contains("error")) << r.body;
  EXPECT_EQ(j["error"]["code"], code) << r.body;
  EXPECT_EQ(j["error"].value("field", ""), field) << r.body;
  EXPECT_GE(r.status, 400);
  EXPECT_LT(r.status, 500);
}

TEST(NetworkRoute, answers_counts_one_welded_mesh_and_every_patch) {
  const json body = grid_body();
  const json a = answer(body.dump());
  ASSERT_TRUE(a.contains("counts"));
  // The default weight: the regularity block states it, with its bound; optimal only when
  // the counts meet that bound.
  ASSERT_TRUE(a.contains("regularity"));
  EXPECT_EQ(a["regularity"]["weight"].get<double>(), qp::kDefaultRegularity);
  EXPECT_LE(a["regularity"]["lower_bound"].get<double>(),
            a["deviation"].get<double>() +
                qp::kDefaultRegularity * a["regularity"]["irregularity"].get<double>() + 1e-6);
  EXPECT_EQ(a["optimal"].get<bool>(), a["regularity"]["gap"].get<double>() == 0);
  // Weight 0: the exact L1 optimum, proven, and no regularity block.
  json plain = body;
  plain["regularity"] = 0;
  const json a0 = answer(plain.dump());
  EXPECT_TRUE(a0["optimal"].get<bool>());
  EXPECT_FALSE(a0.contains("regularity"));
  EXPECT_LE(a0["deviation"].get<double>(), a["deviation"].get<double>() + 1e-9);
  // One count per curve: 12 vertices, 7 patches, genus-0 disc: E = V + F - 1.
  EXPECT_EQ(a["counts"].size(), 12u + 7u - 1u);
  double deviation = 0;
  for (const auto& c : a["counts"])
    deviation += std::abs(c["count"].get<int>() - c["target"].get<double>());
  EXPECT_NEAR(a["deviation"].get<double>(), deviation, 1e-9);
  const auto& mesh = a["mesh"];
  EXPECT_EQ(mesh["vertices"][5], json::parse("[1.0,1.0,0.0]"));  // network vertex 5 kept
  std::set<std::pair<int, int>> directed;
  for (const auto& f : mesh["faces"]) {
    ASSERT_EQ(f.size(), 4u);
    for (int k = 0; k < 4; ++k) {
      EXPECT_TRUE(directed.insert({f[k].get<int>(), f[(k + 1) % 4].get<int>()}).second);
    }
  }
  ASSERT_EQ(a["patches"].size(), 7u);
  int faces = 0;
  for (std::size_t p = 0; p < 7; ++p) {
    const auto& patch = a["patches"][p];
    EXPECT_EQ(patch["sides"].size(), body["patches"][p].size());
    EXPECT_EQ(patch["faces"][0].get<int>(), faces);
    faces += patch["faces"][1].get<int>();
    // The layout rebuilds the patch through /v1/quadrangulate.
    json q = {{"sides", patch["sides"]}, {"layout", patch["layout"]}};
    auto r = qp::api::handle_quadrangulate(q.dump(), kConfig);
    ASSERT_EQ(r.status, 200) << r.body;
    EXPECT_EQ(json::parse(r.body)["mesh"]["faces"].size(), patch["faces"][1].get<std::size_t>());
  }
  EXPECT_EQ(faces, static_cast<int>(mesh["faces"].size()));
  EXPECT_EQ(a["quality"]["inverted_quads"], 0);
}

TEST(NetworkRoute, obj_is_the_same_mesh) {
  const json a = answer(grid_body().dump());
  auto r = handle_network(grid_body().dump(), kConfig, Format::kObj);
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.content_type, "text/plain; charset=utf-8");
  std::size_t v = 0, f = 0;
  for (std::size_t at = 0; at < r.body.size();) {
    const std::size_t end = r.body.find('\n', at);
    if (r.body.compare(at, 2, "v ") == 0) ++v;
    if (r.body.compare(at, 2, "f ") == 0) ++f;
    at = end == std::string::npos ? r.body.size() : end + 1;
  }
  EXPECT_EQ(v, a["mesh"]["vertices"].size());
  EXPECT_EQ(f, a["mesh"]["faces"].size());
  EXPECT_EQ(handle_network(grid_body().dump(), kConfig, Format::kSvg).status, 400);
}

TEST(NetworkRoute, an_answer_sent_back_as_previous_with_one_fix_moves_few_curves) {
  json body = grid_body();
  const json first = answer(body.dump());
  body["previous"] = first["counts"];  // entries are accepted as they are
  const int c0 = first["counts"][0]["count"];
  body["fixed"] = json::array({{{"ends", first["counts"][0]["ends"]}, {"count", c0 + 2}}});
  body["fill"] = false;
  const json second = answer(body.dump());
  EXPECT_FALSE(second.contains("mesh"));
  EXPECT_EQ(second["counts"][0]["count"], c0 + 2);
  // Adding 2 keeps every parity: nothing else needs to move.
  EXPECT_EQ(second["changed"], 1);
  body["fixed"][0]["count"] = c0 + 1;
  const json third = answer(body.dump());
  EXPECT_EQ(third["counts"][0]["count"], c0 + 1);
  EXPECT_GE(third["changed"].get<int>(), 2);  // an odd step needs a partner on each side
}

TEST(NetworkRoute, bad_networks_get_typed_errors_naming_the_item) {
  const auto with = [](const char* key, const json& value) {
    json b = grid_body();
    b[key] = value;
    return b.dump();
  };
  expect_error("{}", "invalid_field", "vertices");
  expect_error(with("patches", json::array()), "invalid_field", "patches");
  expect_error(with("patches", json::parse("[[0,1,5,4],[1,2,6,99]]")), "invalid_field",
               "patches[1][3]");
  expect_error(with("patches", json::parse("[[0,1,5,1]]")), "invalid_field", "patches[0]");
  expect_error(with("patches", json::parse("[[0,1,2,3,7,6,5,4,8,9,10,11,0]]")), "invalid_field",
               "patches[0]");
  expect_error(with("patches", json::parse("[[0,1,2,3,7,11,10,9,8,4,5,6,2,1,0,4,8]]")),
               "unsupported_sides", "patches[0]");
  expect_error(with("patches", json::parse("[[0,1,5],[0,1,4]]")), "invalid_field", "patches[1]");
  expect_error(with("edge_length", -1), "invalid_field", "edge_length");
  expect_error(with("edge_length", "big"), "invalid_field", "edge_length");
  expect_error(with("vertices", json::parse("[[0,0,\"x\"]]")), "invalid_field", "vertices[0]");
  {
    std::string huge = grid_body().dump();
    huge.insert(huge.size() - 1, R"(,"curves":[{"ends":[0,1],"points":[[0.5,0.2,1e999]]}])");
    expect_error(huge, "malformed_json", "");
  }
  expect_error(with("curves", json::parse(R"([{"ends":[0,0]}])")), "invalid_field",
               "curves[0].ends");
  expect_error(with("fixed", json::parse(R"([{"ends":[0,2],"count":2}])")), "invalid_field",
               "fixed[0]");
  expect_error(with("fixed", json::parse(R"([{"ends":[0,1],"count":0}])")), "invalid_field",
               "fixed[0].count");
  expect_error(with("regularity", -1), "invalid_field", "regularity");
  expect_error(with("colour", 1), "invalid_field", "colour");
  expect_error(with("edge_length", 1e-5), "too_large", "patches[0]");
  ApiConfig few;
  few.max_patches = 3;
  auto r = handle_network(grid_body().dump(), few);
  EXPECT_EQ(r.status, 413);
  EXPECT_EQ(json::parse(r.body)["error"]["field"], "patches");
}

TEST(NetworkRoute, two_sided_patches_need_their_curves_named) {
  // A lens between vertices 0 and 1 inside a square: two triangles and the lens.
  json body = json::parse(R"({
    "vertices": [[0,0,0],[2,0,0],[1,-1,0],[1,1,0]],
    "curves": [{"ends":[0,1],"points":[[1,-0.2,0]]},{"ends":[0,1],"points":[[1,0.2,0]]}],
    "patches": [{"corners":[0,2,1],"curves":[-1,-1,0]},{"corners":[1,0],"curves":[1,0]},
                {"corners":[0,1,3],"curves":[1,-1,-1]}],
    "edge_length": 0.4})");
  auto r = handle_network(body.dump(), kConfig);
  ASSERT_EQ(r.status, 200) << r.body;
  const json a = json::parse(r.body);
  EXPECT_EQ(a["patches"][1]["sides"].size(), 2u);
  const int total = a["patches"][1]["sides"][0].get<int>() + a["patches"][1]["sides"][1].get<int>();
  EXPECT_EQ(total % 2, 0);
  EXPECT_GE(total, 4);
  body["patches"][1] = json::parse("[1,0]");
  expect_error(body.dump(), "invalid_field", "patches[1]");
}

TEST(NetworkRoute, limits_report_the_network_caps) {
  const json limits = json::parse(qp::api::limits_json(kConfig, {}));
  EXPECT_EQ(limits["max_patches"], kConfig.max_patches);
  EXPECT_EQ(limits["max_quads"], kConfig.max_quads);
}

}  // namespace
