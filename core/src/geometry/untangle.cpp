// Positions stage, optimiser: untangling and smoothing of a planar quad layout (untangle.h).
//
// Energy. A corner (apex p, edges e1 = next - p, e2 = prev - p) has Jacobian J = [e1 e2] / h
// against a square corner of side h (h^2 = layout area / quads, so an even mesh has det J = 1).
// Split J into its similarity part alpha and anti-similarity part beta (both in R^2, linear in
// the positions): |J|^2 = 2 (|alpha|^2 + |beta|^2), det J = |alpha|^2 - |beta|^2. The corner's
// energy is ((1 - theta) |J|^2 + theta (det^2 + 1)) / chi(det, eps) with
// chi(D, eps) = (D + sqrt(eps^2 + D^2)) / 2 (Garanzha et al.'s regularised denominator; for
// eps = 0 it is D, an exact barrier). As a function of u = |alpha|^2 and v = |beta|^2 its
// Hessian in (alpha, beta) has a closed-form eigensystem: the two rotations (eigenvalues
// 2 f_u, 2 f_v) and a 2 x 2 block in the radial directions, so the projection to a positive
// semi-definite matrix costs a few flops per corner and Newton steps need no eigen solver.
//
// Schedule. From the Laplacian start only the quads that are folded or poor, grown by a few
// rings, move. If a corner there is inverted, Newton steps on the regularised energy run while
// eps shrinks as fast as the energy does (sigma = max(1 - E_new / E_old, 0.1)); once every
// corner is positive, Newton steps on the exact barrier (eps = 0) keep them positive (a step
// that would invert a corner has infinite energy and is halved away) and improve the shapes.
#include "geometry/untangle.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "geometry/frontal_cholesky.h"

namespace qp::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kAreaWeight = 1.0 / 128;  // theta: a little area keeps sizes from running away
constexpr int kUntangleRounds = 80;        // eps steps at most
constexpr int kSmoothNewton = 30;          // Newton steps on the barrier at most
// A Newton run stops once the step would lower the energy by less than this fraction.
constexpr double kNewtonTolerance = 1e-4;

struct Terms {
  double f, fu, fv, fuu, fuv, fvv;
};

// The corner energy as a function of u = |alpha|^2, v = |beta|^2 and its derivatives; false
// where it is infinite (eps = 0 and det J <= 0).
bool corner_terms(double u, double v, double eps, Terms& t) {
  const double d = u - v;
  double chi, chip, chipp;
  if (eps == 0.0) {
    if (!(d > 0.0)) return false;
    chi = d;
    chip = 1.0;
    chipp = 0.0;
  } else {
    const double r = std::sqrt(eps * eps + d * d);
    // (d + r) / 2 cancels for d << 0; (d + r)(r - d) = eps^2 gives the same value stably.
    chi = d >= 0.0 ? 0.5 * (d + r) : eps * eps / (2.0 * (r - d));
    chip = chi / r;
    chipp = eps * eps / (2.0 * r * r * r);
  }
  const double g = 1.0 / chi, gp = -chip * g * g,
               gpp = (2.0 * chip * chip - chi * chipp) * g * g * g;
  const double th = kAreaWeight;
  const double n = (1.0 - th) * 2.0 * (u + v) + th * (d * d + 1.0);
  const double nu = 2.0 * (1.0 - th) + 2.0 * th * d, nv = 2.0 * (1.0 - th) - 2.0 * th * d;
  t.f = n * g;
  t.fu = nu * g + n * gp;
  t.fv = nv * g - n * gp;
  t.fuu = 2.0 * th * g + 2.0 * nu * gp + n * gpp;
  t.fuv = -2.0 * th * g + (nv - nu) * gp - n * gpp;
  t.fvv = 2.0 * th * g - 2.0 * nv * gp + n * gpp;
  return true;
}

struct Corner {
  int v[3];  // apex, next, prev (counter-clockwise)
};

// The corner's edges e1 = next - apex = (a, c), e2 = prev - apex = (b, d).
struct Edges {
  double a, b, c, d;
};

