// SPDX-License-Identifier: MIT
// Static meshes through OpenMesh: OBJ, OFF, PLY, STL, OM. Runs in the child process only
// (child_process.cpp): OpenMesh's readers take counts and indices on trust.
#include <cmath>
#include <cstring>
#include <exception>
#include <numeric>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

// GCC 12 at -O2 reports -Wmaybe-uninitialized inside OpenMesh's handle and property templates
// (a false positive in library headers, instantiated in this file); it stays on elsewhere.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include "loaders.h"

namespace vertexpipe::io {
namespace {

using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;

// OpenMesh reports problems on its own streams; the I/O layer returns them instead.
void silenceOpenMesh() {
  omerr().disable();
  omlog().disable();
  omout().disable();
}

// OpenMesh's importer, remembering the vertices it adds itself: a face that would make the mesh
// non-manifold is added on copies of its corners, and a copy gets the position only (the
// readers set normals and texture coordinates on the file's vertices, before or after).
class Importer : public OpenMesh::IO::ImporterT<OmMesh> {
 public:
  explicit Importer(OmMesh& mesh) : ImporterT(mesh), mesh_(mesh) {}

  using ImporterT::add_face;
  OpenMesh::FaceHandle add_face(const VHandles& corners) override {
    const size_t before = mesh_.n_vertices();
    const OpenMesh::FaceHandle face = ImporterT::add_face(corners);
    if (mesh_.n_vertices() == before + corners.size()) {
      for (size_t c = 0; c < corners.size(); ++c)
        copies_.push_back({static_cast<int>(before + c), corners[c].idx()});
    }
    return face;
  }
  // (copy, the file's vertex it copies), in the order the copies were made.
  const std::vector<std::pair<int, int>>& copies() const { return copies_; }

  // Which vertices the reader gave a normal or texture coordinates: OpenMesh's OBJ reader sets
  // them only on the vertices some face corner names them for, and leaves the others as the
  // property happened to hold.
  using ImporterT::set_normal;
  using ImporterT::set_texcoord;
  void set_normal(OpenMesh::VertexHandle vh, const OpenMesh::Vec3f& normal) override {
    mark(&named_normal_, vh);
    ImporterT::set_normal(vh, normal);
  }
  void set_normal(OpenMesh::VertexHandle vh, const OpenMesh::Vec3d& normal) override {
    mark(&named_normal_, vh);
    ImporterT::set_normal(vh, normal);
  }
  void set_texcoord(OpenMesh::VertexHandle vh, const OpenMesh::Vec2f& texcoord) override {
    mark(&named_texcoord_, vh);
    ImporterT::set_texcoord(vh, texcoord);
  }
  const std::vector<bool>& namedNormal() const { return named_normal_; }
  const std::vector<bool>& namedTexcoord() const { return named_texcoord_; }

 private:
  static void mark(std::vector<bool>* named, OpenMesh::VertexHandle vh) {
    if (vh.idx() < 0) return;
    const auto i = static_cast<size_t>(vh.idx());
    if (named->size() <= i) named->resize(i + 1, false);
    (*named)[i] = true;
  }

  OmMesh& mesh_;
  std::vector<std::pair<int, int>> copies_;
  std::vector<bool> named_normal_, named_texcoord_;
};

bool isUnit(const OmMesh::Normal& n) {
  const double length = std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]);
  return std::fabs(length - 1.0) <= 1e-3;
}

// Binary STL is an 80-byte header, a uint32 triangle count and 50 bytes per triangle; the size
// decides, since binary headers often begin with "solid" too (OpenMesh decides so for a file,
// and has to be told for a stream).
bool isBinaryStl(const char* data, size_t size) {
  if (size < 84) return false;
  uint32_t triangles = 0;
  std::memcpy(&triangles, data + 80, 4);  // little-endian by the format; so is x86
  return size == 84 + uint64_t{50} * triangles;
}

