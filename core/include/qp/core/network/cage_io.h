#pragma once
// Reading a cage (a polygon mesh whose faces become the patches of a network) from a file.

#include <string>
#include <vector>

#include "qp/core/result.h"
#include "qp/core/types.h"

namespace qp {

/// A polygon mesh as plain arrays: positions and faces (vertex ids, in the file's order).
struct Cage {
  std::vector<Vec3> vertices;
  std::vector<std::vector<int>> faces;
};

/// Reads an OBJ, OFF or PLY file with OpenMesh (by its extension). OpenMesh refuses faces
/// that would make the mesh non-manifold; such a file is an error, not a silently smaller
/// cage. Errors: kInvalidField (field "cage": unreadable, unknown format, no faces, a face
/// OpenMesh refused). Not thread-safe (OpenMesh's error stream is process-wide): for the
/// command line.
Result<Cage> read_cage(const std::string& path);

}  // namespace qp