Edges edges(const Vec3& p, const Vec3& next, const Vec3& prev) {
  return {next[0] - p[0], prev[0] - p[0], next[1] - p[1], prev[1] - p[1]};
}

// alpha = (s/2)(a + d, c - b), beta = (s/2)(a - d, c + b).
struct Split {
  double a1, a2, b1, b2;
};

Split split(const Edges& e, double half_s) {
  return {half_s * (e.a + e.d), half_s * (e.c - e.b), half_s * (e.a - e.d), half_s * (e.c + e.b)};
}

// A vector w in (alpha, beta) space pulled back to the six coordinates (apex, next, prev; x
// and y each), without the factor s/2.
void pull_back(const double w[4], double y[6]) {
  const double da = w[0] + w[2], dd = w[0] - w[2], dc = w[1] + w[3], db = -w[1] + w[3];
  y[0] = -(da + db);
  y[1] = -(dc + dd);
  y[2] = da;
  y[3] = dc;
  y[4] = db;
  y[5] = dd;
}

// How the mesh stands: folded quads (a free corner not positive), the worst free corner, whether
// it needs work (a fold, or a free corner below the trigger), and the quads to start the
// region from (folded, or a free corner below kSmoothSeed).
struct Verdict {
  int folds = 0;
  double worst = 1.0;
  bool needs_work = false;
  std::vector<int> bad;
  bool better_than(const Verdict& o) const {
    return folds != o.folds ? folds < o.folds : worst >= o.worst;
  }
};

// Whether the layout needs work at all (the common answer, no, in one cheap pass).
bool needs_work(const std::vector<Quad>& faces, const std::vector<char>& fixed,
                const std::vector<Vec3>& p) {
  constexpr double kTrigger2 = kSmoothTrigger * kSmoothTrigger;
  // Corner k's edges are edge k (from vertex k to k + 1) and the reverse of edge k - 1. Negation
  // is exact, so with each edge and squared length computed once per quad the cross product
  // and the lengths are edges()' bit for bit.
  double ex[4], ey[4], len2[4];
  bool held[4];
  for (const Quad& q : faces) {
    for (int k = 0; k < 4; ++k) {
      const Vec3& from = p[q[k]];
      const Vec3& to = p[q[(k + 1) & 3]];
      ex[k] = to[0] - from[0];
      ey[k] = to[1] - from[1];
      len2[k] = ex[k] * ex[k] + ey[k] * ey[k];
      held[k] = fixed[q[k]] != 0;
    }
    for (int k = 0; k < 4; ++k) {
      const int before = (k + 3) & 3;
      if (held[k] && held[(k + 1) & 3] && held[before]) continue;
      const double c = ey[k] * ex[before] - ex[k] * ey[before];
      if (!(c > 0.0) || c * c < kTrigger2 * len2[k] * len2[before]) return true;
    }
  }
  return false;
}

Verdict judge(const std::vector<Quad>& faces, const std::vector<char>& fixed,
              const std::vector<Vec3>& p) {
  Verdict v;
  // Scaled Jacobians compared without roots: sj = c / sqrt(l2) < t  <=>  c < 0 or c^2 < t^2 l2,
  // and sj < worst  <=>  c |c| < worst |worst| l2.
  constexpr double kTrigger2 = kSmoothTrigger * kSmoothTrigger, kSeed2 = kSmoothSeed * kSmoothSeed;
  double worst_key = 1.0;  // worst |worst|
  for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
    const Quad& q = faces[f];
    bool fold = false, seed = false;
    for (int k = 0; k < 4; ++k) {
      const int a = q[k], n = q[(k + 1) % 4], b = q[(k + 3) % 4];
      if (fixed[a] && fixed[n] && fixed[b]) continue;  // set by the boundary alone
      const Edges e = edges(p[a], p[n], p[b]);
      const double c = e.a * e.d - e.c * e.b;
      const double l2 = (e.a * e.a + e.c * e.c) * (e.b * e.b + e.d * e.d);
      if (!(c > 0.0)) fold = true;
      if (c < 0.0 || c * c < kSeed2 * l2) seed = true;
      if (c < 0.0 || c * c < kTrigger2 * l2) v.needs_work = true;
      if (c * std::abs(c) < worst_key * l2 || !(l2 > 0.0)) {
        v.worst = l2 > 0.0 ? c / std::sqrt(l2) : -1.0;
        worst_key = v.worst * std::abs(v.worst);
      }
    }
    if (fold) {
      ++v.folds;
      v.needs_work = true;
    }
    if (fold || seed) v.bad.push_back(f);
  }
  return v;
}