// OFF through vertexpipe's own parser, into the mesh through OpenMesh's importer (which joins
// polygons into the triangle mesh and separates non-manifold faces as OpenMesh's readers do).
std::string readOff(const char* data, size_t size, size_t max_vertices, Importer* importer,
                    OpenMesh::IO::Options* read) {
  detail::OffData off;
  if (std::string problem = detail::parseOff(data, size, max_vertices, &off); !problem.empty())
    return problem;
  const size_t n = off.positions.size() / 3;
  importer->reserve(static_cast<unsigned>(n), static_cast<unsigned>(3 * n),
                    static_cast<unsigned>(off.face_sizes.size()));
  for (size_t v = 0; v < n; ++v) {
    const float* p = &off.positions[3 * v];
    const OpenMesh::VertexHandle vh = importer->add_vertex(OpenMesh::Vec3f(p[0], p[1], p[2]));
    if (!off.normals.empty()) {
      const float* nrm = &off.normals[3 * v];
      importer->set_normal(vh, OpenMesh::Vec3f(nrm[0], nrm[1], nrm[2]));
    }
    if (!off.texcoords.empty())
      importer->set_texcoord(vh, OpenMesh::Vec2f(off.texcoords[2 * v], off.texcoords[2 * v + 1]));
  }
  OpenMesh::IO::BaseImporter::VHandles face;
  size_t next = 0;
  for (const uint32_t corners : off.face_sizes) {
    face.clear();
    for (uint32_t c = 0; c < corners; ++c)
      face.emplace_back(static_cast<int>(off.face_indices[next++]));
    importer->add_face(face);
  }
  read->clear();
  if (!off.normals.empty()) *read += OpenMesh::IO::Options::VertexNormal;
  if (!off.texcoords.empty()) *read += OpenMesh::IO::Options::VertexTexCoord;
  return {};
}

}  // namespace

