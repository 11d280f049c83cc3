// SPDX-License-Identifier: MIT
// glTF 2.0 (.gltf, .glb) in process: tinygltf parses the JSON and the container and gathers the
// buffers; everything it hands over is then checked against the glTF 2.0 specification before a
// byte of a buffer is read (mesh_io.h lists what is read and how).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "gltf_model.h"
#include "loaders.h"

namespace vertexpipe::io::detail {
namespace {

using tinygltf::Accessor;
using tinygltf::Model;

constexpr size_t kMaxExternalBufferBytes = size_t{1} << 31;

// A problem found while reading the model; the loader turns it into a Result naming the file.
struct GltfError {
  std::string message;
};

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw GltfError{path + ": " + what};
}

// ---- External buffers: only files inside the glTF file's directory, never for memory loads.

struct FileAccess {
  std::string directory;  // empty: loaded from memory, no file may be read
};

bool insideDirectory(const std::string& path, const FileAccess& access) {
  if (access.directory.empty()) return false;
  const std::filesystem::path p(path);
  if (p.is_absolute() && p.string().rfind(access.directory, 0) != 0) return false;
  for (const auto& part : std::filesystem::path(path.substr(access.directory.size())))
    if (part == "..") return false;
  return path.rfind(access.directory, 0) == 0;
}

bool fileExists(const std::string& path, void* user) {
  const auto* access = static_cast<const FileAccess*>(user);
  std::error_code error;
  return insideDirectory(path, *access) && std::filesystem::is_regular_file(path, error);
}

std::string expandPath(const std::string& path, void*) { return path; }

bool readWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                   void* user) {
  const auto* access = static_cast<const FileAccess*>(user);
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  if (!insideDirectory(path, *access) || error || size > kMaxExternalBufferBytes) {
    if (err) *err += "cannot read '" + path + "'\n";
    return false;
  }
  std::ifstream file(path, std::ios::binary);
  out->assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
  if (file.bad()) {
    if (err) *err += "read error on '" + path + "'\n";
    return false;
  }
  return true;
}

bool refuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "the loader writes no files\n";
  return false;
}

// Images are never decoded: the callback keeps nothing and succeeds.
bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
  return true;
}

// ---- Accessors.

std::string index(const char* array, size_t i) {
  return std::string(array) + "[" + std::to_string(i) + "]";
}

const char* typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "an unknown type";
  }
}

int componentsOf(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;  // MAT2 and MAT3 (column padding) are nothing the loader reads
  }
}

int componentBytes(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

// What a use of an accessor allows (glTF 2.0, "Meshes" and "Animations" tables).
enum class Kind {
  kFloat,       // FLOAT only (positions, normals, tangents, matrices, key times, T/S values)
  kUnitFloat,   // FLOAT or normalized (U)BYTE/(U)SHORT (texcoords, rotations, morph weights)
  kWeight,      // FLOAT or normalized UNSIGNED_BYTE/UNSIGNED_SHORT
  kJoint,       // UNSIGNED_BYTE or UNSIGNED_SHORT, not normalized
  kIndex,       // UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT, not normalized
  kSparseIndex  // the same, for sparse indices
};

bool allowed(Kind kind, int component_type, bool normalized) {
  const int c = component_type;
  const bool unsigned_small =
      c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  switch (kind) {
    case Kind::kFloat:
      return c == TINYGLTF_COMPONENT_TYPE_FLOAT && !normalized;
    case Kind::kUnitFloat:
      return (c == TINYGLTF_COMPONENT_TYPE_FLOAT && !normalized) ||
             (normalized && componentBytes(c) > 0 && componentBytes(c) < 4);
    case Kind::kWeight:
      return (c == TINYGLTF_COMPONENT_TYPE_FLOAT && !normalized) || (normalized && unsigned_small);
    case Kind::kJoint:
      return unsigned_small && !normalized;
    case Kind::kIndex:
    case Kind::kSparseIndex:
      return (unsigned_small || c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) && !normalized;
  }
  return false;
}

// One component at `p` as a double: integers as their value, normalized ones as the
// specification maps them to [0, 1] or [-1, 1].
double component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const double v = static_cast<signed char>(p[0]);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

// The bytes `[offset, offset + length)` of buffer view `view`, checked against the view and its
// buffer; `path` and `what` name the user in messages.
const unsigned char* viewBytes(const Model& model, int view, size_t offset, uint64_t length,
                               const std::string& path, const std::string& what,
                               size_t* stride_out) {
  if (view < 0 || static_cast<size_t>(view) >= model.bufferViews.size())
    fail(path, what + " names bufferView " + std::to_string(view) + ", the file has " +
                   std::to_string(model.bufferViews.size()));
  const tinygltf::BufferView& v = model.bufferViews[static_cast<size_t>(view)];
  if (v.buffer < 0 || static_cast<size_t>(v.buffer) >= model.buffers.size())
    fail(index("bufferViews", static_cast<size_t>(view)),
         "names buffer " + std::to_string(v.buffer) + ", the file has " +
             std::to_string(model.buffers.size()));
  const std::vector<unsigned char>& data = model.buffers[static_cast<size_t>(v.buffer)].data;
  if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset)
    fail(index("bufferViews", static_cast<size_t>(view)),
         "bytes " + std::to_string(v.byteOffset) + " + " + std::to_string(v.byteLength) +
             " reach past buffer " + std::to_string(v.buffer) + " of " +
             std::to_string(data.size()) + " bytes");
  if (offset > v.byteLength || length > v.byteLength - offset)
    fail(path, what + " (" + std::to_string(length) + " bytes from byte " + std::to_string(offset) +
                   ") reaches past bufferView " + std::to_string(view) + " of " +
                   std::to_string(v.byteLength) + " bytes");
  if (stride_out != nullptr) *stride_out = v.byteStride;
  return data.data() + v.byteOffset + offset;
}

struct AccessorUse {
  Kind kind;
  std::vector<int> types;  // the allowed TINYGLTF_TYPE_ values
  bool finite = true;      // every value must be finite
};

