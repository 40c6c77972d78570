// The `odd` and `boundary.ring` request fields through the handlers: their answers in every
// format, and their typed errors.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "qp/api/errors.h"
#include "qp/api/handlers.h"

namespace {

using nlohmann::json;
using qp::api::ApiConfig;
using qp::api::Format;
using qp::api::Response;

const ApiConfig kConfig{};

json body_of(const Response& r) {
  json j = json::parse(r.body, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.body;
  return j;
}

void expect_error(const Response& r, const std::string& code, const std::string& field) {
  const json j = body_of(r);
  ASSERT_TRUE(j.contains("error")) << r.body;
  EXPECT_EQ(j["error"]["code"], code) << r.body;
  EXPECT_EQ(j["error"].value("field", ""), field) << r.body;
  EXPECT_EQ(r.status, qp::api::error_info(*qp::api::error_from_name(code)).http_status);
}

// Checks an odd answer: one 3-vertex face (listed in "triangles"), the rest quads, the asked
// sides, the extended sides, and the quality block counting the triangle.
void expect_one_triangle(const json& j, const std::vector<int>& sides) {
  ASSERT_TRUE(j.contains("triangles")) << j.dump();
  ASSERT_EQ(j["triangles"].size(), 1u);
  int triangles = 0;
  for (const auto& f : j["mesh"]["faces"]) {
    ASSERT_TRUE(f.size() == 3 || f.size() == 4);
    triangles += f.size() == 3;
  }
  EXPECT_EQ(triangles, 1);
  EXPECT_EQ(j["mesh"]["faces"][j["triangles"][0].get<int>()].size(), 3u);
  EXPECT_EQ(j["sides"], sides);
  std::vector<int> lengths;
  for (const auto& s : j["mesh"]["sides"]) lengths.push_back(static_cast<int>(s.size()) - 1);
  EXPECT_EQ(lengths, sides);
  EXPECT_EQ(j["quality"]["triangles"], 1);
  EXPECT_EQ(j["quality"]["inverted_quads"], 0);
  int total = 0;
  for (int l : j["extended_sides"]) total += l;
  EXPECT_EQ(total % 2, 0);
}

TEST(OddField, triangle_fills_an_odd_loop_with_one_triangle) {
  auto r = qp::api::handle_quadrangulate(R"({"sides":[3,5,2,3],"odd":"triangle"})", kConfig);
  ASSERT_EQ(r.status, 200) << r.body;
  expect_one_triangle(body_of(r), {3, 5, 2, 3});
  EXPECT_EQ(body_of(r)["extended_sides"], (std::vector<int>{3, 6, 2, 3}));
}

TEST(OddField, error_is_the_default_and_other_values_are_refused) {
  expect_error(qp::api::handle_quadrangulate(R"({"sides":[3,5,2,3]})", kConfig), "odd_total",
               "sides");
  expect_error(qp::api::handle_quadrangulate(R"({"sides":[3,5,2,3],"odd":"error"})", kConfig),
               "odd_total", "sides");
  for (const char* bad : {R"("quad")", "true", "1", R"("TRIANGLE")"}) {
    expect_error(qp::api::handle_quadrangulate(
                     std::string(R"({"sides":[3,5,2,3],"odd":)") + bad + "}", kConfig),
                 "invalid_field", "odd");
  }
}

TEST(OddField, an_even_loop_is_answered_as_without_it) {
  auto a = qp::api::handle_quadrangulate(R"({"sides":[8,6,4,10]})", kConfig);
  auto b = qp::api::handle_quadrangulate(R"({"sides":[8,6,4,10],"odd":"triangle"})", kConfig);
  EXPECT_EQ(a.body, b.body);
}

TEST(OddField, formats_write_the_triangle_with_three_vertices) {
  const char* body = R"({"sides":[7,5,6,3],"odd":"triangle"})";
  auto obj = qp::api::handle_quadrangulate(body, kConfig, Format::kObj);
  ASSERT_EQ(obj.status, 200);
  int three = 0, four = 0;
  std::istringstream lines(obj.body);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("f ", 0) != 0) continue;
    const auto spaces = std::count(line.begin(), line.end(), ' ');
    three += spaces == 3;
    four += spaces == 4;
  }
  EXPECT_EQ(three, 1);
  EXPECT_GT(four, 10);
  auto svg = qp::api::handle_quadrangulate(body, kConfig, Format::kSvg);
  ASSERT_EQ(svg.status, 200);
  int triangles_drawn = 0;
  for (size_t at = svg.body.find("<polygon points=\""); at != std::string::npos;
       at = svg.body.find("<polygon points=\"", at + 1)) {
    const size_t end = svg.body.find('"', at + 17);
    const std::string pts = svg.body.substr(at + 17, end - at - 17);
    triangles_drawn += std::count(pts.begin(), pts.end(), ' ') == 2;
  }
  EXPECT_EQ(triangles_drawn, 1);
}