namespace detail {

Result loadWithOpenMesh(const char* data, size_t size, const std::string& name,
                        const std::string& extension, const LoadOptions& options, LoadedMesh* out) {
  silenceOpenMesh();
  OmMesh mesh;
  mesh.request_vertex_normals();
  mesh.request_vertex_texcoords2D();
  mesh.request_face_normals();
  Importer importer(mesh);
  // What the file held of the two: OpenMesh's readers clear what they did not find (but STL's).
  OpenMesh::IO::Options read_options;
  read_options += OpenMesh::IO::Options::VertexNormal;
  read_options += OpenMesh::IO::Options::VertexTexCoord;
  if (extension == "off") {
    if (std::string problem = readOff(data, size, options.max_vertices, &importer, &read_options);
        !problem.empty())
      return Result::failure(name + ": " + problem);
  } else {
    if (extension == "om" || (extension == "stl" && isBinaryStl(data, size)))
      read_options += OpenMesh::IO::Options::Binary;
    try {
      std::istringstream stream(std::string(data, size), std::ios::binary);
      if (!OpenMesh::IO::IOManager().read(stream, "." + extension, importer, read_options))
        return Result::failure(name + ": OpenMesh could not read the " + extension + " data");
    } catch (const std::exception& e) {
      return Result::failure(name + ": " + e.what());
    }
  }
  if (mesh.n_vertices() > options.max_vertices)
    return Result::failure(name + ": " + std::to_string(mesh.n_vertices()) +
                           " vertices, more than the limit " +
                           std::to_string(options.max_vertices));
  if (mesh.n_vertices() == 0 || mesh.n_faces() == 0)
    return Result::failure(name + ": no usable triangles (degenerate or non-manifold faces)");
  // A triangle mesh holds triangles, but an .om file's halfedge topology can give a face any
  // number of sides (the check proves only that every face's loop closes).
  for (const auto fh : mesh.faces()) {
    if (mesh.valence(fh) != 3)
      return Result::failure(name + ": face " + std::to_string(fh.idx()) + " has " +
                             std::to_string(mesh.valence(fh)) + " sides, not 3");
  }

  // Which vertices the file gives a normal and texture coordinates: every one when the format
  // stores them per vertex (PLY, OM, OFF), those some face corner names them for in an OBJ, and
  // a copy OpenMesh made of a vertex what that vertex has.
  const size_t n = mesh.n_vertices();
  std::vector<int> file_vertex(n);
  std::iota(file_vertex.begin(), file_vertex.end(), 0);
  for (const auto& [copy, original] : importer.copies()) file_vertex[copy] = original;
  // STL has neither (its normals are the facets'), but OpenMesh's STL reader leaves the two
  // options as asked, and the properties uninitialised.
  const bool stl = extension == "stl";
  const bool file_normals = options.normals == Normals::kFile && !stl &&
                            read_options.check(OpenMesh::IO::Options::VertexNormal);
  const bool file_texcoords = !stl && read_options.check(OpenMesh::IO::Options::VertexTexCoord);
  const auto gives = [&](bool in_file, const std::vector<bool>& obj_named, int v) {
    if (!in_file) return false;
    if (extension != "obj") return true;
    return static_cast<size_t>(v) < obj_named.size() && obj_named[static_cast<size_t>(v)];
  };
  std::vector<char> has_normal(n), has_texcoord(n);
  for (size_t v = 0; v < n; ++v) {
    has_normal[v] = gives(file_normals, importer.namedNormal(), file_vertex[v]);
    has_texcoord[v] = gives(file_texcoords, importer.namedTexcoord(), file_vertex[v]);
  }
  for (const auto& [copy, original] : importer.copies()) {
    const OpenMesh::VertexHandle to(copy), from(original);
    if (has_normal[copy]) mesh.set_normal(to, mesh.normal(from));
    if (has_texcoord[copy]) mesh.set_texcoord2D(to, mesh.texcoord2D(from));
  }

  // The file's normals stay as they are, zero or unnormalised (the scene's normalize decides
  // what the pipeline makes of them), but a non-finite one is no direction at all.
  for (const auto vh : mesh.vertices()) {
    const auto nrm = mesh.normal(vh);
    if (has_normal[vh.idx()] &&
        !(std::isfinite(nrm[0]) && std::isfinite(nrm[1]) && std::isfinite(nrm[2]))) {
      std::ostringstream text;
      text << nrm[0] << ", " << nrm[1] << ", " << nrm[2];
      return Result::failure(name + ": vertex " + std::to_string(vh.idx()) +
                             ": the file's normal (" + text.str() + ") is not finite");
    }
  }
  // The others are computed from the faces; a vertex in no face, or only in degenerate ones,
  // then has none, which fails the load.
  size_t computed_normals = 0;
  for (const char given : has_normal) computed_normals += given ? 0 : 1;
  if (computed_normals > 0) {
    mesh.update_face_normals();
    for (const auto vh : mesh.vertices()) {
      if (has_normal[vh.idx()]) continue;
      mesh.update_normal(vh);
      if (!isUnit(mesh.normal(vh)))
        return Result::failure(
            name + ": vertex " + std::to_string(vh.idx()) + " has no normal: " +
            (file_normals ? "the file gives it none, and it is in no face" : "it is in no face") +
            ", or only in degenerate ones");
    }
  }

  LoadedMesh loaded;
  loaded.loader = "openmesh";
  loaded.normals_from_file = computed_normals == 0;
  loaded.computed_normals = computed_normals;
  meshdata::MeshData& m = loaded.mesh;
  m.name = name;
  for (int c = 0; c < 3; ++c) {
    m.position[c].resize(n);
    m.normal[c].resize(n);
  }
  // A vertex without texture coordinates gets (0, 0), never what the property happened to hold.
  for (auto& t : m.texcoord) t.assign(n, 0.0f);
  for (const auto vh : mesh.vertices()) {
    const size_t i = static_cast<size_t>(vh.idx());
    const auto p = mesh.point(vh);
    const auto nrm = mesh.normal(vh);
    for (int c = 0; c < 3; ++c) {
      m.position[c][i] = p[c];
      m.normal[c][i] = nrm[c];
    }
    if (has_texcoord[i]) {
      const auto uv = mesh.texcoord2D(vh);
      m.texcoord[0][i] = uv[0];
      m.texcoord[1][i] = uv[1];
    } else {
      ++loaded.missing_texcoords;
    }
  }
  loaded.texcoords_from_file = loaded.missing_texcoords == 0;
  m.triangles.reserve(mesh.n_faces() * 3);
  for (const auto fh : mesh.faces())
    for (const auto vh : mesh.fv_range(fh)) m.triangles.push_back(static_cast<uint32_t>(vh.idx()));
  *out = std::move(loaded);
  return Result::success();
}

}  // namespace detail