// The values of accessor `a` (count x components, row by row), after checking its type and that
// every byte it reads lies inside its buffer view and buffer; sparse substitution applied.
// `path` is the JSON path of the reference ("meshes[0].primitives[1].attributes.NORMAL").
std::vector<double> readAccessor(const Model& model, int a, const std::string& path,
                                 const AccessorUse& use, size_t max_count, int* components_out) {
  if (a < 0 || static_cast<size_t>(a) >= model.accessors.size())
    fail(path, "accessor " + std::to_string(a) + " does not exist (the file has " +
                   std::to_string(model.accessors.size()) + ")");
  const Accessor& acc = model.accessors[static_cast<size_t>(a)];
  const std::string name = "accessor " + std::to_string(a);
  const int components = componentsOf(acc.type);
  if (components == 0 ||
      std::find(use.types.begin(), use.types.end(), acc.type) == use.types.end() ||
      !allowed(use.kind, acc.componentType, acc.normalized))
    fail(path, name + " is " + typeName(acc.type) + " of component type " +
                   std::to_string(acc.componentType) + (acc.normalized ? " normalized" : "") +
                   ", which this attribute cannot be");
  if (acc.count == 0) fail(path, name + " has no elements");
  if (acc.count > max_count)
    fail(path, name + " has " + std::to_string(acc.count) + " elements, more than the limit " +
                   std::to_string(max_count));
  const size_t component_size = static_cast<size_t>(componentBytes(acc.componentType));
  const size_t element_size = component_size * static_cast<size_t>(components);
  std::vector<double> values(acc.count * static_cast<size_t>(components), 0.0);
  const auto decode = [&](const unsigned char* p, size_t element) {
    for (int c = 0; c < components; ++c)
      values[element * components + c] =
          component(p + c * component_size, acc.componentType, acc.normalized);
  };
  if (acc.bufferView >= 0) {
    size_t stride = 0;
    // The whole span first: its first element's byte offset, then (count - 1) strides and one
    // element. Counts are bounded above, strides by the view's byteStride (a size_t from JSON).
    viewBytes(model, acc.bufferView, 0, 0, path, name, &stride);
    if (stride == 0) stride = element_size;
    if (stride < element_size)
      fail(path, name + ": bufferView " + std::to_string(acc.bufferView) + " has a stride of " +
                     std::to_string(stride) + " bytes, less than its " +
                     std::to_string(element_size) + "-byte elements");
    if (stride > 252)
      fail(path, name + ": bufferView " + std::to_string(acc.bufferView) +
                     " has a stride above 252 bytes");
    const uint64_t span = uint64_t{stride} * (acc.count - 1) + element_size;
    const unsigned char* base =
        viewBytes(model, acc.bufferView, acc.byteOffset, span, path, name, nullptr);
    for (size_t e = 0; e < acc.count; ++e) decode(base + e * stride, e);
  }
  if (acc.sparse.isSparse) {
    const std::string sparse_path = path + " (" + name + ".sparse)";
    if (acc.sparse.count < 1 || static_cast<size_t>(acc.sparse.count) > acc.count)
      fail(sparse_path, "count " + std::to_string(acc.sparse.count) + " is not in 1.." +
                            std::to_string(acc.count));
    const size_t count = static_cast<size_t>(acc.sparse.count);
    const int index_type = acc.sparse.indices.componentType;
    if (!allowed(Kind::kSparseIndex, index_type, false))
      fail(sparse_path, "indices of component type " + std::to_string(index_type));
    if (acc.sparse.indices.byteOffset < 0 || acc.sparse.values.byteOffset < 0)
      fail(sparse_path, "a negative byteOffset");
    const size_t index_size = static_cast<size_t>(componentBytes(index_type));
    const unsigned char* indices = viewBytes(
        model, acc.sparse.indices.bufferView, static_cast<size_t>(acc.sparse.indices.byteOffset),
        uint64_t{index_size} * count, sparse_path, "indices", nullptr);
    const unsigned char* data = viewBytes(
        model, acc.sparse.values.bufferView, static_cast<size_t>(acc.sparse.values.byteOffset),
        uint64_t{element_size} * count, sparse_path, "values", nullptr);
    double previous = -1.0;
    for (size_t s = 0; s < count; ++s) {
      const double target = component(indices + s * index_size, index_type, false);
      if (!(target > previous) || target >= static_cast<double>(acc.count))
        fail(sparse_path, "index " + std::to_string(static_cast<uint64_t>(target)) + " (element " +
                              std::to_string(s) + ") is not increasing or is past the " +
                              std::to_string(acc.count) + " elements");
      previous = target;
      decode(data + s * element_size, static_cast<size_t>(target));
    }
  }
  if (use.finite) {
    for (size_t i = 0; i < values.size(); ++i)
      if (!std::isfinite(values[i]))
        fail(path, name + ": element " + std::to_string(i / components) + " is not finite");
  }
  if (components_out != nullptr) *components_out = components;
  return values;
}

// ---- Nodes and their transforms.

struct NodeRest {
  bool has_matrix = false;
  glm::dmat4 matrix{1.0};
  glm::dvec3 translation{0.0}, scale{1.0};
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
};

// One animation channel's keys, ready to sample.
struct Track {
  size_t node = 0;
  enum Path { kTranslation, kRotation, kScale, kWeights } path = kTranslation;
  enum Interpolation { kLinear, kStep, kCubic } interpolation = kLinear;
  std::vector<double> times;
  std::vector<double> values;  // per key `width` values (3 x width for cubic: in, value, out)
  size_t width = 0;
};

