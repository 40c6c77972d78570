// Internal to qp_core: the Cholesky factorisation of a small graph Laplacian in envelope
// (profile) storage under a reverse Cuthill-McKee numbering. Most patches give systems of tens
// to a few hundred unknowns; for them the ordering is a few breadth-first searches and the
// factor a few short contiguous rows, far less work than nested dissection's tree of fronts.
// FrontalCholesky hands a graph to it when the envelope's work is small.
#pragma once

#include <vector>

#include "geometry/laplacian_graph.h"

namespace qp::detail {

class EnvelopeCholesky {
 public:
  /// Numbers `g` by reverse Cuthill-McKee (each connected component from one of its vertices
  /// of least degree) and returns the multiply-adds its factorisation would take.
  long long order(const LaplacianGraph& g);

  /// Factorises `g` in the numbering of the last order(g); throws std::runtime_error if the
  /// matrix is not positive definite.
  void factorize(const LaplacianGraph& g);

  /// Solves A X = B in place; `b` holds k columns of size() values each (column-major, in the
  /// graph's numbering).
  void solve(double* b, int k);

  int size() const { return static_cast<int>(order_.size()); }

 private:
  template <int K>
  void sweeps(double* x) const;

  std::vector<int> order_;      ///< new index of every unknown
  std::vector<int> inverse_;    ///< unknown at every new index
  std::vector<int> first_;      ///< first column of row i's envelope (i itself if none)
  std::vector<long long> row_;  ///< offset of row i's entries (columns first_[i] .. i-1) in l_
  std::vector<double> l_;       ///< the factor's off-diagonal envelope, row by row
  std::vector<double> inv_diag_;
  std::vector<double> x_;               ///< right-hand sides in the new numbering
  std::vector<int> by_degree_, roots_;  ///< scratch of order()
};

}  // namespace qp::detail
