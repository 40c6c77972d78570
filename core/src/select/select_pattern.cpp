// Selection stage. Integer programs over the parameter vector v with A.v = l' - constant,
// v >= 0 integer. Cheap exact pre-checks reject most (pattern, permutation) pairs before a
// solver is built: each is a necessary condition for A.v = b to have a solution v >= 0
// integer, so a pair they reject is one GLPK would find infeasible (tests/core prove it over
// the sweep box); pairs they pass go to the ILP layer unchanged (ilp.h: an exact certificate
// where the optimum is unique, GLPK otherwise). Each pattern's recipe programs are built once
// per thread; a query writes only their right-hand sides and the centring window.
#include "qp/core/select/select_pattern.h"

#include <algorithm>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

#include "qp/core/select/ilp.h"

namespace qp {
namespace {

// For every y in a small box, y^T A is computed once per pattern:
// - Farkas rows: y^T A >= 0 componentwise, so A.v = b with v >= 0 needs y^T b >= 0
//   (y >= 0 is implied by b >= 0 and left out);
// - congruences: y^T A = 0 mod d, so an integer v needs y^T b = 0 mod d.
struct EqualityChecks {
  std::vector<std::vector<int>> farkas;
  std::vector<std::pair<std::vector<int>, int>> congruences;  // (y, modulus)
  // The same, flattened for the query loop: N entries per vector.
  std::vector<int> farkas_flat;
  std::vector<int> congruence_flat;
  std::vector<int> moduli;
};

// Calls fn(y) for every y in {lo..hi}^n except 0.
template <class Fn>
void for_each_vector(int n, int lo, int hi, Fn fn) {
  std::vector<int> y(n, lo);
  while (true) {
    if (std::any_of(y.begin(), y.end(), [](int v) { return v != 0; })) fn(y);
    int i = 0;
    while (i < n && y[i] == hi) y[i++] = lo;
    if (i == n) return;
    ++y[i];
  }
}

EqualityChecks derive_checks(const Pattern& p) {
  EqualityChecks c;
  const int n = p.num_sides, m = p.num_params;
  // The columns in one array, column j at cols[j * n].
  std::vector<int> cols(static_cast<size_t>(m) * n);
  for (int j = 0; j < m; ++j) {
    for (int s = 0; s < n; ++s) cols[static_cast<size_t>(j) * n + s] = p.columns[j][s];
  }
  auto dot = [&](const std::vector<int>& y, int j) {
    const int* col = cols.data() + static_cast<size_t>(j) * n;
    int t = 0;
    for (int s = 0; s < n; ++s) t += y[s] * col[s];
    return t;
  };
  for_each_vector(n, -2, 2, [&](const std::vector<int>& y) {
    if (std::all_of(y.begin(), y.end(), [](int v) { return v >= 0; })) return;
    for (int j = 0; j < m; ++j) {
      if (dot(y, j) < 0) return;
    }
    int g = 0;
    for (int v : y) g = std::gcd(g, std::abs(v));
    if (g != 1) return;  // a multiple of a vector already listed
    c.farkas.push_back(y);
  });
  // y is implied by any other y1 <= y in the list (y^T b = y1^T b + (y - y1)^T b and b >= 0).
  // The list holds each vector once, and such a y1 has a smaller entry sum than y: only those
  // are compared.
  const size_t count = c.farkas.size();
  std::vector<int> sum(count, 0);
  for (size_t i = 0; i < count; ++i) {
    for (int v : c.farkas[i]) sum[i] += v;
  }
  std::vector<std::vector<int>> kept;
  for (size_t i = 0; i < count; ++i) {
    const std::vector<int>& y = c.farkas[i];
    bool implied = false;
    for (size_t k = 0; k < count && !implied; ++k) {
      if (sum[k] >= sum[i]) continue;
      const std::vector<int>& y1 = c.farkas[k];
      int s = 0;
      while (s < n && y1[s] <= y[s]) ++s;
      implied = s == n;
    }
    if (!implied) kept.push_back(y);
  }
  c.farkas = std::move(kept);
  for (int d : {2, 3, 4}) {
    for_each_vector(n, 0, d - 1, [&](const std::vector<int>& y) {
      for (int j = 0; j < m; ++j) {
        if (dot(y, j) % d != 0) return;
      }
      c.congruences.emplace_back(y, d);
    });
  }
  for (const auto& y : c.farkas) c.farkas_flat.insert(c.farkas_flat.end(), y.begin(), y.end());
  for (const auto& [y, d] : c.congruences) {
    c.congruence_flat.insert(c.congruence_flat.end(), y.begin(), y.end());
    c.moduli.push_back(d);
  }
  return c;
}

const EqualityChecks& checks_for(const Pattern& p) {
  static const std::vector<EqualityChecks> all = [] {
    std::vector<EqualityChecks> out;
    for (const auto& q : patterns()) out.push_back(derive_checks(q));
    return out;
  }();
  const auto& ps = patterns();
  if (&p >= ps.data() && &p < ps.data() + ps.size())
    return all[static_cast<size_t>(&p - ps.data())];
  // A pattern derived outside the catalogue (tests): derive for this call.
  thread_local EqualityChecks local;
  local = derive_checks(p);
  return local;
}

IntegerProgram base_program(const Pattern& p) {
  IntegerProgram ip = IntegerProgram::with_vars(p.num_params);
  for (int s = 0; s < p.num_sides; ++s) {
    LinearConstraint row;
    row.relation = LinearConstraint::Relation::kEqual;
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

// A pattern's recipe programs, built once per thread: a query only writes the right-hand
// sides b (the first N rows of each) and the centring window. Row order, bounds and
// objectives are those the recipe always had, so the programs are the same as rebuilt ones.
struct RecipePrograms {
  IntegerProgram range;       // A.v = b: the centring stage (integer_range sets its objective)
  IntegerProgram strict;      // A.v = b, extra constraints, objective; window per query
  IntegerProgram equalities;  // A.v = b, objective: the fallback

  explicit RecipePrograms(const Pattern& p)
      : range(base_program(p)), strict(range), equalities(range) {
    const Recipe& r = p.data.recipe;
    for (const auto& c : r.extra_constraints) strict.rows.push_back(c);
    set_objective(strict, r.objective, r.maximize);
    set_objective(equalities, r.objective, r.maximize);
  }
};

void set_rhs(IntegerProgram& ip, const std::vector<long long>& b) {
  for (size_t s = 0; s < b.size(); ++s) ip.rows[s].rhs = static_cast<int>(b[s]);
}

RecipePrograms& recipe_programs(const Pattern& p) {
  const auto& ps = patterns();
  thread_local std::vector<std::unique_ptr<RecipePrograms>> programs(ps.size());
  if (&p >= ps.data() && &p < ps.data() + ps.size()) {
    auto& slot = programs[static_cast<size_t>(&p - ps.data())];
    if (!slot) slot = std::make_unique<RecipePrograms>(p);
    return *slot;
  }
  // A pattern derived outside the catalogue (tests): built for this call.
  thread_local std::unique_ptr<RecipePrograms> other;
  other = std::make_unique<RecipePrograms>(p);
  return *other;
}

// The patterns of the default order for N, in that order (derived once).
const std::vector<const Pattern*>& default_order_patterns(int n) {
  static const std::vector<std::vector<const Pattern*>> by_n = [] {
    std::vector<std::vector<const Pattern*>> out(7);
    for (int k = 2; k <= 6; ++k) {
      for (int id : default_selection_order(k)) out[k].push_back(find_pattern(k, id));
    }
    return out;
  }();
  static const std::vector<const Pattern*> none;
  return n >= 2 && n <= 6 ? by_n[n] : none;
}

}  // namespace

bool equalities_surely_infeasible(const Pattern& pattern, const std::vector<long long>& b) {
  for (long long v : b) {
    if (v < 0) return true;
  }
  const EqualityChecks& c = checks_for(pattern);
  const int n = pattern.num_sides;
  const long long* bb = b.data();
  for (const int *y = c.farkas_flat.data(), *end = y + c.farkas_flat.size(); y != end; y += n) {
    long long t = 0;
    for (int s = 0; s < n; ++s) t += y[s] * bb[s];
    if (t < 0) return true;
  }
  const int* y = c.congruence_flat.data();
  for (int d : c.moduli) {
    long long t = 0;
    for (int s = 0; s < n; ++s) t += y[s] * bb[s];
    if (t % d != 0) return true;
    y += n;
  }
  return false;
}

bool satisfies_equations(const Pattern& pattern, const std::vector<int>& permuted,
                         const std::vector<long long>& values) {
  if (static_cast<int>(values.size()) != pattern.num_params) return false;
  for (long long v : values) {
    if (v < 0) return false;
  }
  for (int s = 0; s < pattern.num_sides; ++s) {
    long long l = pattern.constant[s];
    for (int j = 0; j < pattern.num_params; ++j) l += values[j] * pattern.columns[j][s];
    if (l != permuted[s]) return false;
  }
  return true;
}

std::optional<RecipeOutcome> run_recipe_outcome(const Pattern& p, const std::vector<int>& permuted,
                                                RecipeMode mode) {
  thread_local std::vector<long long> b;
  b.resize(p.num_sides);
  for (int s = 0; s < p.num_sides; ++s) b[s] = static_cast<long long>(permuted[s]) - p.constant[s];
  // Every stage includes A.v = b, so when that alone has no solution nothing does.
  if (equalities_surely_infeasible(p, b)) return std::nullopt;
  const Recipe& r = p.data.recipe;
  RecipePrograms& prog = recipe_programs(p);
  IntegerProgram& ip = prog.strict;
  set_rhs(ip, b);
  if (r.centering_index >= 0) {
    const int j = r.centering_index;
    // The centring stage is A.v = b alone: if it fails, so would the fallback. Only the
    // range's end values matter, which any exact method gives identically.
    set_rhs(prog.range, b);
    auto range = integer_range(prog.range, j);
    if (!range) return std::nullopt;
    const long long mid = (range->first + range->second) / 2;
    ip.lower[j] = std::max(0LL, mid - r.centering_half_width);
    ip.upper[j] = mid + r.centering_half_width;
  }
  RecipeOutcome out;
  auto v = solve_integer_program(ip);
  if (!v && mode == RecipeMode::kFallbackToEqualities) {
    // Drops the centring window as well as the extra constraints: both only shape the default.
    set_rhs(prog.equalities, b);
    v = solve_integer_program(prog.equalities);
    out.relaxed = v.has_value();
  }
  if (!v) return std::nullopt;
  if (!satisfies_equations(p, permuted, *v)) {
    throw std::logic_error("ILP solution of pattern " + p.key() + " violates its equations");
  }
  out.values = std::move(*v);
  return out;
}

std::optional<std::vector<long long>> run_recipe(const Pattern& p, const std::vector<int>& permuted,
                                                 RecipeMode mode) {
  auto out = run_recipe_outcome(p, permuted, mode);
  if (!out) return std::nullopt;
  return std::move(out->values);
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
            " edges; a quad mesh needs an even total (add or remove one edge on a side, or send "
            "\"odd\": \"triangle\" for quads and one triangle)",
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

Result<PatternChoice> select_default(const std::vector<int>& sides, SelectionCache* cache) {
  if (cache) {
    if (auto hit = cache->find(sides)) return std::move(*hit);
  }
  const int n = static_cast<int>(sides.size());
  thread_local std::vector<int> permuted;
  permuted.resize(n);
  for (const Pattern* p : default_order_patterns(n)) {
    for (int r = 0; r < 2 * n; ++r) {
      for (int i = 0; i < n; ++i) permuted[i] = sides[permuted_side(i, r, n)];
      if (auto v = run_recipe(*p, permuted)) {
        PatternChoice choice{p->id(), r, std::move(*v)};
        if (cache) cache->insert(sides, choice);
        return choice;
      }
    }
  }
  return make_error(ErrorCode::kNoPattern, "no catalogue pattern fits these sides", "sides");
}

std::optional<Error> check_choice(const std::vector<int>& sides, const PatternChoice& choice) {
  const int n = static_cast<int>(sides.size());
  const Pattern* p = find_pattern(n, choice.id);
  if (!p) {
    return make_error(
        ErrorCode::kInvalidField,
        "there is no pattern " + std::to_string(choice.id) + " for " + std::to_string(n) + " sides",
        "pattern.id");
  }
  if (choice.permutation < 0 || choice.permutation >= 2 * n) {
    return make_error(ErrorCode::kInvalidField,
                      "permutation must be between 0 and " + std::to_string(2 * n - 1),
                      "pattern.permutation");
  }
  if (static_cast<int>(choice.variables.size()) != p->num_params) {
    return make_error(
        ErrorCode::kInvalidField,
        "pattern " + p->key() + " has " + std::to_string(p->num_params) + " variables",
        "pattern.variables");
  }
  for (int j = 0; j < p->num_params; ++j) {
    if (choice.variables[j] < 0) {
      return make_error(
          ErrorCode::kInfeasibleChoice,
          "variable " + p->data.parameters[j] + " is negative; variables are non-negative integers",
          "pattern.variables." + p->data.parameters[j]);
    }
  }
  if (!satisfies_equations(*p, permute_sides(sides, choice.permutation), choice.variables)) {
    return make_error(ErrorCode::kInfeasibleChoice,
                      "these variables do not give the requested sides with pattern " + p->key() +
                          " and permutation " + std::to_string(choice.permutation),
                      "pattern.variables");
  }
  return std::nullopt;
}

}  // namespace qp