// The value of `track` at `seconds`: times outside the keys clamp to the first or last key;
// LINEAR blends linearly (rotations by slerp along the shorter arc), STEP holds the key before,
// CUBICSPLINE is the specification's Hermite spline (rotations normalised after).
std::vector<double> sample(const Track& track, double seconds) {
  const size_t keys = track.times.size(), w = track.width;
  const bool cubic = track.interpolation == Track::kCubic;
  const auto value = [&](size_t k, size_t part) {  // part: 0 in-tangent, 1 value, 2 out-tangent
    const size_t at = cubic ? (3 * k + part) * w : k * w;
    return std::vector<double>(track.values.begin() + static_cast<std::ptrdiff_t>(at),
                               track.values.begin() + static_cast<std::ptrdiff_t>(at + w));
  };
  std::vector<double> out;
  if (keys == 1 || !(seconds > track.times[0])) {
    out = value(0, 1);
  } else if (seconds >= track.times[keys - 1]) {
    out = value(keys - 1, 1);
  } else {
    const size_t next = static_cast<size_t>(
        std::upper_bound(track.times.begin(), track.times.end(), seconds) - track.times.begin());
    const size_t k = next - 1;  // times strictly increase, and times[0] < seconds < times[last]
    const double dt = track.times[k + 1] - track.times[k];
    const double f = (seconds - track.times[k]) / dt;
    const std::vector<double> a = value(k, 1), b = value(k + 1, 1);
    out.resize(w);
    if (track.interpolation == Track::kStep) {
      out = a;
    } else if (cubic) {
      const std::vector<double> out_tangent = value(k, 2), in_tangent = value(k + 1, 0);
      const double f2 = f * f, f3 = f2 * f;
      for (size_t c = 0; c < w; ++c)
        out[c] = (2 * f3 - 3 * f2 + 1) * a[c] + (f3 - 2 * f2 + f) * dt * out_tangent[c] +
                 (-2 * f3 + 3 * f2) * b[c] + (f3 - f2) * dt * in_tangent[c];
    } else if (track.path == Track::kRotation) {
      const glm::dquat qa(a[3], a[0], a[1], a[2]);
      glm::dquat qb(b[3], b[0], b[1], b[2]);
      if (glm::dot(qa, qb) < 0.0) qb = -qb;  // q and -q are the same rotation
      const glm::dquat q = glm::slerp(qa, qb, f);
      out = {q.x, q.y, q.z, q.w};
    } else {
      for (size_t c = 0; c < w; ++c) out[c] = a[c] + (b[c] - a[c]) * f;
    }
  }
  return out;
}

glm::dquat quaternion(const std::vector<double>& xyzw) {
  const glm::dquat q(xyzw[3], xyzw[0], xyzw[1], xyzw[2]);
  const double length = glm::length(q);
  return length > 0.0 && std::isfinite(length) ? q / length : glm::dquat(1.0, 0.0, 0.0, 0.0);
}

// The graph of nodes, checked: every child exists, has one parent and no node is its own
// ancestor (tinygltf checks none of it).
struct Hierarchy {
  std::vector<int> parent;
  std::vector<size_t> order;  // every node after its parent
};

Hierarchy checkHierarchy(const Model& model) {
  const size_t n = model.nodes.size();
  Hierarchy h;
  h.parent.assign(n, -1);
  for (size_t i = 0; i < n; ++i) {
    const std::vector<int>& children = model.nodes[i].children;
    for (size_t c = 0; c < children.size(); ++c) {
      const int child = children[c];
      const std::string path = index("nodes", i) + ".children[" + std::to_string(c) + "]";
      if (child < 0 || static_cast<size_t>(child) >= n)
        fail(path, "node " + std::to_string(child) + " does not exist");
      if (static_cast<size_t>(child) == i)
        fail(path, "node " + std::to_string(i) + " is in a cycle of children");
      if (h.parent[static_cast<size_t>(child)] >= 0)
        fail(path, "node " + std::to_string(child) + " already has parent node " +
                       std::to_string(h.parent[static_cast<size_t>(child)]));
      h.parent[static_cast<size_t>(child)] = static_cast<int>(i);
    }
  }
  // With one parent each, a cycle is a parent chain that comes back to itself.
  std::vector<char> state(n, 0);  // 0 unseen, 1 on the current chain, 2 placed in `order`
  std::vector<size_t> chain;
  for (size_t start = 0; start < n; ++start) {
    chain.clear();
    for (size_t i = start; state[i] != 2;) {
      if (state[i] == 1)
        fail(index("nodes", i), "node " + std::to_string(i) + " is in a cycle of children");
      state[i] = 1;
      chain.push_back(i);
      if (h.parent[i] < 0) break;
      i = static_cast<size_t>(h.parent[i]);
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      state[*it] = 2;
      h.order.push_back(*it);
    }
  }
  return h;
}

NodeRest restOf(const tinygltf::Node& node, size_t i) {
  const std::string path = index("nodes", i);
  const auto finite = [&](const std::vector<double>& v, size_t size, const char* what) {
    if (!v.empty() && v.size() != size)
      fail(path, std::string(what) + " has " + std::to_string(v.size()) + " numbers, not " +
                     std::to_string(size));
    for (const double x : v)
      if (!std::isfinite(x)) fail(path, std::string(what) + " is not finite");
  };
  finite(node.matrix, 16, "matrix");
  finite(node.translation, 3, "translation");
  finite(node.rotation, 4, "rotation");
  finite(node.scale, 3, "scale");
  NodeRest rest;
  if (!node.matrix.empty()) {
    rest.has_matrix = true;
    rest.matrix = glm::make_mat4(node.matrix.data());  // column-major, as glTF stores it
  }
  if (!node.translation.empty()) rest.translation = glm::make_vec3(node.translation.data());
  if (!node.rotation.empty()) rest.rotation = quaternion(node.rotation);
  if (!node.scale.empty()) rest.scale = glm::make_vec3(node.scale.data());
  return rest;
}

// ---- The loader.

class GltfReader {
 public:
  GltfReader(const Model& model, const LoadOptions& options) : model_(model), options_(options) {}

  void read(LoadedMesh* out);

 private:
  std::vector<Track> readAnimation(size_t a, double* duration);
  std::vector<glm::dmat4> globals(const std::vector<Track>* tracks, double seconds,
                                  std::vector<std::vector<double>>* weights) const;
  void readPrimitive(size_t mesh_index, size_t p, size_t node, bool skinned,
                     const std::vector<glm::dmat4>& now, const std::vector<double>& node_weights,
                     LoadedMesh* loaded, std::vector<std::vector<Influence>>* influences);
  uint32_t paletteEntry(size_t node, const glm::dmat4& offset);

