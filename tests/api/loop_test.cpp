// boundary.loop on the wire: the server chooses the corners of the octagon's, a circle's and a
// rounded triangle's loop (checked on the real answers), the loop block of the answer, corners
// and num_sides, sending an alternative or the layout back, SVG, batch, and every bad field.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <string>

#include "loop_shapes.h"
#include "qp/api/errors.h"
#include "qp/api/handlers.h"

namespace {

using nlohmann::json;
using qp::api::ApiConfig;
using qp::api::Format;
using qp::api::Response;

const ApiConfig kConfig{};

json points_json(const std::vector<qp::Vec3>& points, bool planar = true) {
  json out = json::array();
  for (const auto& p : points) {
    out.push_back(planar ? json{p[0], p[1]} : json{p[0], p[1], p[2]});
  }
  return out;
}

json loop_body(const std::vector<qp::Vec3>& points, json fields = json::object()) {
  json body = {{"boundary", {{"loop", points_json(points)}}}};
  for (auto& [k, v] : fields.items()) body[k] = v;
  return body;
}

json call(const json& body, Format format = Format::kJson, Response* raw = nullptr) {
  Response r = qp::api::handle_quadrangulate(body.dump(), kConfig, format);
  if (raw) *raw = r;
  json j = json::parse(r.body, nullptr, false);
  if (format == Format::kJson) {
    EXPECT_FALSE(j.is_discarded()) << r.body;
  }
  return j;
}

void expect_error(const json& body, const std::string& code, const std::string& field) {
  Response r;
  const json j = call(body, Format::kJson, &r);
  ASSERT_TRUE(j.contains("error")) << r.body;
  EXPECT_EQ(j["error"]["code"], code) << body.dump().substr(0, 200) << " -> " << r.body;
  EXPECT_EQ(j["error"].value("field", ""), field) << r.body;
  EXPECT_EQ(r.status, qp::api::error_info(*qp::api::error_from_name(code)).http_status);
}

// Interior vertices of the answer's mesh whose valence is not 4 (counted from its faces).
int interior_singularities(const json& result) {
  std::set<int> boundary;
  for (const auto& side : result["mesh"]["sides"]) {
    for (int v : side) boundary.insert(v);
  }
  std::vector<int> faces(result["mesh"]["vertices"].size(), 0);
  for (const auto& f : result["mesh"]["faces"]) {
    for (int v : f) ++faces[v];
  }
  int count = 0;
  for (size_t v = 0; v < faces.size(); ++v) count += !boundary.count(v) && faces[v] != 4;
  return count;
}

// The answer's loop block agrees with its mesh: sides between the corners, each loop point at
// its mesh vertex, the mesh's corners at the loop corners.
void expect_consistent(const json& result, const std::vector<qp::Vec3>& loop) {
  ASSERT_TRUE(result.contains("loop")) << result.dump().substr(0, 300);
  const json& l = result["loop"];
  const int size = static_cast<int>(loop.size());
  EXPECT_EQ(result["sides"], l["sides"]);
  const auto corners = l["corners"].get<std::vector<int>>();
  int total = 0;
  for (int s : l["sides"]) total += s;
  EXPECT_EQ(total, size);
  ASSERT_EQ(l["vertices"].size(), loop.size());
  for (int i = 0; i < size; ++i) {
    const json& v = result["mesh"]["vertices"][l["vertices"][i].get<int>()];
    EXPECT_NEAR(v[0].get<double>(), loop[i][0], 1e-9);
    EXPECT_NEAR(v[1].get<double>(), loop[i][1], 1e-9);
  }
  for (size_t k = 0; k < corners.size(); ++k) {
    EXPECT_EQ(result["mesh"]["corners"][k], l["vertices"][corners[k]]);
  }
}

TEST(Loop, octagon_gets_four_corners_and_no_interior_singularity) {
  const auto loop = qp::testing::regular_loop(8, 4);
  const json r = call(loop_body(loop));
  expect_consistent(r, loop);
  EXPECT_EQ(r["loop"]["corners"].size(), 4u);
  for (int c : r["loop"]["corners"]) EXPECT_EQ(c % 4, 0);
  EXPECT_EQ(r["sides"], json({8, 8, 8, 8}));
  EXPECT_EQ(r["singularities"].size(), 0u);
  EXPECT_EQ(interior_singularities(r), 0);
  EXPECT_EQ(r["loop"]["score"]["irregular"], 0);
  EXPECT_GE(r["loop"]["alternatives"].size(), 1u);
}

TEST(Loop, circle_gets_a_four_sided_grid) {
  const auto loop = qp::testing::circle_loop(64);
  const json r = call(loop_body(loop));
  expect_consistent(r, loop);
  EXPECT_EQ(r["sides"], json({16, 16, 16, 16}));
  EXPECT_EQ(r["singularities"].size(), 0u);
  EXPECT_EQ(r["mesh"]["faces"].size(), 256u);
}

TEST(Loop, rounded_triangle_gets_three_corners) {
  const auto loop = qp::testing::rounded_loop(3, 0.15, 24);
  const json r = call(loop_body(loop));
  expect_consistent(r, loop);
  EXPECT_EQ(r["loop"]["corners"].size(), 3u);
  EXPECT_EQ(r["sides"], json({8, 8, 8}));
  EXPECT_EQ(interior_singularities(r), 1);
  EXPECT_EQ(r["loop"]["score"]["irregular"], 1);
}

TEST(Loop, an_alternative_sent_back_as_corners_gives_that_fill) {
  const auto loop = qp::testing::regular_loop(10, 4);
  const json r = call(loop_body(loop));
  expect_consistent(r, loop);
  ASSERT_FALSE(r["loop"]["alternatives"].empty());
  const json& alt = r["loop"]["alternatives"][0];
  const json back = call(loop_body(loop, {{"corners", alt["corners"]}}));
  expect_consistent(back, loop);
  EXPECT_EQ(back["loop"]["corners"], alt["corners"]);
  EXPECT_EQ(back["loop"]["score"]["irregular"], alt["score"]["irregular"]);
  EXPECT_TRUE(back["loop"]["alternatives"].empty());
}

TEST(Loop, layout_sent_back_with_the_corners_rebuilds_the_mesh_and_adjusts) {
  const auto loop = qp::testing::regular_loop(8, 3);
  const json r = call(loop_body(loop));
  const json again =
      call(loop_body(loop, {{"corners", r["loop"]["corners"]}, {"layout", r["layout"]}}));
  EXPECT_EQ(again["mesh"]["faces"], r["mesh"]["faces"]);
  // The adjust route takes the loop with fixed corners too.
  const std::string variable = r["pattern"]["variables"].items().begin().key();
  json adjust = loop_body(loop, {{"corners", r["loop"]["corners"]},
                                 {"pattern", r["pattern"]},
                                 {"variable", variable},
                                 {"direction", "increase"}});
  Response a = qp::api::handle_adjust(adjust.dump(), kConfig);
  const json aj = json::parse(a.body);
  EXPECT_TRUE(a.status == 200 ||
              (aj.contains("error") && aj["error"]["code"] == "adjustment_infeasible"))
      << a.body;
  if (a.status == 200) {
    EXPECT_EQ(aj["sides"], r["sides"]);
  }
}

TEST(Loop, num_sides_and_pins) {
  const auto loop = qp::testing::circle_loop(32);
  const json three = call(loop_body(loop, {{"num_sides", 3}}));
  expect_consistent(three, loop);
  EXPECT_EQ(three["loop"]["corners"].size(), 3u);
  const json some = call(loop_body(loop, {{"num_sides", {5, 6}}, {"corners", {7}}}));
  expect_consistent(some, loop);
  const auto c = some["loop"]["corners"].get<std::vector<int>>();
  EXPECT_TRUE(c.size() == 5 || c.size() == 6);
  EXPECT_TRUE(std::find(c.begin(), c.end(), 7) != c.end());
  const json pinned = call(loop_body(loop, {{"corners", {9, 1, 17, 25}}}));
  EXPECT_EQ(pinned["loop"]["corners"], json({1, 9, 17, 25}));
}

TEST(Loop, three_d_odd_ring_svg_and_batch) {
  // 3D points, an odd loop with odd: triangle, and a ring.
  std::vector<qp::Vec3> loop = qp::testing::circle_loop(21);
  for (auto& p : loop) p[2] = 0.2 * p[0] * p[0];
  json body = {{"boundary", {{"loop", points_json(loop, false)}}}, {"odd", "triangle"}};
  const json odd = call(body);
  expect_consistent(odd, loop);
  EXPECT_EQ(odd["triangles"].size(), 1u);
  json ring = json::array();
  for (const auto& p : loop) ring.push_back({1.2 * p[0], 1.2 * p[1], p[2] + 0.1});
  body["boundary"]["ring"] = ring;
  const json ringed = call(body);
  expect_consistent(ringed, loop);
  Response svg;
  call(loop_body(qp::testing::regular_loop(8, 2)), Format::kSvg, &svg);
  EXPECT_EQ(svg.status, 200);
  EXPECT_EQ(svg.content_type, "image/svg+xml");
  EXPECT_NE(svg.body.find("<svg"), std::string::npos);
  const json batch = {
      {"requests", {loop_body(qp::testing::regular_loop(8, 2)), {{"sides", {2, 2}}}}}};
  Response b = qp::api::handle_batch(batch.dump(), kConfig);
  const json bj = json::parse(b.body);
  ASSERT_EQ(bj["results"].size(), 2u);
  EXPECT_EQ(bj["results"][0]["loop"]["corners"].size(), 4u);
  EXPECT_FALSE(bj["results"][1].contains("loop"));
}

TEST(Loop, bad_fields_are_typed_errors) {
  const auto loop = qp::testing::circle_loop(12);
  const json ok = loop_body(loop);
  json both = ok;
  both["sides"] = {4, 4, 4};
  expect_error(both, "invalid_field", "sides");
  expect_error({{"sides", {2, 2}}, {"corners", {0, 1}}}, "invalid_field", "corners");
  expect_error({{"sides", {2, 2}}, {"num_sides", 4}}, "invalid_field", "num_sides");
  expect_error({{"boundary", {{"loop", points_json(loop)}, {"points", points_json(loop)}}}},
               "invalid_field", "boundary");
  expect_error({{"boundary", {{"loop", 3}}}}, "invalid_field", "boundary.loop");
  expect_error({{"boundary", {{"loop", {{0, 0}, {1, 0}}}}}}, "invalid_field", "boundary.loop");
  expect_error({{"boundary", {{"loop", {{0, 0}, {1, "x"}, {1, 1}, {0, 1}}}}}}, "invalid_field",
               "boundary.loop[1]");
  expect_error(loop_body(qp::testing::circle_loop(13)), "odd_total", "boundary.loop");
  expect_error(loop_body(qp::testing::circle_loop(2002)), "too_large", "boundary.loop");
  expect_error(loop_body(loop, {{"corners", {0, 12}}}), "invalid_field", "corners[1]");
  expect_error(loop_body(loop, {{"corners", {3, 3}}}), "invalid_field", "corners[1]");
  expect_error(loop_body(loop, {{"corners", {-1, 3}}}), "invalid_field", "corners[0]");
  expect_error(loop_body(loop, {{"corners", "0,3"}}), "invalid_field", "corners");
  expect_error(loop_body(loop, {{"corners", {0.5, 3}}}), "invalid_field", "corners[0]");
  expect_error(loop_body(loop, {{"corners", {4}}}), "unsupported_sides", "corners");
  expect_error(loop_body(loop, {{"num_sides", 1}}), "unsupported_sides", "num_sides");
  expect_error(loop_body(loop, {{"num_sides", 17}}), "unsupported_sides", "num_sides");
  expect_error(loop_body(loop, {{"num_sides", json::array()}}), "invalid_field", "num_sides");
  expect_error(loop_body(loop, {{"num_sides", "4"}}), "invalid_field", "num_sides");
  expect_error(loop_body(loop, {{"num_sides", 99999999999LL}}), "unsupported_sides", "num_sides");
  expect_error(loop_body(loop, {{"corners", {0, 2, 4, 6}}, {"num_sides", 3}}), "invalid_field",
               "num_sides");
  // A layout (here a well-formed one of the chosen fill) needs the corners it belongs to.
  const json chosen = call(loop_body(loop));
  ASSERT_TRUE(chosen.contains("layout")) << chosen.dump().substr(0, 200);
  expect_error(loop_body(loop, {{"layout", chosen["layout"]}}), "invalid_field", "layout");
  json short_ring = ok;
  short_ring["boundary"]["ring"] = points_json(qp::testing::circle_loop(10));
  expect_error(short_ring, "invalid_field", "boundary.ring");
  // A pattern checked against the fixed corners' sides.
  expect_error(
      loop_body(loop, {{"corners", {0, 3, 6, 9}},
                       {"pattern", {{"id", 0}, {"permutation", 0}, {"variables", {{"x", 1}}}}}}),
      "unknown_variable", "pattern.variables.x");
}

}  // namespace
