#pragma once
// Small integer linear programs, solved with GLPK. This is the only seam to GLPK: no other
// file includes glpk.h. By default (IlpMethod::kExact) an exact solver of our own is asked
// first and answers without GLPK where a certificate proves the optimum unique (or the program
// infeasible): the answer GLPK gives, since an optimal solver has no other choice
// (core/src/select/exact_ilp.h); every program it cannot certify goes to GLPK.
// IlpMethod::kGlpk has glp_intopt answer every program, on a freshly built problem.

#include <optional>
#include <utility>
#include <vector>

#include "qp/core/catalogue/catalogue.h"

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

/// How solve_integer_program and integer_range answer (process-wide; set it at start-up).
enum class IlpMethod {
  /// The default: the exact solver first (exact_ilp.h), glp_intopt where it cannot prove the
  /// optimum unique. The same answers as kGlpk; about 10x faster selection (bench/README.md).
  kExact,
  /// GLPK's glp_intopt (presolver on) for every program, on a problem built for it.
  kGlpk,
};
void set_ilp_method(IlpMethod method);
IlpMethod ilp_method();

/// Solves the program. Returns the optimal integer vector, or nullopt when infeasible: the
/// answer of GLPK's glp_intopt (presolver on), or with IlpMethod::kExact the unique optimum when
/// an exact certificate proves it unique, else glp_intopt on the same data, so the answer is
/// always what glp_intopt returns. GLPK prints nothing. Throws std::runtime_error for a solver
/// failure other than infeasibility (a bug: our programs are small and bounded). Thread-safe.
std::optional<std::vector<long long>> solve_integer_program(const IntegerProgram& ip);

/// As solve_integer_program, but always by glp_intopt on a freshly built problem, whatever the
/// method: the reference the faster path is tested against, and the solver of the min-L1
/// adjust programs (larger than the exact solver takes; GLPK is their solver of record).
std::optional<std::vector<long long>> solve_integer_program_glpk(const IntegerProgram& ip);

/// How far solve_integer_program_within may stop short of a proven optimum.
struct SolveLimits {
  double relative_gap = 0.0;  ///< stop once within this relative gap of the bound (0: optimal)
  int time_limit_ms = 0;      ///< stop after this long with the best point found (0: none)
  /// Try the LP relaxation first: an optimal vertex that is an integer point (checked exactly)
  /// is an integer optimum, and GLPK's branch and bound is skipped.
  bool lp_first = true;
  /// Branch and bound nodes GLPK's default branching (Driebeck-Tomlin) may create before the
  /// program is started again branching on the last fractional variable, for the time left
  /// (0: no second start). The default branching can wander for seconds among the many equally
  /// good points some programs have, which the other rule settles in a few nodes; a node count,
  /// unlike time, does not depend on how busy the machine is.
  int switch_after_nodes = 0;
};

/// As solve_integer_program, but may return the best integer point found within the limits
/// (decomposition search, decomp helper); nullopt when the program is infeasible or the time
/// limit passed before any integer point was found.
std::optional<std::vector<long long>> solve_integer_program_within(const IntegerProgram& ip,
                                                                   const SolveLimits& limits);

/// A sparse mixed-integer program, minimised: for programs with thousands of variables (the
/// counts of a patch network), where IntegerProgram's dense rows do not fit.
struct SparseProgram {
  struct Term {
    int var = 0;
    double coeff = 0;
  };
  struct Row {
    std::vector<Term> terms;
    LinearConstraint::Relation relation = LinearConstraint::Relation::kEqual;
    double rhs = 0;
  };
  std::vector<double> lower;      ///< per variable
  std::vector<double> upper;      ///< per variable; +infinity for none
  std::vector<char> integer;      ///< per variable: integer (1) or continuous (0)
  std::vector<double> objective;  ///< per variable
  std::vector<Row> rows;
};

/// What solve_sparse_program found.
struct SparseOutcome {
  bool found = false;   ///< a feasible point is in `values`
  bool proven = false;  ///< and GLPK proved it optimal
  double objective = 0;
  double gap = 0;  ///< GLPK's relative gap to its bound when it stopped early
  std::vector<double> values;
};

/// glp_intopt on the program within `limits` (lp_first ignored), starting from the feasible
/// point `start` when given (GLPK's incumbent from the first heuristic call on).
SparseOutcome solve_sparse_program(const SparseProgram& program, const SolveLimits& limits,
                                   const std::vector<double>* start = nullptr);

/// The smallest and largest value of variable `var` over the integer points of the program
/// (its objective is ignored), or nullopt when there are none. Values, not solution vectors,
/// so they are the same whichever exact method finds them: each end comes from glp_intopt, or
/// with IlpMethod::kExact from the exact solver where it can tell.
/// \pre the feasible set is bounded in `var`.
std::optional<std::pair<long long, long long>> integer_range(const IntegerProgram& ip, int var);

/// How the calling thread's programs have been answered (for tests and benchmarks): by an
/// exact certificate, or by glp_intopt. integer_range counts each end.
struct IlpCounters {
  long long exact = 0;
  long long glpk = 0;  ///< glp_intopt
};
IlpCounters ilp_counters();

}  // namespace qp
