#include "geometry/envelope_cholesky.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace qp::detail {
namespace {

// a . b over n entries, four partial sums (the rows are short; this keeps the adds from
// waiting on one another).
inline double dot(const double* a, const double* b, int n) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  int t = 0;
  for (; t + 4 <= n; t += 4) {
    s0 += a[t] * b[t];
    s1 += a[t + 1] * b[t + 1];
    s2 += a[t + 2] * b[t + 2];
    s3 += a[t + 3] * b[t + 3];
  }
  for (; t < n; ++t) s0 += a[t] * b[t];
  return (s0 + s1) + (s2 + s3);
}

}  // namespace

long long EnvelopeCholesky::order(const LaplacianGraph& g) {
  const int n = g.size();
  const int* start = g.start.data();
  const int* adj = g.adj.data();
  auto degree = [&](int v) { return start[v + 1] - start[v]; };
  // Roots by increasing degree (a counting sort): each component starts from one of its
  // vertices of least degree, on a patch Laplacian an interior vertex next to a patch corner,
  // which is peripheral.
  int max_degree = 0;
  for (int u = 0; u < n; ++u) max_degree = std::max(max_degree, degree(u));
  by_degree_.assign(max_degree + 2, 0);
  for (int u = 0; u < n; ++u) ++by_degree_[degree(u) + 1];
  for (int d = 0; d <= max_degree; ++d) by_degree_[d + 1] += by_degree_[d];
  roots_.resize(n);
  for (int u = 0; u < n; ++u) roots_[by_degree_[degree(u)]++] = u;

  // Cuthill-McKee into inverse_ (each component in turn), then reversed.
  order_.assign(n, -1);  // -1: not placed yet
  inverse_.resize(n);
  int placed = 0;
  for (int root : roots_) {
    if (order_[root] >= 0) continue;
    int head = placed;
    inverse_[placed++] = root;
    order_[root] = 0;
    while (head < placed) {
      const int u = inverse_[head++];
      const int from = placed;
      for (int k = start[u]; k < start[u + 1]; ++k) {
        const int w = adj[k];
        if (order_[w] >= 0) continue;
        order_[w] = 0;
        inverse_[placed++] = w;
      }
      // Neighbours by increasing degree (a handful: insertion sort, stable).
      for (int i = from + 1; i < placed; ++i) {
        const int v = inverse_[i];
        int j = i;
        for (; j > from && degree(inverse_[j - 1]) > degree(v); --j) inverse_[j] = inverse_[j - 1];
        inverse_[j] = v;
      }
    }
  }
  std::reverse(inverse_.begin(), inverse_.end());
  for (int i = 0; i < n; ++i) order_[inverse_[i]] = i;

  first_.resize(n);
  row_.resize(n + 1);
  long long work = 0;
  row_[0] = 0;
  for (int i = 0; i < n; ++i) {
    const int u = inverse_[i];
    int f = i;
    for (int k = g.start[u]; k < g.start[u + 1]; ++k) f = std::min(f, order_[g.adj[k]]);
    first_[i] = f;
    row_[i + 1] = row_[i] + (i - f);
    work += static_cast<long long>(i - f) * (i - f + 1) / 2;
  }
  return work;
}

// Row by row (Cholesky-Banachiewicz): L(i, j) = (A(i, j) - L(i, :) . L(j, :)) / L(j, j) over
// the columns both envelopes hold; the envelope of L is that of A.
void EnvelopeCholesky::factorize(const LaplacianGraph& g) {
  const int n = size();
  l_.assign(static_cast<size_t>(row_[n]), 0.0);
  inv_diag_.resize(n);
  for (int i = 0; i < n; ++i) {
    const int u = inverse_[i];
    const int fi = first_[i];
    double* li = l_.data() + row_[i];  // li[j - fi] = L(i, j)
    for (int k = g.start[u]; k < g.start[u + 1]; ++k) {
      const int j = order_[g.adj[k]];
      if (j < i) li[j - fi] = g.weight.empty() ? -1.0 : g.weight[k];
    }
    for (int j = fi; j < i; ++j) {
      const int from = std::max(fi, first_[j]);
      const double* lj = l_.data() + row_[j];
      const double s = li[j - fi] - dot(li + (from - fi), lj + (from - first_[j]), j - from);
      li[j - fi] = s * inv_diag_[j];
    }
    const double d = g.diagonal[u] - dot(li, li, i - fi);
    if (!(d > 0.0))
      throw std::runtime_error("Laplacian factorisation failed (not positive definite)");
    inv_diag_[i] = 1.0 / std::sqrt(d);
  }
}

// K right-hand sides at once, interleaved in x (row i's K values together), so that each pass
// over a row of the factor serves all of them.
template <int K>
void EnvelopeCholesky::sweeps(double* x) const {
  const int n = size();
  // L y = b, then L^T x = y (row i of L is column i of L^T).
  for (int i = 0; i < n; ++i) {
    const int fi = first_[i];
    const double* li = l_.data() + row_[i];
    double s[K];
    for (int d = 0; d < K; ++d) s[d] = x[i * K + d];
    for (int j = fi; j < i; ++j) {
      const double l = li[j - fi];
      for (int d = 0; d < K; ++d) s[d] -= l * x[j * K + d];
    }
    for (int d = 0; d < K; ++d) x[i * K + d] = s[d] * inv_diag_[i];
  }
  for (int i = n - 1; i >= 0; --i) {
    const int fi = first_[i];
    const double* li = l_.data() + row_[i];
    double xi[K];
    for (int d = 0; d < K; ++d) xi[d] = x[i * K + d] *= inv_diag_[i];
    for (int j = fi; j < i; ++j) {
      const double l = li[j - fi];
      for (int d = 0; d < K; ++d) x[j * K + d] -= l * xi[d];
    }
  }
}

void EnvelopeCholesky::solve(double* b, int k) {
  const int n = size();
  for (int d0 = 0; d0 < k; d0 += 3) {
    const int take = std::min(3, k - d0);
    x_.resize(static_cast<size_t>(n) * take);
    for (int d = 0; d < take; ++d) {
      const double* col = b + static_cast<size_t>(d0 + d) * n;
      for (int u = 0; u < n; ++u) x_[order_[u] * take + d] = col[u];
    }
    if (take == 3) {
      sweeps<3>(x_.data());
    } else if (take == 2) {
      sweeps<2>(x_.data());
    } else {
      sweeps<1>(x_.data());
    }
    for (int d = 0; d < take; ++d) {
      double* col = b + static_cast<size_t>(d0 + d) * n;
      for (int u = 0; u < n; ++u) col[u] = x_[order_[u] * take + d];
    }
  }
}

}  // namespace qp::detail
