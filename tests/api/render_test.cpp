// The direct result writer produces byte for byte what the JSON tree dump produced, with and
// without extra fields, for every valid input in a box and for large patches.
#include <gtest/gtest.h>

#include "qp/api/formats.h"
#include "qp/core/explore/explore.h"
#include "qp/core/fill/fill_patch.h"
#include "side_box.h"
#include "solve_patch.h"

namespace {

std::string tree_text(const qp::Quadrangulation& q, const nlohmann::ordered_json* extra) {
  nlohmann::ordered_json body = qp::api::result_json(q);
  if (extra) {
    for (const auto& item : extra->items()) body[item.key()] = item.value();
  }
  return qp::api::dump(body);
}

TEST(ResultText, equals_the_tree_dump_for_every_input_in_a_box) {
  long long checked = 0;
  for (int n = 2; n <= 6; ++n) {
    const int max_side = n == 2 ? 12 : n == 3 ? 8 : n == 4 ? 6 : 4;
    std::vector<int> l(n, 1);
    while (true) {
      auto q = qp::testing::solve_patch(l);
      if (q.ok()) {
        ++checked;
        ASSERT_EQ(qp::api::result_json_text(*q), tree_text(*q, nullptr))
            << ::testing::PrintToString(l);
      }
      if (!qp::testing::next_in_box(l, max_side)) break;
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(ResultText, equals_the_tree_dump_with_extras_and_odd_coordinates) {
  qp::PatchRequest opts;
  opts.context.boundary.kind = qp::BoundarySpec::Kind::kCorners;
  opts.context.boundary.points = {
      {-1e-7, 0, 1e20}, {2.5, -0.0, 1}, {2, 3.25e-5, 3}, {0, 2, 123456789.125}};
  auto q = qp::testing::solve_patch({8, 6, 4, 10}, opts);
  ASSERT_TRUE(q.ok());
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
  extra["alternatives"] = nlohmann::ordered_json::array({{{"id", 1}, {"key", "4_1"}}});
  extra["controls"] = {{"variables", nlohmann::ordered_json::object()}, {"note", "caf\xc3\xa9"}};
  EXPECT_EQ(qp::api::result_json_text(*q, &extra), tree_text(*q, &extra));
  nlohmann::ordered_json empty = nlohmann::ordered_json::object();
  EXPECT_EQ(qp::api::result_json_text(*q, &empty), tree_text(*q, &empty));
  // Decomposed results (above six sides) carry decomposition and chords.
  for (const std::vector<int>& sides :
       std::vector<std::vector<int>>{{1, 1, 1, 1, 1, 1, 2},
                                     {3, 5, 2, 4, 6, 1, 3},
                                     {2, 2, 2, 2, 2, 2, 2, 2},
                                     {5, 4, 3, 6, 2, 7, 1, 8, 4, 2}}) {
    auto d = qp::testing::solve_patch(sides);
    ASSERT_TRUE(d.ok()) << ::testing::PrintToString(sides);
    EXPECT_EQ(qp::api::result_json_text(*d, &extra), tree_text(*d, &extra))
        << ::testing::PrintToString(sides);
  }
  auto large = qp::testing::solve_patch({100, 100, 100, 100});
  ASSERT_TRUE(large.ok());
  EXPECT_EQ(qp::api::result_json_text(*large), tree_text(*large, nullptr));
}

}  // namespace