// The quads that move together and their Newton systems (two unknowns, x and y, per free
// vertex).
class Region {
 public:
  Region(const std::vector<Quad>& faces, const std::vector<char>& fixed,
         const std::vector<char>& in_region, const std::vector<int>& vertex_faces_start,
         const std::vector<int>& vertex_faces, double half_s)
      : half_s_(half_s) {
    const int nv = static_cast<int>(fixed.size());
    var_.assign(nv, -1);
    // Free: movable vertices whose quads are all in the region.
    for (int v = 0; v < nv; ++v) {
      if (fixed[v] || vertex_faces_start[v] == vertex_faces_start[v + 1]) continue;
      bool inside = true;
      for (int t = vertex_faces_start[v]; t < vertex_faces_start[v + 1]; ++t)
        inside = inside && in_region[vertex_faces[t]];
      if (inside) {
        var_[v] = n_free_++;
        free_vertices_.push_back(v);
      }
    }
    for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
      if (!in_region[f]) continue;
      const Quad& q = faces[f];
      for (int k = 0; k < 4; ++k) {
        Corner c{{q[k], q[(k + 1) % 4], q[(k + 3) % 4]}};
        if (var_[c.v[0]] >= 0 || var_[c.v[1]] >= 0 || var_[c.v[2]] >= 0) corners_.push_back(c);
      }
    }
    build_pattern();
  }

  int free_count() const { return n_free_; }

  // Smallest det J over the region's corners.
  double min_det(const std::vector<Vec3>& p) const {
    double m = kInf;
    const double s2 = 4.0 * half_s_ * half_s_;
    for (const Corner& c : corners_) {
      const Edges e = edges(p[c.v[0]], p[c.v[1]], p[c.v[2]]);
      m = std::min(m, s2 * (e.a * e.d - e.c * e.b));
    }
    return m;
  }

  // Corners of the region with det J <= 0.
  int inverted_corners(const std::vector<Vec3>& p) const {
    int count = 0;
    for (const Corner& c : corners_) {
      const Edges e = edges(p[c.v[0]], p[c.v[1]], p[c.v[2]]);
      count += !(e.a * e.d - e.c * e.b > 0.0);
    }
    return count;
  }

  double energy(const std::vector<Vec3>& p, double eps) const {
    double e = 0.0;
    Terms t;
    for (const Corner& c : corners_) {
      const Split z = split(edges(p[c.v[0]], p[c.v[1]], p[c.v[2]]), half_s_);
      if (!corner_terms(z.a1 * z.a1 + z.a2 * z.a2, z.b1 * z.b1 + z.b2 * z.b2, eps, t)) return kInf;
      e += t.f;
    }
    return e;
  }

  // Newton steps on the energy with this eps; false when the deadline passed.
  bool newton(std::vector<Vec3>& p, double eps, int max_steps, const Deadline& deadline,
              int& steps) {
    Eigen::VectorXd g(2 * n_free_), d(2 * n_free_);
    std::vector<Vec3> trial;
    for (int it = 0; it < max_steps; ++it) {
      if (deadline.expired()) return false;
      const double e = assemble(p, eps, g);
      if (!std::isfinite(e)) return true;
      ++steps;
      if (!factorize()) return true;
      d = -g;
      chol_.solve(d.data(), 1);
      const double slope = g.dot(d);  // negative for a descent direction
      if (!(slope < -1e-9 * std::max(1.0, e))) return true;
      trial = p;
      double t = 1.0;
      bool moved = false;
      for (int ls = 0; ls < 40; ++ls, t *= 0.5) {
        for (int v : free_vertices_) {
          const int i = 2 * var_[v];
          trial[v][0] = p[v][0] + t * d[i];
          trial[v][1] = p[v][1] + t * d[i + 1];
        }
        if (energy(trial, eps) <= e + 1e-4 * t * slope) {
          moved = true;
          break;
        }
      }
      if (!moved) return true;
      for (int v : free_vertices_) p[v] = trial[v];
      if (-slope < kNewtonTolerance * e) return true;
    }
    return true;
  }

 private:
  // Unknown of local coordinate l (vertex l / 2 of the corner, axis l % 2), or -1.
  int unknown(const Corner& c, int l) const {
    const int v = var_[c.v[l / 2]];
    return v < 0 ? -1 : 2 * v + l % 2;
  }

  void build_pattern() {
    const int n = 2 * n_free_;
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(corners_.size() * 21 + n);
    for (int i = 0; i < n; ++i) trip.emplace_back(i, i, 0.0);
    for (const Corner& c : corners_) {
      for (int la = 0; la < 6; ++la) {
        const int r = unknown(c, la);
        if (r < 0) continue;
        for (int lb = 0; lb <= la; ++lb) {
          const int col = unknown(c, lb);
          if (col >= 0) trip.emplace_back(std::max(r, col), std::min(r, col), 0.0);
        }
      }
    }
    h_.resize(n, n);
    h_.setFromTriplets(trip.begin(), trip.end());
    h_.makeCompressed();
    auto offset = [&](int r, int col) {
      const int* inner = h_.innerIndexPtr();
      const int* b = inner + h_.outerIndexPtr()[col];
      const int* e = inner + h_.outerIndexPtr()[col + 1];
      return static_cast<int>(std::lower_bound(b, e, r) - inner);
    };
    diag_.resize(n);
    for (int i = 0; i < n; ++i) diag_[i] = offset(i, i);
    offsets_.assign(corners_.size() * 21, -1);
    for (size_t k = 0; k < corners_.size(); ++k) {
      const Corner& c = corners_[k];
      int slot = 0;
      for (int la = 0; la < 6; ++la) {
        for (int lb = 0; lb <= la; ++lb, ++slot) {
          const int r = unknown(c, la), col = unknown(c, lb);
          if (r >= 0 && col >= 0)
            offsets_[k * 21 + slot] = offset(std::max(r, col), std::min(r, col));
        }
      }
    }
    build_graph();
  }

  // Energy, gradient and projected Hessian (into h_'s values) at p.
  double assemble(const std::vector<Vec3>& p, double eps, Eigen::VectorXd& g) {
    g.setZero();
    double* val = h_.valuePtr();
    std::fill(val, val + h_.nonZeros(), 0.0);
    double e = 0.0;
    Terms t;
    const double hs = half_s_, hs2 = half_s_ * half_s_;
    for (size_t k = 0; k < corners_.size(); ++k) {
      const Corner& c = corners_[k];
      const Split z = split(edges(p[c.v[0]], p[c.v[1]], p[c.v[2]]), hs);
      const double u = z.a1 * z.a1 + z.a2 * z.a2, v = z.b1 * z.b1 + z.b2 * z.b2;
      if (!corner_terms(u, v, eps, t)) return kInf;
      e += t.f;
      // Gradient: (2 f_u alpha, 2 f_v beta) pulled back.
      const double gw[4] = {2 * t.fu * z.a1, 2 * t.fu * z.a2, 2 * t.fv * z.b1, 2 * t.fv * z.b2};
      double gy[6];
      pull_back(gw, gy);
      for (int l = 0; l < 6; ++l) {
        const int i = unknown(c, l);
        if (i >= 0) g[i] += hs * gy[l];
      }
      // The Hessian in (alpha, beta) with its negative eigenvalues dropped, in closed form: the
      // rotations of alpha and beta (eigenvalues 2 f_u, 2 f_v; directions alpha-perp,
      // beta-perp) and the 2 x 2 block K of the lengths (directions alpha-hat, beta-hat),
      // projected as K+ = sum over its positive eigenvalues mu of mu v v^T.
      const double ra = std::sqrt(u), rb = std::sqrt(v);
      const double a1 = ra > 0 ? z.a1 / ra : 1.0, a2 = ra > 0 ? z.a2 / ra : 0.0;
      const double b1 = rb > 0 ? z.b1 / rb : 1.0, b2 = rb > 0 ? z.b2 / rb : 0.0;
      const double la = std::max(2 * t.fu, 0.0), lb = std::max(2 * t.fv, 0.0);
      double k11 = 2 * t.fu + 4 * u * t.fuu, k22 = 2 * t.fv + 4 * v * t.fvv;
      double k12 = 4 * ra * rb * t.fuv;
      {
        const double mean = 0.5 * (k11 + k22), half = 0.5 * (k11 - k22);
        const double rad = std::sqrt(half * half + k12 * k12);
        const double hi = mean + rad, lo = mean - rad;
        if (!(hi > 0)) {
          k11 = k22 = k12 = 0;
        } else if (lo < 0) {
          // Only hi is positive: K+ = hi (K - lo I) / (hi - lo).
          const double s = hi / (hi - lo);
          k11 = s * (k11 - lo);
          k22 = s * (k22 - lo);
          k12 = s * k12;
        }
      }
      double h4[4][4];
      h4[0][0] = la * a2 * a2 + k11 * a1 * a1;
      h4[1][1] = la * a1 * a1 + k11 * a2 * a2;
      h4[0][1] = h4[1][0] = (k11 - la) * a1 * a2;
      h4[2][2] = lb * b2 * b2 + k22 * b1 * b1;
      h4[3][3] = lb * b1 * b1 + k22 * b2 * b2;
      h4[2][3] = h4[3][2] = (k22 - lb) * b1 * b2;
      h4[0][2] = h4[2][0] = k12 * a1 * b1;
      h4[0][3] = h4[3][0] = k12 * a1 * b2;
      h4[1][2] = h4[2][1] = k12 * a2 * b1;
      h4[1][3] = h4[3][1] = k12 * a2 * b2;
      // M^T H4 M by pulling back H4's columns (Q = M^T H4) and then Q's rows: additions only.
      double q[4][6];  // column s of Q, as q[s]
      for (int r = 0; r < 4; ++r) pull_back(h4[r], q[r]);
      const int* off = &offsets_[k * 21];
      int slot = 0;
      for (int la = 0; la < 6; ++la) {
        const double row[4] = {q[0][la], q[1][la], q[2][la], q[3][la]};
        double h6[6];
        pull_back(row, h6);
        for (int lb = 0; lb <= la; ++lb, ++slot) {
          if (off[slot] >= 0) val[off[slot]] += hs2 * h6[lb];
        }
      }
    }
    return e;
  }

  // The Hessian's graph for the multifrontal Cholesky (frontal_cholesky.h): one node per
  // unknown, each off-diagonal of h_ in both nodes' lists; to_graph_[k] says where h_'s k-th
  // value goes (the diagonal: -1 - node; else the two list positions).
  void build_graph() {
    const int n = static_cast<int>(h_.rows());
    const int* outer = h_.outerIndexPtr();
    const int* inner = h_.innerIndexPtr();
    graph_.start.assign(n + 1, 0);
    for (int col = 0; col < n; ++col) {
      for (int k = outer[col]; k < outer[col + 1]; ++k) {
        if (inner[k] == col) continue;
        ++graph_.start[inner[k] + 1];
        ++graph_.start[col + 1];
      }
    }
    for (int u = 0; u < n; ++u) graph_.start[u + 1] += graph_.start[u];
    graph_.adj.resize(graph_.start[n]);
    graph_.weight.resize(graph_.start[n]);
    graph_.diagonal.assign(n, 0.0);
    std::vector<int> fill(graph_.start.begin(), graph_.start.end() - 1);
    to_graph_.resize(h_.nonZeros());
    for (int col = 0; col < n; ++col) {
      for (int k = outer[col]; k < outer[col + 1]; ++k) {
        const int row = inner[k];
        if (row == col) {
          to_graph_[k] = {-1 - col, 0};
          continue;
        }
        const int a = fill[row]++, b = fill[col]++;
        graph_.adj[a] = col;
        graph_.adj[b] = row;
        to_graph_[k] = {a, b};
      }
    }
  }

  // Cholesky of the projected Hessian plus a small shift (the projection leaves it only
  // semi-definite); a larger shift when that fails.
  bool factorize() {
    const double* val = h_.valuePtr();
    for (size_t k = 0; k < to_graph_.size(); ++k) {
      const auto [a, b] = to_graph_[k];
      if (a < 0) {
        graph_.diagonal[-1 - a] = val[k];
      } else {
        graph_.weight[a] = graph_.weight[b] = val[k];
      }
    }
    double top = 0.0;
    for (double d : graph_.diagonal) top = std::max(top, d);
    double shift = 1e-10 * top + 1e-300;
    for (int attempt = 0; attempt < 8; ++attempt, shift *= 100.0) {
      for (double& d : graph_.diagonal) d += shift;
      try {
        chol_.factorize(graph_);
        return true;
      } catch (const std::runtime_error&) {
        // not positive definite: try again with a larger shift
      }
    }
    return false;
  }

  double half_s_;
  std::vector<int> var_;
  std::vector<int> free_vertices_;
  int n_free_ = 0;
  std::vector<Corner> corners_;
  Eigen::SparseMatrix<double> h_;  // lower triangle
  std::vector<int> diag_, offsets_;
  LaplacianGraph graph_;
  std::vector<std::array<int, 2>> to_graph_;
  FrontalCholesky chol_;
};

