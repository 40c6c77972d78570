// GLPK wrapper: builds a problem object per call and solves it with glp_intopt (presolver on),
// with all terminal output off. integer_range answers from the LP relaxation where that is
// exact (an integral optimal vertex) and asks glp_intopt otherwise.
#include "qp/core/ilp.h"

#include <glpk.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace qp {
namespace {

struct ProblemDeleter {
  void operator()(glp_prob* p) const { glp_delete_prob(p); }
};

// GLPK keeps one environment per thread (terminal setting, memory pools). Set it up once per
// thread and free it when the thread ends: without glp_free_env every short-lived thread
// (e.g. a batch worker) leaks its environment, about 5 KB each.
struct GlpkThreadEnvironment {
  GlpkThreadEnvironment() { glp_term_out(GLP_OFF); }
  ~GlpkThreadEnvironment() { glp_free_env(); }
  GlpkThreadEnvironment(const GlpkThreadEnvironment&) = delete;
  GlpkThreadEnvironment& operator=(const GlpkThreadEnvironment&) = delete;
};

void silence_glpk() { thread_local GlpkThreadEnvironment environment; }

}  // namespace

IntegerProgram IntegerProgram::with_vars(int n) {
  IntegerProgram ip;
  ip.num_vars = n;
  ip.lower.assign(n, 0);
  ip.upper.assign(n, kUnbounded);
  ip.objective.assign(n, 0.0);
  return ip;
}

namespace {

using Problem = std::unique_ptr<glp_prob, ProblemDeleter>;

// The GLPK problem object of `ip` (columns integer, bounds, rows, objective).
Problem build_problem(const IntegerProgram& ip) {
  Problem lp(glp_create_prob());
  glp_prob* p = lp.get();
  glp_set_obj_dir(p, ip.maximize ? GLP_MAX : GLP_MIN);
  glp_add_cols(p, ip.num_vars);
  for (int j = 0; j < ip.num_vars; ++j) {
    const double lo = static_cast<double>(ip.lower[j]);
    if (ip.upper[j] == IntegerProgram::kUnbounded) {
      glp_set_col_bnds(p, j + 1, GLP_LO, lo, 0.0);
    } else if (ip.upper[j] == ip.lower[j]) {
      glp_set_col_bnds(p, j + 1, GLP_FX, lo, lo);
    } else {
      glp_set_col_bnds(p, j + 1, GLP_DB, lo, static_cast<double>(ip.upper[j]));
    }
    glp_set_col_kind(p, j + 1, GLP_IV);
    glp_set_obj_coef(p, j + 1, ip.objective[j]);
  }
  if (!ip.rows.empty()) glp_add_rows(p, static_cast<int>(ip.rows.size()));
  std::vector<int> idx(ip.num_vars + 1);
  std::vector<double> val(ip.num_vars + 1);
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
    int nz = 0;
    for (int j = 0; j < ip.num_vars; ++j) {
      if (row.coeffs[j] != 0) {
        ++nz;
        idx[nz] = j + 1;
        val[nz] = row.coeffs[j];
      }
    }
    glp_set_mat_row(p, ri, nz, idx.data(), val.data());
  }
  return lp;
}

bool has_empty_box(const IntegerProgram& ip) {
  for (int j = 0; j < ip.num_vars; ++j) {
    if (ip.upper[j] != IntegerProgram::kUnbounded && ip.upper[j] < ip.lower[j]) return true;
  }
  return false;
}

// The LP optimum of the problem's current objective, rounded, when it is an integer point
// that satisfies every constraint exactly; then it is also an integer optimum (the LP
// optimum bounds the integer one). nullopt: LP infeasible (so is the integer program) is
// reported through `lp_infeasible`; otherwise the LP said nothing conclusive.
std::optional<std::vector<long long>> integral_lp_optimum(glp_prob* p, const IntegerProgram& ip,
                                                          bool& lp_infeasible) {
  lp_infeasible = false;
  glp_smcp parm;
  glp_init_smcp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  if (glp_simplex(p, &parm) != 0) return std::nullopt;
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

}  // namespace

std::optional<std::pair<long long, long long>> integer_range(const IntegerProgram& ip, int var) {
  silence_glpk();
  if (has_empty_box(ip)) return std::nullopt;
  IntegerProgram unit = ip;
  std::fill(unit.objective.begin(), unit.objective.end(), 0.0);
  unit.objective[var] = 1.0;
  Problem lp = build_problem(unit);
  long long ends[2] = {0, 0};
  for (int side = 0; side < 2; ++side) {
    const bool maximize = side == 1;
    glp_set_obj_dir(lp.get(), maximize ? GLP_MAX : GLP_MIN);
    bool lp_infeasible = false;
    if (auto x = integral_lp_optimum(lp.get(), unit, lp_infeasible)) {
      ends[side] = (*x)[var];
      continue;
    }
    if (lp_infeasible) return std::nullopt;
    // Inconclusive relaxation: the integer program decides.
    unit.maximize = maximize;
    auto x = solve_integer_program(unit);
    if (!x) return std::nullopt;
    ends[side] = (*x)[var];
  }
  return std::make_pair(ends[0], ends[1]);
}

std::optional<std::vector<long long>> solve_integer_program_within(const IntegerProgram& ip,
                                                                   const SolveLimits& limits) {
  silence_glpk();
  if (has_empty_box(ip)) return std::nullopt;
  Problem lp = build_problem(ip);
  glp_prob* p = lp.get();
  if (limits.lp_first) {
    // An advanced initial basis and the dual simplex take about a third fewer instructions on
    // the decomposition programs than the primal simplex from the standard basis.
    glp_adv_basis(p, 0);
    glp_smcp sp;
    glp_init_smcp(&sp);
    sp.msg_lev = GLP_MSG_OFF;
    sp.meth = GLP_DUALP;
    glp_simplex(p, &sp);
    bool lp_infeasible = false;
    if (auto x = integral_lp_optimum(p, ip, lp_infeasible)) return x;
    if (lp_infeasible) return std::nullopt;
  }
  glp_iocp parm;
  glp_init_iocp(&parm);
  parm.msg_lev = GLP_MSG_OFF;
  // Without the presolver glp_intopt starts from the optimal basis of the relaxation.
  parm.presolve = limits.lp_first && glp_get_status(p) == GLP_OPT ? GLP_OFF : GLP_ON;
  parm.mip_gap = limits.relative_gap;
  if (limits.time_limit_ms > 0) parm.tm_lim = limits.time_limit_ms;
  const int rc = glp_intopt(p, &parm);
  if (rc == GLP_ENOPFS || rc == GLP_ENODFS || rc == GLP_ENOFEAS) return std::nullopt;
  if (rc != 0 && rc != GLP_ETMLIM && rc != GLP_EMIPGAP) {
    throw std::runtime_error("GLPK glp_intopt failed with code " + std::to_string(rc));
  }
  const int status = glp_mip_status(p);
  if (status != GLP_OPT && status != GLP_FEAS) return std::nullopt;
  std::vector<long long> x(ip.num_vars);
  for (int j = 0; j < ip.num_vars; ++j) x[j] = std::llround(glp_mip_col_val(p, j + 1));
  return x;
}

std::optional<std::vector<long long>> solve_integer_program(const IntegerProgram& ip) {
  silence_glpk();
  if (has_empty_box(ip)) return std::nullopt;
  Problem lp = build_problem(ip);
  glp_prob* p = lp.get();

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

}  // namespace qp