  const Model& model_;
  const LoadOptions& options_;
  Hierarchy hierarchy_;
  std::vector<NodeRest> rest_;
  std::vector<std::pair<size_t, glm::dmat4>> palette_;  // (node, offset) per bone
  std::vector<std::vector<glm::dmat4>> inverse_binds_;  // per skin
  std::vector<bool> morph_weight_set_;
};

std::vector<Track> GltfReader::readAnimation(size_t a, double* duration) {
  const tinygltf::Animation& animation = model_.animations[a];
  const std::string path = index("animations", a);
  std::vector<Track> tracks;
  *duration = 0.0;
  for (size_t c = 0; c < animation.channels.size(); ++c) {
    const tinygltf::AnimationChannel& channel = animation.channels[c];
    const std::string channel_path = path + ".channels[" + std::to_string(c) + "]";
    Track track;
    if (channel.target_node < 0 || static_cast<size_t>(channel.target_node) >= model_.nodes.size())
      fail(channel_path, "target node " + std::to_string(channel.target_node) + " does not exist");
    track.node = static_cast<size_t>(channel.target_node);
    if (rest_[track.node].has_matrix)
      fail(channel_path, "animates node " + std::to_string(track.node) + ", which has a matrix");
    const std::string& target = channel.target_path;
    size_t width = 0;
    AccessorUse values_use{Kind::kFloat, {TINYGLTF_TYPE_VEC3}};
    if (target == "translation" || target == "scale") {
      track.path = target == "scale" ? Track::kScale : Track::kTranslation;
      width = 3;
    } else if (target == "rotation") {
      track.path = Track::kRotation;
      values_use = {Kind::kUnitFloat, {TINYGLTF_TYPE_VEC4}};
      width = 4;
    } else if (target == "weights") {
      track.path = Track::kWeights;
      values_use = {Kind::kUnitFloat, {TINYGLTF_TYPE_SCALAR}};
      const int mesh = model_.nodes[track.node].mesh;
      width = mesh >= 0 && static_cast<size_t>(mesh) < model_.meshes.size() &&
                      !model_.meshes[static_cast<size_t>(mesh)].primitives.empty()
                  ? model_.meshes[static_cast<size_t>(mesh)].primitives[0].targets.size()
                  : 0;
      if (width == 0) fail(channel_path, "animates the weights of a node without morph targets");
    } else {
      fail(channel_path, "unknown target path '" + target + "'");
    }
    if (channel.sampler < 0 || static_cast<size_t>(channel.sampler) >= animation.samplers.size())
      fail(channel_path, "sampler " + std::to_string(channel.sampler) + " does not exist");
    const tinygltf::AnimationSampler& sampler =
        animation.samplers[static_cast<size_t>(channel.sampler)];
    const std::string sampler_path = path + ".samplers[" + std::to_string(channel.sampler) + "]";
    if (sampler.interpolation == "LINEAR") {
      track.interpolation = Track::kLinear;
    } else if (sampler.interpolation == "STEP") {
      track.interpolation = Track::kStep;
    } else if (sampler.interpolation == "CUBICSPLINE") {
      track.interpolation = Track::kCubic;
    } else {
      fail(sampler_path, "unknown interpolation '" + sampler.interpolation + "'");
    }
    track.times =
        readAccessor(model_, sampler.input, sampler_path + ".input",
                     {Kind::kFloat, {TINYGLTF_TYPE_SCALAR}}, options_.max_vertices, nullptr);
    for (size_t k = 1; k < track.times.size(); ++k)
      if (!(track.times[k] > track.times[k - 1]))
        fail(sampler_path + ".input", "key times do not increase at key " + std::to_string(k));
    track.values = readAccessor(model_, sampler.output, sampler_path + ".output", values_use,
                                options_.max_vertices, nullptr);
    track.width = width;
    const size_t per_key = width * (track.interpolation == Track::kCubic ? 3 : 1);
    if (track.values.size() != per_key * track.times.size())
      fail(sampler_path + ".output", std::to_string(track.values.size()) + " values for " +
                                         std::to_string(track.times.size()) + " keys of " +
                                         std::to_string(per_key));
    *duration = std::max(*duration, track.times.back());
    tracks.push_back(std::move(track));
  }
  return tracks;
}

// Global transforms of every node at `seconds` (tracks null: the rest pose), and the animated
// morph weights per node (empty where not animated).
std::vector<glm::dmat4> GltfReader::globals(const std::vector<Track>* tracks, double seconds,
                                            std::vector<std::vector<double>>* weights) const {
  std::vector<NodeRest> pose = rest_;
  if (weights != nullptr) weights->assign(model_.nodes.size(), {});
  if (tracks != nullptr) {
    for (const Track& track : *tracks) {
      const std::vector<double> v = sample(track, seconds);
      NodeRest& node = pose[track.node];
      switch (track.path) {
        case Track::kTranslation:
          node.translation = glm::dvec3(v[0], v[1], v[2]);
          break;
        case Track::kScale:
          node.scale = glm::dvec3(v[0], v[1], v[2]);
          break;
        case Track::kRotation:
          node.rotation = quaternion(v);
          break;
        case Track::kWeights:
          if (weights != nullptr) (*weights)[track.node] = v;
          break;
      }
    }
  }
  std::vector<glm::dmat4> global(model_.nodes.size(), glm::dmat4(1.0));
  for (const size_t i : hierarchy_.order) {
    const NodeRest& n = pose[i];
    const glm::dmat4 local =
        n.has_matrix ? n.matrix : composeTrs(n.translation, n.rotation, n.scale);
    const int parent = hierarchy_.parent[i];
    global[i] = parent < 0 ? local : global[static_cast<size_t>(parent)] * local;
  }
  return global;
}

