// Odd loops: fill the even patch with one edge more on the longest side, then merge the
// vertex that edge added. See the header.
#include "qp/core/geometry/odd_loops.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/vec3_ops.h"

namespace qp {
namespace {

using vec3::cross;
using vec3::dot;
using vec3::norm;
using vec3::sub;
Vec3 midpoint(const Vec3& a, const Vec3& b) {
  return {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
}

// Smallest corner sine (cross . n / lengths) of a polygon against its own Newell normal: how
// well shaped the faces are that a merge leaves (-1 for a degenerate one).
double worst_corner(const std::vector<Vec3>& p) {
  const int k = static_cast<int>(p.size());
  Vec3 n{0, 0, 0};
  for (int i = 0; i < k; ++i) {
    const Vec3 c = cross(p[i], p[(i + 1) % k]);
    for (int d = 0; d < 3; ++d) n[d] += c[d];
  }
  const double ln = norm(n);
  if (!(ln > 0)) return -1.0;
  double worst = 1.0;
  for (int i = 0; i < k; ++i) {
    const Vec3 e1 = sub(p[(i + 1) % k], p[i]), e2 = sub(p[(i + k - 1) % k], p[i]);
    const double l = norm(e1) * norm(e2);
    worst = std::min(worst, l > 0 ? dot(cross(e1, e2), n) / (l * ln) : -1.0);
  }
  return worst;
}

}  // namespace

std::optional<OddFill> plan_odd_fill(const std::vector<int>& sides) {
  long long total = 0;
  for (int l : sides) total += l;
  if (sides.empty() || total % 2 == 0) return std::nullopt;
  OddFill plan;
  plan.sides = sides;
  plan.side = static_cast<int>(std::max_element(sides.begin(), sides.end()) - sides.begin());
  plan.extended = sides;
  ++plan.extended[plan.side];
  int offset = 0;
  for (int i = 0; i < plan.side; ++i) offset += sides[i];
  plan.added = offset + sides[plan.side] / 2 + 1;
  return plan;
}

Result<BoundarySpec> extend_boundary(const BoundarySpec& spec, const OddFill& plan,
                                     Geometry geometry) {
  auto points = boundary_positions(plan.sides, spec, geometry);
  if (!points) return points.error();
  const size_t total = points->size();
  auto insert_mid = [&](std::vector<Vec3>& list) {
    const Vec3 mid = midpoint(list[plan.added - 1], list[plan.added % total]);
    list.insert(list.begin() + plan.added, mid);
  };
  BoundarySpec out;
  out.kind = BoundarySpec::Kind::kPoints;
  out.points = std::move(*points);
  insert_mid(out.points);
  out.ring = spec.ring;
  if (out.ring.size() == total) insert_mid(out.ring);  // a wrong count is reported later
  return out;
}

int merge_added_vertex(QuadMesh& mesh, const OddFill& plan) {
  const int s = plan.side;
  const int m = plan.sides[s] / 2;  // the added vertex sits at position m + 1 of side s
  std::vector<int>& side = mesh.sides[s];
  const int x = side[m + 1];
  const int neighbour[2] = {side[m], side[m + 2]};

  // Faces that hold x, and what each merge would make of them.
  std::vector<int> around;
  for (int f = 0; f < static_cast<int>(mesh.faces.size()); ++f) {
    if (std::find(mesh.faces[f].begin(), mesh.faces[f].end(), x) != mesh.faces[f].end())
      around.push_back(f);
  }
  auto merged = [&](const Quad& q, int into) {
    std::vector<int> out;
    for (int v : q) {
      if (v == kNoVertex) continue;
      const int w = v == x ? into : v;
      if (std::find(out.begin(), out.end(), w) == out.end()) out.push_back(w);
    }
    return out;
  };
  int best = 0;
  double best_score = -std::numeric_limits<double>::infinity();
  for (int t = 0; t < 2; ++t) {
    double score = 1.0;
    int triangles = 0;
    for (int f : around) {
      const std::vector<int> face = merged(mesh.faces[f], neighbour[t]);
      if (face.size() < 3) score = -2.0;
      triangles += face.size() == 3;
      std::vector<Vec3> p;
      for (int v : face) p.push_back(mesh.vertices[v]);
      if (face.size() >= 3) score = std::min(score, worst_corner(p));
    }
    if (triangles != 1) score = -3.0;
    if (score > best_score + 1e-12) {
      best_score = score;
      best = t;
    }
  }
  const int into = neighbour[best];
  int triangle = -1;
  for (int f : around) {
    const std::vector<int> face = merged(mesh.faces[f], into);
    Quad q{kNoVertex, kNoVertex, kNoVertex, kNoVertex};
    std::copy(face.begin(), face.end(), q.begin());
    if (face.size() == 3) triangle = f;
    mesh.faces[f] = q;
  }
  // Remove x: ids above it move down by one.
  auto renumber = [&](int v) { return v > x ? v - 1 : v; };
  for (auto& q : mesh.faces) {
    for (int& v : q) {
      if (v != kNoVertex) v = renumber(v);
    }
  }
  side.erase(side.begin() + m + 1);
  for (auto& sd : mesh.sides) {
    for (int& v : sd) v = renumber(v);
  }
  for (int& c : mesh.corners) c = renumber(c);
  mesh.vertices.erase(mesh.vertices.begin() + x);
  return triangle;
}

}  // namespace qp
