// GLPK wrapper: builds a problem object per call, solves its LP relaxation with the simplex
// method and then branch-and-cut with glp_intopt, with all terminal output off.
#include "qp/core/ilp.h"

#include <glpk.h>

#include <cmath>
#include <memory>
#include <stdexcept>

namespace qp {
namespace {

struct ProblemDeleter {
  void operator()(glp_prob* p) const { glp_delete_prob(p); }
};

// GLPK keeps one environment per thread and frees it only on glp_free_env(); without this,
// every short-lived thread that solves (e.g. the /v1/batch workers) leaks about 20 KB.
struct ThreadEnvironment {
  ThreadEnvironment() { glp_term_out(GLP_OFF); }  // terminal output is per thread too
  ~ThreadEnvironment() { glp_free_env(); }
};

void silence_glpk() { thread_local ThreadEnvironment environment; }

}  // namespace

IntegerProgram IntegerProgram::with_vars(int n) {
  IntegerProgram ip;
  ip.num_vars = n;
  ip.lower.assign(n, 0);
  ip.upper.assign(n, kUnbounded);
  ip.objective.assign(n, 0.0);
  return ip;
}

std::optional<std::vector<long long>> solve_integer_program(const IntegerProgram& ip) {
  silence_glpk();
  for (int j = 0; j < ip.num_vars; ++j) {
    if (ip.upper[j] != IntegerProgram::kUnbounded && ip.upper[j] < ip.lower[j]) return std::nullopt;
  }
  std::unique_ptr<glp_prob, ProblemDeleter> lp(glp_create_prob());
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
      case LinearConstraint::Relation::kEqual: glp_set_row_bnds(p, ri, GLP_FX, rhs, rhs); break;
      case LinearConstraint::Relation::kLessEqual: glp_set_row_bnds(p, ri, GLP_UP, 0.0, rhs); break;
      case LinearConstraint::Relation::kGreaterEqual: glp_set_row_bnds(p, ri, GLP_LO, rhs, 0.0); break;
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
