// The regularity program of the network counts (regularity.h), in GLPK.
#include "network/regularity.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "qp/core/select/ilp.h"

namespace qp::detail {
namespace {

// How far a count may move from the regularity-0 optimum in the program.
constexpr int kWindow = 2;

}  // namespace

double irregularity(const CountProblem& problem, const std::vector<int>& counts) {
  double total = 0;
  for (const auto& curves : problem.patch_curves) {
    if (curves.size() == 4) {
      total += std::abs(counts[curves[0]] - counts[curves[2]]) +
               std::abs(counts[curves[1]] - counts[curves[3]]);
    } else if (curves.size() == 3) {
      const int sum = counts[curves[0]] + counts[curves[1]] + counts[curves[2]];
      for (int c : curves) total += std::max(0, 2 * counts[c] - sum) / 2.0;
    }
  }
  return total;
}

std::optional<RegularityCounts> improve_regularity(const CountProblem& problem,
                                                   const std::vector<int>& start,
                                                   const CountOptions& options) {
  const int num_patches = static_cast<int>(problem.patch_curves.size());
  if (num_patches > options.regularity_max_patches || options.deadline.expired()) {
    return std::nullopt;
  }
  const int num_curves = static_cast<int>(start.size());
  const double inf = std::numeric_limits<double>::infinity();
  const bool anchored =
      std::any_of(problem.previous.begin(), problem.previous.end(), [](int v) { return v > 0; });
  const double anchor_weight = 2.0 * num_curves + 2;
  const double w = problem.regularity;
  using Rel = LinearConstraint::Relation;

  SparseProgram sp;
  std::vector<double> x0;  // the start point
  const auto add_var = [&](double lo, double hi, bool integer, double cost, double value) {
    sp.lower.push_back(lo);
    sp.upper.push_back(hi);
    sp.integer.push_back(integer ? 1 : 0);
    sp.objective.push_back(cost);
    x0.push_back(value);
    return static_cast<int>(sp.objective.size()) - 1;
  };
  const auto row = [&](std::vector<SparseProgram::Term> terms, Rel rel, double rhs) {
    sp.rows.push_back({std::move(terms), rel, rhs});
  };
  // |a - b| <= v for a new continuous v of this cost, terms a - b given as (var, coeff) plus
  // a constant: v >= lin, v >= -lin.
  const auto absolute = [&](std::vector<SparseProgram::Term> lin, double constant, double cost,
                            double value) {
    const int v = add_var(0, inf, false, cost, value);
    auto plus = lin, minus = lin;
    for (auto& t : minus) t.coeff = -t.coeff;
    plus.push_back({v, -1});
    minus.push_back({v, -1});
    row(plus, Rel::kLessEqual, -constant);
    row(minus, Rel::kLessEqual, constant);
  };

  std::vector<int> x(num_curves);
  for (int c = 0; c < num_curves; ++c) {
    const int f = problem.fixed[c];
    const double lo = f ? f : std::max(1, start[c] - kWindow);
    const double hi = f ? f : start[c] + kWindow;
    x[c] = add_var(lo, hi, true, 0, start[c]);
    const double t = problem.targets[c];
    absolute({{x[c], 1}}, -t, 1.0, std::abs(start[c] - t));
    if (anchored && problem.previous[c] > 0) {
      const double prev = problem.previous[c];
      absolute({{x[c], 1}}, -prev, anchor_weight, std::abs(start[c] - prev));
    }
  }
  for (int p = 0; p < num_patches; ++p) {
    const auto& curves = problem.patch_curves[p];
    long long sum = 0;
    for (int c : curves) sum += start[c];
    const int k = add_var(0, inf, true, 0, static_cast<double>(sum / 2));
    std::vector<SparseProgram::Term> parity;
    for (int c : curves) parity.push_back({x[c], 1});
    parity.push_back({k, -2});
    row(parity, Rel::kEqual, 0);
    if (curves.size() == 2) {
      row({{x[curves[0]], 1}, {x[curves[1]], 1}}, Rel::kGreaterEqual, 4);
    } else if (curves.size() == 4 && w > 0) {
      for (int i = 0; i < 2; ++i) {
        const int a = curves[i], b = curves[i + 2];
        absolute({{x[a], 1}, {x[b], -1}}, 0, w, std::abs(start[a] - start[b]));
      }
    } else if (curves.size() == 3 && w > 0) {
      for (int i = 0; i < 3; ++i) {
        // s >= 2 x_i - (x_0 + x_1 + x_2) = x_i - x_j - x_k, s >= 0, cost w per unit.
        const int a = curves[i], b = curves[(i + 1) % 3], c = curves[(i + 2) % 3];
        const double value = std::max(0, start[a] - start[b] - start[c]);
        const int s = add_var(0, inf, false, w, value);
        row({{x[a], 1}, {x[b], -1}, {x[c], -1}, {s, -1}}, Rel::kLessEqual, 0);
      }
    }
  }
  SolveLimits limits;
  limits.time_limit_ms = options.time_limit_ms;
  limits.relative_gap = options.relative_gap;
  if (options.deadline.is_set()) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(options.deadline.at() -
                                                                            Deadline::Clock::now())
                          .count();
    if (left <= 0) return std::nullopt;
    limits.time_limit_ms =
        limits.time_limit_ms > 0 ? std::min<long long>(limits.time_limit_ms, left) : left;
  }
  const SparseOutcome outcome = solve_sparse_program(sp, limits, &x0);
  RegularityCounts out;
  out.counts = start;
  if (!outcome.found) return out;
  double start_objective = 0;
  for (size_t j = 0; j < x0.size(); ++j) start_objective += sp.objective[j] * x0[j];
  out.optimal = outcome.proven;
  out.gap = outcome.proven ? 0 : outcome.gap;
  if (outcome.objective <= start_objective) {
    for (int c = 0; c < num_curves; ++c)
      out.counts[c] = static_cast<int>(std::llround(outcome.values[x[c]]));
  }
  return out;
}

}  // namespace qp::detail
