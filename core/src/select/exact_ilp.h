#pragma once
// Internal to the ILP layer (core/src/select/ilp.cpp): an exact answer for small integer programs
// without GLPK where one can be proven. A float dual simplex finds bases; every conclusion
// is then checked in integer arithmetic (the basis adjugate, reduced costs and primal values
// times the determinant), so no floating-point error can reach an answer:
// - kUnique: the returned point is the only optimal integer point (every other feasible
//   point is worse); any exact solver, GLPK included, returns exactly this point;
// - kOptimal: (value mode) the point is optimal; its objective value is exact;
// - kInfeasible: a certificate (one tableau row) shows there is no feasible point at all;
// - kUnknown: tied optima, a bound it cannot prove, or a program outside its size: the
//   caller asks GLPK.

#include <vector>

#include "qp/core/select/ilp.h"

namespace qp::detail {

enum class ExactStatus { kUnique, kOptimal, kInfeasible, kUnknown };

/// Solves `ip` by LP-based branch and bound with exact certificates. With `need_unique`,
/// kUnique is returned only when the optimum is proven unique (a tie gives kUnknown);
/// without it, kOptimal gives an optimal point. `x` receives the point.
ExactStatus exact_solve(const IntegerProgram& ip, bool need_unique, std::vector<long long>& x);

}  // namespace qp::detail
