#pragma once
// The patch of one request, for tests and benchmarks that look at the mesh only:
// qp::solve(request).patch, or its error.

#include <utility>
#include <vector>

#include "qp/core/solve.h"

namespace qp::testing {

/// solve() for `sides` with the rest of `request` (preference, context, ...).
inline Result<Quadrangulation> solve_patch(std::vector<int> sides, PatchRequest request = {}) {
  request.sides = std::move(sides);
  auto solved = solve(request);
  if (!solved) return solved.error();
  return std::move(solved->patch);
}

/// solve() for `sides` with an explicit layout.
inline Result<Quadrangulation> solve_patch(std::vector<int> sides, Layout layout,
                                           PatchRequest request = {}) {
  request.layout = std::move(layout);
  return solve_patch(std::move(sides), std::move(request));
}

/// solve() for `sides` with an explicit catalogue choice.
inline Result<Quadrangulation> solve_patch(std::vector<int> sides, const PatternChoice& choice,
                                           PatchRequest request = {}) {
  return solve_patch(std::move(sides), Layout{false, choice, {}}, std::move(request));
}

}  // namespace qp::testing
