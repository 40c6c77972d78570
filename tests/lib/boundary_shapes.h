#pragma once
// Custom boundaries shared by the positions tests and the quality benchmark: three notched
// examples (an arrow, a thin star, a C), more non-convex polygons, random simple polygons
// (star-shaped, and random walks checked for self-intersection) and 3D loops (lifted polygons, a
// saddle, a loop on a sphere, a strip wrapped round a cylinder). Everything is generated from fixed
// seeds with std::mt19937, whose output the standard fixes, so every platform sees the same shapes.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "qp/core/geometry/place_vertices.h"
#include "qp/core/quality/quality.h"
#include "qp/core/types.h"

namespace qp::testing {

struct Shape {
  std::string name;
  std::vector<int> sides;
  BoundarySpec boundary;
};

inline Shape corners_shape(std::string name, std::vector<int> sides, std::vector<Vec3> corners) {
  Shape s{std::move(name), std::move(sides), {}};
  s.boundary.kind = BoundarySpec::Kind::kCorners;
  s.boundary.points = std::move(corners);
  return s;
}

/// Three notched boundaries whose paper positions fold or sliver: an arrow, a thin star, a C.
inline std::vector<Shape> notched_shapes() {
  return {
      corners_shape("arrow", {4, 4, 4, 4, 4},
                    {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {1, 0.6, 0}, {0, 2, 0}}),
      corners_shape("thin star", {4, 6, 4, 6, 4},
                    {{0, 0, 0}, {3, 0, 0}, {1.6, 0.3, 0}, {1.5, 3, 0}, {1.2, 0.3, 0}}),
      corners_shape(
          "C", {4, 2, 3, 1, 3, 2, 4, 1},
          {{0, 0, 0}, {3, 0, 0}, {3, 1, 0}, {1, 1, 0}, {1, 2, 0}, {3, 2, 0}, {3, 3, 0}, {0, 3, 0}}),
  };
}

/// More non-convex polygons with hand-picked counts.
inline std::vector<Shape> more_nonconvex_shapes() {
  return {
      corners_shape("L", {6, 3, 3, 3, 3, 6},
                    {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}}),
      corners_shape("dart", {5, 5, 3, 3}, {{0, 0, 0}, {3, 1, 0}, {1.2, 1.2, 0}, {1, 3, 0}}),
      corners_shape(
          "U", {6, 4, 2, 3, 2, 4, 2, 3},
          {{0, 0, 0}, {3, 0, 0}, {3, 2, 0}, {2, 2, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}}),
      corners_shape("chevron", {6, 4, 4, 6, 2, 2},
                    {{0, 0, 0}, {2, 1, 0}, {4, 0, 0}, {3, 2, 0}, {2, 2.2, 0}, {1, 2, 0}}),
      corners_shape("crescent", {8, 2, 6, 2}, {{0, 0, 0}, {3, 0, 0}, {1.5, 0.8, 0}, {0, 2.5, 0}}),
      corners_shape("notched square", {4, 4, 2, 2, 4, 4},
                    {{0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {1.2, 2, 0}, {1, 1.4, 0}, {0.8, 2, 0}}),
      corners_shape("comb", {6, 3, 1, 2, 1, 2, 1, 2, 1, 3},
                    {{0, 0, 0},
                     {5, 0, 0},
                     {5, 2, 0},
                     {4, 2, 0},
                     {4, 1, 0},
                     {3, 1, 0},
                     {3, 2, 0},
                     {2, 2, 0},
                     {2, 1, 0},
                     {0, 1.2, 0}}),
  };
}

// ---- random simple polygons -----------------------------------------------------------------

inline double unit(std::mt19937& rng) { return (rng() >> 5) * (1.0 / 134217728.0); }  // [0, 1)
inline int uniform_int(std::mt19937& rng, int lo, int hi) {
  return lo + static_cast<int>(rng() % static_cast<unsigned>(hi - lo + 1));
}

inline double orient2(const Vec3& a, const Vec3& b, const Vec3& c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/// Distance from p to segment ab (x, y only).
inline double point_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double l2 = dx * dx + dy * dy;
  double t = l2 > 0 ? ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
}

inline bool segments_cross(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double o1 = orient2(a, b, c), o2 = orient2(a, b, d), o3 = orient2(c, d, a),
               o4 = orient2(c, d, b);
  return ((o1 > 0) != (o2 > 0)) && ((o3 > 0) != (o4 > 0));
}

/// A polygon is "well separated" when it is simple, counter-clockwise, every corner angle is
/// between `min_angle` and 360 degrees minus it, and no corner comes closer than `gap` times
/// the diameter to an edge it is not on: shapes an artist would call a hole, not a crack.
inline bool well_separated(const std::vector<Vec3>& c, double min_angle_deg, double gap) {
  const int n = static_cast<int>(c.size());
  double area = 0, diam = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3& a = c[i];
    const Vec3& b = c[(i + 1) % n];
    area += a[0] * b[1] - b[0] * a[1];
    for (int j = 0; j < n; ++j) diam = std::max(diam, std::hypot(a[0] - c[j][0], a[1] - c[j][1]));
  }
  if (!(area > 0)) return false;
  const double lo = min_angle_deg * std::numbers::pi / 180;
  for (int i = 0; i < n; ++i) {
    const Vec3& prev = c[(i + n - 1) % n];
    const Vec3& at = c[i];
    const Vec3& next = c[(i + 1) % n];
    // Interior angle: from (next - at) counter-clockwise to (prev - at).
    double ang = std::atan2(orient2(at, next, prev), (next[0] - at[0]) * (prev[0] - at[0]) +
                                                         (next[1] - at[1]) * (prev[1] - at[1]));
    if (ang < 0) ang += 2 * std::numbers::pi;
    if (ang < lo || ang > 2 * std::numbers::pi - lo) return false;
    for (int j = 0; j < n; ++j) {
      if (j == i || (j + 1) % n == i) continue;
      if (point_segment(at, c[j], c[(j + 1) % n]) < gap * diam) return false;
    }
    for (int j = i + 2; j < n; ++j) {
      if ((j + 1) % n == i) continue;
      if (segments_cross(at, next, c[j], c[(j + 1) % n])) return false;
    }
  }
  return true;
}