// How eps falls while untangling: Newton steps per value, the least relative decrease, and
// after how many values without fewer inverted corners to give up (the region is then too
// small, or the topology admits no untangled fill). A faster pace than Garanzha et al.'s
// (3 steps, 0.1) costs nothing in robustness on the test and benchmark sets here (Newton
// steps, not L-BFGS) and a third of the time.
struct Schedule {
  int newton_per_eps;
  double sigma_min;
  int stall;
};
constexpr Schedule kUntangle{1, 0.3, 10};

// Untangles (if needed) then smooths the region; false when the deadline passed.
bool optimise(Region& region, std::vector<Vec3>& p, const Schedule& schedule,
              const Deadline& deadline, int& steps) {
  if (region.free_count() == 0) return true;
  double dmin = region.min_det(p);
  if (!(dmin > 0.0)) {
    double eps = std::max(1e-2, std::abs(dmin));
    double e_old = region.energy(p, eps);
    int fewest = region.inverted_corners(p), stalled = 0;
    for (int round = 0; round < kUntangleRounds && stalled < schedule.stall; ++round) {
      if (!region.newton(p, eps, schedule.newton_per_eps, deadline, steps)) return false;
      dmin = region.min_det(p);
      if (dmin > 0.0) break;
      const int inverted = region.inverted_corners(p);
      stalled = inverted < fewest ? 0 : stalled + 1;
      fewest = std::min(fewest, inverted);
      const double e_new = region.energy(p, eps);
      const double sigma = std::max(1.0 - e_new / e_old, schedule.sigma_min);
      eps *= 1.0 - sigma;
      e_old = region.energy(p, eps);
    }
    if (!(dmin > 0.0)) return true;  // could not untangle: leave it to the caller's verdict
  }
  return region.newton(p, 0.0, kSmoothNewton, deadline, steps);
}

