// The "geometry" request field and the "quality" block: smooth (the default) and laplacian give
// the core's positions for each geometry on every route that builds a mesh; any other value is
// a typed 400; the quality block carries every field the OpenAPI document describes.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "qp/api/errors.h"
#include "qp/api/handlers.h"
#include "qp/api/router.h"
#include "qp/core/fill/fill_patch.h"
#include "solve_patch.h"

namespace {

using nlohmann::json;

const qp::api::ApiConfig kConfig{};

const char* kArrow =
    R"("sides":[4,4,4,4,4],"boundary":{"corners":[[0,0,0],[2,0,0],[2,2,0],[1,0.6,0],[0,2,0]]})";

json parse(const qp::api::Response& r) { return json::parse(r.body, nullptr, false); }

std::vector<qp::Vec3> core_positions(qp::Geometry g) {
  qp::PatchRequest opts;
  opts.context.geometry = g;
  opts.context.boundary.kind = qp::BoundarySpec::Kind::kCorners;
  opts.context.boundary.points = {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {1, 0.6, 0}, {0, 2, 0}};
  return qp::testing::solve_patch({4, 4, 4, 4, 4}, opts)->mesh.vertices;
}

std::vector<qp::Vec3> vertices_of(const json& j) {
  std::vector<qp::Vec3> out;
  for (const auto& v : j["mesh"]["vertices"]) out.push_back({v[0], v[1], v[2]});
  return out;
}

TEST(Geometry, smooth_is_the_default_and_laplacian_is_the_paper) {
  const auto plain = parse(qp::api::handle_quadrangulate(std::string("{") + kArrow + "}", kConfig));
  const auto smooth = parse(qp::api::handle_quadrangulate(
      std::string("{") + kArrow + R"(,"geometry":"smooth"})", kConfig));
  const auto paper = parse(qp::api::handle_quadrangulate(
      std::string("{") + kArrow + R"(,"geometry":"laplacian"})", kConfig));
  EXPECT_EQ(vertices_of(plain), core_positions(qp::Geometry::kSmooth));
  EXPECT_EQ(vertices_of(smooth), core_positions(qp::Geometry::kSmooth));
  EXPECT_EQ(vertices_of(paper), core_positions(qp::Geometry::kLaplacian));
  // The arrow folds with the paper's positions and not with the default ones.
  EXPECT_EQ(smooth["quality"]["inverted_quads"], 0);
  EXPECT_GT(paper["quality"]["inverted_quads"].get<int>(), 0);
}

TEST(Geometry, reaches_batch_adjust_and_transfer) {
  // A batch entry is a quadrangulate body.
  const auto batch = parse(qp::api::handle_batch(
      std::string(R"({"requests":[{)") + kArrow + R"(,"geometry":"laplacian"},{)" + kArrow + "}]}",
      kConfig));
  ASSERT_EQ(batch["results"].size(), 2u);
  EXPECT_EQ(vertices_of(batch["results"][0]), core_positions(qp::Geometry::kLaplacian));
  EXPECT_EQ(vertices_of(batch["results"][1]), core_positions(qp::Geometry::kSmooth));
  // Adjust and transfer build a mesh too: the paper's geometry gives the regular square.
  const auto q = parse(qp::api::handle_quadrangulate(R"({"sides":[8,6,4,10]})", kConfig));
  const std::string pattern = q["pattern"].dump();
  int adjusted = 0;
  for (const char* geometry : {"smooth", "laplacian"}) {
    for (const auto& [name, value] : q["pattern"]["variables"].items()) {
      const auto adj = parse(qp::api::handle_adjust(
          R"({"sides":[8,6,4,10],"pattern":)" + pattern + R"(,"variable":")" + name +
              R"(","direction":"increase","geometry":")" + geometry + "\"}",
          kConfig));
      if (adj.contains("error")) continue;  // that variable cannot grow alone
      ++adjusted;
      const double c0y = adj["mesh"]["vertices"][adj["mesh"]["corners"][0].get<int>()][1];
      const double c1y = adj["mesh"]["vertices"][adj["mesh"]["corners"][1].get<int>()][1];
      EXPECT_NEAR(c0y, c1y, 1e-12);  // side 0 horizontal in both
      // The paper's square has its corners at 45 degrees; the default's (8, 6, 4, 10) quad not.
      EXPECT_EQ(std::abs(c0y + std::sqrt(0.5)) < 1e-12, std::string(geometry) == "laplacian");
    }
  }
  EXPECT_GT(adjusted, 0);
  const auto tr = qp::api::handle_transfer(
      R"({"sides":[8,6,4,10],"pattern":)" + pattern + R"(,"from":"x","to":"p0","geometry":"nice"})",
      kConfig);
  EXPECT_EQ(tr.status, 400);
  EXPECT_EQ(parse(tr)["error"]["field"], "geometry");
}

TEST(Geometry, other_values_are_a_typed_400) {
  for (const char* value : {R"("fast")", "3", "true", R"(["smooth"])", R"("Smooth")"}) {
    const auto r = qp::api::handle_quadrangulate(
        std::string(R"({"sides":[4,4,4,4],"geometry":)") + value + "}", kConfig);
    EXPECT_EQ(r.status, 400) << value;
    const auto j = parse(r);
    EXPECT_EQ(j["error"]["code"], "invalid_field") << value;
    EXPECT_EQ(j["error"]["field"], "geometry") << value;
  }
}

TEST(Quality, the_block_has_every_documented_field) {
  const auto j = parse(qp::api::handle_quadrangulate(std::string("{") + kArrow + "}", kConfig));
  const json doc = json::parse(qp::api::openapi_document());
  const auto& schema = doc["components"]["schemas"]["Quality"]["properties"];
  ASSERT_TRUE(j.contains("quality"));
  for (const auto& [name, _] : schema.items()) EXPECT_TRUE(j["quality"].contains(name)) << name;
  for (const auto& [name, _] : j["quality"].items()) EXPECT_TRUE(schema.contains(name)) << name;
  for (const auto& [name, field] : schema.items()) {
    EXPECT_FALSE(field.value("description", "").empty()) << name;
  }
  EXPECT_EQ(doc["components"]["schemas"]["Result"]["properties"]["quality"]["$ref"],
            "#/components/schemas/Quality");
  EXPECT_EQ(doc["components"]["schemas"]["QuadrangulateRequest"]["properties"]["geometry"]["enum"],
            json({"smooth", "laplacian"}));
}

}  // namespace
