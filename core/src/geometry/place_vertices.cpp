// Positions stage. The graph of the uniform Laplacian of the interior vertices is read straight
// from the quad arrays (each interior edge appears once per direction as a face halfedge) and
// handed to a LaplacianSolver (laplacian_solver.h: the multifrontal Cholesky by default), then
// solved for every coordinate that is not zero on the whole boundary. The smooth geometry lays
// the boundary out in a plane, starts from that Laplacian, untangles and smooths the planar
// layout (untangle.h) and carries it back to the boundary's 3D shape.
#include "qp/core/geometry/place_vertices.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <numbers>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>

#include "geometry/frontal_cholesky.h"
#include "geometry/laplacian_solver.h"
#include "geometry/untangle.h"

namespace qp {
namespace {

constexpr double kPi = std::numbers::pi;

Vec3 lerp(const Vec3& a, const Vec3& b, double s) {
  return {a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])};
}

std::vector<Vec3> regular_polygon(int n) {
  std::vector<Vec3> c(n);
  for (int i = 0; i < n; ++i) {
    const double theta = 2.0 * kPi * i / n - kPi / 2 - kPi / n;
    c[i] = {std::cos(theta), std::sin(theta), 0.0};
  }
  return c;
}

std::vector<Vec3> straight_sides(const std::vector<int>& sides, const std::vector<Vec3>& corners) {
  const int n = static_cast<int>(sides.size());
  std::vector<Vec3> out;
  size_t total = 0;
  for (int l : sides) total += static_cast<size_t>(std::max(l, 0));
  out.reserve(total);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < sides[i]; ++j)
      out.push_back(lerp(corners[i], corners[(i + 1) % n], double(j) / sides[i]));
  }
  return out;
}

std::vector<Vec3> lens(const std::vector<int>& sides) {
  std::vector<Vec3> out;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < sides[i]; ++j) {
      const double theta = (2.0 * j / sides[i] - 1.0) * kPi / 3.0;
      if (i == 0) {
        out.push_back({std::sin(theta), 0.5 - std::cos(theta), 0.0});
      } else {
        out.push_back({-std::sin(theta), std::cos(theta) - 0.5, 0.0});
      }
    }
  }
  return out;
}

// Root of a continuous f on [lo, hi] with f(lo) < 0 < f(hi) (Illinois variant of regula falsi:
// superlinear, and never leaves the bracket).
template <class F>
double bracketed_root(F f, double lo, double hi, double f_lo, double f_hi) {
  int side = 0;
  for (int it = 0; it < 100 && hi - lo > 1e-15 * hi; ++it) {
    const double x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    const double fx = f(x);
    if (fx == 0.0) return x;
    if (fx < 0.0) {
      lo = x;
      f_lo = fx;
      if (side == -1) f_hi *= 0.5;
      side = -1;
    } else {
      hi = x;
      f_hi = fx;
      if (side == 1) f_lo *= 0.5;
      side = 1;
    }
  }
  return 0.5 * (lo + hi);
}