/// Star-shaped: n sorted random angles (gaps at least a fifth of the mean), radii in [0.3, 1].
inline std::vector<Vec3> random_star_polygon(std::mt19937& rng, int n) {
  while (true) {
    std::vector<double> a(n);
    for (double& x : a) x = 2 * std::numbers::pi * unit(rng);
    std::sort(a.begin(), a.end());
    bool ok = true;
    for (int i = 0; i < n; ++i) {
      const double gap = (i + 1 < n ? a[i + 1] : a[0] + 2 * std::numbers::pi) - a[i];
      ok = ok && gap > 0.2 * 2 * std::numbers::pi / n;
    }
    if (!ok) continue;
    std::vector<Vec3> c(n);
    for (int i = 0; i < n; ++i) {
      const double r = 0.3 + 0.7 * unit(rng);
      c[i] = {r * std::cos(a[i]), r * std::sin(a[i]), 0.0};
    }
    if (well_separated(c, 12, 0.03)) return c;
  }
}

/// A random walk of n - 1 steps (random direction, length 0.3..1) closed by a last edge, kept
/// when the polygon is simple and well separated (reversed when clockwise).
inline std::vector<Vec3> random_walk_polygon(std::mt19937& rng, int n) {
  while (true) {
    std::vector<Vec3> c(n);
    c[0] = {0, 0, 0};
    double heading = 2 * std::numbers::pi * unit(rng);
    for (int i = 1; i < n; ++i) {
      heading += (unit(rng) - 0.5) * 2.4;
      const double l = 0.3 + 0.7 * unit(rng);
      c[i] = {c[i - 1][0] + l * std::cos(heading), c[i - 1][1] + l * std::sin(heading), 0.0};
    }
    double area = 0;
    for (int i = 0; i < n; ++i) area += c[i][0] * c[(i + 1) % n][1] - c[(i + 1) % n][0] * c[i][1];
    if (area < 0) std::reverse(c.begin(), c.end());
    if (well_separated(c, 12, 0.03)) return c;
  }
}