TEST(OddField, a_batch_entry_adjust_and_transfer_take_it) {
  auto batch = qp::api::handle_batch(
      R"({"requests":[{"sides":[3,5,2,3],"odd":"triangle"},{"sides":[3,5,2,3]}]})", kConfig);
  ASSERT_EQ(batch.status, 200);
  const json results = body_of(batch)["results"];
  expect_one_triangle(results[0], {3, 5, 2, 3});
  EXPECT_EQ(results[1]["error"]["code"], "odd_total");

  // Pick a layout of the extended sides that can step, then adjust it with odd still set.
  auto first = body_of(qp::api::handle_quadrangulate(
      R"({"sides":[7,5,6,3],"odd":"triangle","controls":true,"alternatives":true})", kConfig));
  ASSERT_TRUE(first.contains("controls"));
  std::string variable;
  for (const auto& [name, can] : first["controls"]["variables"].items()) {
    if (can["increase"].get<bool>() && variable.empty()) variable = name;
  }
  ASSERT_FALSE(variable.empty()) << first["controls"].dump();
  json request = {{"sides", {7, 5, 6, 3}},
                  {"odd", "triangle"},
                  {"pattern", first["pattern"]},
                  {"variable", variable},
                  {"direction", "increase"}};
  auto adjusted = qp::api::handle_adjust(request.dump(), kConfig);
  ASSERT_EQ(adjusted.status, 200) << adjusted.body;
  const json a = body_of(adjusted);
  expect_one_triangle(a, {7, 5, 6, 3});
  EXPECT_EQ(a["pattern"]["variables"][variable].get<int>(),
            first["pattern"]["variables"][variable].get<int>() + 1);
  // Without odd the same pattern is for other sides: refused.
  request.erase("odd");
  EXPECT_EQ(qp::api::handle_adjust(request.dump(), kConfig).status, 422);
}

// Points of the 32-gon on the unit sphere's circle at 22.5 degrees from the pole, and the
// ring 11.25 degrees further down.
json sphere_boundary(bool with_ring, int count = 32) {
  json points = json::array(), ring = json::array();
  const double t = std::numbers::pi / 8, s = std::numbers::pi / 16;
  for (int i = 0; i < count; ++i) {
    const double a = 2 * std::numbers::pi * i / count;
    points.push_back({std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t)});
    ring.push_back({std::sin(t + s) * std::cos(a), std::sin(t + s) * std::sin(a), std::cos(t + s)});
  }
  json b = {{"points", points}};
  if (with_ring) b["ring"] = ring;
  return b;
}

double worst_sphere_distance(const json& result) {
  double worst = 0;
  for (const auto& v : result["mesh"]["vertices"]) {
    const double r = std::sqrt(v[0].get<double>() * v[0].get<double>() +
                               v[1].get<double>() * v[1].get<double>() +
                               v[2].get<double>() * v[2].get<double>());
    worst = std::max(worst, std::abs(r - 1));
  }
  return worst;
}

TEST(RingField, continues_a_sphere_and_is_optional) {
  json request = {{"sides", {8, 8, 8, 8}}, {"boundary", sphere_boundary(true)}};
  auto round = qp::api::handle_quadrangulate(request.dump(), kConfig);
  ASSERT_EQ(round.status, 200) << round.body;
  EXPECT_LT(worst_sphere_distance(body_of(round)), 0.01);
  request["boundary"] = sphere_boundary(false);
  auto flat = qp::api::handle_quadrangulate(request.dump(), kConfig);
  ASSERT_EQ(flat.status, 200);
  EXPECT_GT(worst_sphere_distance(body_of(flat)), 0.05);
  request["boundary"]["ring"] = nullptr;  // null = not given
  EXPECT_EQ(qp::api::handle_quadrangulate(request.dump(), kConfig).body, flat.body);
}

TEST(RingField, wrong_rings_are_invalid_field) {
  json request = {{"sides", {8, 8, 8, 8}}, {"boundary", sphere_boundary(true)}};
  request["boundary"]["ring"].erase(request["boundary"]["ring"].size() - 1);
  expect_error(qp::api::handle_quadrangulate(request.dump(), kConfig), "invalid_field",
               "boundary.ring");
  request["boundary"]["ring"] = "around";
  expect_error(qp::api::handle_quadrangulate(request.dump(), kConfig), "invalid_field",
               "boundary.ring");
  request["boundary"]["ring"] = json::array({{1, 2, 3}, {1, "x", 3}});
  expect_error(qp::api::handle_quadrangulate(request.dump(), kConfig), "invalid_field",
               "boundary.ring[1]");
  json ring_only = {{"sides", {8, 8, 8, 8}},
                    {"boundary", {{"ring", sphere_boundary(true)["ring"]}}}};
  expect_error(qp::api::handle_quadrangulate(ring_only.dump(), kConfig), "invalid_field",
               "boundary");
}

TEST(RingField, odd_loops_take_a_ring_of_the_asked_size) {
  json request = {
      {"sides", {8, 8, 8, 7}}, {"odd", "triangle"}, {"boundary", sphere_boundary(true, 31)}};
  auto r = qp::api::handle_quadrangulate(request.dump(), kConfig);
  ASSERT_EQ(r.status, 200) << r.body;
  expect_one_triangle(body_of(r), {8, 8, 8, 7});
  EXPECT_LT(worst_sphere_distance(body_of(r)), 0.01);
  request["boundary"]["ring"].push_back({0, 0, 0});  // 32: one per vertex of the extended loop
  expect_error(qp::api::handle_quadrangulate(request.dump(), kConfig), "invalid_field",
               "boundary.ring");
}

}  // namespace