// Corners of the convex polygon inscribed in the unit circle whose sides are proportional to
// `len`, counter-clockwise, side 0 horizontal at the bottom; nullopt when none exists (the
// longest side not shorter than the others together) or a corner would be sharper than about
// 17 degrees or flatter than about 163 degrees (sine below 0.3: a quad alone at that corner
// would be poor whatever the interior does).
//
// Construction: with x = 1 / (2 R) (R the circumradius in units of len), side i subtends the
// central angle 2 asin(len_i x). If the centre is inside (or on the longest side), the angles
// sum to 2 pi: solve sum asin(len_i x) = pi for x in (0, 1 / len_max]. It is inside exactly
// when that sum is still >= pi at x = 1 / len_max (the longest side a diameter). Otherwise the
// longest side subtends 2 pi - 2 asin(len_max x) (more than pi) and the others together its
// complement: solve sum_{others} asin(len_i x) = asin(len_max x); the difference over x tends
// to (sum of others - len_max) > 0 at x = 0 and is negative at 1 / len_max, so the root lies
// strictly between. The first root is found by safeguarded Newton steps on the longest side's
// half angle, the second by regula falsi; both stay in their bracket.
std::optional<std::vector<Vec3>> cyclic_polygon(const std::vector<double>& len) {
  const int n = static_cast<int>(len.size());
  if (n < 3) return std::nullopt;
  const int longest = static_cast<int>(std::max_element(len.begin(), len.end()) - len.begin());
  const double lmax = len[longest];
  const double others = std::accumulate(len.begin(), len.end(), 0.0) - lmax;
  if (!(lmax < others) || !(lmax > 0)) return std::nullopt;
  const double x_max = 1.0 / lmax;
  auto half_sum = [&](double x, int skip) {
    double s = 0;
    for (int i = 0; i < n; ++i) {
      if (i != skip) s += std::asin(std::min(1.0, len[i] * x));
    }
    return s;
  };
  std::vector<double> angle(n);
  const double at_diameter = half_sum(x_max, -1) - kPi;
  if (at_diameter >= 0) {
    // Unknown: the longest side's half angle theta in (0, pi / 2] (x = sin(theta) / len_max),
    // which keeps the derivative of sum asin(len_i x) - pi finite where that side is nearly a
    // diameter. Safeguarded Newton steps (a step leaving the bracket is a bisection), started
    // at the regular polygon's value for the mean side.
    double lo = 0.0, hi = kPi / 2;
    double theta = std::asin(std::min(1.0, lmax * n * std::sin(kPi / n) / (others + lmax)));
    for (int it = 0; it < 100; ++it) {
      const double s = std::sin(theta), c = std::cos(theta);
      double f = -kPi, df = 0.0;
      for (int i = 0; i < n; ++i) {
        const double r = len[i] / lmax, t = std::min(1.0, r * s), d = 1.0 - t * t;
        angle[i] = 2 * std::asin(t);
        f += 0.5 * angle[i];
        df += d > 0 ? r * c / std::sqrt(d) : 1.0;
      }
      if (std::abs(f) <= 1e-15) break;  // angle[] belongs to this theta
      (f < 0 ? lo : hi) = theta;
      double next = theta - f / df;
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      theta = next;
      if (!(hi - lo > 1e-15) || it == 99) {
        for (int i = 0; i < n; ++i)
          angle[i] = 2 * std::asin(std::min(1.0, len[i] / lmax * std::sin(theta)));
        break;
      }
    }
  } else {
    auto g = [&](double t) { return (half_sum(t, longest) - std::asin(lmax * t)) / t; };
    const double x =
        bracketed_root([&](double t) { return -g(t); }, 0.0, x_max, -(others - lmax), -g(x_max));
    for (int i = 0; i < n; ++i) angle[i] = 2 * std::asin(std::min(1.0, len[i] * x));
    angle[longest] = 2 * kPi - angle[longest];
  }
  // Interior angle at corner i + 1 (between sides i and i + 1): half the arc it does not see.
  for (int i = 0; i < n; ++i) {
    const double interior = kPi - 0.5 * (angle[i] + angle[(i + 1) % n]);
    if (!(std::sin(interior) >= 0.3)) return std::nullopt;
  }
  std::vector<Vec3> c(n);
  double a = -kPi / 2 - angle[0] / 2;
  for (int i = 0; i < n; ++i) {
    c[i] = {std::cos(a), std::sin(a), 0.0};
    a += angle[i];
  }
  return c;
}

// The default boundary of the smooth geometry: straight sides between the corners of the
// cyclic polygon with sides proportional to the counts (every edge the same length), else as
// the paper.
std::vector<Vec3> smooth_default_boundary(const std::vector<int>& sides) {
  const int n = static_cast<int>(sides.size());
  if (n == 2) return lens(sides);
  if (auto corners = cyclic_polygon(std::vector<double>(sides.begin(), sides.end())))
    return straight_sides(sides, *corners);
  return straight_sides(sides, regular_polygon(n));
}

// ---- Solvers -------------------------------------------------------------------------------

class FrontalBackend final : public detail::LaplacianSolver {
 public:
  void factorize_and_solve(const detail::LaplacianGraph& g, double* b, int k) override {
    chol_.factorize_and_solve(g, b, k);
  }
  void solve(double* b, int k) override { chol_.solve(b, k); }
  void set_threads(int threads) override { chol_.set_threads(threads); }
  int size() const override { return chol_.size(); }

 private:
  detail::FrontalCholesky chol_;
};

