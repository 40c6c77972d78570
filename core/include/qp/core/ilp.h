#pragma once
// Small integer linear programs, solved with GLPK. This is the only seam to GLPK: no other
// file includes glpk.h.

#include <optional>
#include <utility>
#include <vector>

#include "qp/core/catalogue.h"

namespace qp {

/// An integer program over `num_vars` integer variables with box bounds.
struct IntegerProgram {
  int num_vars = 0;
  std::vector<long long> lower;  ///< per variable
  std::vector<long long> upper;  ///< per variable; kUnbounded for none
  std::vector<LinearConstraint> rows;
  std::vector<double> objective;  ///< per variable
  bool maximize = true;

  static constexpr long long kUnbounded = -1;

  /// A program with `n` variables, bounds [0, inf), zero objective.
  static IntegerProgram with_vars(int n);
};

/// Solves the program. Returns the optimal integer vector, or nullopt when infeasible.
/// GLPK prints nothing. Throws std::runtime_error for a solver failure other than
/// infeasibility (a bug: our programs are small and bounded).
std::optional<std::vector<long long>> solve_integer_program(const IntegerProgram& ip);

/// The smallest and largest value of variable `var` over the integer points of the program
/// (its objective is ignored), or nullopt when there are none. Values, not solution vectors,
/// so they are the same whichever exact method finds them: each end comes from the LP
/// relaxation when its optimal vertex is an integer point (checked exactly in integers),
/// else from solve_integer_program. \pre the feasible set is bounded in `var`.
std::optional<std::pair<long long, long long>> integer_range(const IntegerProgram& ip, int var);

}  // namespace qp
