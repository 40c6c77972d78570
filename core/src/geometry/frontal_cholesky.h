// Internal to qp_core: a multifrontal Cholesky factorisation of graph Laplacians (the positions
// stage's, behind laplacian_solver.h, and the surface continuation's preconditioner). The
// unknowns are ordered by nested dissection; each node of the dissection tree (a separator, or a
// leaf part of at most 24 vertices) is eliminated in one dense front: fronts up to 48 rows by
// plain loops (two columns per pass, zeros skipped), larger ones by Eigen's blocked LLT, TRSM
// and SYRK kernels. A small graph whose envelope under a reverse Cuthill-McKee numbering is cheap
// goes to the envelope factorisation of envelope_cholesky.h instead.
#pragma once

#include <cstddef>
#include <vector>

#include "geometry/envelope_cholesky.h"
#include "geometry/laplacian_graph.h"

namespace qp::detail {

class FrontalCholesky {
 public:
  /// Orders and factorises; throws std::runtime_error if the matrix is not positive definite.
  void factorize(const LaplacianGraph& g);

  /// Solves A X = B in place with the last factorisation; `b` holds k columns of size()
  /// values each (column-major, in the graph's numbering).
  void solve(double* b, int k);

  /// factorize(g) then solve(b, k), with the forward sweep run inside the factorisation.
  void factorize_and_solve(const LaplacianGraph& g, double* b, int k);

  int size() const { return enveloped_ ? envelope_.size() : static_cast<int>(order_.size()); }

  /// Threads a factorisation or solve may use (default 1). With 2 or more, a large graph's
  /// two top subtrees are eliminated, and swept back, on two threads; results are identical.
  void set_threads(int threads) { threads_ = threads; }

 private:
  struct Node {
    int begin = 0, end = 0;   ///< its own unknowns, in the new numbering
    int child[2] = {-1, -1};  ///< sub-parts, eliminated before it
    int bound_begin = 0;      ///< its boundary (later unknowns it touches) in bound_
    int bound_end = 0;
    long long factor = 0;  ///< offset of its (s + |B|) x s block [L11; L21] in factor_
  };

  // The working state of one elimination thread.
  struct Lane {
    std::vector<double> update, stack, scratch;
    std::vector<long long> stack_top;  ///< where each pending update matrix starts
    std::size_t stack_size = 0;
    std::vector<int> local;  ///< position of a new index in the current front
    std::vector<int> map;    ///< a child's boundary as positions in its parent's front
    double* x = nullptr;     ///< right-hand sides for the fused forward sweep, or null
    void reset(int m, double* rhs);
    void reserve(std::size_t size);
  };

  bool use_envelope(const LaplacianGraph& g);
  void order(const LaplacianGraph& g);
  void factorize_impl(const LaplacianGraph& g, const double* b, int k);
  void eliminate(int t, Lane& lane, int k);
  void backward(int k);
  void permute(const double* b, int k);  ///< b (graph numbering) into rhs_ (new numbering)
  void unpermute(double* b, int k) const;
  void sweep_node(const Node& nd, bool forward, int k, double* x, std::vector<double>& scratch);
  template <int K, bool kForward>
  void sweep(const Node& nd, double* x, std::vector<double>& scratch);
  int dissect(int lo, int hi, int depth, int hint);
  void bfs(int root, int id);
  int add_node(int begin, int end, int c0, int c1);

  const LaplacianGraph* g_ = nullptr;
  std::vector<int> order_;    ///< new index of every unknown
  std::vector<int> inverse_;  ///< unknown at every new index
  std::vector<int> part_, level_;
  std::vector<int> members_, spare_;  ///< the parts, as ranges; scratch of the same size
  std::vector<int> queue_, sizes_;    ///< the last BFS: visiting order, vertices per level
  int reached_ = 0;                   ///< how many it visited
  int next_ = 0, next_part_ = 0;
  std::vector<Node> nodes_;  ///< in postorder (children first)
  std::vector<int> bound_;   ///< boundary index lists of all nodes, in the new numbering
  std::vector<double> factor_;
  std::vector<double> rhs_;
  Lane lanes_[2];
  int threads_ = 1;
  EnvelopeCholesky envelope_;  ///< small graphs: the last factorisation when enveloped_
  bool enveloped_ = false;
};

}  // namespace qp::detail
