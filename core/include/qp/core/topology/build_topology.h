#pragma once
// Topology stage: base faces, polychord duplication, padding and permutation remap
// (catalogue README sections 3 and 4).

#include <vector>

#include "qp/core/catalogue/catalogue.h"
#include "qp/core/types.h"

namespace qp {

/// Side counts that (pattern, values) produce in pattern order: A.v + constant.
std::vector<long long> pattern_side_counts(const Pattern& pattern,
                                           const std::vector<long long>& values);

/// Builds the quad mesh of `pattern` with parameter `values` (>= 0, one per parameter),
/// mapped to the input's corner order by `permutation`. Faces are CCW, corners and sides
/// in the input's order, singularities computed from the connectivity.
/// \pre values.size() == pattern.num_params, all values >= 0, 0 <= permutation < 2N.
Topology build_topology(const Pattern& pattern, const std::vector<long long>& values,
                        int permutation);

/// Irregular vertices of a quad disk (one triangle allowed: it counts as a face like any other)
/// from its connectivity, with the paper's valence:
/// interior = edges, corner = edges + 2, other boundary vertex = edges + 1. Sorted by vertex.
std::vector<Singularity> find_singularities(int num_vertices, const std::vector<Quad>& faces,
                                            const std::vector<int>& corners,
                                            const std::vector<std::vector<int>>& sides);

/// Canonical form of a quad disk (a triangle allowed: it takes four slots, the last -1): faces
/// renumbered by a walk from corner 0 along side 0, flattened, followed by the renumbered
/// corners. Equal keys = identical meshes.
std::vector<int> canonical_key(int num_vertices, const std::vector<Quad>& faces,
                               const std::vector<int>& corners,
                               const std::vector<std::vector<int>>& sides);

}  // namespace qp
