// Mesh quality stage: scaled Jacobians against each quad's patch-oriented Newell normal,
// folds, forced non-convex quads at reflex boundary vertices, straight corners and valences.
#include "qp/core/quality/quality.h"

#include <algorithm>
#include <cmath>
#include <vector>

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

// Boundary vertex ids in order from corner 0 (each once), into `loop`.
void boundary_loop(const QuadMesh& mesh, std::vector<int>& loop) {
  size_t size = 0;
  for (const auto& side : mesh.sides) size += side.empty() ? 0 : side.size() - 1;
  loop.clear();
  loop.reserve(size);
  for (const auto& side : mesh.sides) {
    for (size_t k = 0; k + 1 < side.size(); ++k) loop.push_back(side[k]);
  }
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

// Each face's Newell vector, parallel to mesh.faces, into `out`.
void face_newells(const QuadMesh& mesh, std::vector<Vec3>& out) {
  out.resize(mesh.faces.size());
  Vec3* to = out.data();
  for (const auto& q : mesh.faces) {
    // The vertex count as a constant, so that the cyclic successor needs no division.
    const auto at = [&](int i) -> const Vec3& { return mesh.vertices[q[i]]; };
    *to++ = face_size(q) == 4 ? newell(at, 4) : newell(at, 3);
  }
}

// measure_quality's arrays, kept per thread so that a small patch's report allocates only the
// face lists it returns; a thread drops them after a large mesh instead of keeping its memory.
struct Scratch {
  std::vector<int> loop, faces_at;
  std::vector<char> kind;
  std::vector<Vec3> face_newell;
  std::vector<double> face_newell_z;

  static constexpr size_t kKeep = 1 << 14;  // vertices or faces
  void trim() {
    if (faces_at.size() > kKeep || face_newell.size() > kKeep || face_newell_z.size() > kKeep)
      *this = Scratch{};
  }
};

// A quad's four corner scaled Jacobians and whether its area along the patch normal is
// positive.
struct QuadCorners {
  double value[4];
  bool positive_area;
};

// The corners of quad `q` with Newell vector `nq_raw`, oriented by the unit patch normal.
// Edge i runs from corner i to corner i + 1; corner i's edges are edge i and the reverse of
// edge i - 1. Negation is exact, so cross(edge i, -edge (i - 1)) is cross(edge (i - 1), edge i)
// bit for bit: corner_value's arithmetic with each edge and length computed once.
QuadCorners quad_corners(const Vec3* x, const Quad& q, const Vec3& nq_raw, const Vec3& normal) {
  QuadCorners out;
  out.positive_area = 0.5 * dot(nq_raw, normal) > 0;
  Vec3 n = unit_or(nq_raw, normal);
  if (dot(n, normal) < 0) n = {-n[0], -n[1], -n[2]};
  Vec3 edge[4];
  double length[4];
  for (int i = 0; i < 4; ++i) {
    edge[i] = sub(x[q[(i + 1) & 3]], x[q[i]]);
    length[i] = norm(edge[i]);
  }
  for (int i = 0; i < 4; ++i) {
    const int before = (i + 3) & 3;
    const double l = length[i] * length[before];
    out.value[i] = !(l > 0) ? -1.0 : dot(cross(edge[before], edge[i]), n) / l;
  }
  return out;
}

// quad_corners for a mesh in the plane z = 0 (in_plane_z0),
// from the z component `nz_raw` of the quad's Newell vector and that of the patch normal (whose
// x and y are then zeros). Each x and y term of quad_corners' dot products and norms is then a
// signed zero, and adding a zero to a nonzero number leaves it exactly as it is, so wherever a
// corner's product is nonzero and finite this is quad_corners' value bit for bit; false where
// it may not be (a zero, whose sign the dropped terms decide, or a degenerate edge or normal):
// the caller then asks quad_corners.
bool planar_quad_corners(const Vec3* x, const Quad& q, double nz_raw, double normal_z,
                         QuadCorners& out) {
  const double area = std::sqrt(nz_raw * nz_raw);  // norm() of the Newell vector
  if (!(area > 1e-300)) return false;
  double nz = nz_raw / area;
  if (nz * normal_z < 0) nz = -nz;
  out.positive_area = 0.5 * (nz_raw * normal_z) > 0;
  double ex[4], ey[4], length[4];
  for (int i = 0; i < 4; ++i) {
    const Vec3& from = x[q[i]];
    const Vec3& to = x[q[(i + 1) & 3]];
    ex[i] = to[0] - from[0];
    ey[i] = to[1] - from[1];
    length[i] = std::sqrt(ex[i] * ex[i] + ey[i] * ey[i]);
  }
  for (int i = 0; i < 4; ++i) {
    const int before = (i + 3) & 3;
    const double l = length[i] * length[before];
    const double along = (ex[before] * ey[i] - ey[before] * ex[i]) * nz;
    if (!(l > 0) || !(along != 0)) return false;
    out.value[i] = along / l;
  }
  return true;
}

// Whether every vertex lies in the plane z = 0, with coordinates small enough that nothing
// planar_quad_corners computes overflows (so that a zero times any of it is a zero).
bool in_plane_z0(const QuadMesh& mesh) {
  constexpr double kBound = 1e50;
  for (const Vec3& p : mesh.vertices) {
    if (p[2] != 0.0 || !(std::abs(p[0]) < kBound) || !(std::abs(p[1]) < kBound)) return false;
  }
  return true;
}

// The z component of newell(at, count), the same terms in the same order.
template <int kCount, class At>
double newell_z(const At& at) {
  double z = 0;
  for (int i = 0; i < kCount; ++i) {
    const Vec3& a = at(i);
    const Vec3& b = at((i + 1) % kCount);
    z += (a[0] - b[0]) * (a[1] + b[1]);
  }
  return z;
}

}  // namespace