namespace {

// The OpenMesh mesh of `m` and the options that write it as `extension`; `name` for messages.
Result meshForWriting(const meshdata::MeshData& m, const std::string& name,
                      const std::string& extension, OmMesh* mesh, OpenMesh::IO::Options* options) {
  if (!isStaticFormat(extension))
    return Result::failure(name + ": cannot write '" + extension + "' (obj, off, ply, stl or om)");
  if (m.triangles.size() % 3 != 0)
    return Result::failure(name + ": triangle list not a multiple of 3");
  mesh->request_vertex_normals();
  mesh->request_vertex_texcoords2D();
  const size_t n = m.vertexCount();
  const bool has_texcoords = m.texcoord[0].size() == n && m.texcoord[1].size() == n;
  const bool has_normals =
      m.normal[0].size() == n && m.normal[1].size() == n && m.normal[2].size() == n;
  for (size_t i = 0; i < n; ++i) {
    const auto vh =
        mesh->add_vertex(OmMesh::Point(m.position[0][i], m.position[1][i], m.position[2][i]));
    if (has_normals)
      mesh->set_normal(vh, OmMesh::Normal(m.normal[0][i], m.normal[1][i], m.normal[2][i]));
    if (has_texcoords)
      mesh->set_texcoord2D(vh, OmMesh::TexCoord2D(m.texcoord[0][i], m.texcoord[1][i]));
  }
  for (size_t t = 0; t + 2 < m.triangles.size(); t += 3) {
    if (m.triangles[t] >= n || m.triangles[t + 1] >= n || m.triangles[t + 2] >= n)
      return Result::failure(name + ": triangle " + std::to_string(t / 3) +
                             " indexes past the vertices");
    mesh->add_face(OmMesh::VertexHandle(static_cast<int>(m.triangles[t])),
                   OmMesh::VertexHandle(static_cast<int>(m.triangles[t + 1])),
                   OmMesh::VertexHandle(static_cast<int>(m.triangles[t + 2])));
  }
  if (has_normals && extension != "stl") *options += OpenMesh::IO::Options::VertexNormal;
  if (has_texcoords && extension != "stl") *options += OpenMesh::IO::Options::VertexTexCoord;
  if (extension == "ply" || extension == "om" || extension == "stl")
    *options += OpenMesh::IO::Options::Binary;
  return Result::success();
}

}  // namespace

Result writeStaticMesh(const meshdata::MeshData& m, const std::string& path) {
  silenceOpenMesh();
  OmMesh mesh;
  OpenMesh::IO::Options options;
  if (Result r = meshForWriting(m, path, extensionOf(path), &mesh, &options); !r) return r;
  try {
    if (!OpenMesh::IO::write_mesh(mesh, path, options, 9))
      return Result::failure(path + ": OpenMesh could not write the file");
  } catch (const std::exception& e) {
    return Result::failure(path + ": " + e.what());
  }
  return Result::success();
}

Result staticMeshBlob(const meshdata::MeshData& m, const std::string& extension,
                      std::vector<char>* out) {
  silenceOpenMesh();
  const std::string name = m.name.empty() ? "mesh." + extension : m.name;
  OmMesh mesh;
  OpenMesh::IO::Options options;
  if (Result r = meshForWriting(m, name, extension, &mesh, &options); !r) return r;
  try {
    std::ostringstream stream(std::ios::binary);
    if (!OpenMesh::IO::write_mesh(mesh, stream, "." + extension, options, 9))
      return Result::failure(name + ": OpenMesh could not write the " + extension + " data");
    const std::string bytes = stream.str();
    out->assign(bytes.begin(), bytes.end());
  } catch (const std::exception& e) {
    return Result::failure(name + ": " + e.what());
  }
  return Result::success();
}

}  // namespace vertexpipe::io
