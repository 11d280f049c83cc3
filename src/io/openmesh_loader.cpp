// SPDX-License-Identifier: MIT
// Static meshes through OpenMesh: OBJ, OFF, PLY, STL, OM.
#include <cmath>
#include <exception>
#include <sstream>
#include <string>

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

// The first vertex whose normal is not unit (within 1e-3), or -1. An OBJ whose faces name no
// normal for some vertex, or a cut-off `vn` line, leaves normals that are zero or not unit; a
// vertex in no face (or only in degenerate ones) gets a zero computed normal.
long long firstNonUnitNormal(const OmMesh& mesh) {
  for (const auto vh : mesh.vertices()) {
    const auto nrm = mesh.normal(vh);
    const double length =
        std::sqrt(double(nrm[0]) * nrm[0] + double(nrm[1]) * nrm[1] + double(nrm[2]) * nrm[2]);
    if (!(std::fabs(length - 1.0) <= 1e-3)) return vh.idx();
  }
  return -1;
}

std::string check(const std::string& extension, const char* data, size_t size, size_t max_vertices,
                  bool* binary) {
  *binary = false;
  if (extension == "obj") return detail::checkObj(data, size, max_vertices);
  if (extension == "ply") return detail::checkPly(data, size, max_vertices);
  if (extension == "stl") return detail::checkStl(data, size, max_vertices, binary);
  *binary = true;
  return detail::checkOm(data, size, max_vertices);
}

// OFF through vertexpipe's own parser, into the mesh through OpenMesh's importer (which joins
// polygons into the triangle mesh and separates non-manifold faces as OpenMesh's readers do).
std::string readOff(const char* data, size_t size, size_t max_vertices, OmMesh* mesh,
                    OpenMesh::IO::Options* read) {
  detail::OffData off;
  if (std::string problem = detail::parseOff(data, size, max_vertices, &off); !problem.empty())
    return problem;
  OpenMesh::IO::ImporterT<OmMesh> importer(*mesh);
  const size_t n = off.positions.size() / 3;
  importer.reserve(static_cast<unsigned>(n), static_cast<unsigned>(3 * n),
                   static_cast<unsigned>(off.face_sizes.size()));
  for (size_t v = 0; v < n; ++v) {
    const float* p = &off.positions[3 * v];
    const OpenMesh::VertexHandle vh = importer.add_vertex(OpenMesh::Vec3f(p[0], p[1], p[2]));
    if (!off.normals.empty()) {
      const float* nrm = &off.normals[3 * v];
      importer.set_normal(vh, OpenMesh::Vec3f(nrm[0], nrm[1], nrm[2]));
    }
    if (!off.texcoords.empty())
      importer.set_texcoord(vh, OpenMesh::Vec2f(off.texcoords[2 * v], off.texcoords[2 * v + 1]));
  }
  OpenMesh::IO::BaseImporter::VHandles face;
  size_t next = 0;
  for (const uint32_t corners : off.face_sizes) {
    face.clear();
    for (uint32_t c = 0; c < corners; ++c)
      face.emplace_back(static_cast<int>(off.face_indices[next++]));
    importer.add_face(face);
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
  // What the file held of the two: OpenMesh's readers clear what they did not find.
  OpenMesh::IO::Options read_options;
  read_options += OpenMesh::IO::Options::VertexNormal;
  read_options += OpenMesh::IO::Options::VertexTexCoord;
  if (extension == "off") {
    if (std::string problem = readOff(data, size, options.max_vertices, &mesh, &read_options);
        !problem.empty())
      return Result::failure(name + ": " + problem);
  } else {
    bool binary = false;
    if (std::string problem = check(extension, data, size, options.max_vertices, &binary);
        !problem.empty())
      return Result::failure(name + ": " + problem);
    if (binary) read_options += OpenMesh::IO::Options::Binary;
    try {
      std::istringstream stream(std::string(data, size), std::ios::binary);
      if (!OpenMesh::IO::read_mesh(mesh, stream, "." + extension, read_options))
        return Result::failure(name + ": OpenMesh could not read the " + extension + " data");
    } catch (const std::exception& e) {
      return Result::failure(name + ": " + e.what());
    }
  }
  if (mesh.n_vertices() == 0 || mesh.n_faces() == 0)
    return Result::failure(name + ": no usable triangles (degenerate or non-manifold faces)");
  // A triangle mesh holds triangles, but an .om file's halfedge topology can give a face any
  // number of sides (the check proves only that every face's loop closes).
  for (const auto fh : mesh.faces()) {
    if (mesh.valence(fh) != 3)
      return Result::failure(name + ": face " + std::to_string(fh.idx()) + " has " +
                             std::to_string(mesh.valence(fh)) + " sides, not 3");
  }

  const bool has_normals =
      read_options.check(OpenMesh::IO::Options::VertexNormal) && firstNonUnitNormal(mesh) < 0;
  if (!has_normals) {
    mesh.update_face_normals();
    mesh.update_vertex_normals();
    if (const long long bad = firstNonUnitNormal(mesh); bad >= 0)
      return Result::failure(name + ": vertex " + std::to_string(bad) +
                             " has no normal: it is in no face, or only in degenerate ones");
  }
  const bool has_texcoords = read_options.check(OpenMesh::IO::Options::VertexTexCoord);

  LoadedMesh loaded;
  loaded.loader = "openmesh";
  loaded.normals_from_file = has_normals;
  loaded.texcoords_from_file = has_texcoords;
  meshdata::MeshData& m = loaded.mesh;
  m.name = name;
  const size_t n = mesh.n_vertices();
  for (int c = 0; c < 3; ++c) {
    m.position[c].resize(n);
    m.normal[c].resize(n);
  }
  for (auto& t : m.texcoord) t.assign(n, 0.0f);
  for (const auto vh : mesh.vertices()) {
    const size_t i = static_cast<size_t>(vh.idx());
    const auto p = mesh.point(vh);
    const auto nrm = mesh.normal(vh);
    for (int c = 0; c < 3; ++c) {
      m.position[c][i] = p[c];
      m.normal[c][i] = nrm[c];
    }
    if (has_texcoords) {
      const auto uv = mesh.texcoord2D(vh);
      m.texcoord[0][i] = uv[0];
      m.texcoord[1][i] = uv[1];
    }
  }
  m.triangles.reserve(mesh.n_faces() * 3);
  for (const auto fh : mesh.faces())
    for (const auto vh : mesh.fv_range(fh)) m.triangles.push_back(static_cast<uint32_t>(vh.idx()));
  *out = std::move(loaded);
  return Result::success();
}

}  // namespace detail