SmoothOutcome smooth(const std::vector<Quad>& faces, const std::vector<char>& fixed,
                     std::vector<Vec3>& pos, const Deadline& deadline) {
  SmoothOutcome out;
  if (!needs_work(faces, fixed, pos)) return out;
  const Verdict start = judge(faces, fixed, pos);
  const int nv = static_cast<int>(pos.size()), nf = static_cast<int>(faces.size());
  // The mean quad area: the quads' signed areas sum to the boundary polygon's, folds or not.
  double area = 0.0;
  for (const Quad& q : faces) {
    for (int k = 0; k < 4; ++k) {
      const Vec3& a = pos[q[k]];
      const Vec3& b = pos[q[(k + 1) % 4]];
      area += 0.5 * (a[0] * b[1] - b[0] * a[1]);
    }
  }
  if (!(area > 0.0)) return out;
  const double half_s = 0.5 / std::sqrt(area / nf);

  std::vector<int> vf_start(nv + 1, 0), vf;
  for (const Quad& q : faces) {
    for (int v : q) ++vf_start[v + 1];
  }
  for (int v = 0; v < nv; ++v) vf_start[v + 1] += vf_start[v];
  vf.resize(vf_start[nv]);
  {
    std::vector<int> fill(vf_start.begin(), vf_start.end() - 1);
    for (int f = 0; f < nf; ++f) {
      for (int v : faces[f]) vf[fill[v]++] = f;
    }
  }

  std::vector<Vec3> p = pos;
  Verdict now = start;
  // A wide fold needs room to untangle: start with more rings the more quads are folded.
  int rings = 2 + static_cast<int>(std::sqrt(static_cast<double>(start.folds)));
  for (int round = 0; round < 4; ++round) {
    // The region: the quads that want work, grown by `rings` rings of quads.
    std::vector<char> in(nf, 0);
    std::vector<int> frontier = now.bad, next;
    for (int f : frontier) in[f] = 1;
    int count = static_cast<int>(frontier.size());
    for (int r = 0; r < rings && !frontier.empty(); ++r) {
      next.clear();
      for (int f : frontier) {
        for (int v : faces[f]) {
          for (int t = vf_start[v]; t < vf_start[v + 1]; ++t) {
            if (!in[vf[t]]) {
              in[vf[t]] = 1;
              next.push_back(vf[t]);
            }
          }
        }
      }
      count += static_cast<int>(next.size());
      frontier.swap(next);
    }
    const bool all = round == 3 || 5 * count >= 3 * nf;
    if (all) std::fill(in.begin(), in.end(), 1);
    Region region(faces, fixed, in, vf_start, vf, half_s);
    if (!optimise(region, p, kUntangle, deadline, out.newton_steps)) {
      out.deadline_passed = true;
      return out;
    }
    now = judge(faces, fixed, p);
    if (all || !now.needs_work || (now.folds == 0 && round >= 1)) break;
    rings = 2 * rings + 2;
  }
  if (now.better_than(start)) {
    for (int v = 0; v < nv; ++v) {
      if (!fixed[v]) {
        pos[v][0] = p[v][0];
        pos[v][1] = p[v][1];
      }
    }
    out.changed = true;
  }
  return out;
}

}  // namespace