uint32_t GltfReader::paletteEntry(size_t node, const glm::dmat4& offset) {
  for (size_t b = 0; b < palette_.size(); ++b)
    if (palette_[b].first == node && palette_[b].second == offset) return static_cast<uint32_t>(b);
  palette_.emplace_back(node, offset);
  return static_cast<uint32_t>(palette_.size() - 1);
}

void GltfReader::readPrimitive(size_t mesh_index, size_t p, size_t node, bool skinned,
                               const std::vector<glm::dmat4>& now,
                               const std::vector<double>& node_weights, LoadedMesh* loaded,
                               std::vector<std::vector<Influence>>* influences) {
  const tinygltf::Mesh& mesh = model_.meshes[mesh_index];
  const tinygltf::Primitive& primitive = mesh.primitives[p];
  const std::string path = index("meshes", mesh_index) + ".primitives[" + std::to_string(p) + "]";
  const auto attribute = [&](const char* name) {
    const auto it = primitive.attributes.find(name);
    return it == primitive.attributes.end() ? -1 : it->second;
  };
  const std::string attributes = path + ".attributes.";
  const int position_accessor = attribute("POSITION");
  if (position_accessor < 0) fail(path, "has no POSITION");
  const std::vector<double> positions =
      readAccessor(model_, position_accessor, attributes + "POSITION",
                   {Kind::kFloat, {TINYGLTF_TYPE_VEC3}}, options_.max_vertices, nullptr);
  const size_t n = positions.size() / 3;
  const auto vertexAttribute = [&](const char* name, const AccessorUse& use) {
    const int a = attribute(name);
    if (a < 0) return std::vector<double>();
    std::vector<double> values =
        readAccessor(model_, a, attributes + name, use, options_.max_vertices, nullptr);
    if (model_.accessors[static_cast<size_t>(a)].count != n)
      fail(attributes + name, std::to_string(model_.accessors[static_cast<size_t>(a)].count) +
                                  " elements, POSITION has " + std::to_string(n));
    return values;
  };
  const std::vector<double> normals =
      vertexAttribute("NORMAL", {Kind::kFloat, {TINYGLTF_TYPE_VEC3}, false});
  const std::vector<double> tangents =
      vertexAttribute("TANGENT", {Kind::kFloat, {TINYGLTF_TYPE_VEC4}});
  const std::vector<double> texcoords =
      vertexAttribute("TEXCOORD_0", {Kind::kUnitFloat, {TINYGLTF_TYPE_VEC2}});
  std::vector<double> joints[2], weights[2];
  for (int s = 0; s < 2; ++s) {
    const std::string j = "JOINTS_" + std::to_string(s), w = "WEIGHTS_" + std::to_string(s);
    joints[s] = vertexAttribute(j.c_str(), {Kind::kJoint, {TINYGLTF_TYPE_VEC4}});
    weights[s] = vertexAttribute(w.c_str(), {Kind::kWeight, {TINYGLTF_TYPE_VEC4}});
    if (joints[s].empty() != weights[s].empty())
      fail(path, "has one of " + j + " and " + w + " without the other");
  }

  // Triangles of the primitive (points and lines are left out, as the tool draws triangles).
  const int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
  if (mode > TINYGLTF_MODE_TRIANGLE_FAN)
    fail(path, "unknown primitive mode " + std::to_string(mode));
  std::vector<uint32_t> corners;
  if (primitive.indices >= 0) {
    const std::vector<double> indices = readAccessor(model_, primitive.indices, path + ".indices",
                                                     {Kind::kIndex, {TINYGLTF_TYPE_SCALAR}},
                                                     std::numeric_limits<uint32_t>::max(), nullptr);
    corners.reserve(indices.size());
    for (size_t i = 0; i < indices.size(); ++i) {
      if (indices[i] >= static_cast<double>(n))
        fail(path + ".indices", "index " + std::to_string(static_cast<uint64_t>(indices[i])) +
                                    " (element " + std::to_string(i) + ") is past the " +
                                    std::to_string(n) + " vertices");
      corners.push_back(static_cast<uint32_t>(indices[i]));
    }
  } else {
    for (size_t i = 0; i < n; ++i) corners.push_back(static_cast<uint32_t>(i));
  }
  if (mode < TINYGLTF_MODE_TRIANGLES) return;
  std::vector<uint32_t> triangles;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (corners.size() % 3 != 0)
      fail(path, std::to_string(corners.size()) + " corners, not a multiple of 3");
    triangles = corners;
  } else {
    if (corners.size() < 3)
      fail(path,
           std::to_string(corners.size()) + " vertices for primitive mode " + std::to_string(mode));
    for (size_t i = 0; i + 2 < corners.size(); ++i) {
      if (mode == TINYGLTF_MODE_TRIANGLE_FAN)
        triangles.insert(triangles.end(), {corners[i + 1], corners[i + 2], corners[0]});
      else if (i % 2 == 0)
        triangles.insert(triangles.end(), {corners[i], corners[i + 1], corners[i + 2]});
      else
        triangles.insert(triangles.end(), {corners[i + 1], corners[i], corners[i + 2]});
    }
  }

  // Morph targets: their deltas, counted against the vertices.
  if (primitive.targets.size() > 255) fail(path, "more than 255 morph targets");
  std::vector<std::vector<double>> deltas[3];  // position, normal, tangent per target
  const char* const kTargetAttributes[3] = {"POSITION", "NORMAL", "TANGENT"};
  for (size_t t = 0; t < primitive.targets.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      deltas[k].emplace_back();
      const auto it = primitive.targets[t].find(kTargetAttributes[k]);
      if (it == primitive.targets[t].end()) continue;
      const std::string target_path =
          path + ".targets[" + std::to_string(t) + "]." + kTargetAttributes[k];
      deltas[k].back() =
          readAccessor(model_, it->second, target_path, {Kind::kUnitFloat, {TINYGLTF_TYPE_VEC3}},
                       options_.max_vertices, nullptr);
      if (deltas[k].back().size() != 3 * n)
        fail(target_path, std::to_string(deltas[k].back().size() / 3) + " elements, POSITION has " +
                              std::to_string(n));
    }
  }

  meshdata::MeshData& m = loaded->mesh;
  const size_t base = m.vertexCount();
  if (base + n > options_.max_vertices)
    fail(path, std::to_string(base + n) + " vertices, more than the limit " +
                   std::to_string(options_.max_vertices));

  // Normals: the file's, as they are; computed for a primitive without (or every one, asked).
  const bool file_normals = !normals.empty() && options_.normals == Normals::kFile;
  std::vector<glm::dvec3> computed;
  if (!file_normals) computed = smoothNormals(positions, triangles, n);
  if (file_normals) {
    for (size_t v = 0; v < n; ++v) {
      const double* q = &normals[3 * v];
      if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]))) {
        std::ostringstream text;
        text << q[0] << ", " << q[1] << ", " << q[2];
        throw GltfError{"vertex " + std::to_string(base + v) + ": the file's normal (" +
                        text.str() + ") is not finite"};
      }
    }
  }

  // A static file is baked with its node's transform at the time asked.
  const glm::dmat4 bake = skinned ? glm::dmat4(1.0) : now[node];
  const glm::dmat3 linear(bake);
  const glm::dmat3 normal_matrix = glm::inverseTranspose(linear);
  const auto turn = [](const glm::dmat3& matrix, const glm::dvec3& v, bool keep_length) {
    glm::dvec3 out = matrix * v;
    const double length = glm::length(out), original = glm::length(v);
    if (length > 0.0 && std::isfinite(length)) out *= (keep_length ? original : 1.0) / length;
    return out;
  };
  for (size_t v = 0; v < n; ++v) {
    const glm::dvec3 baked = glm::dvec3(
        bake * glm::dvec4(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2], 1.0));
    glm::dvec3 nrm;
    if (file_normals) {
      nrm = turn(normal_matrix, glm::dvec3(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]),
                 true);
    } else {
      const double length = glm::length(computed[v]);
      if (!(length > 0.0))
        throw GltfError{"vertex " + std::to_string(base + v) +
                        " has no normal: it is in no face, or only in degenerate ones"};
      nrm = turn(normal_matrix, computed[v] / length, false);
      ++loaded->computed_normals;
    }
    for (int c = 0; c < 3; ++c) {
      m.position[c].push_back(static_cast<float>(baked[c]));
      m.normal[c].push_back(static_cast<float>(nrm[c]));
    }
    m.texcoord[0].push_back(texcoords.empty() ? 0.0f : static_cast<float>(texcoords[2 * v]));
    m.texcoord[1].push_back(texcoords.empty() ? 0.0f : static_cast<float>(texcoords[2 * v + 1]));
  }
  if (texcoords.empty()) loaded->missing_texcoords += n;
  for (const uint32_t corner : triangles)
    m.triangles.push_back(static_cast<uint32_t>(base + corner));

  // Tangents: x, y, z turned as a direction (keeping its length), w as the file gives it; a
  // primitive without tangents among others that have some gets zeros.
  const bool any_tangents = !tangents.empty() || !m.tangent[0].empty();
  if (any_tangents) {
    for (int c = 0; c < 4; ++c) m.tangent[c].resize(base, 0.0f);
    for (size_t v = 0; v < n; ++v) {
      glm::dvec3 t(0.0);
      double w = 0.0;
      if (!tangents.empty()) {
        t = turn(linear, glm::dvec3(tangents[4 * v], tangents[4 * v + 1], tangents[4 * v + 2]),
                 true);
        w = tangents[4 * v + 3];
      }
      for (int c = 0; c < 3; ++c) m.tangent[c].push_back(static_cast<float>(t[c]));
      m.tangent[3].push_back(static_cast<float>(w));
    }
  }

  // Morph targets, merged by target index; vertices of primitives without target t hold zeros.
  if (primitive.targets.size() > m.morph_targets.size()) {
    m.morph_targets.resize(primitive.targets.size());
    m.morph_weights.resize(primitive.targets.size(), 0.0f);
    morph_weight_set_.resize(primitive.targets.size(), false);
  }
  const std::vector<double>& defaults = !node_weights.empty() ? node_weights : mesh.weights;
  if (!defaults.empty() && defaults.size() != primitive.targets.size())
    fail(path, std::to_string(defaults.size()) + " morph weights for " +
                   std::to_string(primitive.targets.size()) + " targets");
  for (size_t t = 0; t < primitive.targets.size(); ++t) {
    if (morph_weight_set_[t]) continue;
    morph_weight_set_[t] = true;
    m.morph_weights[t] = defaults.empty() ? 0.0f : static_cast<float>(defaults[t]);
    if (!std::isfinite(m.morph_weights[t])) fail(path, "a morph weight is not finite");
  }
  for (size_t t = 0; t < m.morph_targets.size(); ++t) {
    meshdata::MeshData::MorphTarget& target = m.morph_targets[t];
    std::vector<float>* arrays[3] = {target.position, target.normal, target.tangent};
    const glm::dmat3* matrices[3] = {&linear, &normal_matrix, &linear};
    for (int k = 0; k < 3; ++k) {
      const std::vector<double>* d =
          t < primitive.targets.size() && !deltas[k][t].empty() ? &deltas[k][t] : nullptr;
      if (d == nullptr && arrays[k][0].empty()) continue;
      for (int c = 0; c < 3; ++c) arrays[k][c].resize(base, 0.0f);
      for (size_t v = 0; v < n; ++v) {
        const glm::dvec3 delta =
            d == nullptr ? glm::dvec3(0.0)
                         : *matrices[k] * glm::dvec3((*d)[3 * v], (*d)[3 * v + 1], (*d)[3 * v + 2]);
        for (int c = 0; c < 3; ++c) arrays[k][c].push_back(static_cast<float>(delta[c]));
      }
    }
  }

  if (!skinned) return;
  influences->resize(base + n);
  const int skin = model_.nodes[node].skin;
  if (skin < 0) {
    // A mesh without a skin in a skinned file follows its node rigidly.
    const uint32_t b = paletteEntry(node, glm::dmat4(1.0));
    for (size_t v = 0; v < n; ++v) (*influences)[base + v].push_back({b, 1.0f});
    ++loaded->skinning.rigid_meshes;
    return;
  }
  const tinygltf::Skin& s = model_.skins[static_cast<size_t>(skin)];
  for (int set = 0; set < 2; ++set) {
    if (joints[set].empty()) continue;
    const std::string joint_path = attributes + "JOINTS_" + std::to_string(set);
    for (size_t v = 0; v < n; ++v) {
      for (int k = 0; k < 4; ++k) {
        const double joint = joints[set][4 * v + k];
        const double weight = weights[set][4 * v + k];
        if (joint >= static_cast<double>(s.joints.size()))
          fail(joint_path, "element " + std::to_string(v) + " names joint " +
                               std::to_string(static_cast<uint64_t>(joint)) + ", skin " +
                               std::to_string(skin) + " has " + std::to_string(s.joints.size()));
        if (weight < 0.0)
          fail(attributes + "WEIGHTS_" + std::to_string(set),
               "element " + std::to_string(v) + " has a negative weight");
        if (!(weight > 0.0)) continue;  // zero weights carry no influence
        const size_t j = static_cast<size_t>(joint);
        const uint32_t b = paletteEntry(static_cast<size_t>(s.joints[j]),
                                        inverse_binds_[static_cast<size_t>(skin)][j]);
        (*influences)[base + v].push_back({b, static_cast<float>(weight)});
      }
    }
  }
  // Vertices the skin leaves unweighted follow the mesh's node, as if the mesh were rigid.
  for (size_t v = 0; v < n; ++v)
    if ((*influences)[base + v].empty())
      (*influences)[base + v].push_back({paletteEntry(node, glm::dmat4(1.0)), 1.0f});
}

