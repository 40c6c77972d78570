#pragma once
// Closed loops of the shapes a modeller meets, for the corner search's tests and benchmark:
// regular polygons with a given number of edges a side (an octagon, a decagon), circles,
// rounded polygons sampled evenly by arc length (a rounded triangle), an L, and a lifted
// pentagon (3D). Counter-clockwise around +z unless lifted.

#include <cmath>
#include <numbers>
#include <vector>

#include "qp/core/types.h"

namespace qp::testing {

/// A regular polygon of `n` corners on the unit circle (corner 0 at angle 0), `per` edges a
/// side, points evenly spaced along each side; `lift` raises each point by lift * (x^2 - y^2).
inline std::vector<Vec3> regular_loop(int n, int per, double lift = 0) {
  std::vector<Vec3> out;
  for (int k = 0; k < n; ++k) {
    const double a0 = 2 * std::numbers::pi * k / n, a1 = 2 * std::numbers::pi * (k + 1) / n;
    for (int j = 0; j < per; ++j) {
      const double t = static_cast<double>(j) / per;
      const double x = std::cos(a0) + (std::cos(a1) - std::cos(a0)) * t;
      const double y = std::sin(a0) + (std::sin(a1) - std::sin(a0)) * t;
      out.push_back({x, y, lift * (x * x - y * y)});
    }
  }
  return out;
}

/// `count` points evenly spaced on the unit circle.
inline std::vector<Vec3> circle_loop(int count) {
  std::vector<Vec3> out;
  for (int i = 0; i < count; ++i) {
    const double a = 2 * std::numbers::pi * i / count;
    out.push_back({std::cos(a), std::sin(a), 0});
  }
  return out;
}

/// A regular polygon of `n` corners (circumradius 1, corner 0 at the top) whose corners are
/// rounded by arcs of radius `radius`, sampled at `count` points evenly spaced by arc length
/// from the start of the first straight part.
inline std::vector<Vec3> rounded_loop(int n, double radius, int count) {
  struct Piece {
    double x0, y0, x1, y1;        // a straight part
    double cx, cy, start, sweep;  // or an arc (sweep > 0)
    double length;
  };
  std::vector<Piece> pieces;
  const double half = std::numbers::pi * (n - 2) / n / 2;  // half the interior angle
  const double cut = radius / std::tan(half);
  for (int k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * k / n + std::numbers::pi / 2;
    const double b = 2 * std::numbers::pi * (k + 1) / n + std::numbers::pi / 2;
    const double ax = std::cos(a), ay = std::sin(a), bx = std::cos(b), by = std::sin(b);
    const double len = std::hypot(bx - ax, by - ay), ux = (bx - ax) / len, uy = (by - ay) / len;
    Piece line{ax + ux * cut, ay + uy * cut, bx - ux * cut, by - uy * cut, 0, 0, 0, 0, 0};
    line.length = len - 2 * cut;
    pieces.push_back(line);
    const double cx = line.x1 - uy * radius, cy = line.y1 + ux * radius;
    Piece arc{0,
              0,
              0,
              0,
              cx,
              cy,
              std::atan2(line.y1 - cy, line.x1 - cx),
              2 * std::numbers::pi / n,
              radius * 2 * std::numbers::pi / n};
    pieces.push_back(arc);
  }
  double total = 0;
  for (const auto& p : pieces) total += p.length;
  std::vector<Vec3> out;
  for (int i = 0; i < count; ++i) {
    double s = total * i / count;
    for (size_t k = 0; k < pieces.size(); ++k) {
      const Piece& p = pieces[k];
      if (s > p.length && k + 1 < pieces.size()) {
        s -= p.length;
        continue;
      }
      const double t = p.length > 0 ? s / p.length : 0;
      if (p.sweep > 0) {
        const double a = p.start + t * p.sweep;
        out.push_back({p.cx + radius * std::cos(a), p.cy + radius * std::sin(a), 0});
      } else {
        out.push_back({p.x0 + (p.x1 - p.x0) * t, p.y0 + (p.y1 - p.y0) * t, 0});
      }
      break;
    }
  }
  return out;
}

/// An L of three 2 x 2 blocks of unit squares: 16 unit edges, five convex corners and one
/// notch (loop index 8, at (2, 2)).
inline std::vector<Vec3> l_loop() {
  const double path[6][2] = {{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}};
  std::vector<Vec3> out;
  for (int k = 0; k < 6; ++k) {
    const double* a = path[k];
    const double* b = path[(k + 1) % 6];
    const int edges = static_cast<int>(std::lround(std::hypot(b[0] - a[0], b[1] - a[1])));
    for (int j = 0; j < edges; ++j) {
      out.push_back({a[0] + (b[0] - a[0]) * j / edges, a[1] + (b[1] - a[1]) * j / edges, 0});
    }
  }
  return out;
}

}  // namespace qp::testing
