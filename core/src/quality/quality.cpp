// Mesh quality stage: scaled Jacobians against each quad's patch-oriented Newell normal,
// folds, forced non-convex quads at reflex boundary vertices, straight corners and valences.
#include "qp/core/quality/quality.h"

#include <algorithm>
#include <cmath>

#include "geometry/vec3_ops.h"

namespace qp {
namespace {

using vec3::cross;
using vec3::dot;
using vec3::norm;
using vec3::sub;

using vec3::newell;

Vec3 unit_or(const Vec3& v, const Vec3& fallback) {
  const double l = norm(v);
  if (!(l > 1e-300)) return fallback;
  return {v[0] / l, v[1] / l, v[2] / l};
}

// Boundary vertex ids in order from corner 0 (each once).
std::vector<int> boundary_loop(const QuadMesh& mesh) {
  std::vector<int> loop;
  for (const auto& side : mesh.sides) {
    for (size_t k = 0; k + 1 < side.size(); ++k) loop.push_back(side[k]);
  }
  return loop;
}

// Scaled Jacobian of corner `at` with edges to `next` and `prev`, against unit normal n.
double corner_value(const Vec3& at, const Vec3& next, const Vec3& prev, const Vec3& n) {
  const Vec3 e1 = sub(next, at), e2 = sub(prev, at);
  const double l = norm(e1) * norm(e2);
  if (!(l > 0)) return -1.0;
  return dot(cross(e1, e2), n) / l;
}

}  // namespace

double quad_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                    const Vec3& normal) {
  const Vec3 p[4] = {a, b, c, d};
  Vec3 n = unit_or(newell([&](int i) -> const Vec3& { return p[i]; }, 4), normal);
  if (dot(n, normal) < 0) n = {-n[0], -n[1], -n[2]};
  double q = 1.0;
  for (int i = 0; i < 4; ++i)
    q = std::min(q, corner_value(p[i], p[(i + 1) % 4], p[(i + 3) % 4], n));
  return q;
}

namespace {

// The patch normal from the boundary loop and each face's Newell vector (parallel to
// mesh.faces).
Vec3 patch_normal_of(const QuadMesh& mesh, const std::vector<int>& loop,
                     const std::vector<Vec3>& face_newell) {
  Vec3 n = newell([&](int i) -> const Vec3& { return mesh.vertices[loop[i]]; },
                  static_cast<int>(loop.size()));
  const double loop_area = norm(n);
  Vec3 faces{0, 0, 0};
  double face_area = 0;
  for (const Vec3& f : face_newell) {
    for (int d = 0; d < 3; ++d) faces[d] += f[d];
    face_area += norm(f);
  }
  // A loop that encloses next to nothing seen along its own normal (a saddle, a closed tube
  // end) does not orient the patch; the faces' sum does.
  if (!(loop_area > 1e-3 * face_area)) n = faces;
  return unit_or(n, Vec3{0, 0, 1});
}

std::vector<Vec3> face_newells(const QuadMesh& mesh) {
  std::vector<Vec3> out;
  out.reserve(mesh.faces.size());
  for (const auto& q : mesh.faces) {
    // The vertex count as a constant, so that the cyclic successor needs no division.
    const auto at = [&](int i) -> const Vec3& { return mesh.vertices[q[i]]; };
    out.push_back(face_size(q) == 4 ? newell(at, 4) : newell(at, 3));
  }
  return out;
}

}  // namespace

Vec3 patch_normal(const QuadMesh& mesh) {
  return patch_normal_of(mesh, boundary_loop(mesh), face_newells(mesh));
}

QualityReport measure_quality(const QuadMesh& mesh) {
  QualityReport r;
  const int nv = static_cast<int>(mesh.vertices.size());
  const std::vector<int> loop = boundary_loop(mesh);
  const std::vector<Vec3> face_newell = face_newells(mesh);
  const Vec3 normal = patch_normal_of(mesh, loop, face_newell);

  // Valence (paper convention) and, per boundary vertex, how many quads hold it; `kind` is 2
  // on a corner, 1 elsewhere on the boundary, 0 inside.
  std::vector<int> faces_at(nv, 0);
  for (const auto& q : mesh.faces) {
    for (int k = 0; k < face_size(q); ++k) ++faces_at[q[k]];
  }
  std::vector<char> kind(nv, 0);
  for (int v : loop) kind[v] = 1;
  for (int c : mesh.corners) kind[c] = 2;
  for (int v = 0; v < nv; ++v) {
    const int allowance = kind[v] == 2 ? 3 : (kind[v] == 1 ? 2 : 0);
    if (faces_at[v] > 0 || allowance > 0)
      r.max_valence = std::max(r.max_valence, faces_at[v] + allowance);
    if (kind[v] == 1 && faces_at[v] == 1) ++r.straight_corners;
  }

  double sum = 0;
  int quads = 0;
  for (int f = 0; f < static_cast<int>(mesh.faces.size()); ++f) {
    const Quad& q = mesh.faces[f];
    if (face_size(q) == 3) {  // an odd loop's triangle: counted, not measured as a quad
      ++r.triangles;
      continue;
    }
    ++quads;
    const Vec3& nq_raw = face_newell[f];
    const double signed_area = 0.5 * dot(nq_raw, normal);
    Vec3 n = unit_or(nq_raw, normal);
    if (dot(n, normal) < 0) n = {-n[0], -n[1], -n[2]};
    // Edge i runs from corner i to corner i + 1; corner i's edges are edge i and the reverse
    // of edge i - 1 (negation is exact, so this is corner_value's arithmetic with each edge
    // length computed once).
    Vec3 edge[4];
    double length[4];
    for (int i = 0; i < 4; ++i) {
      edge[i] = sub(mesh.vertices[q[(i + 1) % 4]], mesh.vertices[q[i]]);
      length[i] = norm(edge[i]);
    }
    double quality = 1.0;
    bool unforced_negative = false, forced_negative = false, free_poor = false;
    for (int i = 0; i < 4; ++i) {
      const int before = (i + 3) % 4;
      const Vec3& e1 = edge[i];
      const Vec3 e2{-edge[before][0], -edge[before][1], -edge[before][2]};
      const double l = length[i] * length[before];
      const double v = !(l > 0) ? -1.0 : dot(cross(e1, e2), n) / l;
      quality = std::min(quality, v);
      if (v < kPoorQuality && !(kind[q[i]] && kind[q[(i + 1) % 4]] && kind[q[before]]))
        free_poor = true;
      if (v < -kStraightTolerance) {
        // Forced: the quad is the only one at this boundary vertex, so its corner there is the
        // boundary's own angle, negative only where the boundary turns clockwise (a reflex
        // vertex; in 3D seen along this quad's normal, since a side bent out of the surface is
        // straight to within its bending there).
        if (kind[q[i]] && faces_at[q[i]] == 1) {
          forced_negative = true;
        } else {
          unforced_negative = true;
        }
      }
    }
    sum += quality;
    if (!(signed_area > 0) || unforced_negative) {
      ++r.inverted_quads;
      r.inverted_faces.push_back(f);
    } else if (forced_negative) {
      ++r.forced_nonconvex_quads;
      r.forced_nonconvex_faces.push_back(f);
    }
    if (quality < kPoorQuality) {
      ++r.poor_quads;
      r.poor_faces.push_back(f);
      if (free_poor) ++r.free_poor_quads;
    }
    r.min_scaled_jacobian = std::min(r.min_scaled_jacobian, quality);
  }
  if (quads > 0) r.mean_scaled_jacobian = sum / static_cast<double>(quads);
  return r;
}

}  // namespace qp
