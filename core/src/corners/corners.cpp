// Corner search stage (corners.h): candidates from the loop's turns and from even spreads,
// an estimate from the angles alone, the layout's topology for the best estimates, and
// positions for the few best of those.
#include "qp/core/corners/corners.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <tuple>
#include <utility>

#include "geometry/vec3_ops.h"
#include "qp/core/quality/quality.h"

namespace qp {
namespace {

using vec3::cross;
using vec3::dot;
using vec3::norm;
using vec3::sub;

constexpr double kPi = std::numbers::pi;
constexpr double kDegree = kPi / 180;
// Smallest scaled Jacobians this close to the best count as equal (the positions' own noise:
// moving a corner by one vertex changes it by up to 0.04); the same tolerance the comparison
// with other fills uses.
constexpr double kCornerBand = 0.05;

Vec3 scaled(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }

Vec3 unit(const Vec3& a, const Vec3& fallback) {
  const double l = norm(a);
  return l > 1e-300 ? scaled(a, 1 / l) : fallback;
}

int wrap(int i, int size) { return ((i % size) + size) % size; }

// Scaled Jacobian of the corner at `at` between the edges to `next` and `prev` (quality.h).
double corner_value(const Vec3& at, const Vec3& next, const Vec3& prev, const Vec3& n) {
  const Vec3 e1 = sub(next, at), e2 = sub(prev, at);
  const double l = norm(e1) * norm(e2);
  if (!(l > 0)) return -1.0;
  return dot(cross(e1, e2), n) / l;
}

// Loop vertices from `a` to `b` (exclusive) going forward, by arc length: the smallest.
double arc_between(const LoopGeometry& g, int a, int b) {
  double d = g.arc_length[b] - g.arc_length[a];
  if (d < 0) d += g.perimeter;
  return d;
}

double arc_distance(const LoopGeometry& g, int a, int b) {
  const double d = arc_between(g, a, b);
  return std::min(d, g.perimeter - d);
}

// The windowed turn (sum over i - w .. i + w) at every vertex.
std::vector<double> window_turn(const LoopGeometry& g, int w) {
  const int size = static_cast<int>(g.turn.size());
  std::vector<double> out(size, 0);
  for (int i = 0; i < size; ++i) {
    for (int d = -w; d <= w; ++d) out[i] += g.turn[wrap(i + d, size)];
  }
  return out;
}

// Vertices whose windowed turn is a local extremum over +-(w + 1) (sign = 1: maxima, -1:
// minima) that stands out: at least twice a typical windowed turn in size, the smaller of the
// median and the mean (the loop turns 360 degrees in all, so the mean is (2w + 1) 360 / L
// degrees: a loop that is round for most of its length, such as a rounded rectangle, has a
// median as large as its corners' turns). Differences below 1e-6 radians are rounding (a
// circle's turns are all equal); a plateau gives its first vertex.
std::vector<int> extrema(const std::vector<double>& t, int w, double sign) {
  const int size = static_cast<int>(t.size());
  std::vector<double> magnitude(size);
  for (int i = 0; i < size; ++i) magnitude[i] = std::abs(t[i]);
  std::nth_element(magnitude.begin(), magnitude.begin() + size / 2, magnitude.end());
  const double mean_turn = (2 * w + 1) * 2 * kPi / size;
  const double typical = std::min(magnitude[size / 2], mean_turn);
  constexpr double kRounding = 1e-6;
  std::vector<int> out;
  for (int i = 0; i < size; ++i) {
    bool peak = sign * t[i] >= 2 * typical + kRounding;
    for (int d = 1; d <= w + 1 && peak; ++d) {
      peak = sign * t[i] > sign * t[wrap(i - d, size)] + kRounding &&
             sign * t[i] >= sign * t[wrap(i + d, size)] - kRounding;
    }
    if (peak) out.push_back(i);
  }
  return out;
}

// Fits `raw` (with the pins) to `n` corners: the weakest unpinned corners (smallest turn)
// leave, or the vertices farthest along the loop from every corner (sharper first) join.
std::vector<int> fit(std::vector<int> c, const std::vector<int>& pins, int n,
                     const LoopGeometry& g) {
  const int size = static_cast<int>(g.turn.size());
  std::vector<char> pinned(size, 0), in(size, 0);
  for (int p : pins) pinned[p] = 1;
  for (int v : c) in[v] = 1;
  while (static_cast<int>(c.size()) > n) {
    int weakest = -1;
    for (int v : c) {
      if (pinned[v]) continue;
      if (weakest < 0 || g.turn[v] < g.turn[weakest]) weakest = v;
    }
    if (weakest < 0) break;
    in[weakest] = 0;
    c.erase(std::find(c.begin(), c.end(), weakest));
  }
  while (static_cast<int>(c.size()) < n) {
    int best = -1;
    double best_gap = -1;
    for (int v = 0; v < size; ++v) {
      if (in[v]) continue;
      double gap = g.perimeter;
      for (int u : c) gap = std::min(gap, arc_distance(g, u, v));
      // Within a thousandth of the loop counts as equally far: then the sharper turn.
      const double tol = 1e-3 * g.perimeter;
      if (best < 0 || gap > best_gap + tol ||
          (gap > best_gap - tol && g.turn[v] > g.turn[best] + 1e-12)) {
        best = v;
        best_gap = gap;
      }
    }
    if (best < 0) break;
    in[best] = 1;
    c.push_back(best);
  }
  std::sort(c.begin(), c.end());
  return c;
}

// The allowed corner counts of a loop request.
std::vector<int> allowed_counts(const Loop& loop, const Limits& limits) {
  const int size = static_cast<int>(loop.points.size());
  std::vector<int> out;
  if (!loop.num_sides.empty()) {
    out = loop.num_sides;
  } else if (!loop.corners.empty()) {
    out = {static_cast<int>(loop.corners.size())};
  } else {
    for (int n = std::max(2, limits.min_sides); n <= std::min(limits.max_sides, size); ++n) {
      out.push_back(n);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  out.erase(std::remove_if(out.begin(), out.end(),
                           [&](int n) { return n < static_cast<int>(loop.corners.size()); }),
            out.end());
  return out;
}

// Widest turn window: w = 0..3 while the window fits four times around the loop.
int widest_window(int size) {
  int w = 0;
  while (w < 3 && (2 * (w + 1) + 1) * 4 <= size) ++w;
  return w;
}

// How sharp a corner set's corners are: the sum over its corners of their turns summed over
// windows 0..widest (a vertex in the middle of a rounded corner beats one at its edge).
double sharpness(const LoopGeometry& g, const std::vector<int>& corners) {
  const int size = static_cast<int>(g.turn.size());
  const int widest = widest_window(size);
  double s = 0;
  for (int c : corners) {
    for (int w = 0; w <= widest; ++w) {
      for (int d = -w; d <= w; ++d) s += g.turn[wrap(c + d, size)];
    }
  }
  return s;
}

BoundarySpec candidate_boundary(const std::vector<Vec3>& points, const std::vector<Vec3>& ring,
                                int first) {
  const int size = static_cast<int>(points.size());
  BoundarySpec b;
  b.kind = BoundarySpec::Kind::kPoints;
  b.points.reserve(size);
  for (int p = 0; p < size; ++p) b.points.push_back(points[(first + p) % size]);
  if (!ring.empty()) {
    b.ring.reserve(size);
    for (int p = 0; p < size; ++p) b.ring.push_back(ring[(first + p) % size]);
  }
  return b;
}

// A candidate on its way through the phases.
struct Evaluated {
  std::vector<int> corners;
  int estimate = 0;
  double sharpness = 0;
  CornerScore score;
  bool scored = false;
};

}  // namespace

void rank_corner_sets(std::vector<CornerSet>& sets) {
  // The best measured smallest scaled Jacobian of each count: the band is relative to it.
  std::vector<std::pair<int, double>> best;  // (irregular, best min)
  for (const auto& c : sets) {
    if (!c.score.min_scaled_jacobian) continue;
    auto it = std::find_if(best.begin(), best.end(),
                           [&](const auto& b) { return b.first == c.score.irregular; });
    if (it == best.end()) {
      best.emplace_back(c.score.irregular, *c.score.min_scaled_jacobian);
    } else {
      it->second = std::max(it->second, *c.score.min_scaled_jacobian);
    }
  }
  auto quantised = [](double v) { return std::llround(v * 1e6); };
  using Key = std::tuple<int, int, int, int, long long, long long>;
  auto key = [&](const CornerScore& s) -> Key {
    if (!s.min_scaled_jacobian) return {s.irregular, 1, 0, 0, 0, 0};
    double top = *s.min_scaled_jacobian;
    for (const auto& b : best) {
      if (b.first == s.irregular) top = b.second;
    }
    const long long mean = quantised(s.mean_scaled_jacobian.value_or(0));
    const long long smallest = quantised(*s.min_scaled_jacobian);
    if (*s.min_scaled_jacobian >= top - kCornerBand) {
      return {s.irregular, 0, 0, s.interior_irregular, -mean, -smallest};
    }
    return {s.irregular, 0, 1, 0, -smallest, -mean};
  };
  std::vector<std::pair<Key, size_t>> order;
  for (size_t k = 0; k < sets.size(); ++k) order.emplace_back(key(sets[k].score), k);
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<CornerSet> sorted;
  sorted.reserve(sets.size());
  for (const auto& [k, index] : order) sorted.push_back(std::move(sets[index]));
  sets = std::move(sorted);
}

LoopGeometry loop_geometry(const std::vector<Vec3>& points) {
  LoopGeometry g;
  const int size = static_cast<int>(points.size());
  g.normal =
      unit(vec3::newell([&](int i) -> const Vec3& { return points[i]; }, size), Vec3{0, 0, 1});
  const Vec3 helper = std::abs(g.normal[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 u = unit(cross(helper, g.normal), Vec3{1, 0, 0});
  const Vec3 v = cross(g.normal, u);
  std::vector<std::array<double, 2>> flat(size);
  for (int i = 0; i < size; ++i) flat[i] = {dot(points[i], u), dot(points[i], v)};
  g.turn.resize(size);
  g.angle.resize(size);
  g.arc_length.resize(size);
  for (int i = 0; i < size; ++i) {
    const auto& p = flat[wrap(i - 1, size)];
    const auto& q = flat[i];
    const auto& r = flat[(i + 1) % size];
    const double ax = q[0] - p[0], ay = q[1] - p[1], bx = r[0] - q[0], by = r[1] - q[1];
    const double c = ax * by - ay * bx, d = ax * bx + ay * by;
    g.turn[i] = (c == 0 && d == 0) ? 0.0 : std::atan2(c, d);
    g.angle[i] = kPi - g.turn[i];
  }
  double s = 0;
  for (int i = 0; i < size; ++i) {
    g.arc_length[i] = s;
    s += norm(sub(points[(i + 1) % size], points[i]));
  }
  g.perimeter = s > 0 ? s : 1;
  return g;
}

bool splits_badly(double angle, int faces) {
  if (faces <= 0) return true;
  return std::abs(angle / kDegree / faces - 90.0) > 45.0 + 1e-9;
}

std::vector<int> sides_of(const std::vector<int>& corners, int size) {
  const int n = static_cast<int>(corners.size());
  std::vector<int> sides(n);
  for (int k = 0; k < n; ++k) {
    const int d = corners[(k + 1) % n] - corners[k];
    sides[k] = n == 1 ? size : wrap(d, size);
  }
  return sides;
}

int estimate_irregular(const LoopGeometry& g, const std::vector<int>& corners) {
  const int size = static_cast<int>(g.angle.size());
  const int n = static_cast<int>(corners.size());
  std::vector<char> is_corner(size, 0);
  for (int c : corners) is_corner[c] = 1;
  int count = std::abs(n - 4);
  for (int i = 0; i < size; ++i) count += splits_badly(g.angle[i], is_corner[i] ? 1 : 2);
  return count;
}

CornerScore score_fill(const QuadMesh& mesh, const LoopGeometry& g, int first, bool measured) {
  const int size = static_cast<int>(g.angle.size());
  const int nv = static_cast<int>(mesh.vertices.size());
  std::vector<int> faces_at(nv, 0);
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < face_size(f); ++k) ++faces_at[f[k]];
  }
  std::vector<char> on_loop(nv, 0);
  int p = 0;
  CornerScore s;
  for (const auto& side : mesh.sides) {
    for (size_t k = 0; k + 1 < side.size(); ++k, ++p) {
      const int v = side[k];
      on_loop[v] = 1;
      s.loop_irregular += splits_badly(g.angle[wrap(first + p, size)], faces_at[v]);
    }
  }
  for (int v = 0; v < nv; ++v) {
    // An interior vertex has as many edges as faces.
    if (!on_loop[v] && faces_at[v] != 4) ++s.interior_irregular;
  }
  s.irregular = s.interior_irregular + s.loop_irregular;
  if (!measured) return s;
  const Vec3 normal = patch_normal(mesh);
  double smallest = 1.0, mean = 0;
  int quads = 0;
  for (const auto& f : mesh.faces) {
    if (face_size(f) != 4) continue;
    const Vec3* q[4] = {&mesh.vertices[f[0]], &mesh.vertices[f[1]], &mesh.vertices[f[2]],
                        &mesh.vertices[f[3]]};
    mean += quad_quality(*q[0], *q[1], *q[2], *q[3], normal);
    ++quads;
    Vec3 n = unit(vec3::newell([&](int i) -> const Vec3& { return *q[i]; }, 4), normal);
    if (dot(n, normal) < 0) n = scaled(n, -1);
    for (int k = 0; k < 4; ++k) {
      smallest = std::min(smallest, corner_value(*q[k], *q[(k + 1) % 4], *q[(k + 3) % 4], n));
    }
  }
  s.min_scaled_jacobian = smallest;
  s.mean_scaled_jacobian = quads > 0 ? mean / quads : 1.0;
  return s;
}

std::vector<std::vector<int>> corner_candidates(const Loop& loop, const LoopGeometry& g,
                                                const Limits& limits) {
  const int size = static_cast<int>(loop.points.size());
  const std::vector<int> allowed = allowed_counts(loop, limits);
  std::vector<int> pins = loop.corners;
  std::sort(pins.begin(), pins.end());
  if (allowed.empty()) return {};
  if (allowed.size() == 1 && allowed[0] == static_cast<int>(pins.size())) return {pins};

  std::set<std::vector<int>> raw;
  std::set<std::vector<int>> strong;  // convex sets of the turn family
  // 1. The vertices whose (windowed) turn stands out, at several thresholds and widths.
  const double thresholds[] = {15, 25, 35, 50, 70, 100};
  for (int w = 0; w <= widest_window(size); ++w) {
    const std::vector<double> t = window_turn(g, w);
    const std::vector<int> peaks = extrema(t, w, 1), notches = extrema(t, w, -1);
    for (double degrees : thresholds) {
      std::vector<int> convex, both;
      for (int i : peaks) {
        if (t[i] >= degrees * kDegree) convex.push_back(i);
      }
      both = convex;
      for (int i : notches) {
        if (-t[i] >= degrees * kDegree) both.push_back(i);
      }
      std::sort(both.begin(), both.end());
      if (!convex.empty()) {
        raw.insert(convex);
        strong.insert(convex);
      }
      if (both.size() > convex.size()) raw.insert(both);
    }
  }
  // 2. Evenly spread subsets of many similar corners (four of an octagon's eight).
  for (const auto& s : strong) {
    const int m = static_cast<int>(s.size());
    if (m < 3 || m > 24) continue;
    for (int k = 2; k <= std::min(6, m - 1); ++k) {
      for (int r = 0; r < m; ++r) {
        std::vector<int> c;
        for (int j = 0; j < k; ++j) {
          c.push_back(
              s[(r + static_cast<int>(std::floor(static_cast<double>(j) * m / k + 0.5))) % m]);
        }
        std::sort(c.begin(), c.end());
        c.erase(std::unique(c.begin(), c.end()), c.end());
        if (static_cast<int>(c.size()) == k) raw.insert(c);
      }
    }
  }
  // 3. Points evenly spread by arc length (two to six points of a circle), a few rotations.
  for (int k = 2; k <= std::min(6, size); ++k) {
    const int rotations = std::max(1, std::min(4, size / k));
    for (int r = 0; r < rotations; ++r) {
      std::vector<int> c;
      for (int j = 0; j < k; ++j) {
        const double target =
            std::fmod((r / static_cast<double>(rotations) + j) * g.perimeter / k, g.perimeter);
        int best = 0;
        double best_d = g.perimeter;
        for (int v = 0; v < size; ++v) {
          const double d = std::abs(g.arc_length[v] - target);
          const double around = std::min(d, g.perimeter - d);
          if (around < best_d - 1e-12 * g.perimeter) {
            best = v;
            best_d = around;
          }
        }
        c.push_back(best);
      }
      std::sort(c.begin(), c.end());
      c.erase(std::unique(c.begin(), c.end()), c.end());
      if (static_cast<int>(c.size()) == k) raw.insert(c);
    }
  }

  // Fitted to the allowed counts (the nearest below and above), pins included.
  std::set<std::vector<int>> fitted;
  for (std::vector<int> c : raw) {
    for (int p : pins) {
      if (!std::binary_search(c.begin(), c.end(), p)) c.push_back(p);
    }
    std::sort(c.begin(), c.end());
    const int n = static_cast<int>(c.size());
    const auto above = std::lower_bound(allowed.begin(), allowed.end(), n);
    if (above != allowed.end()) fitted.insert(fit(c, pins, *above, g));
    if (above != allowed.begin() && (above == allowed.end() || *above != n)) {
      fitted.insert(fit(c, pins, *std::prev(above), g));
    }
  }
  // Every allowed count gets at least one candidate (a loop with no corner standing out and
  // only large counts allowed).
  for (int n : allowed) {
    bool found = false;
    for (const auto& c : fitted) found = found || static_cast<int>(c.size()) == n;
    if (!found) fitted.insert(fit(pins, pins, n, g));
  }

  std::vector<Evaluated> ranked;
  for (const auto& c : fitted) {
    if (c.size() < 2) continue;
    Evaluated e;
    e.corners = c;
    e.estimate = estimate_irregular(g, c);
    e.sharpness = sharpness(g, c);
    ranked.push_back(std::move(e));
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const Evaluated& a, const Evaluated& b) {
    const int na = static_cast<int>(a.corners.size()), nb = static_cast<int>(b.corners.size());
    return std::make_tuple(a.estimate, std::abs(na - 4), -std::llround(a.sharpness * 1e6)) <
           std::make_tuple(b.estimate, std::abs(nb - 4), -std::llround(b.sharpness * 1e6));
  });
  std::vector<std::vector<int>> out;
  out.reserve(ranked.size());
  for (auto& e : ranked) out.push_back(std::move(e.corners));
  return out;
}

std::optional<Error> validate_loop(const Loop& loop, const Limits& limits, OddMode odd,
                                   const BoundarySpec& boundary) {
  const int size = static_cast<int>(loop.points.size());
  if (size < 3) {
    return make_error(ErrorCode::kInvalidField,
                      "boundary.loop needs at least three points, got " + std::to_string(size),
                      "boundary.loop");
  }
  for (int i = 0; i < size; ++i) {
    for (double x : loop.points[i]) {
      if (!std::isfinite(x)) {
        const std::string field = "boundary.loop[" + std::to_string(i) + "]";
        return make_error(ErrorCode::kInvalidField, field + " must hold finite numbers", field);
      }
    }
  }
  if (size > limits.max_total) {
    return make_error(ErrorCode::kTooLarge,
                      "the loop has " + std::to_string(size) + " edges, over the limit of " +
                          std::to_string(limits.max_total),
                      "boundary.loop");
  }
  if (size % 2 != 0 && odd != OddMode::kTriangle) {
    return make_error(ErrorCode::kOddTotal,
                      "the loop has " + std::to_string(size) +
                          " edges: a quad mesh needs an even number (or odd: \"triangle\")",
                      "boundary.loop");
  }
  if (size < 4 && odd != OddMode::kTriangle) {
    return make_error(ErrorCode::kTooFewEdges, "a loop needs at least four edges", "boundary.loop");
  }
  if (!boundary.ring.empty() && static_cast<int>(boundary.ring.size()) != size) {
    return make_error(ErrorCode::kInvalidField,
                      "boundary.ring must hold one point per loop point (" + std::to_string(size) +
                          "), got " + std::to_string(boundary.ring.size()),
                      "boundary.ring");
  }
  std::vector<char> seen(size, 0);
  for (size_t k = 0; k < loop.corners.size(); ++k) {
    const int c = loop.corners[k];
    const std::string field = "corners[" + std::to_string(k) + "]";
    if (c < 0 || c >= size) {
      return make_error(ErrorCode::kInvalidField,
                        field + " must be a loop index, 0.." + std::to_string(size - 1), field);
    }
    if (seen[c]) return make_error(ErrorCode::kInvalidField, field + " repeats a corner", field);
    seen[c] = 1;
  }
  const int pins = static_cast<int>(loop.corners.size());
  for (size_t k = 0; k < loop.num_sides.size(); ++k) {
    const int n = loop.num_sides[k];
    if (n < limits.min_sides || n > limits.max_sides || n > size) {
      return make_error(ErrorCode::kUnsupportedSides,
                        "num_sides " + std::to_string(n) + ": a patch of this loop has " +
                            std::to_string(limits.min_sides) + " to " +
                            std::to_string(std::min(limits.max_sides, size)) + " sides",
                        "num_sides");
    }
  }
  if (loop.num_sides.empty() && pins > 0 && (pins < limits.min_sides || pins > limits.max_sides)) {
    return make_error(ErrorCode::kUnsupportedSides,
                      std::to_string(pins) + " corners: a patch has " +
                          std::to_string(limits.min_sides) + " to " +
                          std::to_string(limits.max_sides) +
                          " (to pin fewer and let the server add the others, give num_sides)",
                      "corners");
  }
  if (!loop.num_sides.empty() &&
      *std::max_element(loop.num_sides.begin(), loop.num_sides.end()) < pins) {
    return make_error(
        ErrorCode::kInvalidField,
        "num_sides allows fewer sides than the " + std::to_string(pins) + " pinned corners",
        "num_sides");
  }
  return std::nullopt;
}

Result<CornerSearch> search_corners(const Loop& loop, const Context& context, OddMode odd,
                                    const CornerFill& fill, const CornerSearchOptions& options,
                                    int max_alternatives) {
  if (auto err = validate_loop(loop, context.limits, odd, context.boundary)) return *err;
  const int size = static_cast<int>(loop.points.size());
  const LoopGeometry g = loop_geometry(loop.points);
  const std::vector<std::vector<int>> candidates = corner_candidates(loop, g, context.limits);
  const std::vector<Vec3>& ring = context.boundary.ring;

  CornerSearch out;
  std::vector<CornerSet> scored;
  std::vector<std::pair<std::vector<int>, Quadrangulation>> patches;  // the filled ones
  auto run_full = [&](const std::vector<int>& c) -> std::optional<Error> {
    if (context.deadline.expired()) return deadline_error("the corner search");
    const std::vector<int> sides = sides_of(c, size);
    auto q = fill(sides, candidate_boundary(loop.points, ring, c[0]), true);
    if (!q) {
      if (q.error().code == ErrorCode::kDeadlineExceeded || candidates.size() == 1) {
        return q.error();
      }
      return std::nullopt;  // this candidate cannot be filled; the others still can
    }
    scored.push_back(CornerSet{c, sides, score_fill(q->mesh, g, c[0], q->quality.has_value())});
    patches.emplace_back(c, std::move(*q));
    return std::nullopt;
  };

  if (candidates.size() == 1) {
    if (auto err = run_full(candidates[0])) return *err;
  } else {
    // Phase 1: the layout's topology for the best estimates of at most six sides.
    std::vector<Evaluated> small, large;
    for (const auto& c : candidates) {
      Evaluated e;
      e.corners = c;
      e.estimate = estimate_irregular(g, c);
      (c.size() <= 6 ? small : large).push_back(std::move(e));
    }
    // At most a quarter of the places per corner count, so that no count crowds out the others.
    {
      const int per_count = std::max(1, (options.topology + 3) / 4);
      std::vector<int> per(context.limits.max_sides + 1, 0);
      std::vector<Evaluated> kept;
      for (auto& e : small) {
        if (static_cast<int>(kept.size()) >= options.topology) break;
        if (per[e.corners.size()]++ < per_count) kept.push_back(std::move(e));
      }
      small = std::move(kept);
    }
    for (auto& e : small) {
      if (context.deadline.expired()) return deadline_error("the corner search");
      auto q = fill(sides_of(e.corners, size), candidate_boundary(loop.points, ring, e.corners[0]),
                    false);
      if (!q) {
        if (q.error().code == ErrorCode::kDeadlineExceeded) return q.error();
        continue;
      }
      e.score = score_fill(q->mesh, g, e.corners[0], false);
      e.scored = true;
    }
    small.erase(
        std::remove_if(small.begin(), small.end(), [](const Evaluated& e) { return !e.scored; }),
        small.end());
    std::stable_sort(small.begin(), small.end(), [](const Evaluated& a, const Evaluated& b) {
      return a.score.irregular < b.score.irregular;
    });
    // Phase 2: positions for the few best, and for the large candidates that might beat them.
    const int best_count =
        small.empty() ? std::numeric_limits<int>::max() : small[0].score.irregular;
    // The best of each corner count first (counts often tie across N: a circle's 2, 3 and 4
    // corners all leave four irregular vertices; the positions decide), then the next best.
    std::vector<char> taken(small.size(), 0);
    std::set<size_t> counts;
    int filled = 0;
    for (size_t k = 0; k < small.size() && filled < options.filled; ++k) {
      if (small[k].score.irregular > best_count || !counts.insert(small[k].corners.size()).second) {
        continue;
      }
      taken[k] = 1;
      ++filled;
      if (auto err = run_full(small[k].corners)) return *err;
    }
    for (size_t k = 0; k < small.size() && filled < options.filled; ++k) {
      if (taken[k]) continue;
      taken[k] = 1;
      ++filled;
      if (auto err = run_full(small[k].corners)) return *err;
    }
    int large_filled = 0;
    for (const auto& e : large) {
      if (large_filled >= options.filled_large) break;
      if (e.estimate > best_count) continue;
      ++large_filled;
      if (auto err = run_full(e.corners)) return *err;
    }
    // The topology-only ones are alternatives too (their counts, without quality).
    for (size_t k = 0; k < small.size(); ++k) {
      if (taken[k]) continue;
      scored.push_back(
          CornerSet{small[k].corners, sides_of(small[k].corners, size), small[k].score});
    }
    // Nothing could be filled with positions: the first that can, down the list.
    for (size_t k = 0; patches.empty() && k < candidates.size(); ++k) {
      if (auto err = run_full(candidates[k])) return *err;
    }
  }
  if (patches.empty()) {
    return make_error(ErrorCode::kNoPattern, "no corner set of this loop could be filled",
                      "boundary.loop");
  }
  rank_corner_sets(scored);
  // The chosen one is the best that was filled (one ranked by its topology alone may come
  // first in rare cases: then it leads the alternatives).
  size_t chosen = 0;
  auto filled_at = [&](const std::vector<int>& c) {
    return std::find_if(patches.begin(), patches.end(),
                        [&](const auto& p) { return p.first == c; });
  };
  while (filled_at(scored[chosen].corners) == patches.end()) ++chosen;
  out.choice.chosen = scored[chosen];
  out.patch = std::move(filled_at(scored[chosen].corners)->second);
  std::set<std::vector<int>> seen{out.choice.chosen.corners};
  for (size_t k = 0; k < scored.size(); ++k) {
    if (static_cast<int>(out.choice.alternatives.size()) >= max_alternatives) break;
    if (!seen.insert(scored[k].corners).second) continue;
    out.choice.alternatives.push_back(std::move(scored[k]));
  }
  return out;
}

}  // namespace qp