/// Random side counts 1..max_side with an even total.
inline std::vector<int> random_counts(std::mt19937& rng, int n, int max_side) {
  while (true) {
    std::vector<int> l(n);
    int total = 0;
    for (int& x : l) total += (x = uniform_int(rng, 1, max_side));
    if (total % 2 == 0 && total >= 4) return l;
  }
}

/// Random simple polygons drawn from `rng`: `stars` star-shaped and `walks` random-walk ones
/// with N = 3..6 and counts 1..12, then `big_walks` random walks with N = 7..10 and counts
/// 1..8 (decompositions); named "star i", "walk i", "walk7+ i".
inline std::vector<Shape> random_simple_shapes(std::mt19937& rng, int stars, int walks,
                                               int big_walks) {
  std::vector<Shape> out;
  auto add = [&](const std::string& name, int i, int n, std::vector<Vec3> corners, int max) {
    out.push_back(corners_shape(name + " " + std::to_string(i), random_counts(rng, n, max),
                                std::move(corners)));
  };
  for (int i = 0; i < stars; ++i) {
    const int n = uniform_int(rng, 3, 6);
    add("star", i, n, random_star_polygon(rng, n), 12);
  }
  for (int i = 0; i < walks; ++i) {
    const int n = uniform_int(rng, 3, 6);
    add("walk", i, n, random_walk_polygon(rng, n), 12);
  }
  for (int i = 0; i < big_walks; ++i) {
    const int n = uniform_int(rng, 7, 10);
    add("walk7+", i, n, random_walk_polygon(rng, n), 8);
  }
  return out;
}

// ---- 3D --------------------------------------------------------------------------------------

/// Every boundary point of a corners shape with straight sides (as the core would place them).
inline std::vector<Vec3> side_points(const Shape& s) {
  const int n = static_cast<int>(s.sides.size());
  std::vector<Vec3> out;
  for (int i = 0; i < n; ++i) {
    const Vec3& a = s.boundary.points[i];
    const Vec3& b = s.boundary.points[(i + 1) % n];
    for (int j = 0; j < s.sides[i]; ++j) {
      const double t = double(j) / s.sides[i];
      out.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])});
    }
  }
  return out;
}

/// The shape's boundary points raised by a Gaussian bump (height `bump` times the diameter,
/// centred at a random point of the bounding box), then turned by a random rotation.
inline Shape lifted(const Shape& s, std::mt19937& rng, double bump) {
  std::vector<Vec3> pts = side_points(s);
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (const auto& p : pts) {
    for (int d = 0; d < 2; ++d) {
      lo[d] = std::min(lo[d], p[d]);
      hi[d] = std::max(hi[d], p[d]);
    }
  }
  const double diam = std::hypot(hi[0] - lo[0], hi[1] - lo[1]);
  const double cx = lo[0] + unit(rng) * (hi[0] - lo[0]), cy = lo[1] + unit(rng) * (hi[1] - lo[1]);
  const double sigma = 0.35 * diam;
  for (auto& p : pts) {
    const double r2 = (p[0] - cx) * (p[0] - cx) + (p[1] - cy) * (p[1] - cy);
    p[2] += bump * diam * std::exp(-r2 / (sigma * sigma));
  }
  // A random rotation: Euler angles about z, x, z.
  const double a = 2 * std::numbers::pi * unit(rng), b = std::numbers::pi * unit(rng),
               c = 2 * std::numbers::pi * unit(rng);
  auto rot_z = [](Vec3 p, double t) {
    return Vec3{std::cos(t) * p[0] - std::sin(t) * p[1], std::sin(t) * p[0] + std::cos(t) * p[1],
                p[2]};
  };
  auto rot_x = [](Vec3 p, double t) {
    return Vec3{p[0], std::cos(t) * p[1] - std::sin(t) * p[2],
                std::sin(t) * p[1] + std::cos(t) * p[2]};
  };
  for (auto& p : pts) p = rot_z(rot_x(rot_z(p, a), b), c);
  Shape out{s.name + " lifted", s.sides, {}};
  out.boundary.kind = BoundarySpec::Kind::kPoints;
  out.boundary.points = std::move(pts);
  return out;
}