class EigenBackend final : public detail::LaplacianSolver {
 public:
  void factorize_and_solve(const detail::LaplacianGraph& g, double* b, int k) override {
    const int m = g.size();
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(m + g.adj.size() / 2);
    for (int u = 0; u < m; ++u) {
      trip.emplace_back(u, u, g.diagonal[u]);
      for (int t = g.start[u]; t < g.start[u + 1]; ++t) {
        if (g.adj[t] > u) trip.emplace_back(g.adj[t], u, g.weight.empty() ? -1.0 : g.weight[t]);
      }
    }
    Eigen::SparseMatrix<double> a(m, m);
    a.setFromTriplets(trip.begin(), trip.end());
    llt_.compute(a);
    if (llt_.info() != Eigen::Success)
      throw std::runtime_error("Laplacian factorisation failed (not positive definite)");
    size_ = m;
    solve(b, k);
  }
  void solve(double* b, int k) override {
    for (int d = 0; d < k; ++d) {
      Eigen::Map<Eigen::VectorXd> col(b + static_cast<size_t>(d) * size_, size_);
      col = llt_.solve(Eigen::VectorXd(col));
    }
  }
  void set_threads(int) override {}
  int size() const override { return size_; }

 private:
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> llt_;
  int size_ = 0;
};

// Buffers of one solve. Freshly allocated pages cost about as much as the factorisation on
// this kind of VM, so a few workspaces are kept in a process-wide pool and reused by whichever
// thread solves next; the pool is bounded (the server runs many HTTP threads but computes on
// a few at once), and a workspace that served a huge patch is dropped, not kept.
struct Workspace {
  std::vector<int> unknown, fill;
  detail::LaplacianGraph graph;
  std::vector<double> rhs;
  FrontalBackend solver;
};

class WorkspacePool {
 public:
  static constexpr size_t kMaxKept = 4;
  static constexpr int kKeepUnknowns = 16384;  // a 128 x 128 grid: a few MB of factor

  std::unique_ptr<Workspace> acquire() {
    {
      std::lock_guard lock(mu_);
      if (!free_.empty()) {
        auto ws = std::move(free_.back());
        free_.pop_back();
        return ws;
      }
    }
    return std::make_unique<Workspace>();
  }
  void release(std::unique_ptr<Workspace> ws) {
    if (ws->solver.size() > kKeepUnknowns) return;
    std::lock_guard lock(mu_);
    if (free_.size() < kMaxKept) free_.push_back(std::move(ws));
  }

 private:
  std::mutex mu_;
  std::vector<std::unique_ptr<Workspace>> free_;
};

// A workspace for the duration of one call, back to the pool on every exit path.
class Lease {
 public:
  Lease() : ws_(pool().acquire()) {}
  ~Lease() { pool().release(std::move(ws_)); }
  Lease(const Lease&) = delete;
  Lease& operator=(const Lease&) = delete;
  Workspace& operator*() { return *ws_; }

 private:
  static WorkspacePool& pool() {
    static WorkspacePool p;
    return p;
  }
  std::unique_ptr<Workspace> ws_;
};

