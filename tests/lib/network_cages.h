#pragma once
// Patch networks made in code for the network tests and benchmarks: planar grids of quads
// with some split into triangles and some pairs merged into hexagons, subdivided cube
// surfaces (closed), and random count programs with chains of two-sided patches.

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "qp/core/network/counts.h"
#include "qp/core/network/network.h"

namespace qp::testing {

/// A planar nx-by-ny grid of unit cells, corners jittered by up to `jitter`; a cell is split
/// into two triangles with probability `triangles`, and a cell merged with its right
/// neighbour into a hexagon with probability `hexagons` (both counter-clockwise).
inline NetworkRequest grid_network(int nx, int ny, double jitter, unsigned seed,
                                   double triangles = 0, double hexagons = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter), coin(0, 1);
  NetworkRequest r;
  const auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      const bool border = i == 0 || j == 0 || i == nx || j == ny;
      r.vertices.push_back({i + (border ? 0 : u(rng)), j + (border ? 0 : u(rng)), 0});
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (i + 1 < nx && coin(rng) < hexagons) {
        const int b2 = id(i + 2, j), c2 = id(i + 2, j + 1);
        r.patches.push_back({a, b, b2, c2, c, d});
        ++i;
      } else if (coin(rng) < triangles) {
        r.patches.push_back({a, b, c});
        r.patches.push_back({a, c, d});
      } else {
        r.patches.push_back({a, b, c, d});
      }
    }
  }
  return r;
}

/// The surface of the cube [0, n]^3 cut into n x n unit quads per face, oriented outwards.
inline NetworkRequest cube_network(int n) {
  NetworkRequest r;
  std::vector<std::array<int, 3>> keys;
  const auto vertex = [&](int x, int y, int z) {
    const std::array<int, 3> k{x, y, z};
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] == k) return static_cast<int>(i);
    }
    keys.push_back(k);
    r.vertices.push_back({double(x), double(y), double(z)});
    return static_cast<int>(keys.size()) - 1;
  };
  // Each face: origin o, two axes u, v with u x v the outward normal.
  struct Face {
    std::array<int, 3> o, u, v;
  };
  const Face faces[] = {
      {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}},  // z = 0, normal -z
      {{0, 0, n}, {1, 0, 0}, {0, 1, 0}},  // z = n
      {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}},  // y = 0, normal -y
      {{0, n, 0}, {0, 0, 1}, {1, 0, 0}},  // y = n
      {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}},  // x = 0, normal -x
      {{n, 0, 0}, {0, 1, 0}, {0, 0, 1}},  // x = n
  };
  for (const Face& f : faces) {
    const auto at = [&](int i, int j) {
      return vertex(f.o[0] + i * f.u[0] + j * f.v[0], f.o[1] + i * f.u[1] + j * f.v[1],
                    f.o[2] + i * f.u[2] + j * f.v[2]);
    };
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) {
        r.patches.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      }
    }
  }
  return r;
}

/// A random count program: `num_patches` patches of 3..6 sides glued at random along
/// shared curves (each curve in one or two patches), then chains of two-sided patches
/// inserted into some curves; targets in [0.3, 4.3], a few curves fixed.
inline CountProblem random_counts(int num_patches, int lenses, unsigned seed,
                                  double fixed_share = 0.1) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> sides(3, 6);
  std::uniform_real_distribution<double> coin(0, 1), target(0.3, 4.3);
  CountProblem pb;
  std::vector<int> open;  // curves so far in one patch
  for (int p = 0; p < num_patches; ++p) {
    const int n = sides(rng);
    std::vector<int> list;
    for (int k = 0; k < n; ++k) {
      if (!open.empty() && coin(rng) < 0.6) {
        std::uniform_int_distribution<std::size_t> pick(0, open.size() - 1);
        const std::size_t i = pick(rng);
        const int c = open[i];
        if (std::find(list.begin(), list.end(), c) == list.end()) {
          list.push_back(c);
          open.erase(open.begin() + static_cast<long>(i));
          continue;
        }
      }
      const int c = static_cast<int>(pb.targets.size());
      pb.targets.push_back(target(rng));
      list.push_back(c);
      open.push_back(c);
    }
    pb.patch_curves.push_back(list);
  }
  // Chains of two-sided patches: curve c becomes c, c1, ..., ck with k lenses between.
  for (int l = 0; l < lenses; ++l) {
    std::uniform_int_distribution<int> pick(0, static_cast<int>(pb.targets.size()) - 1);
    const int c = pick(rng);
    int owner = -1;
    for (std::size_t p = 0; p < pb.patch_curves.size(); ++p) {
      auto& list = pb.patch_curves[p];
      if (list.size() > 2 && std::find(list.begin(), list.end(), c) != list.end()) {
        owner = static_cast<int>(p);
      }
    }
    if (owner < 0) continue;
    const int k = 1 + static_cast<int>(coin(rng) * 3);
    int previous = c;
    for (int i = 0; i < k; ++i) {
      const int next = static_cast<int>(pb.targets.size());
      pb.targets.push_back(coin(rng) < 0.5 ? target(rng) : 0.4 + 0.3 * coin(rng));
      pb.patch_curves.push_back({previous, next});
      previous = next;
    }
    for (int& x : pb.patch_curves[owner]) {
      if (x == c) x = previous;
    }
  }
  const std::size_t curves = pb.targets.size();
  pb.fixed.assign(curves, 0);
  pb.previous.assign(curves, 0);
  for (std::size_t c = 0; c < curves; ++c) {
    if (coin(rng) < fixed_share) pb.fixed[c] = 1 + static_cast<int>(coin(rng) * 4);
  }
  return pb;
}

}  // namespace qp::testing
