#include "geometry/frontal_cholesky.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <thread>

namespace qp::detail {
namespace {

// Parts at most this big are not dissected further: one dense front eliminates them.
constexpr int kLeafSize = 24;

using Matrix = Eigen::MatrixXd;

[[noreturn]] void not_positive_definite() {
  throw std::runtime_error("Laplacian factorisation failed (not positive definite)");
}

// Fronts up to this order are factorised by the plain loops below: they are common (the
// leaves and low separators) and too small for blocked kernels to pay for their set-up.
constexpr int kSmallFront = 48;

// Right-looking partial Cholesky of a front whose first s columns (f = s + nb rows, leading
// dimension f) are in `lcols` and whose trailing nb x nb block is in `upd` (leading dimension
// nb); lower triangles only. Columns are eliminated in pairs (one rank-2 update of the
// trailing block per pair), skipping the zeros a freshly assembled front is full of.
void partial_factor_small(double* lcols, double* upd, int s, int nb) {
  const int f = s + nb;
  // Column j of the front, indexed by front row minus shift(j).
  auto column = [&](int j) {
    return j < s ? lcols + static_cast<size_t>(j) * f : upd + static_cast<size_t>(j - s) * nb;
  };
  auto shift = [&](int j) { return j < s ? 0 : s; };
  auto pivot = [&](double* lc, int c) {
    if (!(lc[c] > 0.0)) not_positive_definite();
    const double d = std::sqrt(lc[c]);
    lc[c] = d;
    const double inv = 1.0 / d;
    for (int r = c + 1; r < f; ++r) lc[r] *= inv;
  };
  int c = 0;
  for (; c + 1 < s; c += 2) {
    double* l0 = lcols + static_cast<size_t>(c) * f;
    double* l1 = l0 + f;
    pivot(l0, c);
    if (const double a = l0[c + 1]; a != 0.0) {
      for (int r = c + 1; r < f; ++r) l1[r] -= l0[r] * a;
    }
    pivot(l1, c + 1);
    for (int j = c + 2; j < f; ++j) {
      const double a0 = l0[j], a1 = l1[j];
      if (a0 == 0.0 && a1 == 0.0) continue;
      double* dst = column(j);
      const int sh = shift(j);
      for (int i = j; i < f; ++i) dst[i - sh] -= l0[i] * a0 + l1[i] * a1;
    }
  }
  if (c < s) {
    double* l0 = lcols + static_cast<size_t>(c) * f;
    pivot(l0, c);
    for (int j = c + 1; j < f; ++j) {
      const double a0 = l0[j];
      if (a0 == 0.0) continue;
      double* dst = column(j);
      const int sh = shift(j);
      for (int i = j; i < f; ++i) dst[i - sh] -= l0[i] * a0;
    }
  }
}

// Graphs up to this many unknowns whose envelope factorisation takes at most this many
// multiply-adds go to EnvelopeCholesky.
constexpr int kEnvelopeMaxUnknowns = 4096;
constexpr long long kEnvelopeMaxWork = 50000;

// Graphs from this many unknowns up are eliminated on two threads when allowed (below it,
// starting a thread costs more than it saves).
constexpr int kParallelUnknowns = 2048;

// Runs `first` on a new thread and `second` on this one; rethrows the first exception.
template <class F1, class F2>
void run_in_parallel(F1&& first, F2&& second) {
  std::exception_ptr error;
  std::thread other([&] {
    try {
      first();
    } catch (...) {
      error = std::current_exception();
    }
  });
  try {
    second();
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

// Nested dissection by breadth-first level structures (George's automatic nested dissection):
// a part is split by a middle level of a BFS from a pseudo-peripheral vertex; the two halves
// are numbered first and the separator last, so every subtree of the dissection owns a
// contiguous range of the new numbering and touches only its ancestors' separators.
void FrontalCholesky::order(const LaplacianGraph& g) {
  const int n = g.size();
  part_.assign(n, 0);
  level_.resize(n);
  order_.assign(n, -1);
  members_.resize(n);
  for (int u = 0; u < n; ++u) members_[u] = u;
  spare_.resize(n);
  queue_.resize(n);
  nodes_.clear();
  next_ = 0;
  next_part_ = 0;
  if (n > 0) dissect(0, n, 0, -1);
  inverse_.resize(n);
  for (int u = 0; u < n; ++u) inverse_[order_[u]] = u;
}

// BFS from `root` within the part marked `id`; leaves the visiting order in queue_, the
// number of vertices per level in sizes_, and marks the visited vertices with -id.
void FrontalCholesky::bfs(int root, int id) {
  int* queue = queue_.data();  // sized to the whole graph by order()
  int tail = 0;
  queue[tail++] = root;
  sizes_.assign(1, 1);
  part_[root] = -id;
  level_[root] = 0;
  const int* start = g_->start.data();
  const int* adj = g_->adj.data();
  for (int h = 0; h < tail; ++h) {
    const int u = queue[h];
    const int next_level = level_[u] + 1;
    int found = 0;
    for (int k = start[u]; k < start[u + 1]; ++k) {
      const int w = adj[k];
      if (part_[w] != id) continue;  // outside the part, or visited
      part_[w] = -id;
      level_[w] = next_level;
      queue[tail++] = w;
      ++found;
    }
    if (found > 0) {
      if (next_level >= static_cast<int>(sizes_.size())) sizes_.push_back(0);
      sizes_[next_level] += found;
    }
  }
  reached_ = tail;
}

int FrontalCholesky::add_node(int begin, int end, int c0, int c1) {
  Node node;
  node.begin = begin;
  node.end = end;
  node.child[0] = c0;
  node.child[1] = c1;
  nodes_.push_back(node);
  return static_cast<int>(nodes_.size()) - 1;
}

// Numbers the part members_[lo, hi) and returns its tree node; the range is rearranged in
// place into its sub-parts. `hint` >= 0 is a vertex of the part already known to be
// peripheral (an end of the parent's separator front), used as the BFS root.
int FrontalCholesky::dissect(int lo, int hi, int depth, int hint) {
  auto leaf = [&] {
    const int begin = next_;
    for (int i = lo; i < hi; ++i) order_[members_[i]] = next_++;
    return add_node(begin, next_, -1, -1);
  };
  if (hi - lo <= kLeafSize || depth > 60) return leaf();
  // Members of the part carry its id; a BFS marks those it visits with -id.
  const int id = ++next_part_;
  for (int i = lo; i < hi; ++i) part_[members_[i]] = id;
  if (hint >= 0) {
    bfs(hint, id);
  } else {
    // Pseudo-peripheral root: the last vertex a BFS from anywhere reaches.
    bfs(members_[lo], id);
    const int far = queue_[reached_ - 1];
    for (int i = 0; i < reached_; ++i) part_[queue_[i]] = id;
    bfs(far, id);
  }
  const int reached = reached_;
  if (lo + reached < hi) {
    // Several components: the reached one first, then the rest, each dissected on its own
    // under a node with no unknowns.
    int w = lo + reached;
    for (int i = lo; i < hi; ++i) {
      if (part_[members_[i]] == id) spare_[w++] = members_[i];
    }
    std::copy(queue_.begin(), queue_.begin() + reached, members_.begin() + lo);
    std::copy(spare_.begin() + lo + reached, spare_.begin() + hi, members_.begin() + lo + reached);
    const int a = dissect(lo, lo + reached, depth + 1, -1);
    const int b = dissect(lo + reached, hi, depth + 1, -1);
    return add_node(next_, next_, a, b);
  }
  // The separator: the smallest level among those where the running count lies between 35%
  // and 65% (balanced halves, short cut).
  int cut = -1;
  const long long total = reached;
  long long acc = 0;
  for (int l = 0; l < static_cast<int>(sizes_.size()); ++l) {
    const long long before = acc;
    acc += sizes_[l];
    const bool balanced = 100 * before <= 65 * total && 100 * acc >= 35 * total;
    if (balanced && (cut < 0 || sizes_[l] < sizes_[cut])) cut = l;
  }
  if (cut <= 0 || cut + 1 >= static_cast<int>(sizes_.size())) {
    std::copy(queue_.begin(), queue_.begin() + reached, members_.begin() + lo);  // BFS order
    return leaf();
  }
  // BFS order is level order: levels below the cut, the cut, then above. Rearranged as low
  // half, high half, separator. Roots for the halves: the last vertex the BFS reached on
  // either side next to the separator, an end of the front (saves a pseudo-peripheral search
  // per part).
  int n_low = 0;
  for (int l = 0; l < cut; ++l) n_low += sizes_[l];
  const int n_sep = sizes_[cut];
  const int n_high = reached - n_low - n_sep;
  const int low_hint = queue_[n_low - 1];
  const int high_hint = queue_[n_low + n_sep + sizes_[cut + 1] - 1];
  std::copy(queue_.begin(), queue_.begin() + n_low, members_.begin() + lo);
  std::copy(queue_.begin() + n_low + n_sep, queue_.begin() + reached,
            members_.begin() + lo + n_low);
  std::copy(queue_.begin() + n_low, queue_.begin() + n_low + n_sep,
            members_.begin() + lo + n_low + n_high);
  const int a = dissect(lo, lo + n_low, depth + 1, low_hint);
  const int b = dissect(lo + n_low, lo + n_low + n_high, depth + 1, high_hint);
  const int begin = next_;
  for (int i = lo + n_low + n_high; i < hi; ++i) order_[members_[i]] = next_++;
  return add_node(begin, next_, a, b);
}

// Small graphs: the envelope factorisation when its work stays below a bound (measured on grids
// and patch Laplacians, it is then faster than the fronts, ordering included).
bool FrontalCholesky::use_envelope(const LaplacianGraph& g) {
  enveloped_ = g.size() <= kEnvelopeMaxUnknowns && envelope_.order(g) <= kEnvelopeMaxWork;
  return enveloped_;
}

void FrontalCholesky::factorize(const LaplacianGraph& g) {
  if (use_envelope(g)) return envelope_.factorize(g);
  factorize_impl(g, nullptr, 0);
}

void FrontalCholesky::factorize_and_solve(const LaplacianGraph& g, double* b, int k) {
  if (use_envelope(g)) {
    envelope_.factorize(g);
    envelope_.solve(b, k);
    return;
  }
  factorize_impl(g, b, k);
  backward(k);
  unpermute(b, k);
}

void FrontalCholesky::permute(const double* b, int k) {
  const int m = size();
  rhs_.resize(static_cast<size_t>(m) * k);
  for (int d = 0; d < k; ++d) {
    const size_t col = static_cast<size_t>(d) * m;
    for (int u = 0; u < m; ++u) rhs_[col + order_[u]] = b[col + u];
  }
}

void FrontalCholesky::unpermute(double* b, int k) const {
  const int m = size();
  for (int d = 0; d < k; ++d) {
    const size_t col = static_cast<size_t>(d) * m;
    for (int u = 0; u < m; ++u) b[col + u] = rhs_[col + order_[u]];
  }
}

// `b` non-null: also runs the forward sweep on those right-hand sides (permuted into rhs_ once
// the numbering is known), node by node right after each node's factorisation, while its
// block is still in cache.
void FrontalCholesky::factorize_impl(const LaplacianGraph& g, const double* b, int k) {
  g_ = &g;
  order(g);
  const int m = g.size();
  const int num_nodes = static_cast<int>(nodes_.size());
  if (b != nullptr) permute(b, k);

  // Boundaries: the later unknowns a node's front couples, from its own rows and its
  // children's boundaries; and the factor storage, (s + |B|) x s per node.
  bound_.clear();
  std::vector<int>& mark = lanes_[0].local;
  mark.assign(m, -1);
  long long factor_size = 0;
  for (int t = 0; t < num_nodes; ++t) {
    Node& nd = nodes_[t];
    nd.bound_begin = static_cast<int>(bound_.size());
    auto add = [&](int j) {
      if (j >= nd.end && mark[j] != t) {
        mark[j] = t;
        bound_.push_back(j);
      }
    };
    for (int c : nd.child) {
      if (c < 0) continue;
      for (int r = nodes_[c].bound_begin; r < nodes_[c].bound_end; ++r) add(bound_[r]);
    }
    for (int i = nd.begin; i < nd.end; ++i) {
      const int u = inverse_[i];
      for (int k = g.start[u]; k < g.start[u + 1]; ++k) add(order_[g.adj[k]]);
    }
    nd.bound_end = static_cast<int>(bound_.size());
    std::sort(bound_.begin() + nd.bound_begin, bound_.end());
    nd.factor = factor_size;
    const long long s = nd.end - nd.begin;
    factor_size += (s + nd.bound_end - nd.bound_begin) * s;
  }
  factor_.resize(static_cast<size_t>(factor_size));
  // Fronts in postorder. The two subtrees under the root are independent: on a large graph
  // each is eliminated on its own thread (lane), then the root on this one. Elimination
  // reads and writes only a node's own factor block and its lane, so the factor is the same
  // either way.
  const int root = num_nodes - 1;
  const int a = nodes_[root].child[0], c = nodes_[root].child[1];
  const bool split = threads_ > 1 && m >= kParallelUnknowns && a >= 0 && c >= 0;
  // Split, the forward sweep runs after the factorisation, in the serial order: summing the
  // two subtrees' contributions to the root's rows in another order would change the last
  // bits, and the answer must not depend on the thread count.
  Lane& lane0 = lanes_[0];
  lane0.reset(m, b != nullptr && !split ? rhs_.data() : nullptr);
  if (!split) {
    for (int t = 0; t < num_nodes; ++t) eliminate(t, lane0, k);
    return;
  }
  Lane& lane1 = lanes_[1];
  lane1.reset(m, nullptr);
  run_in_parallel(
      [&] {
        for (int t = 0; t <= a; ++t) eliminate(t, lane0, k);
      },
      [&] {
        for (int t = a + 1; t <= c; ++t) eliminate(t, lane1, k);
      });
  // The second child's update joins the first's on lane 0's stack, as in the serial order.
  const size_t nb = lane1.stack_size - static_cast<size_t>(lane1.stack_top.back());
  lane0.stack_top.push_back(static_cast<long long>(lane0.stack_size));
  lane0.reserve(lane0.stack_size + nb);
  std::copy(lane1.stack.begin() + lane1.stack_top.back(),
            lane1.stack.begin() + static_cast<long long>(lane1.stack_size),
            lane0.stack.begin() + static_cast<long long>(lane0.stack_size));
  lane0.stack_size += nb;
  eliminate(root, lane0, k);
  if (b != nullptr) {
    for (const Node& nd : nodes_) sweep_node(nd, true, k, rhs_.data(), lane0.scratch);
  }
}

void FrontalCholesky::Lane::reset(int m, double* rhs) {
  local.resize(m);  // every entry is written before it is read (eliminate())
  stack_size = 0;
  stack_top.clear();
  x = rhs;
}

void FrontalCholesky::Lane::reserve(size_t size) {
  if (stack.size() < size) stack.resize(std::max(size, 2 * stack.size()));
}

// Eliminates node t: a front [F11 .; F21 F22] kept in two pieces, its first s columns
// [F11; F21] assembled and factorised where the factor is stored, F22 (which becomes the
// update matrix for the parent) in lane.update. Only lower triangles are read or written.
// The children's update matrices are the newest entries of the lane's stack; this node's
// goes on top. With lane.x set, the node's forward sweep follows.
void FrontalCholesky::eliminate(int t, Lane& lane, int k) {
  const LaplacianGraph& g = *g_;
  std::vector<int>& local = lane.local;
  std::vector<int>& map = lane.map;
  const Node& nd = nodes_[t];
  const int s = nd.end - nd.begin;
  const int nb = nd.bound_end - nd.bound_begin;
  const int f = s + nb;
  double* lcols = factor_.data() + nd.factor;
  for (int c = 0; c < s; ++c) std::fill(lcols + c * f + c, lcols + (c + 1) * f, 0.0);
  if (lane.update.size() < static_cast<size_t>(nb) * nb)
    lane.update.resize(static_cast<size_t>(nb) * nb);
  double* upd = lane.update.data();
  for (int c = 0; c < nb; ++c) std::fill(upd + c * nb + c, upd + (c + 1) * nb, 0.0);
  for (int i = 0; i < s; ++i) local[nd.begin + i] = i;
  for (int r = 0; r < nb; ++r) local[bound_[nd.bound_begin + r]] = s + r;
  // The matrix's own columns.
  for (int i = 0; i < s; ++i) {
    const int u = inverse_[nd.begin + i];
    lcols[static_cast<size_t>(i) * f + i] = g.diagonal[u];
    for (int e = g.start[u]; e < g.start[u + 1]; ++e) {
      const int j = order_[g.adj[e]];
      if (j < nd.begin) continue;  // eliminated below, arrives through an update
      const int l = local[j];
      if (l > i) lcols[static_cast<size_t>(i) * f + l] = g.weight.empty() ? -1.0 : g.weight[e];
    }
  }
  // Extend-add the children's updates. Local positions grow with the new numbering, so
  // lower triangles stay lower.
  int present[2];
  int children = 0;
  for (int c : nd.child) {
    if (c >= 0) present[children++] = c;
  }
  for (int q = 0; q < children; ++q) {
    const Node& ch = nodes_[present[q]];
    const int cb = ch.bound_end - ch.bound_begin;
    const double* u = lane.stack.data() + lane.stack_top[lane.stack_top.size() - children + q];
    map.resize(cb);
    for (int r = 0; r < cb; ++r) map[r] = local[bound_[ch.bound_begin + r]];
    for (int cc = 0; cc < cb; ++cc) {
      // Column pc of the front lives in the factor block or, past s, in lane.update (whose
      // rows start at front row s).
      const int pc = map[cc];
      double* dst =
          pc < s ? lcols + static_cast<size_t>(pc) * f : upd + static_cast<size_t>(pc - s) * nb;
      const int shift = pc < s ? 0 : s;
      const double* col = u + static_cast<size_t>(cc) * cb;
      for (int rr = cc; rr < cb; ++rr) dst[map[rr] - shift] += col[rr];
    }
  }
  if (children > 0) {
    lane.stack_size = static_cast<size_t>(lane.stack_top[lane.stack_top.size() - children]);
    lane.stack_top.resize(lane.stack_top.size() - children);
  }
  // Partial factorisation: L11 L11^T = F11, L21 = F21 L11^-T, update = F22 - L21 L21^T.
  if (s > 0 && f <= kSmallFront) {
    partial_factor_small(lcols, upd, s, nb);
  } else if (s > 0) {
    Eigen::Map<Matrix> front_cols(lcols, f, s);
    Eigen::Ref<Matrix> f11 = front_cols.topRows(s);
    Eigen::LLT<Eigen::Ref<Matrix>> llt(f11);
    if (llt.info() != Eigen::Success) not_positive_definite();
    if (nb > 0) {
      auto f21 = front_cols.bottomRows(nb);
      f11.triangularView<Eigen::Lower>().adjoint().solveInPlace<Eigen::OnTheRight>(f21);
      Eigen::Map<Matrix>(upd, nb, nb).selfadjointView<Eigen::Lower>().rankUpdate(f21, -1.0);
    }
  }
  lane.stack_top.push_back(static_cast<long long>(lane.stack_size));
  const size_t need = lane.stack_size + static_cast<size_t>(nb) * nb;
  lane.reserve(need);
  std::copy(upd, upd + static_cast<size_t>(nb) * nb, lane.stack.data() + lane.stack_size);
  lane.stack_size = need;
  if (lane.x != nullptr) sweep_node(nd, true, k, lane.x, lane.scratch);
}

void FrontalCholesky::solve(double* b, int k) {
  if (enveloped_) return envelope_.solve(b, k);
  permute(b, k);
  for (const Node& nd : nodes_) sweep_node(nd, true, k, rhs_.data(), lanes_[0].scratch);
  backward(k);
  unpermute(b, k);
}

// The backward sweep, in reverse postorder. Below the root the two subtrees only read the
// root's rows, so on a large graph they run on two threads, as in the factorisation.
void FrontalCholesky::backward(int k) {
  const int num_nodes = static_cast<int>(nodes_.size());
  if (num_nodes == 0) return;
  const int root = num_nodes - 1;
  const int a = nodes_[root].child[0], c = nodes_[root].child[1];
  double* x = rhs_.data();
  if (!(threads_ > 1 && size() >= kParallelUnknowns && a >= 0 && c >= 0)) {
    for (int t = root; t >= 0; --t) sweep_node(nodes_[t], false, k, x, lanes_[0].scratch);
    return;
  }
  sweep_node(nodes_[root], false, k, x, lanes_[0].scratch);
  run_in_parallel(
      [&] {
        for (int t = a; t >= 0; --t) sweep_node(nodes_[t], false, k, x, lanes_[0].scratch);
      },
      [&] {
        for (int t = c; t > a; --t) sweep_node(nodes_[t], false, k, x, lanes_[1].scratch);
      });
}

void FrontalCholesky::sweep_node(const Node& nd, bool forward, int k, double* x,
                                 std::vector<double>& scratch) {
  if (nd.end == nd.begin) return;
  const size_t m = order_.size();
  for (int d = 0; d < k;) {
    const int take = std::min(3, k - d);
    double* xd = x + d * m;
    if (take == 3) {
      forward ? sweep<3, true>(nd, xd, scratch) : sweep<3, false>(nd, xd, scratch);
    } else if (take == 2) {
      forward ? sweep<2, true>(nd, xd, scratch) : sweep<2, false>(nd, xd, scratch);
    } else {
      forward ? sweep<1, true>(nd, xd, scratch) : sweep<1, false>(nd, xd, scratch);
    }
    d += take;
  }
}

// Both sweeps run column by column over a node's stored block [L11; L21] (f x s) on a small
// dense copy w of the front's rows (own unknowns, then boundary), K right-hand sides
// interleaved so that each pass over the factor serves all of them: a handful of columns does
// not pay for blocked kernels. `x` holds K columns of size() values (new numbering).
// Forward: L y = b; the boundary rows receive the node's contributions. Backward: L^T x = y,
// reading the (already final) boundary rows.
template <int K, bool kForward>
void FrontalCholesky::sweep(const Node& nd, double* x, std::vector<double>& scratch) {
  const size_t m = order_.size();
  const int s = nd.end - nd.begin;
  const int f = s + nd.bound_end - nd.bound_begin;
  const int* bound = bound_.data() + nd.bound_begin;
  const double* l = factor_.data() + nd.factor;
  scratch.resize(static_cast<size_t>(f) * K);
  double* w = scratch.data();
  for (int r = 0; r < s; ++r) {
    for (int d = 0; d < K; ++d) w[r * K + d] = x[d * m + nd.begin + r];
  }
  if constexpr (kForward) {
    std::fill(w + s * K, w + f * K, 0.0);
    for (int c = 0; c < s; ++c) {
      const double* lc = l + static_cast<size_t>(c) * f;
      double v[K];
      for (int d = 0; d < K; ++d) v[d] = w[c * K + d] /= lc[c];
      for (int r = c + 1; r < f; ++r) {
        const double lr = lc[r];
        for (int d = 0; d < K; ++d) w[r * K + d] -= lr * v[d];
      }
    }
  } else {
    for (int r = s; r < f; ++r) {
      for (int d = 0; d < K; ++d) w[r * K + d] = x[d * m + bound[r - s]];
    }
    for (int c = s - 1; c >= 0; --c) {
      const double* lc = l + static_cast<size_t>(c) * f;
      double t[K];
      for (int d = 0; d < K; ++d) t[d] = w[c * K + d];
      for (int r = c + 1; r < f; ++r) {
        const double lr = lc[r];
        for (int d = 0; d < K; ++d) t[d] -= lr * w[r * K + d];
      }
      for (int d = 0; d < K; ++d) w[c * K + d] = t[d] / lc[c];
    }
  }
  for (int r = 0; r < s; ++r) {
    for (int d = 0; d < K; ++d) x[d * m + nd.begin + r] = w[r * K + d];
  }
  if constexpr (kForward) {
    for (int r = s; r < f; ++r) {
      for (int d = 0; d < K; ++d) x[d * m + bound[r - s]] += w[r * K + d];
    }
  }
}

}  // namespace qp::detail