Vec3 patch_normal(const QuadMesh& mesh) {
  std::vector<int> loop;
  std::vector<Vec3> face_newell;
  boundary_loop(mesh, loop);
  face_newells(mesh, face_newell);
  return patch_normal_of(mesh, loop, face_newell);
}

QualityReport measure_quality(const QuadMesh& mesh) {
  thread_local Scratch scratch;
  QualityReport r;
  const int nv = static_cast<int>(mesh.vertices.size());
  const int nf = static_cast<int>(mesh.faces.size());
  const Vec3* x = mesh.vertices.data();
  std::vector<int>& loop = scratch.loop;
  boundary_loop(mesh, loop);

  // The patch normal. A mesh in the plane z = 0 needs only the z components of the faces'
  // Newell vectors (their norms are those of the whole vectors), as long as the loop orients
  // the patch; otherwise, and for any other mesh, every face's whole Newell vector.
  bool planar = in_plane_z0(mesh);
  Vec3 normal{0, 0, 1};
  std::vector<double>& face_newell_z = scratch.face_newell_z;
  std::vector<Vec3>& face_newell = scratch.face_newell;
  if (planar) {
    face_newell_z.resize(nf);
    double face_area = 0;
    for (int f = 0; f < nf; ++f) {
      const Quad& q = mesh.faces[f];
      const auto at = [&](int i) -> const Vec3& { return x[q[i]]; };
      const double z = face_size(q) == 4 ? newell_z<4>(at) : newell_z<3>(at);
      face_newell_z[f] = z;
      face_area += std::sqrt(z * z);
    }
    const Vec3 n =
        newell([&](int i) -> const Vec3& { return x[loop[i]]; }, static_cast<int>(loop.size()));
    planar = norm(n) > 1e-3 * face_area;
    if (planar) normal = unit_or(n, Vec3{0, 0, 1});
  }
  if (!planar) {
    face_newells(mesh, face_newell);
    normal = patch_normal_of(mesh, loop, face_newell);
  }

  // Valence (paper convention) and, per boundary vertex, how many quads hold it; `kind` is 2
  // on a corner, 1 elsewhere on the boundary, 0 inside.
  std::vector<int>& faces_at = scratch.faces_at;
  faces_at.assign(nv, 0);
  for (const auto& q : mesh.faces) {
    for (int k = 0; k < face_size(q); ++k) ++faces_at[q[k]];
  }
  std::vector<char>& kind = scratch.kind;
  kind.assign(nv, 0);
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
  for (int f = 0; f < nf; ++f) {
    const Quad& q = mesh.faces[f];
    if (face_size(q) == 3) {  // an odd loop's triangle: counted, not measured as a quad
      ++r.triangles;
      continue;
    }
    ++quads;
    QuadCorners corners;
    if (!planar) {
      corners = quad_corners(x, q, face_newell[f], normal);
    } else if (!planar_quad_corners(x, q, face_newell_z[f], normal[2], corners)) {
      corners =
          quad_corners(x, q, newell([&](int i) -> const Vec3& { return x[q[i]]; }, 4), normal);
    }
    const bool on_boundary[4] = {kind[q[0]] != 0, kind[q[1]] != 0, kind[q[2]] != 0,
                                 kind[q[3]] != 0};
    double quality = 1.0;
    bool unforced_negative = false, forced_negative = false, free_poor = false;
    for (int i = 0; i < 4; ++i) {
      const int before = (i + 3) & 3;
      const double v = corners.value[i];
      quality = std::min(quality, v);
      if (v < kPoorQuality && !(on_boundary[i] && on_boundary[(i + 1) & 3] && on_boundary[before]))
        free_poor = true;
      if (v < -kStraightTolerance) {
        // Forced: the quad is the only one at this boundary vertex, so its corner there is the
        // boundary's own angle, negative only where the boundary turns clockwise (a reflex
        // vertex; in 3D seen along this quad's normal, since a side bent out of the surface is
        // straight to within its bending there).
        if (on_boundary[i] && faces_at[q[i]] == 1) {
          forced_negative = true;
        } else {
          unforced_negative = true;
        }
      }
    }
    sum += quality;
    if (!corners.positive_area || unforced_negative) {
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
  scratch.trim();
  return r;
}

}  // namespace qp
