// Layouts on the wire: every result and alternative carries one, sending it back rebuilds the
// same mesh (quadrangulate, batch), adjust and transfer take one, tampered layouts get typed
// errors, and `prefer` selects the preference.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "qp/api/errors.h"
#include "qp/api/handlers.h"
#include "side_box.h"

namespace {

using nlohmann::json;
using qp::api::ApiConfig;
using qp::api::Response;

const ApiConfig kConfig{};

json body_of(const Response& r) {
  json j = json::parse(r.body, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << r.body;
  return j;
}

json quadrangulate(const json& request) {
  const Response r = qp::api::handle_quadrangulate(request.dump(), kConfig);
  EXPECT_EQ(r.status, 200) << request.dump() << " -> " << r.body;
  return body_of(r);
}

void expect_error(const Response& r, const std::string& code, const std::string& field) {
  const json j = body_of(r);
  ASSERT_TRUE(j.contains("error")) << r.body;
  EXPECT_EQ(j["error"]["code"], code) << r.body;
  EXPECT_EQ(j["error"].value("field", ""), field) << r.body;
  EXPECT_EQ(r.status, qp::api::error_info(*qp::api::error_from_name(code)).http_status);
}

// Checks every alternative of `sides`: its layout sent back rebuilds a mesh with the entry's
// counts and choices, whose own layout is the one sent. Returns the number checked.
int round_trip_all(const std::vector<int>& sides) {
  const Response r = qp::api::handle_alternatives(json{{"sides", sides}}.dump(), kConfig);
  EXPECT_EQ(r.status, 200) << r.body;
  const json alts = body_of(r)["alternatives"];
  int checked = 0;
  for (const auto& a : alts) {
    EXPECT_TRUE(a.contains("layout") && a.contains("max_valence")) << a.dump();
    const json q = quadrangulate({{"sides", sides}, {"layout", a["layout"]}});
    if (::testing::Test::HasFailure()) return checked;
    EXPECT_EQ(q["layout"], a["layout"]);
    EXPECT_EQ(q["mesh"]["faces"].size(), a["faces"].get<size_t>());
    EXPECT_EQ(q["mesh"]["vertices"].size(), a["vertices"].get<size_t>());
    EXPECT_EQ(q["singularities"].size(), a["irregular_vertices"].get<size_t>());
    EXPECT_EQ(q["quality"]["max_valence"], a["max_valence"]);
    if (a["id"].is_null()) {
      EXPECT_EQ(q["decomposition"], a["decomposition"]);
      EXPECT_EQ(q["chords"], a["chords"]);
    } else {
      EXPECT_EQ(q["pattern"]["id"], a["id"]);
      EXPECT_EQ(q["pattern"]["permutation"], a["permutation"]);
      EXPECT_EQ(q["pattern"]["variables"], a["variables"]);
    }
    ++checked;
  }
  return checked;
}

TEST(LayoutApi, every_alternative_in_a_box_rebuilds_from_its_layout) {
  int checked = 0;
  for (int n = 2; n <= 9; ++n) {
    const int max_side = n == 2 ? 7 : n <= 4 ? 4 : n <= 7 ? 3 : 2;
    std::vector<int> l(n, 1);
    while (true) {
      int total = 0;
      for (int x : l) total += x;
      if (total % 2 == 0 && !(n == 2 && l[0] == 1 && l[1] == 1)) checked += round_trip_all(l);
      if (::testing::Test::HasFailure()) return;
      if (!qp::testing::next_in_box(l, max_side, 1)) break;
    }
  }
  std::cout << checked << " alternatives rebuilt from their layouts\n";
  EXPECT_GT(checked, 1000);
}

TEST(LayoutApi, a_result_sent_back_gives_the_same_body) {
  for (const auto& sides : std::vector<std::vector<int>>{
           std::vector<int>{3, 5, 2, 4}, std::vector<int>{4, 4, 4, 4, 4, 4, 4, 4},
           std::vector<int>{5, 3, 6, 4, 5, 7, 3, 4, 6, 5, 2}}) {
    json first = quadrangulate({{"sides", sides}});
    // Whether the ranking could have kept a singularity off the sides is a verdict on its
    // choice; a layout sent back is the client's, so the answer has none.
    if (first.contains("side_singularities")) first["side_singularities"].erase("forced");
    const json again = quadrangulate({{"sides", sides}, {"layout", first["layout"]}});
    EXPECT_EQ(first, again);
    // A decomposed result's `pattern` sent back (what the editor does) works too.
    const json echoed = quadrangulate({{"sides", sides}, {"pattern", first["pattern"]}});
    EXPECT_EQ(first, echoed);
    // So does /v1/batch.
    const Response b = qp::api::handle_batch(
        json{{"requests", {{{"sides", sides}, {"layout", first["layout"]}}}}}.dump(), kConfig);
    ASSERT_EQ(b.status, 200);
    EXPECT_EQ(body_of(b)["results"][0], first);
  }
}

TEST(LayoutApi, an_odd_loop_sends_back_its_layout_for_the_extended_sides) {
  for (const auto& sides : std::vector<std::vector<int>>{std::vector<int>{3, 5, 2, 3},
                                                         std::vector<int>{3, 5, 2, 4, 6, 3, 2}}) {
    const json first = quadrangulate({{"sides", sides}, {"odd", "triangle"}});
    ASSERT_EQ(first["triangles"].size(), 1u);
    const json again =
        quadrangulate({{"sides", sides}, {"odd", "triangle"}, {"layout", first["layout"]}});
    EXPECT_EQ(first, again);
  }
}

TEST(LayoutApi, adjust_and_transfer_take_a_decomposition_layout) {
  const std::vector<int> sides = {4, 4, 4, 4, 4, 4, 4, 4};
  const json first = quadrangulate({{"sides", sides}, {"controls", true}});
  ASSERT_TRUE(first["layout"]["kind"] == "decomposition");
  int moved = 0;
  for (const auto& [name, c] : first["controls"]["variables"].items()) {
    if (!c["increase"].get<bool>() || moved >= 5) continue;
    const Response r = qp::api::handle_adjust(json{{"sides", sides},
                                                   {"layout", first["layout"]},
                                                   {"variable", name},
                                                   {"direction", "increase"},
                                                   {"controls", true}}
                                                  .dump(),
                                              kConfig);
    ASSERT_EQ(r.status, 200) << name << ": " << r.body;
    const json next = body_of(r);
    EXPECT_GE(next["controls"]["variables"][name]["value"].get<long long>(),
              c["value"].get<long long>() + 1)
        << name;
    ++moved;
  }
  EXPECT_GT(moved, 0);
  expect_error(qp::api::handle_adjust(json{{"sides", sides},
                                           {"layout", first["layout"]},
                                           {"variable", "part99.x"},
                                           {"direction", "increase"}}
                                          .dump(),
                                      kConfig),
               "unknown_variable", "variable");
  expect_error(qp::api::handle_transfer(json{{"sides", sides},
                                             {"layout", first["layout"]},
                                             {"from", "part0.p0"},
                                             {"to", "part1.p0"}}
                                            .dump(),
                                        kConfig),
               "transfer_infeasible", "to");
  // A pattern layout works like `pattern`.
  const json pat = quadrangulate({{"sides", {8, 6, 4, 10}}});
  const Response r = qp::api::handle_adjust(json{{"sides", {8, 6, 4, 10}},
                                                 {"layout", pat["layout"]},
                                                 {"variable", "p0"},
                                                 {"direction", "increase"}}
                                                .dump(),
                                            kConfig);
  EXPECT_EQ(r.status, 200) << r.body;
}

TEST(LayoutApi, tampered_layouts_get_typed_errors) {
  const std::vector<int> sides = {4, 4, 4, 4, 4, 4, 4, 4};
  const json first = quadrangulate({{"sides", sides}});
  auto send = [&](const json& layout) {
    return qp::api::handle_quadrangulate(json{{"sides", sides}, {"layout", layout}}.dump(),
                                         kConfig);
  };
  json l = first["layout"];
  l["chords"][0]["edges"] = 5;  // an odd part, or parts whose choices no longer fit
  const Response odd = send(l);
  EXPECT_EQ(odd.status, 422) << odd.body;
  l = first["layout"];
  l["chords"][0]["from"] = {{"boundary", 999}};
  expect_error(send(l), "invalid_field", "layout.chords[0].from");
  l = first["layout"];
  l["chords"][0]["from"] = {{"chord", 0}, {"at", 1}, {"side", "up"}};
  expect_error(send(l), "invalid_field", "layout.chords[0].from.side");
  l = first["layout"];
  l["parts"].erase(0);
  expect_error(send(l), "invalid_field", "layout.parts");
  l = first["layout"];
  l["parts"][1]["variables"]["p0"] = l["parts"][1]["variables"]["p0"].get<int>() + 1;
  expect_error(send(l), "infeasible_choice", "layout.parts[1].variables");
  l = first["layout"];
  l["parts"][2]["id"] = 7;
  expect_error(send(l), "invalid_field", "layout.parts[2].id");
  l = first["layout"];
  l["kind"] = "mesh";
  expect_error(send(l), "invalid_field", "layout.kind");
  l = first["layout"];
  l["extra"] = 1;
  expect_error(send(l), "invalid_field", "layout.extra");
  expect_error(
      qp::api::handle_quadrangulate(
          json{{"sides", sides}, {"layout", first["layout"]}, {"pattern", first["layout"]}}.dump(),
          kConfig),
      "invalid_field", "layout");
  // A pattern layout for the wrong sides.
  expect_error(qp::api::handle_quadrangulate(
                   json{{"sides", {8, 6, 4, 12}},
                        {"layout", quadrangulate({{"sides", {8, 6, 4, 10}}})["layout"]}}
                       .dump(),
                   kConfig),
               "infeasible_choice", "layout.variables");
}

TEST(LayoutApi, prefer_selects_the_preference_and_rejects_unknown_values) {
  const json paper = quadrangulate({{"sides", {2, 4, 10, 2, 4}}});
  const json same = quadrangulate({{"sides", {2, 4, 10, 2, 4}}, {"prefer", "paper"}});
  EXPECT_EQ(paper, same);
  const json fewest =
      quadrangulate({{"sides", {2, 4, 10, 2, 4}}, {"prefer", "fewest_singularities"}});
  EXPECT_LT(fewest["singularities"].size(), paper["singularities"].size());
  const json quality = quadrangulate({{"sides", {2, 4, 10, 2, 4}}, {"prefer", "quality"}});
  EXPECT_EQ(quality["layout"]["kind"], "pattern");
  expect_error(qp::api::handle_quadrangulate(R"({"sides":[3,5,2,4],"prefer":"best"})", kConfig),
               "invalid_field", "prefer");
  expect_error(qp::api::handle_quadrangulate(R"({"sides":[3,5,2,4],"prefer":1})", kConfig),
               "invalid_field", "prefer");
}

TEST(LayoutApi, alternatives_are_best_first_with_their_valences) {
  const Response r = qp::api::handle_alternatives(R"({"sides":[3,5,7,9,4,2]})", kConfig);
  ASSERT_EQ(r.status, 200);
  const json alts = body_of(r)["alternatives"];
  ASSERT_GT(alts.size(), 1u);
  for (size_t i = 1; i < alts.size(); ++i) {
    const auto key = [](const json& a) {
      return std::make_tuple(a["max_valence"].get<int>(), a["valence_excess"].get<int>(),
                             a["irregular_vertices"].get<int>());
    };
    EXPECT_LE(key(alts[i - 1]), key(alts[i]));
  }
  EXPECT_TRUE(alts[0].contains("quality"));
}

}  // namespace
