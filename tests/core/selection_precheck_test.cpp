// The pre-checks that run before GLPK are exact: whenever they call A.v = b infeasible, GLPK
// finds no solution of A.v = b, v >= 0 integer either, for every pattern and permutation of
// every input in a box. And the recipes they let through are unchanged (the sweep covers
// the selections themselves).
#include <gtest/gtest.h>

#include <functional>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/select/ilp.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"
#include "side_box.h"

namespace {

bool glpk_finds_equalities_feasible(const qp::Pattern& p, const std::vector<long long>& b) {
  qp::IntegerProgram ip = qp::IntegerProgram::with_vars(p.num_params);
  for (int s = 0; s < p.num_sides; ++s) {
    qp::LinearConstraint row;
    row.relation = qp::LinearConstraint::Relation::kEqual;
    row.rhs = static_cast<int>(b[s]);
    for (int j = 0; j < p.num_params; ++j) row.coeffs.push_back(p.columns[j][s]);
    ip.rows.push_back(row);
  }
  return qp::solve_integer_program(ip).has_value();
}

void check_box(int n, int max_side) {
  long long rejected = 0, passed = 0;
  std::vector<int> l(n, 1);
  while (true) {
    for (const qp::Pattern* p : qp::patterns_for(n)) {
      for (int r = 0; r < 2 * n; ++r) {
        const auto permuted = qp::permute_sides(l, r);
        std::vector<long long> b(n);
        for (int s = 0; s < n; ++s) b[s] = permuted[s] - p->constant[s];
        // Negative b is the trivial case; the interesting ones reach the Farkas/congruence rows.
        bool negative = false;
        for (long long v : b) negative = negative || v < 0;
        if (qp::equalities_surely_infeasible(*p, b)) {
          if (!negative) {
            ++rejected;
            ASSERT_FALSE(glpk_finds_equalities_feasible(*p, b))
                << p->key() << " permutation " << r << " sides " << ::testing::PrintToString(l);
          }
        } else {
          ++passed;
        }
      }
    }
    if (!qp::testing::next_in_box(l, max_side)) break;
  }
  std::cout << "N=" << n << " sides<=" << max_side << ": " << rejected
            << " pairs rejected beyond b >= 0, " << passed << " passed to GLPK\n";
  EXPECT_GT(rejected, 0);
  EXPECT_GT(passed, 0);
}

TEST(SelectionPrecheck, rejects_only_infeasible_pairs_two_sides) { check_box(2, 30); }
TEST(SelectionPrecheck, rejects_only_infeasible_pairs_three_sides) { check_box(3, 14); }
TEST(SelectionPrecheck, rejects_only_infeasible_pairs_four_sides) { check_box(4, 8); }
TEST(SelectionPrecheck, rejects_only_infeasible_pairs_five_sides) { check_box(5, 5); }
TEST(SelectionPrecheck, rejects_only_infeasible_pairs_six_sides) { check_box(6, 4); }

TEST(SelectionPrecheck, recipe_outcome_matches_the_two_pass_recipe) {
  // run_recipe_outcome folds "strict, else fallback" into one pass; both paths must agree.
  for (int n = 2; n <= 6; ++n) {
    std::vector<int> l(n, 1);
    const int max_side = n <= 3 ? 9 : n == 4 ? 6 : 4;
    while (true) {
      for (const qp::Pattern* p : qp::patterns_for(n)) {
        for (int r = 0; r < 2 * n; ++r) {
          const auto permuted = qp::permute_sides(l, r);
          auto strict = qp::run_recipe(*p, permuted, qp::RecipeMode::kStrict);
          auto fallback = qp::run_recipe(*p, permuted, qp::RecipeMode::kFallbackToEqualities);
          auto one = qp::run_recipe_outcome(*p, permuted, qp::RecipeMode::kFallbackToEqualities);
          ASSERT_EQ(one.has_value(), fallback.has_value());
          if (!one) continue;
          EXPECT_EQ(one->values, *fallback);
          EXPECT_EQ(one->relaxed, !strict.has_value());
        }
      }
      if (!qp::testing::next_in_box(l, max_side)) break;
    }
  }
}

}  // namespace

namespace {

// The centring window comes from integer_range; it must give exactly the ends that two
// glp_intopt solves (min and max of the variable) give, for every centred pattern, every
// permutation and every input in a box.
TEST(SelectionPrecheck, integer_range_equals_the_two_glpk_solves) {
  long long compared = 0;
  for (const auto& p : qp::patterns()) {
    const int j = p.data.recipe.centering_index;
    if (j < 0) continue;
    const int n = p.num_sides;
    const int max_side = n == 2 ? 24 : n == 3 ? 11 : n == 5 ? 5 : 4;
    std::vector<int> l(n, 1);
    while (true) {
      for (int r = 0; r < 2 * n; ++r) {
        const auto permuted = qp::permute_sides(l, r);
        std::vector<long long> b(n);
        bool negative = false;
        for (int s = 0; s < n; ++s) negative = negative || (b[s] = permuted[s] - p.constant[s]) < 0;
        if (negative) continue;
        qp::IntegerProgram ip = qp::IntegerProgram::with_vars(p.num_params);
        for (int s = 0; s < n; ++s) {
          qp::LinearConstraint row;
          row.relation = qp::LinearConstraint::Relation::kEqual;
          row.rhs = static_cast<int>(b[s]);
          for (int k = 0; k < p.num_params; ++k) row.coeffs.push_back(p.columns[k][s]);
          ip.rows.push_back(row);
        }
        ip.objective.assign(p.num_params, 0.0);
        ip.objective[j] = 1.0;
        ip.maximize = false;
        const auto lo = qp::solve_integer_program(ip);
        ip.maximize = true;
        const auto hi = qp::solve_integer_program(ip);
        const auto range = qp::integer_range(ip, j);
        ASSERT_EQ(range.has_value(), lo.has_value())
            << p.key() << " " << ::testing::PrintToString(l);
        if (!range) continue;
        ++compared;
        ASSERT_EQ(range->first, (*lo)[j])
            << p.key() << " r" << r << " " << ::testing::PrintToString(l);
        ASSERT_EQ(range->second, (*hi)[j])
            << p.key() << " r" << r << " " << ::testing::PrintToString(l);
      }
      if (!qp::testing::next_in_box(l, max_side)) break;
    }
  }
  EXPECT_GT(compared, 1000);
}

}  // namespace
