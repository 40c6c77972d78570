// Internal to qp_core: the few 3-vector operations the geometry files share.
#pragma once

#include <cmath>

#include "qp/core/types.h"

namespace qp::vec3 {

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

/// Newell's vector of the closed polygon `at(0), ..., at(count - 1)`: twice its area times its
/// unit normal.
template <class At>
Vec3 newell(const At& at, int count) {
  Vec3 n{0, 0, 0};
  for (int i = 0; i < count; ++i) {
    const Vec3& a = at(i);
    const Vec3& b = at(i + 1 == count ? 0 : i + 1);
    n[0] += (a[1] - b[1]) * (a[2] + b[2]);
    n[1] += (a[2] - b[2]) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  return n;
}

}  // namespace qp::vec3