void GltfReader::read(LoadedMesh* out) {
  const Model& model = model_;
  if (model.asset.version.rfind("2.", 0) != 0)
    throw GltfError{"glTF version '" + model.asset.version + "' is not 2.x"};
  for (const std::string& extension : model.extensionsRequired) {
    static const char* const kHarmless[] = {"KHR_materials_", "KHR_texture_", "KHR_lights_punctual",
                                            "KHR_mesh_quantization", "EXT_texture_webp"};
    bool known = false;
    for (const char* prefix : kHarmless) known = known || extension.rfind(prefix, 0) == 0;
    if (!known)
      throw GltfError{"the file requires the extension " + extension +
                      ", which the loader does not read"};
  }
  hierarchy_ = checkHierarchy(model);
  rest_.clear();
  for (size_t i = 0; i < model.nodes.size(); ++i) rest_.push_back(restOf(model.nodes[i], i));
  for (size_t i = 0; i < model.nodes.size(); ++i) {
    const tinygltf::Node& node = model.nodes[i];
    if (node.mesh >= 0 && static_cast<size_t>(node.mesh) >= model.meshes.size())
      fail(index("nodes", i), "mesh " + std::to_string(node.mesh) + " does not exist");
    if (node.skin >= 0 && static_cast<size_t>(node.skin) >= model.skins.size())
      fail(index("nodes", i), "skin " + std::to_string(node.skin) + " does not exist");
  }
  for (size_t s = 0; s < model.skins.size(); ++s) {
    const tinygltf::Skin& skin = model.skins[s];
    const std::string path = index("skins", s);
    if (skin.joints.empty()) fail(path, "has no joints");
    for (size_t j = 0; j < skin.joints.size(); ++j)
      if (skin.joints[j] < 0 || static_cast<size_t>(skin.joints[j]) >= model.nodes.size())
        fail(path + ".joints[" + std::to_string(j) + "]",
             "node " + std::to_string(skin.joints[j]) + " does not exist");
    // Without inverseBindMatrices every one is the identity (glTF 2.0).
    std::vector<glm::dmat4> inverse(skin.joints.size(), glm::dmat4(1.0));
    if (skin.inverseBindMatrices >= 0) {
      const std::vector<double> m =
          readAccessor(model, skin.inverseBindMatrices, path + ".inverseBindMatrices",
                       {Kind::kFloat, {TINYGLTF_TYPE_MAT4}}, options_.max_vertices, nullptr);
      if (m.size() < 16 * skin.joints.size())
        fail(path + ".inverseBindMatrices", std::to_string(m.size() / 16) + " matrices for " +
                                                std::to_string(skin.joints.size()) + " joints");
      for (size_t j = 0; j < skin.joints.size(); ++j) inverse[j] = glm::make_mat4(&m[16 * j]);
    }
    inverse_binds_.push_back(std::move(inverse));
  }

  // The scene drawn: the default one, else the first, else every root node.
  std::vector<size_t> roots;
  if (!model.scenes.empty()) {
    const int chosen = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (static_cast<size_t>(chosen) >= model.scenes.size())
      throw GltfError{"scene " + std::to_string(chosen) + " does not exist"};
    const std::vector<int>& nodes = model.scenes[static_cast<size_t>(chosen)].nodes;
    for (size_t i = 0; i < nodes.size(); ++i) {
      const std::string path =
          index("scenes", static_cast<size_t>(chosen)) + ".nodes[" + std::to_string(i) + "]";
      if (nodes[i] < 0 || static_cast<size_t>(nodes[i]) >= model.nodes.size())
        fail(path, "node " + std::to_string(nodes[i]) + " does not exist");
      if (hierarchy_.parent[static_cast<size_t>(nodes[i])] >= 0)
        fail(path, "node " + std::to_string(nodes[i]) + " is not a root node");
      roots.push_back(static_cast<size_t>(nodes[i]));
    }
  } else {
    for (size_t i = 0; i < model.nodes.size(); ++i)
      if (hierarchy_.parent[i] < 0) roots.push_back(i);
  }
  // The mesh nodes under those roots, depth first as the file orders children.
  std::vector<size_t> mesh_nodes, stack(roots.rbegin(), roots.rend());
  std::vector<char> seen(model.nodes.size(), 0);
  while (!stack.empty()) {
    const size_t i = stack.back();
    stack.pop_back();
    if (seen[i]) continue;  // a root listed twice
    seen[i] = 1;
    if (model.nodes[i].mesh >= 0) mesh_nodes.push_back(i);
    const std::vector<int>& children = model.nodes[i].children;
    for (auto it = children.rbegin(); it != children.rend(); ++it)
      stack.push_back(static_cast<size_t>(*it));
  }
  bool skinned = false;
  size_t total_vertices = 0;
  for (const size_t i : mesh_nodes) {
    skinned = skinned || model.nodes[i].skin >= 0;
    const tinygltf::Mesh& mesh = model.meshes[static_cast<size_t>(model.nodes[i].mesh)];
    for (const tinygltf::Primitive& primitive : mesh.primitives) {
      const auto it = primitive.attributes.find("POSITION");
      if (it != primitive.attributes.end() && it->second >= 0 &&
          static_cast<size_t>(it->second) < model.accessors.size())
        total_vertices += model.accessors[static_cast<size_t>(it->second)].count;
    }
    // Checked before any vertex is read, so instancing cannot multiply the work unseen.
    if (total_vertices > options_.max_vertices)
      throw GltfError{std::to_string(total_vertices) + " vertices, more than the limit " +
                      std::to_string(options_.max_vertices)};
  }

  double duration = 0.0;
  std::vector<Track> tracks;
  if (!model.animations.empty()) {
    if (options_.animation >= model.animations.size())
      throw GltfError{"animation " + std::to_string(options_.animation) +
                      " requested, the file has " + std::to_string(model.animations.size())};
    tracks = readAnimation(options_.animation, &duration);
  }
  std::vector<std::vector<double>> animated_weights;
  const std::vector<glm::dmat4> rest = globals(nullptr, 0.0, nullptr);
  const std::vector<glm::dmat4> now = globals(&tracks, options_.time_seconds, &animated_weights);

  LoadedMesh loaded;
  loaded.loader = "gltf";
  std::vector<std::vector<Influence>> influences;
  for (const size_t i : mesh_nodes) {
    const size_t mesh = static_cast<size_t>(model.nodes[i].mesh);
    const std::vector<double>& node_weights =
        !animated_weights[i].empty() ? animated_weights[i] : model.nodes[i].weights;
    for (size_t p = 0; p < model.meshes[mesh].primitives.size(); ++p)
      readPrimitive(mesh, p, i, skinned, now, node_weights, &loaded, &influences);
  }
  meshdata::MeshData& m = loaded.mesh;
  if (m.triangles.empty()) throw GltfError{"the file has no triangles"};
  for (int c = 0; c < 4; ++c)
    if (!m.tangent[c].empty()) m.tangent[c].resize(m.vertexCount(), 0.0f);
  for (meshdata::MeshData::MorphTarget& target : m.morph_targets) {
    for (auto* arrays : {target.position, target.normal, target.tangent})
      if (!arrays[0].empty())
        for (int c = 0; c < 3; ++c) arrays[c].resize(m.vertexCount(), 0.0f);
  }
  loaded.normals_from_file = loaded.computed_normals == 0;
  loaded.texcoords_from_file = loaded.missing_texcoords == 0;

  if (skinned) {
    Skinning& skin = loaded.skinning;
    if (palette_.size() > 65536)
      throw GltfError{std::to_string(palette_.size()) + " bones, more than 65536"};
    m.bone_count = static_cast<uint32_t>(palette_.size());
    keepLargestInfluences(&influences, &loaded);
    for (const auto& [node, offset] : palette_) {
      const std::string& name = model.nodes[node].name;
      skin.bone_names.push_back(name.empty() ? "node" + std::to_string(node) : name);
      skin.offsets.emplace_back(offset);
      skin.bind_pose.emplace_back(rest[node]);
      m.palette.emplace_back(now[node] * offset);
    }
    skin.animation_count = model.animations.size();
    if (!tracks.empty() || !model.animations.empty()) {
      skin.animation_name = model.animations[options_.animation].name;
      skin.animation_seconds = duration;
    }
  }
  *out = std::move(loaded);
}

}  // namespace

