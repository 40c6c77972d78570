// Exploring the solution space: alternatives, explicit choices, adjust (checked against brute
// force), transfers and controls.
#include "qp/core/explore/explore.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <set>

#include "mesh_checks.h"
#include "qp/core/catalogue/catalogue.h"
#include "qp/core/fill/fill_patch.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"
#include "side_box.h"
#include "solve_patch.h"

namespace {

void for_each_valid_input(int n, int max_side,
                          const std::function<void(const std::vector<int>&)>& fn) {
  std::vector<int> l(n, 1);
  while (true) {
    long long total = 0;
    for (int x : l) total += x;
    if (total % 2 == 0 && total >= 4) fn(l);
    if (!qp::testing::next_in_box(l, max_side)) return;
  }
}

std::vector<int> key_of(const qp::Topology& t) {
  return qp::canonical_key(t.num_vertices, t.faces, t.corners, t.sides);
}

// Every feasible parameter vector of (pattern, permuted input), by pruned enumeration.
void enumerate_feasible(const qp::Pattern& p, const std::vector<int>& permuted,
                        const std::function<void(const std::vector<long long>&)>& fn) {
  std::vector<long long> residual(p.num_sides);
  for (int s = 0; s < p.num_sides; ++s) residual[s] = permuted[s] - p.constant[s];
  for (long long r : residual) {
    if (r < 0) return;
  }
  std::vector<long long> v(p.num_params, 0);
  std::function<void(int)> rec = [&](int j) {
    if (j == p.num_params) {
      for (long long r : residual) {
        if (r != 0) return;
      }
      fn(v);
      return;
    }
    for (long long x = 0;; ++x) {
      bool fits = true;
      for (int s = 0; s < p.num_sides; ++s) fits = fits && residual[s] - x * p.columns[j][s] >= 0;
      if (!fits) break;
      for (int s = 0; s < p.num_sides; ++s) residual[s] -= x * p.columns[j][s];
      v[j] = x;
      rec(j + 1);
      for (int s = 0; s < p.num_sides; ++s) residual[s] += x * p.columns[j][s];
    }
    v[j] = 0;
  };
  rec(0);
}

void check_alternatives(int n, int max_side) {
  long long inputs = 0, entries = 0;
  for_each_valid_input(n, max_side, [&](const std::vector<int>& l) {
    ++inputs;
    auto alts = qp::list_alternatives(l);
    ASSERT_FALSE(alts.empty()) << ::testing::PrintToString(l);
    auto def = qp::select_default(l);
    ASSERT_TRUE(def.ok());
    const qp::Pattern* dp = qp::find_pattern(n, def->id);
    const auto def_key = key_of(qp::build_topology(*dp, def->variables, def->permutation));
    std::set<std::vector<int>> keys;
    bool default_listed = false;
    int fewest = std::numeric_limits<int>::max();
    for (size_t i = 0; i < alts.size(); ++i) {
      const auto& a = alts[i];
      ++entries;
      if (i > 0) {
        const auto& b = alts[i - 1];
        ASSERT_LE(std::tie(b.irregular_count, b.choice.id, b.choice.permutation),
                  std::tie(a.irregular_count, a.choice.id, a.choice.permutation));
      }
      const qp::Pattern* p = qp::find_pattern(n, a.choice.id);
      ASSERT_NE(p, nullptr);
      ASSERT_TRUE(qp::satisfies_equations(*p, qp::permute_sides(l, a.choice.permutation),
                                          a.choice.variables));
      const auto t = qp::build_topology(*p, a.choice.variables, a.choice.permutation);
      ASSERT_EQ(
          qp::testing::check_patch(l, t.num_vertices, t.faces, t.corners, t.sides, t.singularities),
          "")
          << ::testing::PrintToString(l) << " alternative " << p->key() << "/"
          << a.choice.permutation;
      ASSERT_EQ(static_cast<int>(t.singularities.size()), a.irregular_count);
      ASSERT_EQ(static_cast<int>(t.faces.size()), a.face_count);
      const auto k = key_of(t);
      ASSERT_TRUE(keys.insert(k).second)
          << "duplicate mesh listed for " << ::testing::PrintToString(l);
      if (k == def_key) default_listed = true;
      fewest = std::min(fewest, a.irregular_count);
    }
    ASSERT_TRUE(default_listed) << ::testing::PrintToString(l);
    // The default has the fewest singularities of all listed layouts.
    ASSERT_EQ(dp->irregular_count(), fewest) << ::testing::PrintToString(l);
  });
  std::cout << "N=" << n << " sides<=" << max_side << ": " << inputs << " inputs, " << entries
            << " alternatives\n";
}

TEST(Alternatives, three_sides_up_to_8) { check_alternatives(3, 8); }
TEST(Alternatives, four_sides_up_to_7) { check_alternatives(4, 7); }
TEST(Alternatives, five_sides_up_to_5) { check_alternatives(5, 5); }
TEST(Alternatives, six_sides_up_to_4) { check_alternatives(6, 4); }

TEST(Alternatives, invalid_input_is_refused) {
  auto r = qp::rank_alternatives({3, 2, 2}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, qp::ErrorCode::kOddTotal);
}

TEST(Alternatives, switching_only_patterns_are_listed) {
  // 3_3 (sides [4,2,2] at zero parameters) is never a default but must appear for its input.
  auto r = qp::list_alternatives({4, 2, 2});
  bool has_3_3 = false;
  for (const auto& a : r) has_3_3 = has_3_3 || a.choice.id == 3;
  EXPECT_TRUE(has_3_3);
}

// Adjust against brute force: on every alternative of small inputs, for every variable and
// direction, the ILP's L1 change is the true minimum, the forced variable moved the right way,
// and infeasibility is reported exactly when no vector exists.
TEST(Adjust, is_optimal_against_brute_force) {
  long long checked = 0, infeasible = 0;
  const std::vector<std::pair<int, int>> boxes = {{2, 9}, {3, 6}, {4, 5}, {5, 4}, {6, 3}};
  for (auto [n, max_side] : boxes) {
    for_each_valid_input(n, max_side, [&](const std::vector<int>& l) {
      auto alts = qp::list_alternatives(l);
      for (const auto& a : alts) {
        const qp::Pattern& p = *qp::find_pattern(n, a.choice.id);
        const auto permuted = qp::permute_sides(l, a.choice.permutation);
        std::vector<std::vector<long long>> feasible;
        enumerate_feasible(p, permuted,
                           [&](const std::vector<long long>& v) { feasible.push_back(v); });
        for (int k = 0; k < p.num_params; ++k) {
          for (auto dir : {qp::Direction::kIncrease, qp::Direction::kDecrease}) {
            long long best = std::numeric_limits<long long>::max();
            for (const auto& v : feasible) {
              const long long cur = a.choice.variables[k];
              if (dir == qp::Direction::kIncrease ? v[k] < cur + 1 : v[k] > cur - 1) continue;
              long long l1 = 0;
              for (int j = 0; j < p.num_params; ++j) l1 += std::llabs(v[j] - a.choice.variables[j]);
              best = std::min(best, l1);
            }
            auto r = qp::adjust(l, a.choice, k, dir);
            ++checked;
            if (best == std::numeric_limits<long long>::max()) {
              ++infeasible;
              ASSERT_FALSE(r.ok()) << p.key() << " " << ::testing::PrintToString(l);
              ASSERT_EQ(r.error().code, qp::ErrorCode::kAdjustmentInfeasible);
              continue;
            }
            ASSERT_TRUE(r.ok()) << p.key() << " " << ::testing::PrintToString(l) << " var " << k;
            long long l1 = 0;
            for (int j = 0; j < p.num_params; ++j)
              l1 += std::llabs(r->variables[j] - a.choice.variables[j]);
            ASSERT_EQ(l1, best) << p.key() << " " << ::testing::PrintToString(l) << " var " << k;
            if (dir == qp::Direction::kIncrease) {
              ASSERT_GT(r->variables[k], a.choice.variables[k]);
            } else {
              ASSERT_LT(r->variables[k], a.choice.variables[k]);
            }
            ASSERT_TRUE(qp::satisfies_equations(p, permuted, r->variables));
            ASSERT_EQ(r->id, a.choice.id);
            ASSERT_EQ(r->permutation, a.choice.permutation);
          }
        }
      }
    });
  }
  std::cout << checked << " adjustments checked against brute force, " << infeasible
            << " infeasible\n";
  EXPECT_GT(checked - infeasible, 1000);
  EXPECT_GT(infeasible, 0);
}

std::set<std::pair<long long, long long>> singular_positions(const qp::Quadrangulation& q) {
  std::set<std::pair<long long, long long>> out;
  for (const auto& s : q.singularities) {
    const auto& v = q.mesh.vertices[s.vertex];
    out.insert({std::llround(v[0] * 1e6), std::llround(v[1] * 1e6)});
  }
  return out;
}

TEST(Transfer, keeps_the_boundary_and_moves_singularities) {
  long long moved = 0;
  const std::vector<std::vector<int>> inputs = {{8, 6, 4, 10},   {6, 8, 6, 8}, {3, 5, 7, 9, 4, 2},
                                                {4, 6, 8, 2, 6}, {9, 5, 6},    {12, 4, 4},
                                                {10, 6, 3, 7}};
  for (const auto& l : inputs) {
    auto alts = qp::list_alternatives(l);
    for (const auto& a : alts) {
      const auto c = qp::controls(l, a.choice);
      for (const auto& t : c.transfers) {
        auto next = qp::transfer(l, a.choice, t.from, t.to);
        ASSERT_TRUE(next.ok());
        EXPECT_EQ(next->variables[t.from], a.choice.variables[t.from] - 1);
        EXPECT_EQ(next->variables[t.to], a.choice.variables[t.to] + 1);
        auto before = qp::testing::solve_patch(l, a.choice);
        auto after = qp::testing::solve_patch(l, *next);
        ASSERT_TRUE(before.ok());
        ASSERT_TRUE(after.ok());
        const auto& m = after->mesh;
        ASSERT_EQ(qp::testing::check_patch(l, static_cast<int>(m.vertices.size()), m.faces,
                                           m.corners, m.sides, after->singularities),
                  "");
        // Boundary positions are fixed by the sides alone, so they are unchanged.
        for (size_t s = 0; s < m.sides.size(); ++s) {
          for (size_t k = 0; k < m.sides[s].size(); ++k) {
            const auto& p0 = before->mesh.vertices[before->mesh.sides[s][k]];
            const auto& p1 = m.vertices[m.sides[s][k]];
            ASSERT_NEAR(p0[0], p1[0], 1e-12);
            ASSERT_NEAR(p0[1], p1[1], 1e-12);
          }
        }
        EXPECT_NE(singular_positions(*before), singular_positions(*after))
            << ::testing::PrintToString(l) << " pattern " << a.choice.id << " transfer " << t.from
            << "->" << t.to;
        ++moved;
      }
    }
  }
  EXPECT_GT(moved, 10);
}

TEST(Transfer, refuses_different_columns_zero_source_and_same_variable) {
  const std::vector<int> l = {8, 6, 4, 10};
  auto def = qp::select_default(l);
  ASSERT_TRUE(def.ok());
  const qp::Pattern& p = *qp::find_pattern(4, def->id);
  for (int a = 0; a < p.num_params; ++a) {
    for (int b = 0; b < p.num_params; ++b) {
      auto r = qp::transfer(l, *def, a, b);
      const bool possible = a != b && p.columns[a] == p.columns[b] && def->variables[a] > 0;
      ASSERT_EQ(r.ok(), possible) << a << "->" << b;
      if (!possible) {
        ASSERT_EQ(r.error().code, qp::ErrorCode::kTransferInfeasible);
      }
    }
  }
}

TEST(Controls, agree_with_adjust_and_transfer) {
  for (const auto& l :
       std::vector<std::vector<int>>{{8, 6, 4, 10}, {3, 5, 7, 9, 4, 2}, {7, 3, 4}, {5, 1}}) {
    auto alts = qp::list_alternatives(l);
    for (const auto& a : alts) {
      const auto c = qp::controls(l, a.choice);
      const qp::Pattern& p = *qp::find_pattern(static_cast<int>(l.size()), a.choice.id);
      for (int j = 0; j < p.num_params; ++j) {
        EXPECT_EQ(c.can_increase[j], qp::adjust(l, a.choice, j, qp::Direction::kIncrease).ok());
        EXPECT_EQ(c.can_decrease[j], qp::adjust(l, a.choice, j, qp::Direction::kDecrease).ok());
      }
      size_t expected = 0;
      for (int f = 0; f < p.num_params; ++f) {
        for (int t = 0; t < p.num_params; ++t) expected += qp::transfer(l, a.choice, f, t).ok();
      }
      EXPECT_EQ(c.transfers.size(), expected);
    }
  }
}

TEST(ExplicitChoice, is_checked) {
  const std::vector<int> l = {3, 5, 2, 4};
  auto def = qp::select_default(l);
  ASSERT_TRUE(def.ok());
  EXPECT_FALSE(qp::check_choice(l, *def).has_value());
  auto q = qp::testing::solve_patch(l, *def);
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(q->choice, *def);

  qp::PatternChoice bad = *def;
  bad.variables[0] += 1;  // breaks the equations
  auto r = qp::testing::solve_patch(l, bad);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, qp::ErrorCode::kInfeasibleChoice);

