// The ILP layer. By default (IlpMethod::kExact) the exact solver of exact_ilp.h is asked
// first: when it proves the optimum unique (or the program infeasible) that is the answer, the
// one GLPK would return too, since an optimal solver has no other choice; ties, and whatever
// it cannot prove, go to GLPK's glp_intopt (presolver on, terminal output off) on the
// thread's problem object of that program structure (matrix, relations, objective built once
// per thread, only the bounds rewritten per query: the same data as a fresh problem's, so the
// same answer). With IlpMethod::kGlpk every program goes to glp_intopt on a problem built for
// it.
#include "qp/core/select/ilp.h"

#include <glpk.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "select/exact_ilp.h"

namespace qp {
namespace {

struct ProblemDeleter {
  void operator()(glp_prob* p) const { glp_delete_prob(p); }
};
using Problem = std::unique_ptr<glp_prob, ProblemDeleter>;

// The GLPK problem of one program structure, reused for every query of that structure.
struct CachedProblem {
  std::vector<long long> key;
  Problem problem;
  std::uint64_t last_use = 0;
};

// GLPK keeps one environment per thread (terminal setting, memory pools). Set it up once per
// thread and free it when the thread ends: without glp_free_env every short-lived thread
// (e.g. a batch worker) leaks its environment, about 5 KB each. The thread's cached problems
// are deleted before the environment (members are destroyed in reverse order).
struct GlpkThreadState {
  struct Environment {
    Environment() { glp_term_out(GLP_OFF); }
    ~Environment() { glp_free_env(); }
  } environment;
  static constexpr size_t kMaxProblems = 6;  // bounded: 5-20 KB each
  std::vector<CachedProblem> problems;
  std::uint64_t clock = 0;
  std::vector<long long> key;  // scratch
  IlpCounters counters;