inline Shape points_shape(std::string name, std::vector<int> sides, std::vector<Vec3> pts) {
  Shape s{std::move(name), std::move(sides), {}};
  s.boundary.kind = BoundarySpec::Kind::kPoints;
  s.boundary.points = std::move(pts);
  return s;
}

/// The square [-1, 1]^2 on the saddle z = x y (its sides are straight lines of the surface).
inline Shape saddle(std::vector<int> sides) {
  Shape flat = corners_shape("saddle", sides, {{-1, -1, 1}, {1, -1, -1}, {1, 1, 1}, {-1, 1, -1}});
  auto pts = side_points(flat);
  for (auto& p : pts) p[2] = p[0] * p[1];
  return points_shape("saddle", std::move(sides), std::move(pts));
}

/// A wavy loop on the unit sphere round the north pole (polar angle 50 degrees plus or minus
/// 15, three waves), corners spread evenly by angle, points by angle within each side.
inline Shape sphere_cap(std::vector<int> sides) {
  int total = 0;
  for (int l : sides) total += l;
  std::vector<Vec3> pts;
  for (int i = 0; i < total; ++i) {
    const double phi = 2 * std::numbers::pi * i / total;
    const double theta = (50 + 15 * std::sin(3 * phi)) * std::numbers::pi / 180;
    pts.push_back(
        {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)});
  }
  return points_shape("sphere cap", std::move(sides), std::move(pts));
}

/// The boundary of a strip wrapped 300 degrees round the unit cylinder (z in [0, 1]): its
/// projection to any plane is not simple, so the layout goes through the convex fallback.
/// Corners at (angle -150, z 0), (150, 0), (150, 1), (-150, 1).
inline Shape wrapped_strip(int around, int up) {
  std::vector<Vec3> pts;
  const double a0 = -150 * std::numbers::pi / 180, a1 = 150 * std::numbers::pi / 180;
  for (int j = 0; j < around; ++j) {
    const double a = a0 + (a1 - a0) * j / around;
    pts.push_back({std::cos(a), std::sin(a), 0.0});
  }
  for (int j = 0; j < up; ++j) pts.push_back({std::cos(a1), std::sin(a1), double(j) / up});
  for (int j = 0; j < around; ++j) {
    const double a = a1 + (a0 - a1) * j / around;
    pts.push_back({std::cos(a), std::sin(a), 1.0});
  }
  for (int j = 0; j < up; ++j) pts.push_back({std::cos(a0), std::sin(a0), 1.0 - double(j) / up});
  return points_shape("wrapped strip", {around, up, around, up}, std::move(pts));
}

// ---- admissibility ---------------------------------------------------------------------------

