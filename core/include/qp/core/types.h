#pragma once
// Value types that enter and leave the core. The mesh leaves as plain arrays.

#include <array>
#include <vector>

namespace qp {

using Vec3 = std::array<double, 3>;
/// A face: four vertex ids, counter-clockwise. The one triangle of an odd-loop fill
/// (OddMode::kTriangle, odd_loops.h) has kNoVertex as its fourth id; every other face is a quad.
using Quad = std::array<int, 4>;
inline constexpr int kNoVertex = -1;
/// 3 for the triangle of an odd-loop fill, else 4.
inline int face_size(const Quad& f) { return f[3] == kNoVertex ? 3 : 4; }

/// A (pattern, permutation, parameter values) triple: everything that fixes the topology.
struct PatternChoice {
  int id = -1;                       ///< pattern id within its N
  int permutation = 0;               ///< 0..2N-1; N and above are reflections
  std::vector<long long> variables;  ///< in the catalogue's parameter order
  bool operator==(const PatternChoice&) const = default;
};

/// An irregular vertex (valence != 4, paper section 2's definition).
struct Singularity {
  int vertex = 0;
  int valence = 0;
  bool operator==(const Singularity&) const = default;
};

/// Connectivity of a quadrangulated patch.
struct Topology {
  int num_vertices = 0;
  std::vector<Quad> faces;                 ///< counter-clockwise
  std::vector<int> corners;                ///< N corner vertex ids, in order
  std::vector<std::vector<int>> sides;     ///< per side: vertex ids from its start to end corner
  std::vector<Singularity> singularities;  ///< sorted by vertex id
};

/// Connectivity plus positions (always 3 components).
struct QuadMesh {
  std::vector<Vec3> vertices;
  std::vector<Quad> faces;  ///< quads, counter-clockwise (plus one triangle: see Quad)
  std::vector<int> corners;
  std::vector<std::vector<int>> sides;
};

/// Caps on the input that keep one request from taking the machine.
struct Limits {
  int min_sides = 2;
  int max_sides = 16;          ///< above six sides the patch is decomposed (decompose.h)
  long long max_total = 2000;  ///< cap on the sum of the sides
};

}  // namespace qp