Result writeStaticMesh(const meshdata::MeshData& m, const std::string& path) {
  silenceOpenMesh();
  const std::string extension = extensionOf(path);
  if (!isStaticFormat(extension))
    return Result::failure(path + ": cannot write '" + extension + "' (obj, off, ply, stl or om)");
  if (m.triangles.size() % 3 != 0)
    return Result::failure(path + ": triangle list not a multiple of 3");
  OmMesh mesh;
  mesh.request_vertex_normals();
  mesh.request_vertex_texcoords2D();
  const size_t n = m.vertexCount();
  const bool has_texcoords = m.texcoord[0].size() == n && m.texcoord[1].size() == n;
  const bool has_normals =
      m.normal[0].size() == n && m.normal[1].size() == n && m.normal[2].size() == n;
  for (size_t i = 0; i < n; ++i) {
    const auto vh =
        mesh.add_vertex(OmMesh::Point(m.position[0][i], m.position[1][i], m.position[2][i]));
    if (has_normals)
      mesh.set_normal(vh, OmMesh::Normal(m.normal[0][i], m.normal[1][i], m.normal[2][i]));
    if (has_texcoords)
      mesh.set_texcoord2D(vh, OmMesh::TexCoord2D(m.texcoord[0][i], m.texcoord[1][i]));
  }
  for (size_t t = 0; t + 2 < m.triangles.size(); t += 3) {
    if (m.triangles[t] >= n || m.triangles[t + 1] >= n || m.triangles[t + 2] >= n)
      return Result::failure(path + ": triangle " + std::to_string(t / 3) +
                             " indexes past the vertices");
    mesh.add_face(OmMesh::VertexHandle(static_cast<int>(m.triangles[t])),
                  OmMesh::VertexHandle(static_cast<int>(m.triangles[t + 1])),
                  OmMesh::VertexHandle(static_cast<int>(m.triangles[t + 2])));
  }
  OpenMesh::IO::Options options;
  if (has_normals && extension != "stl") options += OpenMesh::IO::Options::VertexNormal;
  if (has_texcoords && extension != "stl") options += OpenMesh::IO::Options::VertexTexCoord;
  if (extension == "ply" || extension == "om" || extension == "stl")
    options += OpenMesh::IO::Options::Binary;
  try {
    if (!OpenMesh::IO::write_mesh(mesh, path, options, 9))
      return Result::failure(path + ": OpenMesh could not write the file");
  } catch (const std::exception& e) {
    return Result::failure(path + ": " + e.what());
  }
  return Result::success();
}

}  // namespace vertexpipe::io