Result loadGltf(const char* data, size_t size, const std::string& path, const std::string& name,
                bool binary, const LoadOptions& options, LoadedMesh* out) {
  if (size > std::numeric_limits<unsigned int>::max())
    return Result::failure(name + ": larger than 4 GB");
  FileAccess access;
  if (!path.empty()) {
    std::error_code error;
    const std::filesystem::path absolute = std::filesystem::absolute(path, error);
    access.directory = absolute.parent_path().string();
  }
  tinygltf::TinyGLTF parser;
  parser.SetImageLoader(skipImage, nullptr);
  parser.SetFsCallbacks({fileExists, expandPath, readWholeFile, refuseWrite, &access});
  Model model;
  std::string error, warning;
  bool parsed = false;
  try {
    parsed = binary ? parser.LoadBinaryFromMemory(&model, &error, &warning,
                                                  reinterpret_cast<const unsigned char*>(data),
                                                  static_cast<unsigned int>(size), access.directory)
                    : parser.LoadASCIIFromString(&model, &error, &warning, data,
                                                 static_cast<unsigned int>(size), access.directory);
  } catch (const std::exception& e) {
    return Result::failure(name + ": glTF: " + e.what());
  }
  if (!parsed) {
    while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
    for (char& c : error)
      if (c == '\n') c = ';';
    return Result::failure(name + ": glTF: " + (error.empty() ? "cannot be read" : error));
  }
  try {
    LoadedMesh loaded;
    GltfReader(model, options).read(&loaded);
    loaded.mesh.name = name;
    *out = std::move(loaded);
  } catch (const GltfError& e) {
    return Result::failure(name + ": " + e.message);
  } catch (const std::bad_alloc&) {
    return Result::failure(name + ": out of memory");
  }
  return Result::success();
}

}  // namespace vertexpipe::io::detail