// ---- Plane layout of the boundary ----------------------------------------------------------

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross3(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

// Coordinates (u, v) in a plane and h along its normal: p = origin + u e1 + v e2 + h n.
struct Frame {
  Vec3 origin{0, 0, 0}, e1{1, 0, 0}, e2{0, 1, 0}, n{0, 0, 1};
  bool valid = false;  ///< false when the loop encloses no area in any direction
};

// The best-fit plane of a closed loop: its Newell normal (the direction along which the loop
// encloses the most area, counter-clockwise), through the centroid. A loop in a plane z =
// const keeps x and y exactly (origin 0, e1 = x, e2 = +-y).
Frame plane_frame(const std::vector<Vec3>& loop) {
  Frame f;
  const int nb = static_cast<int>(loop.size());
  Vec3 nw{0, 0, 0};
  for (int i = 0; i < nb; ++i) {
    const Vec3& a = loop[i];
    const Vec3& b = loop[(i + 1) % nb];
    nw[0] += (a[1] - b[1]) * (a[2] + b[2]);
    nw[1] += (a[2] - b[2]) * (a[0] + b[0]);
    nw[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  const double l = norm(nw);
  double extent2 = 0;
  for (const Vec3& p : loop) extent2 = std::max(extent2, dot(sub(p, loop[0]), sub(p, loop[0])));
  if (!(l > 1e-12 * extent2)) return f;
  f.valid = true;
  if (nw[0] == 0.0 && nw[1] == 0.0) {
    const double s = nw[2] > 0 ? 1.0 : -1.0;
    f.n = {0, 0, s};
    f.e2 = {0, s, 0};
    return f;
  }
  f.n = {nw[0] / l, nw[1] / l, nw[2] / l};
  int axis = 0;
  for (int d = 1; d < 3; ++d) {
    if (std::abs(f.n[d]) < std::abs(f.n[axis])) axis = d;
  }
  Vec3 ref{0, 0, 0};
  ref[axis] = 1;
  const double c = dot(ref, f.n);
  Vec3 e1{ref[0] - c * f.n[0], ref[1] - c * f.n[1], ref[2] - c * f.n[2]};
  const double le = norm(e1);
  f.e1 = {e1[0] / le, e1[1] / le, e1[2] / le};
  f.e2 = cross3(f.n, f.e1);
  Vec3 o{0, 0, 0};
  for (const Vec3& p : loop) {
    for (int d = 0; d < 3; ++d) o[d] += p[d];
  }
  for (int d = 0; d < 3; ++d) o[d] /= nb;
  f.origin = o;
  return f;
}

double orient(const Vec3& a, const Vec3& b, const Vec3& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

bool on_segment(const Vec3& a, const Vec3& b, const Vec3& p) {
  return std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) &&
         std::min(a[1], b[1]) <= p[1] && p[1] <= std::max(a[1], b[1]);
}

// Closed segments ab and cd share a point.
bool segments_meet(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a),
               o4 = orient(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
    return true;
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

// Whether the closed polygon (x, y of `p`) is simple: no repeated consecutive point, no edge
// folding back onto its predecessor, no two other edges meeting. Edges are swept in order of
// their smallest x so that only overlapping x ranges are compared.
bool is_simple(const std::vector<Vec3>& p) {
  const int n = static_cast<int>(p.size());
  if (n < 3) return false;
  // Fast path: no right turn (beyond rounding along a straight side) and no reversal, and the
  // edge direction passes from the lower to the upper half-plane exactly once (it turns round
  // once): a convex polygon, hence simple.
  {
    bool convex = true;
    int turns = 0;
    auto upper = [](double dx, double dy) { return dy > 0 || (dy == 0 && dx > 0); };
    for (int i = 0; i < n && convex; ++i) {
      const Vec3& a = p[i];
      const Vec3& b = p[(i + 1) % n];
      const Vec3& c = p[(i + 2) % n];
      const double ux = b[0] - a[0], uy = b[1] - a[1], wx = c[0] - b[0], wy = c[1] - b[1];
      const double turn = ux * wy - uy * wx;
      const double dot_uw = ux * wx + uy * wy;
      const double scale = (ux * ux + uy * uy) * (wx * wx + wy * wy);
      if (turn * std::abs(turn) < -1e-24 * scale || (ux == 0 && uy == 0) ||
          (std::abs(turn) * std::abs(turn) <= 1e-24 * scale && dot_uw < 0))
        convex = false;
      if (!upper(ux, uy) && upper(wx, wy)) ++turns;
    }
    if (convex && turns == 1) return true;
  }
  std::vector<int> order(n);
  std::vector<double> lo(n), hi(n);
  for (int i = 0; i < n; ++i) {
    const Vec3& a = p[i];
    const Vec3& b = p[(i + 1) % n];
    if (a[0] == b[0] && a[1] == b[1]) return false;
    const Vec3& c = p[(i + 2) % n];
    // The next edge turning straight back along this one.
    if (orient(a, b, c) == 0 && (c[0] - b[0]) * (b[0] - a[0]) + (c[1] - b[1]) * (b[1] - a[1]) < 0)
      return false;
    lo[i] = std::min(a[0], b[0]);
    hi[i] = std::max(a[0], b[0]);
    order[i] = i;
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) { return lo[a] < lo[b]; });
  for (int s = 0; s < n; ++s) {
    const int i = order[s];
    for (int t = s + 1; t < n && lo[order[t]] <= hi[i]; ++t) {
      const int j = order[t];
      if (j == (i + 1) % n || i == (j + 1) % n) continue;  // neighbours share a corner
      if (segments_meet(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) return false;
    }
  }
  return true;
}

// A convex layout of a loop whose projection is not simple: corners on the cyclic polygon
// whose sides are proportional to the sides' 3D lengths (the regular N-gon when there is none),
// each side's vertices spaced along it by 3D arc length.
std::vector<Vec3> convex_layout(const std::vector<Vec3>& loop,
                                const std::vector<std::array<int, 2>>& side_ranges) {
  const int n = static_cast<int>(side_ranges.size());
  const int nb = static_cast<int>(loop.size());
  std::vector<double> arc(nb + 1, 0.0);
  for (int i = 0; i < nb; ++i) arc[i + 1] = arc[i] + norm(sub(loop[(i + 1) % nb], loop[i]));
  std::vector<double> side_len(n);
  for (int s = 0; s < n; ++s) side_len[s] = arc[side_ranges[s][1]] - arc[side_ranges[s][0]];
  std::vector<Vec3> corners;
  if (n >= 3) {
    auto c = cyclic_polygon(side_len);
    corners = c ? *c : regular_polygon(n);
  }
  std::vector<Vec3> out(nb);
  for (int s = 0; s < n; ++s) {
    const int a = side_ranges[s][0], b = side_ranges[s][1];
    const double total = arc[b] - arc[a];
    for (int i = a; i < b; ++i) {
      const double t = total > 0 ? (arc[i] - arc[a]) / total : double(i - a) / (b - a);
      if (n == 2) {
        // Two sides: the lens of the paper, by arc length.
        const double theta = (2.0 * t - 1.0) * kPi / 3.0;
        out[i] = s == 0 ? Vec3{std::sin(theta), 0.5 - std::cos(theta), 0.0}
                        : Vec3{-std::sin(theta), std::cos(theta) - 0.5, 0.0};
      } else {
        out[i] = lerp(corners[s], corners[(s + 1) % n], t);
      }
    }
  }
  return out;
}

// Interior values of `cols` columns of `pos` that are, at each interior vertex, the mean
// value coordinate combination of its one-ring (edge neighbours and opposite quad corners)
// in the planar layout `layout`; boundary entries of `pos` are the data. Mean value weights
// reproduce linear functions and are positive where the layout is fold-free, so a planar
// boundary gives back the layout and the surface follows the boundary's shape.
void mean_value_fill(const Topology& topology, const std::vector<char>& fixed,
                     const std::vector<Vec3>& layout, std::vector<Vec3>& pos,
                     const std::vector<int>& cols) {
  const int nv = topology.num_vertices;
  std::vector<int> index(nv, -1);
  int m = 0;
  for (int v = 0; v < nv; ++v) {
    if (!fixed[v]) index[v] = m++;
  }
  if (m == 0) return;
  std::vector<Eigen::Triplet<double>> trip;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m, static_cast<int>(cols.size()));
  auto add = [&](int v, int j, double w) {
    trip.emplace_back(index[v], index[v], w);
    if (index[j] >= 0) {
      trip.emplace_back(index[v], index[j], -w);
    } else {
      for (size_t c = 0; c < cols.size(); ++c) rhs(index[v], c) += w * pos[j][cols[c]];
    }
  };
  for (const Quad& q : topology.faces) {
    for (int k = 0; k < 4; ++k) {
      const int v = q[k];
      if (index[v] < 0) continue;
      const int ring[3] = {q[(k + 1) % 4], q[(k + 2) % 4], q[(k + 3) % 4]};
      for (int s = 0; s < 2; ++s) {
        const int a = ring[s], b = ring[s + 1];
        const double ax = layout[a][0] - layout[v][0], ay = layout[a][1] - layout[v][1];
        const double bx = layout[b][0] - layout[v][0], by = layout[b][1] - layout[v][1];
        const double ra = std::hypot(ax, ay), rb = std::hypot(bx, by);
        const double cr = ax * by - ay * bx, dt = ax * bx + ay * by;
        // tan(angle / 2) of the sector, in the form that is accurate for its angle.
        const double t = dt >= 0 ? cr / (ra * rb + dt) : (ra * rb - dt) / cr;
        if (!(ra > 0 && rb > 0 && std::isfinite(t))) continue;
        add(v, a, t / ra);
        add(v, b, t / rb);
      }
    }
  }
  Eigen::SparseMatrix<double> a(m, m);
  a.setFromTriplets(trip.begin(), trip.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;
  lu.compute(a);
  if (lu.info() != Eigen::Success) return;  // keep what is there (the Laplacian's values)
  const Eigen::MatrixXd x = lu.solve(rhs);
  for (int v = 0; v < nv; ++v) {
    if (index[v] < 0) continue;
    for (size_t c = 0; c < cols.size(); ++c) pos[v][cols[c]] = x(index[v], c);
  }
}

// Lifting a fold-free layout can twist a thin quad enough that, seen along its own normal, a
// corner turns over. A planar quad over a fold-free layout cannot fold, and planarity is linear
// in the heights (the affine dependence lambda of its four layout points: sum lambda_i h_i = 0),
// so the heights are corrected by the smallest change (Dirichlet energy of the correction) that
// makes the folded quads as planar as they can be; repeated while new folds appear.
void untwist_heights(const Topology& topology, const std::vector<char>& fixed,
                     std::vector<Vec3>& layout) {
  const int nv = topology.num_vertices;
  std::vector<char> planar(topology.faces.size(), 0);
  for (int round = 0; round < 8; ++round) {
    const std::vector<int> folds = detail::surface_folds(topology.faces, fixed, layout);
    bool grew = false;
    for (int f : folds) {
      grew = grew || !planar[f];
      planar[f] = 1;
    }
    if (!grew) return;
    std::vector<int> index(nv, -1);
    int m = 0;
    for (int v = 0; v < nv; ++v) {
      if (!fixed[v]) index[v] = m++;
    }
    if (m == 0) return;
    std::vector<Eigen::Triplet<double>> trip;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m);
    for (const Quad& q : topology.faces) {
      for (int e = 0; e < 4; ++e) {
        const int a = index[q[e]], b = index[q[(e + 1) % 4]];
        // Each interior edge twice (once per quad), each boundary one once: weights 1/2, 1.
        const double w = 0.5;
        if (a >= 0) trip.emplace_back(a, a, w);
        if (b >= 0) trip.emplace_back(b, b, w);
        if (a >= 0 && b >= 0) {
          trip.emplace_back(a, b, -w);
          trip.emplace_back(b, a, -w);
        }
      }
    }
    constexpr double kPlanarWeight = 1e4;
    for (size_t f = 0; f < topology.faces.size(); ++f) {
      if (!planar[f]) continue;
      const Quad& q = topology.faces[f];
      auto det = [&](int i, int j, int k) {
        const Vec3 &a = layout[q[i]], &b = layout[q[j]], &c = layout[q[k]];
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
      };
      double lam[4] = {det(1, 2, 3), -det(0, 2, 3), det(0, 1, 3), -det(0, 1, 2)};
      const double scale =
          0.5 * (std::abs(lam[0]) + std::abs(lam[1]) + std::abs(lam[2]) + std::abs(lam[3]));
      if (!(scale > 0)) continue;
      double r = 0;
      for (int i = 0; i < 4; ++i) {
        lam[i] /= scale;
        r += lam[i] * layout[q[i]][2];
      }
      for (int i = 0; i < 4; ++i) {
        const int a = index[q[i]];
        if (a < 0) continue;
        rhs[a] -= kPlanarWeight * lam[i] * r;
        for (int j = 0; j < 4; ++j) {
          const int b = index[q[j]];
          if (b >= 0) trip.emplace_back(a, b, kPlanarWeight * lam[i] * lam[j]);
        }
      }
    }
    Eigen::SparseMatrix<double> a(m, m);
    a.setFromTriplets(trip.begin(), trip.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(a);
    if (ldlt.info() != Eigen::Success) return;
    const Eigen::VectorXd delta = ldlt.solve(rhs);
    for (int v = 0; v < nv; ++v) {
      if (index[v] >= 0) layout[v][2] += delta[index[v]];
    }
  }
}

}  // namespace

namespace detail {

std::unique_ptr<LaplacianSolver> make_laplacian_solver(SolverBackend backend) {
  if (backend == SolverBackend::kEigenSimplicial) return std::make_unique<EigenBackend>();
  return std::make_unique<FrontalBackend>();
}

std::vector<Vec3> laplacian_positions(const Topology& topology, const std::vector<Vec3>& boundary,
                                      int threads, SolverBackend backend) {
  Lease lease;
  Workspace& ws = *lease;
  const int nv = topology.num_vertices;
  std::vector<Vec3> pos(nv, Vec3{0, 0, 0});
  // unknown[v] = index among interior vertices, or -1 for boundary vertices.
  std::vector<int>& unknown = ws.unknown;
  unknown.assign(nv, 0);
  size_t b = 0;
  for (const auto& side : topology.sides) {
    for (size_t k = 0; k + 1 < side.size(); ++k) {
      pos[side[k]] = boundary[b++];
      unknown[side[k]] = -1;
    }
  }
  int m = 0;
  for (int v = 0; v < nv; ++v) {
    if (unknown[v] == 0) unknown[v] = m++;
  }
  if (m == 0) return pos;

  // Coordinates that vanish on the whole boundary vanish inside too (harmonic with zero data).
  std::array<bool, 3> used{false, false, false};
  for (const auto& p : boundary) {
    for (int d = 0; d < 3; ++d) used[d] = used[d] || p[d] != 0.0;
  }
  std::array<int, 3> dims{};
  int k = 0;
  for (int d = 0; d < 3; ++d) {
    if (used[d]) dims[k++] = d;
  }
  if (k == 0) return pos;

  // Graph and right-hand side (column-major, m x k) from the halfedges leaving interior
  // vertices: the diagonal counts every edge, boundary neighbours move to the right.
  detail::LaplacianGraph& g = ws.graph;
  g.diagonal.assign(m, 0.0);
  g.start.assign(m + 1, 0);
  for (const auto& q : topology.faces) {
    for (int e = 0; e < 4; ++e) {
      const int ia = unknown[q[e]];
      if (ia < 0) continue;
      g.diagonal[ia] += 1.0;
      if (unknown[q[(e + 1) % 4]] >= 0) ++g.start[ia + 1];
    }
  }
  for (int u = 0; u < m; ++u) g.start[u + 1] += g.start[u];
  g.adj.resize(g.start[m]);
  ws.fill.assign(g.start.begin(), g.start.end() - 1);
  ws.rhs.assign(static_cast<size_t>(m) * k, 0.0);
  for (const auto& q : topology.faces) {
    for (int e = 0; e < 4; ++e) {
      const int ia = unknown[q[e]];
      if (ia < 0) continue;
      const int c = q[(e + 1) % 4];
      const int ic = unknown[c];
      if (ic >= 0) {
        g.adj[ws.fill[ia]++] = ic;
      } else {
        for (int d = 0; d < k; ++d) ws.rhs[static_cast<size_t>(d) * m + ia] += pos[c][dims[d]];
      }
    }
  }

  std::unique_ptr<LaplacianSolver> other;
  LaplacianSolver* solver = &ws.solver;
  if (backend != SolverBackend::kFrontal) {
    other = make_laplacian_solver(backend);
    solver = other.get();
  }
  solver->set_threads(threads);
  solver->factorize_and_solve(g, ws.rhs.data(), k);
  for (int v = 0; v < nv; ++v) {
    const int u = unknown[v];
    if (u < 0) continue;
    for (int d = 0; d < k; ++d) pos[v][dims[d]] = ws.rhs[static_cast<size_t>(d) * m + u];
  }
  return pos;
}

}  // namespace detail

Result<std::vector<Vec3>> boundary_positions(const std::vector<int>& sides,
                                             const BoundarySpec& spec, Geometry geometry) {
  const int n = static_cast<int>(sides.size());
  long long total = 0;
  for (int l : sides) total += l;
  for (const auto& p : spec.points) {
    for (double c : p) {
      if (!std::isfinite(c))
        return make_error(ErrorCode::kInvalidField, "boundary coordinates must be finite numbers",
                          "boundary");
    }
  }
  switch (spec.kind) {
    case BoundarySpec::Kind::kDefault:
      if (geometry == Geometry::kSmooth) return smooth_default_boundary(sides);
      return n == 2 ? lens(sides) : straight_sides(sides, regular_polygon(n));
    case BoundarySpec::Kind::kCorners:
      if (static_cast<int>(spec.points.size()) != n) {
        return make_error(
            ErrorCode::kInvalidField,
            "boundary.corners needs exactly " + std::to_string(n) + " points (one per corner)",
            "boundary.corners");
      }
      return straight_sides(sides, spec.points);
    case BoundarySpec::Kind::kPoints:
      if (static_cast<long long>(spec.points.size()) != total) {
        return make_error(ErrorCode::kInvalidField,
                          "boundary.points needs exactly " + std::to_string(total) +
                              " points (every boundary vertex, in order from corner 0)",
                          "boundary.points");
      }
      return spec.points;
  }
  return make_error(ErrorCode::kInvalidField, "unknown boundary kind", "boundary");
}

Result<std::vector<Vec3>> boundary_positions(const std::vector<int>& sides,
                                             const BoundarySpec& spec) {
  return boundary_positions(sides, spec, Geometry::kLaplacian);
}

std::vector<Vec3> place_vertices(const Topology& topology, const std::vector<Vec3>& boundary,
                                 int threads) {
  return detail::laplacian_positions(topology, boundary, threads, detail::SolverBackend::kFrontal);
}

Result<std::vector<Vec3>> place_vertices(const Topology& topology,
                                         const std::vector<Vec3>& boundary,
                                         const PositionOptions& options) {
  const Context& context = options.context;
  if (context.geometry == Geometry::kLaplacian)
    return place_vertices(topology, boundary, context.threads);
  const int nv = topology.num_vertices;
  const int nb = static_cast<int>(boundary.size());
  std::vector<char> fixed(nv, 0);
  std::vector<int> loop;
  loop.reserve(nb);
  for (const auto& side : topology.sides) {
    for (size_t k = 0; k + 1 < side.size(); ++k) {
      fixed[side[k]] = 1;
      loop.push_back(side[k]);
    }
  }

  // The planar layout of the boundary: (u, v) in the best-fit plane and the height over it
  // (relative to the first vertex's, so a planar loop has exactly zero heights), or a convex
  // layout when the projection is not simple.
  const Frame frame = plane_frame(boundary);
  std::vector<Vec3> layout_boundary(nb);
  bool height_field = frame.valid;
  double h0 = 0;
  if (height_field) {
    h0 = dot(sub(boundary[0], frame.origin), frame.n);
    for (int i = 0; i < nb; ++i) {
      const Vec3 d = sub(boundary[i], frame.origin);
      layout_boundary[i] = {dot(d, frame.e1), dot(d, frame.e2), dot(d, frame.n) - h0};
    }
    height_field = options.convex_boundary || is_simple(layout_boundary);
  }
  if (!height_field) {
    std::vector<std::array<int, 2>> side_ranges;
    int at = 0;
    for (const auto& side : topology.sides) {
      side_ranges.push_back({at, at + static_cast<int>(side.size()) - 1});
      at += static_cast<int>(side.size()) - 1;
    }
    layout_boundary = convex_layout(boundary, side_ranges);
  }
  bool flat = true;
  for (const Vec3& p : layout_boundary) flat = flat && p[2] == 0.0;

  std::vector<Vec3> layout = detail::laplacian_positions(topology, layout_boundary, context.threads,
                                                         detail::SolverBackend::kFrontal);
  const auto outcome = detail::smooth_layout(topology.faces, fixed, layout, context.deadline);
  if (outcome.deadline_passed) return deadline_error("positions");

  std::vector<Vec3> pos;
  if (height_field) {
    // The Laplacian's heights belong to the Laplacian's layout; a moved layout gets heights
    // interpolated over itself.
    if (outcome.changed && !flat) mean_value_fill(topology, fixed, layout, layout, {2});
    if (!flat) untwist_heights(topology, fixed, layout);
    if (frame.n[0] == 0.0 && frame.n[1] == 0.0) {
      // The plane z = const in its own axes: x as laid out, y and z up to the side's sign.
      const double s = frame.n[2];
      for (Vec3& p : layout) p = {p[0], s * p[1], s * (p[2] + h0)};
    } else {
      for (Vec3& p : layout) {
        const double u = p[0], w = p[1], h = p[2] + h0;
        for (int d = 0; d < 3; ++d)
          p[d] = frame.origin[d] + u * frame.e1[d] + w * frame.e2[d] + h * frame.n[d];
      }
    }
    pos = std::move(layout);
  } else {
    // Harmonic interpolation of the 3D boundary over the convex layout; the paper's positions
    // stand in should that system fail.
    pos = place_vertices(topology, boundary, context.threads);
    mean_value_fill(topology, fixed, layout, pos, {0, 1, 2});
  }
  for (int i = 0; i < nb; ++i) pos[loop[i]] = boundary[i];
  return pos;
}

}  // namespace qp