  GlpkThreadState() = default;
  GlpkThreadState(const GlpkThreadState&) = delete;
  GlpkThreadState& operator=(const GlpkThreadState&) = delete;
  ~GlpkThreadState() { problems.clear(); }
};

GlpkThreadState& glpk_state() {
  thread_local GlpkThreadState state;
  return state;
}

std::atomic<IlpMethod> g_method{IlpMethod::kExact};

// Structure of a program for GLPK: sizes, sense, objective (bit patterns) and every row's
// relation and coefficients. Right-hand sides and bounds are not part of it.
void glpk_key(const IntegerProgram& ip, std::vector<long long>& key) {
  key.clear();
  key.push_back(ip.num_vars);
  key.push_back(ip.maximize ? 1 : 0);
  for (double v : ip.objective) {
    long long bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    key.push_back(bits);
  }
  key.push_back(static_cast<long long>(ip.rows.size()));
  for (const auto& row : ip.rows) {
    key.push_back(static_cast<long long>(row.relation));
    key.push_back(static_cast<long long>(row.coeffs.size()));
    for (int c : row.coeffs) key.push_back(c);
  }
}

// The right-hand sides and column bounds of `ip`, written into `p` (whose structure is ip's).
void set_values(glp_prob* p, const IntegerProgram& ip) {
  for (int j = 0; j < ip.num_vars; ++j) {
    const double lo = static_cast<double>(ip.lower[j]);
    if (ip.upper[j] == IntegerProgram::kUnbounded) {
      glp_set_col_bnds(p, j + 1, GLP_LO, lo, 0.0);
    } else if (ip.upper[j] == ip.lower[j]) {
      glp_set_col_bnds(p, j + 1, GLP_FX, lo, lo);
    } else {
      glp_set_col_bnds(p, j + 1, GLP_DB, lo, static_cast<double>(ip.upper[j]));
    }
  }
  for (size_t r = 0; r < ip.rows.size(); ++r) {
    const auto& row = ip.rows[r];
    const int ri = static_cast<int>(r) + 1;
    const double rhs = row.rhs;
    switch (row.relation) {
      case LinearConstraint::Relation::kEqual:
        glp_set_row_bnds(p, ri, GLP_FX, rhs, rhs);
        break;
      case LinearConstraint::Relation::kLessEqual:
        glp_set_row_bnds(p, ri, GLP_UP, 0.0, rhs);
        break;
      case LinearConstraint::Relation::kGreaterEqual:
        glp_set_row_bnds(p, ri, GLP_LO, rhs, 0.0);
        break;
    }
  }
  // glp_intopt starts its count from the problem's; a fresh problem has 0.
  glp_set_it_cnt(p, 0);
}

// The GLPK problem object of `ip` (columns integer, bounds, rows, objective).
Problem build_problem(const IntegerProgram& ip) {
  Problem lp(glp_create_prob());
  glp_prob* p = lp.get();
  glp_set_obj_dir(p, ip.maximize ? GLP_MAX : GLP_MIN);
  glp_add_cols(p, ip.num_vars);
  for (int j = 0; j < ip.num_vars; ++j) {
    glp_set_col_kind(p, j + 1, GLP_IV);
    glp_set_obj_coef(p, j + 1, ip.objective[j]);
  }
  if (!ip.rows.empty()) glp_add_rows(p, static_cast<int>(ip.rows.size()));
  std::vector<int> idx(ip.num_vars + 1);
  std::vector<double> val(ip.num_vars + 1);
  for (size_t r = 0; r < ip.rows.size(); ++r) {
    const auto& row = ip.rows[r];
    int nz = 0;
    for (int j = 0; j < ip.num_vars; ++j) {
      if (row.coeffs[j] != 0) {
        ++nz;
        idx[nz] = j + 1;
        val[nz] = row.coeffs[j];
      }
    }
    glp_set_mat_row(p, static_cast<int>(r) + 1, nz, idx.data(), val.data());
  }
  set_values(p, ip);
  return lp;
}

bool has_empty_box(const IntegerProgram& ip) {
  for (int j = 0; j < ip.num_vars; ++j) {
    if (ip.upper[j] != IntegerProgram::kUnbounded && ip.upper[j] < ip.lower[j]) return true;
  }
  return false;
}

// The LP solution glp_simplex left in `p`, rounded, when it is optimal and an integer point
// that satisfies every constraint exactly; then it is also an integer optimum (the LP
// optimum bounds the integer one). nullopt: LP infeasible (so is the integer program) is
// reported through `lp_infeasible`; otherwise the LP said nothing conclusive.
std::optional<std::vector<long long>> integral_lp_point(glp_prob* p, const IntegerProgram& ip,
                                                        bool& lp_infeasible) {
  lp_infeasible = false;
  const int status = glp_get_status(p);
  if (status == GLP_NOFEAS) {
    lp_infeasible = true;
    return std::nullopt;
  }
  if (status != GLP_OPT) return std::nullopt;
  std::vector<long long> x(ip.num_vars);
  for (int j = 0; j < ip.num_vars; ++j) {
    const double v = glp_get_col_prim(p, j + 1);
    x[j] = std::llround(v);
    if (std::abs(v - static_cast<double>(x[j])) > 1e-6) return std::nullopt;
    if (x[j] < ip.lower[j]) return std::nullopt;
    if (ip.upper[j] != IntegerProgram::kUnbounded && x[j] > ip.upper[j]) return std::nullopt;
  }
  for (const auto& row : ip.rows) {
    long long t = 0;
    for (int j = 0; j < ip.num_vars; ++j) t += static_cast<long long>(row.coeffs[j]) * x[j];
    const bool ok = row.relation == LinearConstraint::Relation::kEqual       ? t == row.rhs
                    : row.relation == LinearConstraint::Relation::kLessEqual ? t <= row.rhs
                                                                             : t >= row.rhs;
    if (!ok) return std::nullopt;
  }
  return x;
}

// glp_intopt on `p` (holding ip's data).
std::optional<std::vector<long long>> run_intopt(glp_prob* p, const IntegerProgram& ip) {
  glp_iocp parm;
  glp_init_iocp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_ON;
  const int rc = glp_intopt(p, &parm);
  if (rc == GLP_ENOPFS || rc == GLP_ENODFS) return std::nullopt;
  if (rc != 0) throw std::runtime_error("GLPK glp_intopt failed with code " + std::to_string(rc));
  const int status = glp_mip_status(p);
  if (status == GLP_NOFEAS || status == GLP_UNDEF) return std::nullopt;
  if (status != GLP_OPT) throw std::runtime_error("GLPK returned a non-optimal MIP status");
  std::vector<long long> x(ip.num_vars);
  for (int j = 0; j < ip.num_vars; ++j) x[j] = std::llround(glp_mip_col_val(p, j + 1));
  return x;
}

// The thread's problem of ip's structure holding ip's values (built on first use, least
// recently used one replaced when the thread holds kMaxProblems).
glp_prob* cached_problem(const IntegerProgram& ip) {
  GlpkThreadState& st = glpk_state();
  glpk_key(ip, st.key);
  CachedProblem* hit = nullptr;
  for (auto& cp : st.problems) {
    if (cp.key == st.key) hit = &cp;
  }
  if (hit) {
    set_values(hit->problem.get(), ip);
  } else {
    if (st.problems.size() < GlpkThreadState::kMaxProblems) {
      st.problems.emplace_back();
      hit = &st.problems.back();
    } else {
      hit = &*std::min_element(
          st.problems.begin(), st.problems.end(),
          [](const CachedProblem& a, const CachedProblem& b) { return a.last_use < b.last_use; });
    }
    hit->key = st.key;
    hit->problem = build_problem(ip);
  }
  hit->last_use = ++st.clock;
  return hit->problem.get();
}

// glp_intopt on the thread's problem of ip's structure.
std::optional<std::vector<long long>> solve_with_glpk(const IntegerProgram& ip) {
  ++glpk_state().counters.glpk;
  return run_intopt(cached_problem(ip), ip);
}

// glp_intopt on a problem built for this query alone: what the selection always did before
// IlpMethod existed, and (measured) the fastest way to have GLPK answer these small programs:
// a reused problem object, warm-started or not, costs GLPK more per call than a fresh one.
std::optional<std::vector<long long>> solve_with_fresh_glpk(const IntegerProgram& ip) {
  ++glpk_state().counters.glpk;
  Problem lp = build_problem(ip);
  return run_intopt(lp.get(), ip);
}

}  // namespace

IntegerProgram IntegerProgram::with_vars(int n) {
  IntegerProgram ip;
  ip.num_vars = n;
  ip.lower.assign(n, 0);
  ip.upper.assign(n, kUnbounded);
  ip.objective.assign(n, 0.0);
  return ip;
}

void set_ilp_method(IlpMethod method) { g_method.store(method, std::memory_order_relaxed); }

IlpMethod ilp_method() { return g_method.load(std::memory_order_relaxed); }

std::optional<std::vector<long long>> solve_integer_program(const IntegerProgram& ip) {
  GlpkThreadState& st = glpk_state();
  if (has_empty_box(ip)) return std::nullopt;
  if (ilp_method() == IlpMethod::kGlpk) return solve_with_fresh_glpk(ip);
  std::vector<long long> x;
  switch (detail::exact_solve(ip, /*need_unique=*/true, x)) {
    case detail::ExactStatus::kUnique:
    case detail::ExactStatus::kOptimal:
      ++st.counters.exact;
      return x;
    case detail::ExactStatus::kInfeasible:
      ++st.counters.exact;
      return std::nullopt;
    case detail::ExactStatus::kUnknown:
      break;
  }
  return solve_with_glpk(ip);
}

std::optional<std::vector<long long>> solve_integer_program_glpk(const IntegerProgram& ip) {
  glpk_state();
  if (has_empty_box(ip)) return std::nullopt;
  Problem lp = build_problem(ip);
  return run_intopt(lp.get(), ip);
}

namespace {

// The branch and bound of solve_integer_program_within: glp_intopt on `p` (its relaxation
// solved, or not: `presolve`) with `branching`, stopped after `node_limit` nodes (0: none) or
// `time_limit_ms`. Returns glp_intopt's code; GLP_ESTOP when the node limit stopped it.
int branch_and_bound(glp_prob* p, bool presolve, double gap, int branching, int node_limit,
                     int time_limit_ms) {
  glp_iocp parm;
  glp_init_iocp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = presolve ? GLP_ON : GLP_OFF;
  parm.mip_gap = gap;
  parm.br_tech = branching;
  if (time_limit_ms > 0) parm.tm_lim = time_limit_ms;
  if (node_limit > 0) {
    parm.cb_func = [](glp_tree* tree, void* info) {
      int active = 0, current = 0, total = 0;
      glp_ios_tree_size(tree, &active, &current, &total);
      if (total > *static_cast<const int*>(info)) glp_ios_terminate(tree);
    };
    parm.cb_info = &node_limit;
  }
  return glp_intopt(p, &parm);
}

// The relaxation of `p` by the dual simplex from an advanced basis (about a third fewer
// instructions on the decomposition programs than the primal simplex from the standard basis).
void solve_relaxation(glp_prob* p) {
  glp_adv_basis(p, 0);
  glp_smcp sp;
  glp_init_smcp(&sp);
  sp.msg_lev = GLP_MSG_OFF;
  sp.meth = GLP_DUALP;
  glp_simplex(p, &sp);
}

// glp_intopt's codes that solve_integer_program_within answers; others are failures.
void check_intopt(int code) {
  if (code != 0 && code != GLP_ETMLIM && code != GLP_EMIPGAP && code != GLP_ESTOP &&
      code != GLP_ENOPFS && code != GLP_ENODFS && code != GLP_ENOFEAS) {
    throw std::runtime_error("GLPK glp_intopt failed with code " + std::to_string(code));
  }
}

bool no_feasible_point(int code) {
  return code == GLP_ENOPFS || code == GLP_ENODFS || code == GLP_ENOFEAS;
}

// The integer point glp_intopt left in `p`, if it found one.
std::optional<std::vector<long long>> mip_point(glp_prob* p, int num_vars) {
  const int status = glp_mip_status(p);
  if (status != GLP_OPT && status != GLP_FEAS) return std::nullopt;
  std::vector<long long> x(num_vars);
  for (int j = 0; j < num_vars; ++j) x[j] = std::llround(glp_mip_col_val(p, j + 1));
  return x;
}

}  // namespace

std::optional<std::vector<long long>> solve_integer_program_within(const IntegerProgram& ip,
                                                                   const SolveLimits& limits) {
  glpk_state();
  if (has_empty_box(ip)) return std::nullopt;
  Problem lp = build_problem(ip);
  glp_prob* p = lp.get();
  if (limits.lp_first) {
    solve_relaxation(p);
    bool lp_infeasible = false;
    if (auto x = integral_lp_point(p, ip, lp_infeasible)) return x;
    if (lp_infeasible) return std::nullopt;
  }
  // Without the presolver glp_intopt starts from the optimal basis of the relaxation.
  const bool presolve = !(limits.lp_first && glp_get_status(p) == GLP_OPT);
  const auto start = std::chrono::steady_clock::now();
  const int rc = branch_and_bound(p, presolve, limits.relative_gap, GLP_BR_DTH,
                                  limits.switch_after_nodes, limits.time_limit_ms);
  check_intopt(rc);
  if (no_feasible_point(rc)) return std::nullopt;
  if (rc != GLP_ESTOP) return mip_point(p, ip.num_vars);
  // Not settled within the nodes: the program again, branching on the last fractional
  // variable, for the time left; the better of the two points (the first on a tie).
  int left_ms = 0;
  if (limits.time_limit_ms > 0) {
    const auto spent = std::chrono::duration_cast<std::chrono::milliseconds>(
                           std::chrono::steady_clock::now() - start)
                           .count();
    left_ms = static_cast<int>(std::max<long long>(1, limits.time_limit_ms - spent));
  }
  auto first = mip_point(p, ip.num_vars);
  Problem again = build_problem(ip);
  glp_prob* q = again.get();
  if (limits.lp_first) solve_relaxation(q);
  const int rc2 = branch_and_bound(q, presolve, limits.relative_gap, GLP_BR_LFV, 0, left_ms);
  check_intopt(rc2);
  auto second = no_feasible_point(rc2) ? std::nullopt : mip_point(q, ip.num_vars);
  if (!second) return first;
  if (!first) return second;
  auto objective = [&](const std::vector<long long>& x) {
    double v = 0;
    for (int j = 0; j < ip.num_vars; ++j) v += ip.objective[j] * static_cast<double>(x[j]);
    return v;
  };
  const double a = objective(*first), b = objective(*second);
  return (ip.maximize ? b > a : b < a) ? second : first;
}

namespace {

// Hands GLPK the caller's start point once, at its first heuristic call, and keeps the
// search's last relative gap.
struct StartPoint {
  const std::vector<double>* values = nullptr;
  bool given = false;
  double gap = 1.0;
};

void offer_start(glp_tree* tree, void* info) {
  auto* start = static_cast<StartPoint*>(info);
  if (glp_mip_status(glp_ios_get_prob(tree)) == GLP_FEAS) start->gap = glp_ios_mip_gap(tree);
  if (glp_ios_reason(tree) != GLP_IHEUR || start->given || !start->values) return;
  start->given = true;
  std::vector<double> x(start->values->size() + 1);
  std::copy(start->values->begin(), start->values->end(), x.begin() + 1);
  glp_ios_heur_sol(tree, x.data());
}

}  // namespace

SparseOutcome solve_sparse_program(const SparseProgram& program, const SolveLimits& limits,
                                   const std::vector<double>* start) {
  glpk_state();
  SparseOutcome out;
  const int n = static_cast<int>(program.objective.size());
  Problem lp(glp_create_prob());
  glp_prob* p = lp.get();
  glp_set_obj_dir(p, GLP_MIN);
  if (n > 0) glp_add_cols(p, n);
  for (int j = 0; j < n; ++j) {
    const double lo = program.lower[j], hi = program.upper[j];
    const int type = std::isinf(hi) ? GLP_LO : lo == hi ? GLP_FX : GLP_DB;
    glp_set_col_bnds(p, j + 1, type, lo, std::isinf(hi) ? 0.0 : hi);
    glp_set_col_kind(p, j + 1, program.integer[j] ? GLP_IV : GLP_CV);
    glp_set_obj_coef(p, j + 1, program.objective[j]);
  }
  if (!program.rows.empty()) glp_add_rows(p, static_cast<int>(program.rows.size()));
  std::vector<int> idx;
  std::vector<double> val;
  for (size_t r = 0; r < program.rows.size(); ++r) {
    const auto& row = program.rows[r];
    idx.assign(1, 0);
    val.assign(1, 0.0);
    for (const auto& t : row.terms) {
      idx.push_back(t.var + 1);
      val.push_back(t.coeff);
    }
    glp_set_mat_row(p, static_cast<int>(r) + 1, static_cast<int>(row.terms.size()), idx.data(),
                    val.data());
    const int type = row.relation == LinearConstraint::Relation::kEqual       ? GLP_FX
                     : row.relation == LinearConstraint::Relation::kLessEqual ? GLP_UP
                                                                              : GLP_LO;
    glp_set_row_bnds(p, static_cast<int>(r) + 1, type, row.rhs, row.rhs);
  }
  StartPoint offered{start, false};
  glp_iocp parm;
  glp_init_iocp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  parm.presolve = GLP_ON;
  parm.mip_gap = limits.relative_gap;
  if (limits.time_limit_ms > 0) parm.tm_lim = limits.time_limit_ms;
  parm.cb_func = offer_start;
  parm.cb_info = &offered;
  const int rc = glp_intopt(p, &parm);
  if (rc != 0 && rc != GLP_ETMLIM && rc != GLP_EMIPGAP && rc != GLP_ENOPFS && rc != GLP_ENODFS) {
    throw std::runtime_error("GLPK glp_intopt failed with code " + std::to_string(rc));
  }
  const int status = glp_mip_status(p);
  if (status != GLP_OPT && status != GLP_FEAS) return out;
  out.found = true;
  out.proven = status == GLP_OPT && rc == 0;
  out.objective = glp_mip_obj_val(p);
  out.values.resize(n);
  for (int j = 0; j < n; ++j) out.values[j] = glp_mip_col_val(p, j + 1);
  if (!out.proven) out.gap = offered.gap;
  return out;
}

std::optional<std::pair<long long, long long>> integer_range(const IntegerProgram& ip, int var) {
  GlpkThreadState& st = glpk_state();
  if (has_empty_box(ip)) return std::nullopt;
  // Only the two end values matter, and they are the same whichever exact method finds them.
  thread_local IntegerProgram unit;
  unit = ip;
  std::fill(unit.objective.begin(), unit.objective.end(), 0.0);
  unit.objective[var] = 1.0;
  long long ends[2] = {0, 0};
  if (ilp_method() == IlpMethod::kGlpk) {
    // One problem for both ends: GLPK's LP relaxation decides an end when its optimal vertex
    // is an integer point (or it is infeasible), glp_intopt otherwise.
    Problem lp = build_problem(unit);
    for (int side = 0; side < 2; ++side) {
      unit.maximize = side == 1;
      glp_set_obj_dir(lp.get(), unit.maximize ? GLP_MAX : GLP_MIN);
      glp_smcp parm;
      glp_init_smcp(&parm);
      parm.msg_lev = GLP_MSG_OFF;
      bool lp_infeasible = false;
      if (glp_simplex(lp.get(), &parm) == 0) {
        if (auto x = integral_lp_point(lp.get(), unit, lp_infeasible)) {
          ++st.counters.glpk;
          ends[side] = (*x)[var];
          continue;
        }
      }
      if (lp_infeasible) {
        ++st.counters.glpk;
        return std::nullopt;
      }
      auto v = solve_with_fresh_glpk(unit);
      if (!v) return std::nullopt;
      ends[side] = (*v)[var];
    }
    return std::make_pair(ends[0], ends[1]);
  }
  for (int side = 0; side < 2; ++side) {
    unit.maximize = side == 1;
    std::vector<long long> x;
    const auto status = detail::exact_solve(unit, /*need_unique=*/false, x);
    if (status == detail::ExactStatus::kInfeasible) {
      ++st.counters.exact;
      return std::nullopt;
    }
    if (status == detail::ExactStatus::kUnknown) {
      auto v = solve_with_glpk(unit);
      if (!v) return std::nullopt;
      x = std::move(*v);
    } else {
      ++st.counters.exact;
    }
    ends[side] = x[var];
  }
  return std::make_pair(ends[0], ends[1]);
}

IlpCounters ilp_counters() { return glpk_state().counters; }

}  // namespace qp
