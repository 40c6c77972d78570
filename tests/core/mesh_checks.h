#pragma once
// Independent validity checks of a quadrangulated patch, used by every sweep. They rebuild
// edges and the boundary loop from the faces alone and do not trust the core's bookkeeping.

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "qp/core/types.h"

namespace qp::testing {

/// Irregular vertices recomputed by counting distinct edges (paper valence).
inline std::vector<Singularity> recount_singularities(int num_vertices,
                                                      const std::vector<Quad>& faces,
                                                      const std::vector<int>& corners,
                                                      const std::vector<std::vector<int>>& sides) {
  std::set<std::pair<int, int>> edges;
  for (const auto& q : faces) {
    const int size = face_size(q);
    for (int k = 0; k < size; ++k) {
      int a = q[k], b = q[(k + 1) % size];
      edges.insert({std::min(a, b), std::max(a, b)});
    }
  }
  std::vector<int> deg(num_vertices, 0);
  for (auto [a, b] : edges) {
    ++deg[a];
    ++deg[b];
  }
  std::vector<int> bonus(num_vertices, 0);
  for (const auto& s : sides) {
    for (int v : s) bonus[v] = 1;
  }
  for (int c : corners) bonus[c] = 2;
  std::vector<Singularity> out;
  for (int v = 0; v < num_vertices; ++v) {
    if (deg[v] + bonus[v] != 4) out.push_back({v, deg[v] + bonus[v]});
  }
  return out;
}

/// Checks everything the core sweep requires; returns an empty string when valid, else why not.
/// Faces are quads; `triangles` of them may be triangles (an odd loop's fill has one).
inline std::string check_patch(const std::vector<int>& requested, int num_vertices,
                               const std::vector<Quad>& faces, const std::vector<int>& corners,
                               const std::vector<std::vector<int>>& sides,
                               const std::vector<Singularity>& reported, int triangles = 0) {
  const int n = static_cast<int>(requested.size());
  if (faces.empty()) return "no faces";
  std::vector<int> used(num_vertices, 0);
  std::map<std::pair<int, int>, int> halfedges;  // directed edge -> count
  int seen_triangles = 0;
  for (const auto& q : faces) {
    const int size = face_size(q);
    seen_triangles += size == 3;
    std::set<int> distinct(q.begin(), q.begin() + size);
    if (static_cast<int>(distinct.size()) != size) return "degenerate face";
    for (int k = 0; k < size; ++k) {
      if (q[k] < 0 || q[k] >= num_vertices) return "vertex id out of range";
      used[q[k]] = 1;
      if (++halfedges[{q[k], q[(k + 1) % size]}] > 1)
        return "a directed edge is used twice (inconsistent orientation or non-manifold)";
    }
  }
  if (seen_triangles != triangles)
    return std::to_string(seen_triangles) + " triangles, wanted " + std::to_string(triangles);
  for (int v = 0; v < num_vertices; ++v) {
    if (!used[v]) return "isolated vertex " + std::to_string(v);
  }
  std::set<std::pair<int, int>> edges;
  std::map<int, int> boundary_next;  // boundary loop, walked with the interior on the left
  for (const auto& [h, count] : halfedges) {
    edges.insert({std::min(h.first, h.second), std::max(h.first, h.second)});
    if (!halfedges.count({h.second, h.first})) {
      if (boundary_next.count(h.first))
        return "boundary is not a simple loop (vertex " + std::to_string(h.first) + ")";
      boundary_next[h.first] = h.second;
    }
  }
  const long long euler = static_cast<long long>(num_vertices) -
                          static_cast<long long>(edges.size()) +
                          static_cast<long long>(faces.size());
  if (euler != 1) return "Euler characteristic " + std::to_string(euler) + " != 1";
  // One boundary loop holding every boundary halfedge.
  if (boundary_next.empty()) return "no boundary";
  int start = boundary_next.begin()->first, v = start;
  size_t steps = 0;
  do {
    auto it = boundary_next.find(v);
    if (it == boundary_next.end()) return "boundary loop is broken";
    v = it->second;
    ++steps;
  } while (v != start && steps <= boundary_next.size());
  if (v != start || steps != boundary_next.size()) return "more than one boundary loop";
  // Sides: consecutive boundary edges from corner i to corner i+1, in the loop's order.
  if (static_cast<int>(corners.size()) != n || static_cast<int>(sides.size()) != n)
    return "wrong number of corners/sides";
  long long total = 0;
  for (int i = 0; i < n; ++i) {
    const auto& s = sides[i];
    if (static_cast<int>(s.size()) != requested[i] + 1) {
      return "side " + std::to_string(i) + " has " + std::to_string(s.size() - 1) +
             " edges, wanted " + std::to_string(requested[i]);
    }
    if (s.front() != corners[i] || s.back() != corners[(i + 1) % n])
      return "side " + std::to_string(i) + " does not run corner to corner";
    for (size_t k = 0; k + 1 < s.size(); ++k) {
      auto it = boundary_next.find(s[k]);
      if (it == boundary_next.end() || it->second != s[k + 1])
        return "side " + std::to_string(i) + " is not along the CCW boundary";
    }
    total += requested[i];
  }
  if (static_cast<long long>(boundary_next.size()) != total)
    return "boundary is longer than the sides";
  std::set<int> corner_set(corners.begin(), corners.end());
  if (static_cast<int>(corner_set.size()) != n) return "corners repeat";
  auto expected = recount_singularities(num_vertices, faces, corners, sides);
  if (expected != reported) return "reported singularities differ from the connectivity";
  return {};
}

}  // namespace qp::testing
