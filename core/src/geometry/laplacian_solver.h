// Internal to qp_core: the seam between the positions stage and the sparse solver of its graph
// Laplacians. The default backend is the multifrontal Cholesky of frontal_cholesky.h; Eigen's
// SimplicialLLT is the second (a reference the first is tested against, and the solver a later
// system with general weights, such as a bi-Laplacian continuation, can start from).
#pragma once

#include <memory>
#include <vector>

#include "geometry/frontal_cholesky.h"
#include "qp/core/types.h"

namespace qp::detail {

enum class SolverBackend { kFrontal, kEigenSimplicial };

/// Solves A X = B for a LaplacianGraph matrix A (symmetric positive definite).
class LaplacianSolver {
 public:
  virtual ~LaplacianSolver() = default;
  /// Factorises `g` and solves in place: `b` holds k columns of g.size() values (column-major).
  /// Throws std::runtime_error when the matrix is not positive definite.
  virtual void factorize_and_solve(const LaplacianGraph& g, double* b, int k) = 0;
  /// Solves with the last factorisation.
  virtual void solve(double* b, int k) = 0;
  /// Threads a factorisation may use (backends that cannot use more ignore it).
  virtual void set_threads(int threads) = 0;
  /// Unknowns of the last factorisation.
  virtual int size() const = 0;
};

std::unique_ptr<LaplacianSolver> make_laplacian_solver(SolverBackend backend);

/// The paper's positions (Eq. 1-2: boundary fixed at `boundary`, interior from the uniform
/// Laplacian) with the given backend; place_vertices(topology, boundary, threads) is this with
/// kFrontal. Only coordinates that are non-zero somewhere on the boundary are solved.
std::vector<Vec3> laplacian_positions(const Topology& topology, const std::vector<Vec3>& boundary,
                                      int threads, SolverBackend backend);

}  // namespace qp::detail
