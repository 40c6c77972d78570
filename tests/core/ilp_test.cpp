// The ILP layer answers exactly as glp_intopt on a freshly built problem, with either method:
// the exact certificates of IlpMethod::kExact (unique optimum, infeasibility, range ends) and
// its reused GLPK problems change nothing. Checked on
// the recipe programs of every pattern over random inputs larger than the golden boxes, on random
// programs (signs, relations, bounds and sizes the recipes never use, the same structures asked
// again and again with new right-hand sides), and from many threads at once.
#include "qp/core/select/ilp.h"

#include <gtest/gtest.h>

#include <random>
#include <thread>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"

namespace {

using Program = qp::IntegerProgram;

// Every equality test runs with both methods; the process default (kExact) is restored after.
class IlpMethods : public ::testing::TestWithParam<qp::IlpMethod> {
 protected:
  void SetUp() override { qp::set_ilp_method(GetParam()); }
  void TearDown() override { qp::set_ilp_method(qp::IlpMethod::kExact); }
  bool exact() const { return GetParam() == qp::IlpMethod::kExact; }
};

std::string method_name(const ::testing::TestParamInfo<qp::IlpMethod>& info) {
  return info.param == qp::IlpMethod::kGlpk ? "glpk" : "exact";
}
using Rel = qp::LinearConstraint::Relation;

Program equalities(const qp::Pattern& p, const std::vector<int>& permuted) {
  Program ip = Program::with_vars(p.num_params);
  for (int s = 0; s < p.num_sides; ++s) {
    qp::LinearConstraint row;
    row.relation = Rel::kEqual;
    row.rhs = permuted[s] - p.constant[s];
    for (int j = 0; j < p.num_params; ++j) row.coeffs.push_back(p.columns[j][s]);
    ip.rows.push_back(row);
  }
  return ip;
}

void expect_same(const Program& ip, const std::string& what) {
  const auto fresh = qp::solve_integer_program_glpk(ip);
  const auto fast = qp::solve_integer_program(ip);
  ASSERT_EQ(fast.has_value(), fresh.has_value()) << what;
  if (fast) {
    ASSERT_EQ(*fast, *fresh) << what;
  }
}

// The three programs of a recipe, built here from the catalogue data (not by the selection
// code): centring range, strict recipe, equalities-only fallback.
void check_recipe(const qp::Pattern& p, const std::vector<int>& permuted, const std::string& what) {
  const qp::Recipe& r = p.data.recipe;
  Program base = equalities(p, permuted);
  for (const auto& row : base.rows) {
    if (row.rhs < 0) return;  // the pre-check's trivial case
  }
  Program strict = base;
  if (r.centering_index >= 0) {
    const int j = r.centering_index;
    Program unit = base;
    unit.objective[j] = 1;
    unit.maximize = false;
    const auto lo = qp::solve_integer_program_glpk(unit);
    unit.maximize = true;
    const auto hi = qp::solve_integer_program_glpk(unit);
    const auto range = qp::integer_range(base, j);
    ASSERT_EQ(range.has_value(), lo.has_value()) << what;
    if (!range) return;
    ASSERT_EQ(range->first, (*lo)[j]) << what;
    ASSERT_EQ(range->second, (*hi)[j]) << what;
    const long long mid = (range->first + range->second) / 2;
    strict.lower[j] = std::max(0LL, mid - r.centering_half_width);
    strict.upper[j] = mid + r.centering_half_width;
  }
  for (const auto& c : r.extra_constraints) strict.rows.push_back(c);
  for (int j = 0; j < p.num_params; ++j) strict.objective[j] = base.objective[j] = r.objective[j];
  strict.maximize = base.maximize = r.maximize;
  expect_same(strict, what + " strict");
  expect_same(base, what + " equalities");
}

TEST_P(IlpMethods, recipe_programs_equal_fresh_glpk_on_random_inputs) {
  const auto before = qp::ilp_counters();
  std::mt19937 rng(14);
  for (int n = 2; n <= 6; ++n) {
    std::uniform_int_distribution<int> side(1, n <= 3 ? 90 : n == 4 ? 60 : 40);
    for (int k = 0; k < 60; ++k) {
      std::vector<int> l(n);
      for (int& x : l) x = side(rng);
      for (const qp::Pattern* p : qp::patterns_for(n)) {
        for (int r = 0; r < 2 * n; ++r) {
          check_recipe(*p, qp::permute_sides(l, r),
                       p->key() + " r" + std::to_string(r) + " " + ::testing::PrintToString(l));
          if (HasFatalFailure()) return;
        }
      }
    }
  }
  const auto after = qp::ilp_counters();
  std::cout << after.exact - before.exact << " answers by certificates, "
            << after.glpk - before.glpk << " by glp_intopt\n";
}

// A random program with small coefficients of both signs, all three relations and mixed
// bounds; every variable is bounded (by its box or by a row over all of them), so GLPK
// never meets an unbounded relaxation.
struct RandomStructure {
  Program ip;
  std::vector<int> free_upper;  // variables whose upper bound is left open
};

RandomStructure random_structure(std::mt19937& rng) {
  std::uniform_int_distribution<int> nv(1, 7), nr(1, 6), coef(-3, 3), rel(0, 2), obj(-4, 4);
  RandomStructure rs;
  Program& ip = rs.ip;
  ip = Program::with_vars(nv(rng));
  const int rows = nr(rng);
  for (int i = 0; i < rows; ++i) {
    qp::LinearConstraint row;
    row.relation = static_cast<Rel>(rel(rng));
    for (int j = 0; j < ip.num_vars; ++j) row.coeffs.push_back(coef(rng));
    ip.rows.push_back(row);
  }
  qp::LinearConstraint cap;  // sum of the variables <= rhs: keeps everything bounded
  cap.relation = Rel::kLessEqual;
  cap.coeffs.assign(ip.num_vars, 1);
  ip.rows.push_back(cap);
  for (int j = 0; j < ip.num_vars; ++j) ip.objective[j] = obj(rng);
  ip.maximize = rng() % 2 == 0;
  return rs;
}

// New bounds and right-hand sides around a random integer point, so the program is feasible:
// GLPK 5.0's MIP presolver aborts or loops forever on some small infeasible programs with
// negative coefficients (e.g. x0 - x1 >= 2, x1 - x0 >= 1), which the recipes never produce;
// infeasible recipe programs are compared in the test above.
void randomise_values(Program& ip, std::mt19937& rng) {
  std::uniform_int_distribution<int> lo(0, 3), width(0, 12), open(0, 2), slack(0, 3);
  std::vector<long long> x0(ip.num_vars);
  for (int j = 0; j < ip.num_vars; ++j) {
    ip.lower[j] = lo(rng);
    ip.upper[j] = open(rng) == 0 ? Program::kUnbounded : ip.lower[j] + width(rng);
    const long long hi = ip.upper[j] == Program::kUnbounded ? ip.lower[j] + 6 : ip.upper[j];
    x0[j] = ip.lower[j] + static_cast<long long>(rng() % (hi - ip.lower[j] + 1));
  }
  for (auto& row : ip.rows) {
    long long t = 0;
    for (int j = 0; j < ip.num_vars; ++j) t += row.coeffs[j] * x0[j];
    row.rhs = static_cast<int>(row.relation == Rel::kEqual       ? t
                               : row.relation == Rel::kLessEqual ? t + slack(rng)
                                                                 : t - slack(rng));
  }
}

TEST_P(IlpMethods, random_programs_equal_fresh_glpk) {
  std::mt19937 rng(2024);
  const auto before = qp::ilp_counters();
  long long solved = 0;
  // 120 structures (each also gives two range objectives): well within the exact solver's
  // 512 remembered structures, past which it leaves programs to GLPK.
  for (int k = 0; k < 120; ++k) {
    RandomStructure rs = random_structure(rng);
    for (int q = 0; q < 20; ++q) {  // the same structure, new right-hand sides and bounds
      randomise_values(rs.ip, rng);
      const auto fresh = qp::solve_integer_program_glpk(rs.ip);
      const auto fast = qp::solve_integer_program(rs.ip);
      ASSERT_TRUE(fast && fresh) << "structure " << k << " query " << q;
      ++solved;
      ASSERT_EQ(*fast, *fresh) << "structure " << k << " query " << q;
      // Range ends equal two fresh solves of the variable's minimum and maximum.
      const int v = k % rs.ip.num_vars;  // one variable per structure (each is a structure)
      Program unit = rs.ip;
      std::fill(unit.objective.begin(), unit.objective.end(), 0.0);
      unit.objective[v] = 1;
      unit.maximize = false;
      const auto lo = qp::solve_integer_program_glpk(unit);
      unit.maximize = true;
      const auto hi = qp::solve_integer_program_glpk(unit);
      const auto range = qp::integer_range(rs.ip, v);
      ASSERT_TRUE(range && lo && hi);
      ASSERT_EQ(range->first, (*lo)[v]) << "structure " << k << " query " << q;
      ASSERT_EQ(range->second, (*hi)[v]) << "structure " << k << " query " << q;
    }
  }
  EXPECT_EQ(solved, 120 * 20);
  const auto after = qp::ilp_counters();
  std::cout << after.exact - before.exact << " answers by certificates, "
            << after.glpk - before.glpk << " by glp_intopt\n";
  if (exact()) {
    // Most programs are settled by certificates.
    EXPECT_GT(after.exact - before.exact, 2 * (after.glpk - before.glpk));
  } else {
    EXPECT_EQ(after.exact, before.exact);
    EXPECT_GE(after.glpk - before.glpk, 120 * 20);  // each solve and range end by glp_intopt
  }
}

// solve_integer_program_within started again with the other branching rule (after one node,
// so nearly every program that needs branching takes the second start) still returns a point of
// the program with the optimal objective, as glp_intopt does with no limits.
TEST(Ilp, a_second_start_with_the_other_branching_keeps_the_optimum) {
  std::mt19937 rng(77);
  qp::SolveLimits limits;
  limits.switch_after_nodes = 1;
  int compared = 0;
  for (int k = 0; k < 150; ++k) {
    RandomStructure rs = random_structure(rng);
    for (int q = 0; q < 4; ++q) {
      randomise_values(rs.ip, rng);
      const auto optimum = qp::solve_integer_program_glpk(rs.ip);
      const auto within = qp::solve_integer_program_within(rs.ip, limits);
      ASSERT_TRUE(optimum && within) << "structure " << k << " query " << q;
      const Program& ip = rs.ip;
      double a = 0, b = 0;
      for (int j = 0; j < ip.num_vars; ++j) {
        a += ip.objective[j] * static_cast<double>((*optimum)[j]);
        b += ip.objective[j] * static_cast<double>((*within)[j]);
        ASSERT_GE((*within)[j], ip.lower[j]);
        if (ip.upper[j] != Program::kUnbounded) {
          ASSERT_LE((*within)[j], ip.upper[j]);
        }
      }
      for (const auto& row : ip.rows) {
        long long t = 0;
        for (int j = 0; j < ip.num_vars; ++j) t += row.coeffs[j] * (*within)[j];
        ASSERT_TRUE(row.relation == Rel::kEqual       ? t == row.rhs
                    : row.relation == Rel::kLessEqual ? t <= row.rhs
                                                      : t >= row.rhs);
      }
      ASSERT_EQ(a, b) << "structure " << k << " query " << q;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 600);
}

// The default selection of 400 random inputs (N 3..6, sides 1..12; the even totals among them);
// `count` is how many were selected.
void random_default_selections(int& count) {
  std::mt19937 rng(3);
  for (int k = 0; k < 400; ++k) {
    std::uniform_int_distribution<int> n_dist(3, 6), side(1, 12);
    std::vector<int> l(n_dist(rng));
    int total = 0;
    for (int& x : l) total += (x = side(rng));
    if (total % 2 == 0) {
      ASSERT_TRUE(qp::select_default(l).ok());
      ++count;
    }
  }
}

TEST(Ilp, most_default_selections_need_no_glpk_by_default) {
  ASSERT_EQ(qp::ilp_method(), qp::IlpMethod::kExact);
  const auto before = qp::ilp_counters();
  int selections = 0;
  ASSERT_NO_FATAL_FAILURE(random_default_selections(selections));
  const auto after = qp::ilp_counters();
  const long long exact = after.exact - before.exact, glpk = after.glpk - before.glpk;
  std::cout << exact << " programs answered by certificates, " << glpk << " by GLPK\n";
  // Ties (several optimal parameter vectors) still go to GLPK; they are a small minority.
  EXPECT_GT(exact, 8 * glpk);
  EXPECT_GT(glpk, 0);
}

TEST(Ilp, every_default_selection_program_goes_to_glpk_with_the_glpk_method) {
  qp::set_ilp_method(qp::IlpMethod::kGlpk);
  const auto before = qp::ilp_counters();
  int selections = 0;
  ASSERT_NO_FATAL_FAILURE(random_default_selections(selections));
  const auto after = qp::ilp_counters();
  qp::set_ilp_method(qp::IlpMethod::kExact);
  EXPECT_EQ(after.exact, before.exact);
  EXPECT_GE(after.glpk - before.glpk, selections);  // at least one program each, all GLPK's
}

TEST_P(IlpMethods, threads_get_the_sequential_answers) {
  std::mt19937 rng(99);
  std::vector<Program> programs;
  for (int k = 0; k < 60; ++k) {
    RandomStructure rs = random_structure(rng);
    for (int q = 0; q < 4; ++q) {
      randomise_values(rs.ip, rng);
      programs.push_back(rs.ip);
    }
  }
  std::vector<std::optional<std::vector<long long>>> expected;
  for (const auto& ip : programs) expected.push_back(qp::solve_integer_program_glpk(ip));
  const int threads = 6;
  std::vector<int> mismatches(threads, 0);
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&, t] {
      for (int round = 0; round < 3; ++round) {
        for (size_t i = t % 3; i < programs.size(); i += 1 + t % 2) {
          if (qp::solve_integer_program(programs[i]) != expected[i]) ++mismatches[t];
        }
      }
    });
  }
  for (auto& th : pool) th.join();
  for (int t = 0; t < threads; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

INSTANTIATE_TEST_SUITE_P(Both, IlpMethods,
                         ::testing::Values(qp::IlpMethod::kGlpk, qp::IlpMethod::kExact),
                         method_name);

}  // namespace
