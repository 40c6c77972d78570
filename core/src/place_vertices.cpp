// Positions stage. The uniform Laplacian of the interior vertices is assembled straight from
// the quad arrays (each interior edge appears once per direction as a face halfedge) and
// factorised once with a simplicial LDL^T for all three coordinates.
#include "qp/core/place_vertices.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace qp {
namespace {

Vec3 lerp(const Vec3& a, const Vec3& b, double s) {
  return {a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]), a[2] + s * (b[2] - a[2])};
}

std::vector<Vec3> regular_polygon(int n) {
  std::vector<Vec3> c(n);
  for (int i = 0; i < n; ++i) {
    const double theta =
        2.0 * std::numbers::pi * i / n - std::numbers::pi / 2 - std::numbers::pi / n;
    c[i] = {std::cos(theta), std::sin(theta), 0.0};
  }
  return c;
}

std::vector<Vec3> straight_sides(const std::vector<int>& sides, const std::vector<Vec3>& corners) {
  const int n = static_cast<int>(sides.size());
  std::vector<Vec3> out;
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
      const double theta = (2.0 * j / sides[i] - 1.0) * std::numbers::pi / 3.0;
      if (i == 0) {
        out.push_back({std::sin(theta), 0.5 - std::cos(theta), 0.0});
      } else {
        out.push_back({-std::sin(theta), std::cos(theta) - 0.5, 0.0});
      }
    }
  }
  return out;
}

}  // namespace

Result<std::vector<Vec3>> boundary_positions(const std::vector<int>& sides,
                                             const BoundarySpec& spec) {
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

std::vector<Vec3> place_vertices(const Topology& topology, const std::vector<Vec3>& boundary) {
  const int nv = topology.num_vertices;
  std::vector<Vec3> pos(nv, Vec3{0, 0, 0});
  // unknown[v] = index among interior vertices, or -1 for boundary vertices.
  std::vector<int> unknown(nv, 0);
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

  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(topology.faces.size() * 8);
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m, 3);
  for (const auto& q : topology.faces) {
    for (int k = 0; k < 4; ++k) {
      const int a = q[k], c = q[(k + 1) % 4];
      const int ia = unknown[a];
      if (ia < 0) continue;
      triplets.emplace_back(ia, ia, 1.0);
      const int ic = unknown[c];
      if (ic >= 0) {
        triplets.emplace_back(ia, ic, -1.0);
      } else {
        for (int d = 0; d < 3; ++d) rhs(ia, d) += pos[c][d];
      }
    }
  }
  Eigen::SparseMatrix<double> lap(m, m);
  lap.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(lap);
  if (solver.info() != Eigen::Success) throw std::runtime_error("Laplacian factorisation failed");
  Eigen::MatrixXd x = solver.solve(rhs);
  for (int v = 0; v < nv; ++v) {
    if (unknown[v] >= 0) pos[v] = {x(unknown[v], 0), x(unknown[v], 1), x(unknown[v], 2)};
  }
  return pos;
}

}  // namespace qp
