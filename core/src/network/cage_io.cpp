// Cage files through OpenMesh (cage_io.h).
#include "qp/core/network/cage_io.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <cctype>
#include <iostream>
#include <sstream>

namespace qp {
namespace {

using Mesh = OpenMesh::PolyMesh_ArrayKernelT<>;

Error cage_error(const std::string& what) {
  return make_error(ErrorCode::kInvalidField, what, "cage");
}

// Sends OpenMesh's error stream to a string while it lives (never to the terminal).
class CaptureErrors {
 public:
  CaptureErrors() {
    omerr().disconnect(std::cerr);
    omerr().connect(text_);
    omlog().disable();
    omout().disable();
  }
  ~CaptureErrors() {
    omerr().flush();
    omerr().disconnect(text_);
    omerr().connect(std::cerr);
  }
  CaptureErrors(const CaptureErrors&) = delete;
  CaptureErrors& operator=(const CaptureErrors&) = delete;
  std::string text() {
    omerr().flush();
    return text_.str();
  }

 private:
  std::ostringstream text_;
};

}  // namespace

Result<Cage> read_cage(const std::string& path) {
  const auto dot = path.rfind('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext != "obj" && ext != "off" && ext != "ply") {
    return cage_error("cannot read " + path + ": the cage must be an .obj, .off or .ply file");
  }
  Mesh mesh;
  CaptureErrors capture;
  OpenMesh::IO::Options options;
  if (!OpenMesh::IO::read_mesh(mesh, path, options)) {
    return cage_error("cannot read " + path + " as a polygon mesh");
  }
  const std::string complaints = capture.text();
  if (complaints.find("add_face") != std::string::npos ||
      complaints.find("complex") != std::string::npos) {
    return cage_error(path +
                      " is not a manifold polygon mesh (OpenMesh refused a face: a "
                      "curve in three faces, or faces of opposite orientation)");
  }
  if (mesh.n_faces() == 0) return cage_error(path + " has no faces");
  Cage cage;
  cage.vertices.reserve(mesh.n_vertices());
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    cage.vertices.push_back({p[0], p[1], p[2]});
  }
  cage.faces.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {
    std::vector<int> corners;
    for (auto v : mesh.fv_range(f)) corners.push_back(v.idx());
    cage.faces.push_back(std::move(corners));
  }
  return cage;
}

}  // namespace qp