  bad = *def;
  bad.variables[0] = -1;
  EXPECT_EQ(qp::check_choice(l, bad)->code, qp::ErrorCode::kInfeasibleChoice);

  bad = *def;
  bad.variables.pop_back();
  EXPECT_EQ(qp::check_choice(l, bad)->code, qp::ErrorCode::kInvalidField);

  bad = *def;
  bad.id = 17;
  EXPECT_EQ(qp::check_choice(l, bad)->code, qp::ErrorCode::kInvalidField);
  EXPECT_EQ(qp::check_choice(l, bad)->field, "pattern.id");

  bad = *def;
  bad.permutation = 8;
  EXPECT_EQ(qp::check_choice(l, bad)->field, "pattern.permutation");

  // Invalid sides are reported before the choice is looked at.
  auto odd = qp::testing::solve_patch({3, 5, 2, 3}, *def);
  ASSERT_FALSE(odd.ok());
  EXPECT_EQ(odd.error().code, qp::ErrorCode::kOddTotal);
}

TEST(CanonicalKey, ignores_vertex_numbering_but_not_corner_placement) {
  const auto& p = *qp::find_pattern(4, 0);
  auto t = qp::build_topology(p, {2, 1}, 0);
  const auto key = key_of(t);
  // Renumber vertices by reversing ids: same mesh.
  const int nv = t.num_vertices;
  qp::Topology r = t;
  for (auto& f : r.faces) {
    for (int& v : f) v = nv - 1 - v;
  }
  for (int& c : r.corners) c = nv - 1 - c;
  for (auto& s : r.sides) {
    for (int& v : s) v = nv - 1 - v;
  }
  EXPECT_EQ(key_of(r), key);
  // The same grid with corners rotated by one is a different patch layout.
  auto rotated = qp::build_topology(p, {2, 1}, 1);
  EXPECT_NE(key_of(rotated), key);
}

}  // namespace