/// The loop projected to the plane of its Newell normal (x, y of the result; z = 0).
inline std::vector<Vec3> project_to_best_plane(const std::vector<Vec3>& loop) {
  const int n = static_cast<int>(loop.size());
  Vec3 nw{0, 0, 0};
  for (int i = 0; i < n; ++i) {
    const Vec3& a = loop[i];
    const Vec3& b = loop[(i + 1) % n];
    nw[0] += (a[1] - b[1]) * (a[2] + b[2]);
    nw[1] += (a[2] - b[2]) * (a[0] + b[0]);
    nw[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  const double l = std::sqrt(nw[0] * nw[0] + nw[1] * nw[1] + nw[2] * nw[2]);
  const Vec3 nn{nw[0] / l, nw[1] / l, nw[2] / l};
  Vec3 e1 = std::abs(nn[2]) < 0.9 ? Vec3{-nn[1], nn[0], 0} : Vec3{1, 0, 0};
  const double c = e1[0] * nn[0] + e1[1] * nn[1] + e1[2] * nn[2];
  for (int d = 0; d < 3; ++d) e1[d] -= c * nn[d];
  const double le = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
  for (double& x : e1) x /= le;
  const Vec3 e2{nn[1] * e1[2] - nn[2] * e1[1], nn[2] * e1[0] - nn[0] * e1[2],
                nn[0] * e1[1] - nn[1] * e1[0]};
  std::vector<Vec3> out;
  for (const auto& p : loop)
    out.push_back({p[0] * e1[0] + p[1] * e1[1] + p[2] * e1[2],
                   p[0] * e2[0] + p[1] * e2[1] + p[2] * e2[2], 0.0});
  return out;
}

/// A certificate that no fold-free positions exist: an edge of the topology joining two
/// boundary vertices (a chord, fixed by the boundary) that is not inside the boundary polygon
/// (it meets another boundary edge or point, or its midpoint is outside). Fold-free quads with
/// a fixed boundary tile the polygon, so each of their edges lies inside it. `boundary` holds
/// the boundary points in order from corner 0 (3D loops are projected to their Newell plane).
inline bool chord_leaves_polygon(const Topology& t, const std::vector<Vec3>& boundary) {
  const std::vector<Vec3> p = project_to_best_plane(boundary);
  const int nb = static_cast<int>(p.size());
  std::vector<int> at(t.num_vertices, -1);
  int k = 0;
  for (const auto& side : t.sides) {
    for (size_t j = 0; j + 1 < side.size(); ++j) at[side[j]] = k++;
  }
  auto inside = [&](double x, double y) {
    bool in = false;
    for (int i = 0; i < nb; ++i) {
      const Vec3& a = p[i];
      const Vec3& b = p[(i + 1) % nb];
      if ((a[1] > y) != (b[1] > y) && x < a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]))
        in = !in;
    }
    return in;
  };
  for (const auto& q : t.faces) {
    for (int e = 0; e < 4; ++e) {
      const int ia = at[q[e]], ib = at[q[(e + 1) % 4]];
      if (ia < 0 || ib < 0 || (ia + 1) % nb == ib || (ib + 1) % nb == ia) continue;
      const Vec3& a = p[ia];
      const Vec3& b = p[ib];
      if (!inside(0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]))) return true;
      for (int i = 0; i < nb; ++i) {
        const int j = (i + 1) % nb;
        if (i == ia || i == ib || j == ia || j == ib) continue;
        const double o1 = orient2(a, b, p[i]), o2 = orient2(a, b, p[j]);
        const double o3 = orient2(p[i], p[j], a), o4 = orient2(p[i], p[j], b);
        if (((o1 >= 0) != (o2 >= 0) || o1 == 0 || o2 == 0) && (o3 > 0) != (o4 > 0)) return true;
      }
    }
  }
  return false;
}

/// Whether no positions can fill this patch without a fold: a chord leaves the polygon
/// (chord_leaves_polygon), or every fold `report` counts is a quad whose four vertices all lie
/// on the boundary (fixed by it: in 3D such a quad can be twisted into a fold by the boundary
/// alone).
inline bool no_fold_free_fill(const Topology& t, const std::vector<Vec3>& boundary,
                              const QualityReport& report) {
  if (chord_leaves_polygon(t, boundary)) return true;
  if (report.inverted_faces.empty()) return false;
  std::vector<char> on_boundary(t.num_vertices, 0);
  for (const auto& side : t.sides) {
    for (int v : side) on_boundary[v] = 1;
  }
  for (int f : report.inverted_faces) {
    for (int v : t.faces[f]) {
      if (!on_boundary[v]) return false;
    }
  }
  return true;
}

}  // namespace qp::testing
