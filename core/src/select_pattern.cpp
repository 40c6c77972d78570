// Selection stage. Integer programs over the parameter vector v with A.v = l' - constant,
// v >= 0 integer; a cheap exact pre-check (every column is non-negative, so b >= 0 is
// necessary) rejects most (pattern, permutation) pairs before a solver is built.
#include "qp/core/select_pattern.h"

#include <stdexcept>
#include <string>

#include "qp/core/build_topology.h"
#include "qp/core/ilp.h"

namespace qp {
namespace {

IntegerProgram base_program(const Pattern& p, const std::vector<long long>& b) {
  IntegerProgram ip = IntegerProgram::with_vars(p.num_params);
  for (int s = 0; s < p.num_sides; ++s) {
    LinearConstraint row;
    row.relation = LinearConstraint::Relation::kEqual;
    row.rhs = static_cast<int>(b[s]);
    row.coeffs.resize(p.num_params);
    for (int j = 0; j < p.num_params; ++j) row.coeffs[j] = p.columns[j][s];
    ip.rows.push_back(std::move(row));
  }
  return ip;
}

void set_objective(IntegerProgram& ip, const std::vector<int>& coeffs, bool maximize) {
  for (int j = 0; j < ip.num_vars; ++j) ip.objective[j] = coeffs[j];
  ip.maximize = maximize;
}

}  // namespace

bool satisfies_equations(const Pattern& pattern, const std::vector<int>& permuted,
                         const std::vector<long long>& values) {
  if (static_cast<int>(values.size()) != pattern.num_params) return false;
  for (long long v : values) {
    if (v < 0) return false;
  }
  const auto l = pattern_side_counts(pattern, values);
  for (int s = 0; s < pattern.num_sides; ++s) {
    if (l[s] != permuted[s]) return false;
  }
  return true;
}

std::optional<std::vector<long long>> run_recipe(const Pattern& p, const std::vector<int>& permuted,
                                                 RecipeMode mode) {
  std::vector<long long> b(p.num_sides);
  for (int s = 0; s < p.num_sides; ++s) {
    b[s] = static_cast<long long>(permuted[s]) - p.constant[s];
    if (b[s] < 0) return std::nullopt;
  }
  const Recipe& r = p.data.recipe;
  IntegerProgram ip = base_program(p, b);
  if (r.centering_index >= 0) {
    const int j = r.centering_index;
    std::vector<int> unit(p.num_params, 0);
    unit[j] = 1;
    set_objective(ip, unit, false);
    auto lo = solve_integer_program(ip);
    if (!lo) return std::nullopt;
    set_objective(ip, unit, true);
    auto hi = solve_integer_program(ip);
    if (!hi) return std::nullopt;
    const long long mid = ((*lo)[j] + (*hi)[j]) / 2;
    ip.lower[j] = std::max(0LL, mid - r.centering_half_width);
    ip.upper[j] = mid + r.centering_half_width;
  }
  for (const auto& c : r.extra_constraints) ip.rows.push_back(c);
  set_objective(ip, r.objective, r.maximize);
  auto v = solve_integer_program(ip);
  if (!v && mode == RecipeMode::kFallbackToEqualities) {
    // Drops the centring window as well as the extra constraints: both only shape the default.
    IntegerProgram equalities_only = base_program(p, b);
    set_objective(equalities_only, r.objective, r.maximize);
    v = solve_integer_program(equalities_only);
  }
  if (v && !satisfies_equations(p, permuted, *v)) {
    throw std::logic_error("ILP solution of pattern " + p.key() + " violates its equations");
  }
  return v;
}

std::optional<Error> validate_sides(const std::vector<int>& sides, const Limits& limits) {
  const int n = static_cast<int>(sides.size());
  if (n < limits.min_sides || n > limits.max_sides) {
    return make_error(ErrorCode::kUnsupportedSides,
                      "a patch needs between " + std::to_string(limits.min_sides) + " and " +
                          std::to_string(limits.max_sides) + " sides, got " + std::to_string(n),
                      "sides");
  }
  long long total = 0;
  for (int i = 0; i < n; ++i) {
    if (sides[i] < 1) {
      return make_error(ErrorCode::kSideTooSmall,
                        "side " + std::to_string(i) + " has " + std::to_string(sides[i]) +
                            " edges; every side needs at least 1",
                        "sides");
    }
    total += sides[i];
  }
  if (total > limits.max_total) {
    return make_error(ErrorCode::kTooLarge,
                      "the sides add up to " + std::to_string(total) + " edges; the limit is " +
                          std::to_string(limits.max_total),
                      "sides");
  }
  if (total % 2 != 0) {
    return make_error(
        ErrorCode::kOddTotal,
        "the sides add up to " + std::to_string(total) +
            " edges; a quad mesh needs an even total (add or remove one edge on a side)",
        "sides");
  }
  if (total < 4) {
    return make_error(ErrorCode::kTooFewEdges,
                      "the sides add up to " + std::to_string(total) +
                          " edges; at least 4 are needed (e.g. (3,1) or (2,2))",
                      "sides");
  }
  return std::nullopt;
}

Result<PatternChoice> select_default(const std::vector<int>& sides, const Limits& limits) {
  if (auto err = validate_sides(sides, limits)) return *err;
  const int n = static_cast<int>(sides.size());
  for (int id : default_selection_order(n)) {
    const Pattern* p = find_pattern(n, id);
    for (int r = 0; r < 2 * n; ++r) {
      if (auto v = run_recipe(*p, permute_sides(sides, r)))
        return PatternChoice{id, r, std::move(*v)};
    }
  }
  return make_error(ErrorCode::kNoPattern, "no catalogue pattern fits these sides", "sides");
}

}  // namespace qp
