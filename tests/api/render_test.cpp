// The direct result writer produces the JSON tree of result_json (the same fields in the same
// order, every number the same value), with and without extra fields, for every valid input in
// a box and for large patches; its numbers read back exactly and are laid out as the tree dump
// lays them out.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>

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

// The text read back, dumped by nlohmann: equal to tree_text exactly when the text holds the
// tree's fields in its order with the same values (numbers compared by their dumps, so -0.0
// and 0.0 differ).
std::string reparsed(const std::string& text) {
  return qp::api::dump(nlohmann::ordered_json::parse(text));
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
        ASSERT_EQ(reparsed(qp::api::result_json_text(*q)), tree_text(*q, nullptr))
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
  EXPECT_EQ(reparsed(qp::api::result_json_text(*q, &extra)), tree_text(*q, &extra));
  nlohmann::ordered_json empty = nlohmann::ordered_json::object();
  EXPECT_EQ(reparsed(qp::api::result_json_text(*q, &empty)), tree_text(*q, &empty));
  // Decomposed results (above six sides) carry decomposition and chords.
  for (const std::vector<int>& sides :
       std::vector<std::vector<int>>{{1, 1, 1, 1, 1, 1, 2},
                                     {3, 5, 2, 4, 6, 1, 3},
                                     {2, 2, 2, 2, 2, 2, 2, 2},
                                     {5, 4, 3, 6, 2, 7, 1, 8, 4, 2}}) {
    auto d = qp::testing::solve_patch(sides);
    ASSERT_TRUE(d.ok()) << ::testing::PrintToString(sides);
    EXPECT_EQ(reparsed(qp::api::result_json_text(*d, &extra)), tree_text(*d, &extra))
        << ::testing::PrintToString(sides);
  }
  auto large = qp::testing::solve_patch({100, 100, 100, 100});
  ASSERT_TRUE(large.ok());
  EXPECT_EQ(reparsed(qp::api::result_json_text(*large)), tree_text(*large, nullptr));
}

std::string number_text(double v) {
  std::string out;
  qp::api::append_json_number(out, v);
  return out;
}

// A number's text is nlohmann's dump of it, or (where nlohmann's Grisu2 digits are not the
// shortest, or not the closest of the shortest) a text no longer than it in the same layout;
// either way it reads back as v.
void expect_number(double v) {
  const std::string ours = number_text(v);
  const std::string theirs = nlohmann::json(v).dump();
  ASSERT_EQ(std::bit_cast<std::uint64_t>(std::strtod(ours.c_str(), nullptr)),
            std::bit_cast<std::uint64_t>(v))
      << ours;
  if (ours == theirs) return;
  ASSERT_LE(ours.size(), theirs.size()) << ours << " against " << theirs;
  ASSERT_EQ(ours.find('e') == std::string::npos, theirs.find('e') == std::string::npos)
      << ours << " against " << theirs;
}

TEST(ResultText, numbers_read_back_exactly_in_the_tree_dumps_layout) {
  EXPECT_EQ(number_text(0.0), "0.0");
  EXPECT_EQ(number_text(-0.0), "-0.0");
  EXPECT_EQ(number_text(1.0), "1.0");
  EXPECT_EQ(number_text(-2.5), "-2.5");
  EXPECT_EQ(number_text(123456789.125), "123456789.125");
  EXPECT_EQ(number_text(1e14), "100000000000000.0");
  EXPECT_EQ(number_text(1e15), "1e+15");
  EXPECT_EQ(number_text(1e20), "1e+20");
  EXPECT_EQ(number_text(0.0001), "0.0001");
  EXPECT_EQ(number_text(0.00012), "0.00012");
  EXPECT_EQ(number_text(1e-5), "1e-05");
  EXPECT_EQ(number_text(-1e-7), "-1e-07");
  EXPECT_EQ(number_text(1.1102230246251565e-16), "1.1102230246251565e-16");
  EXPECT_EQ(number_text(1e300), "1e+300");
  EXPECT_EQ(number_text(std::numeric_limits<double>::denorm_min()), "5e-324");
  EXPECT_EQ(number_text(std::numeric_limits<double>::quiet_NaN()), "null");
  EXPECT_EQ(number_text(-std::numeric_limits<double>::infinity()), "null");
  for (double v : {0.1, 1.0 / 3, 2.0 / 3, 0.7327307726157611, 5e-324, 1.7976931348623157e308,
                   2.2250738585072014e-308, 9007199254740993.0, 999999999999999.0}) {
    ASSERT_NO_FATAL_FAILURE(expect_number(v));
    ASSERT_NO_FATAL_FAILURE(expect_number(-v));
  }
  // Positions-like values and arbitrary bit patterns.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.5, 1.5);
  for (int k = 0; k < 200000; ++k) {
    ASSERT_NO_FATAL_FAILURE(expect_number(unit(rng)));
    const double any = std::bit_cast<double>(rng());
    if (std::isfinite(any)) {
      ASSERT_NO_FATAL_FAILURE(expect_number(any));
    }
  }
}

// The text of v from std::to_chars's shortest scientific digits, laid out as the tree dump
// lays numbers out: fixed from 1e-4 to below 1e15 (".0" on whole numbers), else d.ddde+XX.
std::string to_chars_layout(double v) {
  std::string out = std::signbit(v) ? "-" : "";
  v = std::fabs(v);
  if (v == 0) return out + "0.0";
  char sci[40];
  char* end = std::to_chars(sci, sci + sizeof sci - 1, v, std::chars_format::scientific).ptr;
  *end = '\0';
  const char* e = std::find(sci, end, 'e');
  std::string digits(1, sci[0]);
  if (sci[1] == '.') digits.append(sci + 2, static_cast<size_t>(e - sci - 2));
  const int point = std::atoi(e + 1) + 1;
  const int len = static_cast<int>(digits.size());
  if (len <= point && point <= 15) return out + digits + std::string(point - len, '0') + ".0";
  if (0 < point && point <= 15) return out + digits.substr(0, point) + "." + digits.substr(point);
  if (-3 <= point && point <= 0) return out + "0." + std::string(-point, '0') + digits;
  const int x = point - 1;
  char exponent[16];
  std::snprintf(exponent, sizeof exponent, "e%c%02d", x < 0 ? '-' : '+', std::abs(x));
  return out + digits.substr(0, 1) + (len > 1 ? "." + digits.substr(1) : "") + exponent;
}

TEST(ResultText, numbers_have_the_shortest_digits_of_to_chars) {
  for (double v : {0.5, 1.0, 10.0, 123.0, 0.0001, 0.001, 1e-5, 1e14, 1e15, 1e16, 12.5, 1e21, 1e-300,
                   5e-324, 1.7976931348623157e308, 9007199254740993.0, 0.1 + 0.2}) {
    EXPECT_EQ(number_text(v), to_chars_layout(v));
    EXPECT_EQ(number_text(-v), to_chars_layout(-v));
  }
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.5, 1.5);
  for (int k = 0; k < 200000; ++k) {
    const double u = unit(rng);
    ASSERT_EQ(number_text(u), to_chars_layout(u));
    const double scaled = u * std::pow(10.0, static_cast<int>(rng() % 40) - 20);
    ASSERT_EQ(number_text(scaled), to_chars_layout(scaled));
    const double decimal = static_cast<double>(rng() % 100000) / std::pow(10.0, rng() % 8);
    ASSERT_EQ(number_text(decimal), to_chars_layout(decimal));
    const double any = std::bit_cast<double>(rng());
    if (std::isfinite(any)) {
      ASSERT_EQ(number_text(any), to_chars_layout(any));
    }
  }
}

}  // namespace
