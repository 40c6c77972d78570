#include "qp/core/explore/explore.h"

#include <algorithm>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/select/ilp.h"
#include "qp/core/select/select_pattern.h"
#include "qp/core/topology/build_topology.h"

namespace qp {
namespace {

bool same_column(const Pattern& p, int a, int b) { return p.columns[a] == p.columns[b]; }

}  // namespace

std::vector<Alternative> list_alternatives(const std::vector<int>& sides) {
  const int n = static_cast<int>(sides.size());
  std::vector<Alternative> found;
  for (const Pattern* p : patterns_for(n)) {
    // Permutations that present the pattern the same side counts (repeated sides) get the
    // same recipe outcome: solve each distinct presentation once.
    std::vector<std::pair<std::vector<int>, std::optional<RecipeOutcome>>> seen;
    for (int r = 0; r < 2 * n; ++r) {
      auto permuted = permute_sides(sides, r);
      auto hit = std::find_if(seen.begin(), seen.end(),
                              [&](const auto& e) { return e.first == permuted; });
      if (hit == seen.end()) {
        auto outcome = run_recipe_outcome(*p, permuted, RecipeMode::kFallbackToEqualities);
        seen.emplace_back(std::move(permuted), std::move(outcome));
        hit = seen.end() - 1;
      }
      if (!hit->second) continue;
      auto v = hit->second;
      Alternative a;
      a.choice = {p->id(), r, std::move(v->values)};
      a.irregular_count = p->irregular_count();
      a.relaxed = v->relaxed;
      found.push_back(std::move(a));
    }
  }
  std::stable_sort(found.begin(), found.end(), [](const Alternative& a, const Alternative& b) {
    return std::tie(a.irregular_count, a.choice.id, a.choice.permutation) <
           std::tie(b.irregular_count, b.choice.id, b.choice.permutation);
  });
  // Identical meshes have identical (V, F, singular valences); canonical keys, the costly
  // part, are only compared among entries that share that signature.
  struct Kept {
    Topology topology;
    std::vector<int> key;  // computed when a second entry with the signature arrives
  };
  std::map<std::vector<int>, std::vector<Kept>> groups;
  auto key_of = [](const Topology& t) {
    return canonical_key(t.num_vertices, t.faces, t.corners, t.sides);
  };
  std::vector<Alternative> out;
  for (auto& a : found) {
    const Pattern* p = find_pattern(n, a.choice.id);
    Topology t = build_topology(*p, a.choice.variables, a.choice.permutation);
    std::vector<int> signature{t.num_vertices, static_cast<int>(t.faces.size())};
    for (const auto& s : t.singularities) signature.push_back(s.valence);
    std::sort(signature.begin() + 2, signature.end());
    auto& group = groups[std::move(signature)];
    if (!group.empty()) {
      const std::vector<int> key = key_of(t);
      bool duplicate = false;
      for (auto& kept : group) {
        if (kept.key.empty()) kept.key = key_of(kept.topology);
        if (kept.key == key) {
          duplicate = true;
          break;
        }
      }
      if (duplicate) continue;
      a.face_count = static_cast<int>(t.faces.size());
      a.vertex_count = t.num_vertices;
      group.push_back({std::move(t), key});
    } else {
      a.face_count = static_cast<int>(t.faces.size());
      a.vertex_count = t.num_vertices;
      group.push_back({std::move(t), {}});
    }
    out.push_back(std::move(a));
  }
  return out;
}

Result<PatternChoice> adjust(const std::vector<int>& sides, const PatternChoice& choice, int k,
                             Direction direction) {
  const int n = static_cast<int>(sides.size());
  const Pattern* p = find_pattern(n, choice.id);
  const int m = p->num_params;
  const auto permuted = permute_sides(sides, choice.permutation);
  const auto& cur = choice.variables;
  if (direction == Direction::kDecrease && cur[k] == 0) {
    return make_error(ErrorCode::kAdjustmentInfeasible,
                      "variable " + p->data.parameters[k] + " is already 0 and cannot decrease",
                      "variable");
  }
  // Variables: v_0..v_{m-1}, then w_0..w_{m-1} with w_j >= |v_j - cur_j|.
  IntegerProgram ip = IntegerProgram::with_vars(2 * m);
  ip.maximize = false;
  for (int j = 0; j < m; ++j) ip.objective[m + j] = 1.0;
  for (int s = 0; s < n; ++s) {
    LinearConstraint row;
    row.relation = LinearConstraint::Relation::kEqual;
    row.rhs = permuted[s] - p->constant[s];
    row.coeffs.assign(2 * m, 0);
    for (int j = 0; j < m; ++j) row.coeffs[j] = p->columns[j][s];
    ip.rows.push_back(std::move(row));
  }
  for (int j = 0; j < m; ++j) {
    LinearConstraint up, down;
    up.coeffs.assign(2 * m, 0);
    up.coeffs[j] = 1;
    up.coeffs[m + j] = -1;
    up.rhs = static_cast<int>(cur[j]);
    down.coeffs.assign(2 * m, 0);
    down.coeffs[j] = -1;
    down.coeffs[m + j] = -1;
    down.rhs = -static_cast<int>(cur[j]);
    ip.rows.push_back(std::move(up));
    ip.rows.push_back(std::move(down));
  }
  if (direction == Direction::kIncrease) {
    ip.lower[k] = cur[k] + 1;
  } else {
    ip.upper[k] = cur[k] - 1;
  }
  // A min-L1 program (N + 2M rows): GLPK is its solver of record.
  auto sol = solve_integer_program_glpk(ip);
  if (!sol) {
    return make_error(ErrorCode::kAdjustmentInfeasible,
                      "no parameter values for these sides let " + p->data.parameters[k] +
                          (direction == Direction::kIncrease ? " increase" : " decrease"),
                      "variable");
  }
  PatternChoice next = choice;
  next.variables.assign(sol->begin(), sol->begin() + m);
  if (!satisfies_equations(*p, permuted, next.variables)) {
    throw std::logic_error("adjust produced values that violate the equations");
  }
  return next;
}

Result<PatternChoice> transfer(const std::vector<int>& sides, const PatternChoice& choice, int from,
                               int to) {
  const Pattern* p = find_pattern(static_cast<int>(sides.size()), choice.id);
  const auto& names = p->data.parameters;
  if (from == to) {
    return make_error(ErrorCode::kTransferInfeasible, "a transfer needs two different variables",
                      "to");
  }
  if (!same_column(*p, from, to)) {
    return make_error(
        ErrorCode::kTransferInfeasible,
        names[from] + " and " + names[to] +
            " change the sides differently (their constraint columns differ), so a unit "
            "cannot move between them",
        "to");
  }
  if (choice.variables[from] <= 0) {
    return make_error(ErrorCode::kTransferInfeasible,
                      names[from] + " is 0: there is no unit to move", "from");
  }
  PatternChoice next = choice;
  --next.variables[from];
  ++next.variables[to];
  return next;
}

Controls controls(const std::vector<int>& sides, const PatternChoice& choice) {
  const Pattern* p = find_pattern(static_cast<int>(sides.size()), choice.id);
  Controls c;
  const int m = p->num_params;
  c.can_increase.assign(m, false);
  c.can_decrease.assign(m, false);
  for (int j = 0; j < m; ++j) {
    c.can_increase[j] = adjust(sides, choice, j, Direction::kIncrease).ok();
    c.can_decrease[j] =
        choice.variables[j] > 0 && adjust(sides, choice, j, Direction::kDecrease).ok();
    for (int t = 0; t < m; ++t) {
      if (t != j && choice.variables[j] > 0 && same_column(*p, j, t)) c.transfers.push_back({j, t});
    }
  }
  return c;
}

}  // namespace qp