SmoothOutcome smooth_layout(const std::vector<Quad>& faces, const std::vector<char>& fixed,
                            std::vector<Vec3>& pos, const Deadline& deadline) {
  return smooth(faces, fixed, pos, deadline);
}

std::vector<int> surface_folds(const std::vector<Quad>& faces, const std::vector<char>& fixed,
                               const std::vector<Vec3>& pos) {
  std::vector<int> out;
  for (int f = 0; f < static_cast<int>(faces.size()); ++f) {
    const Quad& q = faces[f];
    double n[3] = {0, 0, 0};
    for (int k = 0; k < 4; ++k) {
      const Vec3& a = pos[q[k]];
      const Vec3& b = pos[q[(k + 1) % 4]];
      n[0] += (a[1] - b[1]) * (a[2] + b[2]);
      n[1] += (a[2] - b[2]) * (a[0] + b[0]);
      n[2] += (a[0] - b[0]) * (a[1] + b[1]);
    }
    if (n[2] < 0) n[0] = -n[0], n[1] = -n[1], n[2] = -n[2];
    for (int k = 0; k < 4; ++k) {
      const int a = q[k], nx = q[(k + 1) % 4], b = q[(k + 3) % 4];
      if (fixed[a] && fixed[nx] && fixed[b]) continue;  // set by the boundary alone
      double e1[3], e2[3];
      for (int d = 0; d < 3; ++d) {
        e1[d] = pos[nx][d] - pos[a][d];
        e2[d] = pos[b][d] - pos[a][d];
      }
      const double c = (e1[1] * e2[2] - e1[2] * e2[1]) * n[0] +
                       (e1[2] * e2[0] - e1[0] * e2[2]) * n[1] +
                       (e1[0] * e2[1] - e1[1] * e2[0]) * n[2];
      if (!(c > 0.0)) {
        out.push_back(f);
        break;
      }
    }
  }
  return out;
}

}  // namespace qp::detail
