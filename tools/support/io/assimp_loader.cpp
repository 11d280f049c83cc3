// SPDX-License-Identifier: MIT
// Skinned (and any other) meshes through Assimp: FBX, Collada, DirectX .x, ... Runs in the
// child process only (child_process.cpp): Assimp's importers are not trusted with the tool.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "loaders.h"

namespace vertexpipe::io {
namespace {

// aiMatrix4x4 is row-major with column vectors (a4 is the x translation); GLM stores columns.
glm::dmat4 toGlm(const aiMatrix4x4& m) { return glm::transpose(glm::dmat4(glm::make_mat4(&m.a1))); }

template <class Key>
std::pair<unsigned, double> bracket(const Key* keys, unsigned count, double ticks) {
  // The key at or before `ticks` and the blend factor towards the next one; times outside the
  // keys clamp to the first or the last.
  if (count == 1 || ticks <= keys[0].mTime) return {0, 0.0};
  if (ticks >= keys[count - 1].mTime) return {count - 1, 0.0};
  const Key* next = std::upper_bound(keys, keys + count, ticks,
                                     [](double t, const Key& k) { return t < k.mTime; });
  // Key times out of order or NaN (a file's, unchecked by Assimp) leave the search's answer
  // anywhere in [keys, keys + count]: keep it to a pair of keys and the blend to [0, 1].
  if (next == keys) return {0, 0.0};
  if (next == keys + count) return {count - 1, 0.0};
  const unsigned i = static_cast<unsigned>(next - keys) - 1;
  const double span = keys[i + 1].mTime - keys[i].mTime;
  const double f = span > 0.0 ? (ticks - keys[i].mTime) / span : 0.0;
  return {i, f >= 0.0 ? std::min(f, 1.0) : 0.0};
}

glm::dvec3 sampleVector(const aiVectorKey* keys, unsigned count, double ticks,
                        glm::dvec3 fallback) {
  if (count == 0) return fallback;
  const auto [i, f] = bracket(keys, count, ticks);
  const glm::dvec3 a(keys[i].mValue.x, keys[i].mValue.y, keys[i].mValue.z);
  if (f == 0.0) return a;
  const glm::dvec3 b(keys[i + 1].mValue.x, keys[i + 1].mValue.y, keys[i + 1].mValue.z);
  return a + (b - a) * f;
}

glm::dquat sampleRotation(const aiQuatKey* keys, unsigned count, double ticks,
                          glm::dquat fallback) {
  if (count == 0) return fallback;
  const auto [i, f] = bracket(keys, count, ticks);
  const aiQuaternion& qa = keys[i].mValue;
  const glm::dquat a(qa.w, qa.x, qa.y, qa.z);
  if (f == 0.0) return glm::normalize(a);
  const aiQuaternion& qb = keys[i + 1].mValue;
  glm::dquat b(qb.w, qb.x, qb.y, qb.z);
  // Shortest arc: q and -q are the same rotation.
  if (glm::dot(a, b) < 0.0) b = -b;
  return glm::normalize(glm::slerp(a, b, f));
}

struct Decomposed {
  glm::dvec3 translation{0.0}, scale{1.0};
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
};

Decomposed decompose(const aiMatrix4x4& m) {
  aiVector3D s, t;
  aiQuaternion r;
  m.Decompose(s, r, t);
  Decomposed d;
  d.translation = {t.x, t.y, t.z};
  d.scale = {s.x, s.y, s.z};
  d.rotation = glm::dquat(r.w, r.x, r.y, r.z);
  return d;
}

// Global node transforms at one animation time.
class Pose {
 public:
  Pose(const aiScene* scene, const aiAnimation* animation, double seconds) {
    if (animation != nullptr) {
      const double rate = animation->mTicksPerSecond > 0.0 ? animation->mTicksPerSecond : 25.0;
      ticks_ = seconds * rate;
      for (unsigned c = 0; c < animation->mNumChannels; ++c) {
        const aiNodeAnim* channel = animation->mChannels[c];
        if (channel != nullptr) channels_[channel->mNodeName.C_Str()] = channel;
      }
    }
    walk(scene->mRootNode, glm::dmat4(1.0), 0);
  }
  // false if the node is not in the hierarchy.
  bool global(const std::string& name, glm::dmat4* out) const {
    const auto it = globals_.find(name);
    if (it == globals_.end()) return false;
    *out = it->second;
    return true;
  }
  bool global(const aiNode* node, glm::dmat4* out) const {
    const auto it = by_node_.find(node);
    if (it == by_node_.end()) return false;
    *out = it->second;
    return true;
  }

 private:
  glm::dmat4 local(const aiNode* node) const {
    const auto it = channels_.find(node->mName.C_Str());
    if (it == channels_.end()) return toGlm(node->mTransformation);
    const aiNodeAnim* ch = it->second;
    // Channels without keys of one kind keep the node's own value of that kind.
    const Decomposed rest = decompose(node->mTransformation);
    const glm::dvec3 t =
        sampleVector(ch->mPositionKeys, ch->mNumPositionKeys, ticks_, rest.translation);
    const glm::dquat r =
        sampleRotation(ch->mRotationKeys, ch->mNumRotationKeys, ticks_, rest.rotation);
    const glm::dvec3 s = sampleVector(ch->mScalingKeys, ch->mNumScalingKeys, ticks_, rest.scale);
    return detail::composeTrs(t, r, s);
  }
  void walk(const aiNode* node, const glm::dmat4& parent, int depth) {
    // Assimp validates the hierarchy; the depth bound only guards against a cycle.
    if (node == nullptr || depth > 1024) return;
    const glm::dmat4 g = parent * local(node);
    globals_.emplace(node->mName.C_Str(), g);
    by_node_.emplace(node, g);
    for (unsigned i = 0; i < node->mNumChildren; ++i) walk(node->mChildren[i], g, depth + 1);
  }

  double ticks_ = 0.0;
  std::map<std::string, const aiNodeAnim*> channels_;
  std::map<std::string, glm::dmat4> globals_;
  std::map<const aiNode*, glm::dmat4> by_node_;
};

struct MeshInstance {
  const aiMesh* mesh;
  const aiNode* node;
};

void collectInstances(const aiScene* scene, const aiNode* node, int depth,
                      std::vector<MeshInstance>* out) {
  if (node == nullptr || depth > 1024) return;
  for (unsigned i = 0; i < node->mNumMeshes; ++i) {
    const unsigned index = node->mMeshes[i];
    if (index < scene->mNumMeshes && scene->mMeshes[index] != nullptr)
      out->push_back({scene->mMeshes[index], node});
  }
  for (unsigned i = 0; i < node->mNumChildren; ++i)
    collectInstances(scene, node->mChildren[i], depth + 1, out);
}

// Builds the palette: bones are identified by node name and offset matrix (the same joint
// bound by two meshes shares one entry).
class PaletteBuilder {
 public:
  uint32_t add(const std::string& node_name, const glm::dmat4& offset) {
    for (uint32_t b = 0; b < names_.size(); ++b)
      if (names_[b] == node_name && offsets_[b] == offset) return b;
    names_.push_back(node_name);
    offsets_.push_back(offset);
    return static_cast<uint32_t>(names_.size() - 1);
  }
  size_t size() const { return names_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<glm::dmat4>& offsets() const { return offsets_; }

 private:
  std::vector<std::string> names_;
  std::vector<glm::dmat4> offsets_;
};

// `file_normals`: the meshes whose normals are the file's (Assimp computed the others').
Result fromScene(const aiScene* scene, const std::string& name, const LoadOptions& options,
                 const std::set<const aiMesh*>& file_normals, LoadedMesh* out) {
  if (scene->mRootNode == nullptr)
    return Result::failure(name + ": the file has no node hierarchy");
  std::vector<MeshInstance> instances;
  collectInstances(scene, scene->mRootNode, 0, &instances);
  size_t total_vertices = 0;
  bool skinned = false;
  for (const MeshInstance& inst : instances) {
    if ((inst.mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0) continue;
    total_vertices += inst.mesh->mNumVertices;
    skinned = skinned || inst.mesh->mNumBones > 0;
  }
  if (total_vertices == 0) return Result::failure(name + ": the file has no triangle meshes");
  if (total_vertices > options.max_vertices)
    return Result::failure(name + ": " + std::to_string(total_vertices) +
                           " vertices, more than the limit " +
                           std::to_string(options.max_vertices));

  const aiAnimation* animation = nullptr;
  if (scene->mNumAnimations > 0) {
    if (options.animation >= scene->mNumAnimations)
      return Result::failure(name + ": animation " + std::to_string(options.animation) +
                             " requested, the file has " + std::to_string(scene->mNumAnimations));
    animation = scene->mAnimations[options.animation];
  }
  const Pose rest(scene, nullptr, 0.0);
  const Pose pose(scene, animation, options.time_seconds);

  LoadedMesh loaded;
  loaded.loader = "assimp";
  meshdata::MeshData& m = loaded.mesh;
  m.name = name;
  Skinning& skin = loaded.skinning;
  PaletteBuilder palette;
  std::vector<std::vector<detail::Influence>> influences;
  for (const MeshInstance& inst : instances) {
    const aiMesh* mesh = inst.mesh;
    if ((mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0) continue;
    const uint32_t base = static_cast<uint32_t>(m.vertexCount());
    const unsigned n = mesh->mNumVertices;
    if (mesh->mVertices == nullptr) return Result::failure(name + ": a mesh has no positions");
    const bool normals_from_file = file_normals.count(mesh) != 0;
    if (mesh->mTextureCoords[0] == nullptr) loaded.missing_texcoords += n;
    // Static files are baked into object space with their nodes' transforms at the time asked.
    glm::dmat4 bake(1.0);
    if (!skinned) pose.global(inst.node, &bake);
    const glm::dmat3 bake_normal = glm::inverseTranspose(glm::dmat3(bake));
    for (unsigned v = 0; v < n; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      const glm::dvec3 pw = glm::dvec3(bake * glm::dvec4(p.x, p.y, p.z, 1.0));
      glm::dvec3 nw(0.0);
      if (mesh->mNormals != nullptr) {
        const aiVector3D& q = mesh->mNormals[v];
        const glm::dvec3 normal(q.x, q.y, q.z);
        nw = bake_normal * normal;
        const double len = glm::length(nw);
        if (normals_from_file) {
          // The file's normal as it is, zero or unnormalised: a static file's bake turns it and
          // keeps its length.
          if (!std::isfinite(glm::length(normal))) {
            std::ostringstream text;
            text << q.x << ", " << q.y << ", " << q.z;
            return Result::failure(name + ": vertex " + std::to_string(base + v) +
                                   ": the file's normal (" + text.str() + ") is not finite");
          }
          if (len > 0.0 && std::isfinite(len)) nw *= glm::length(normal) / len;
        } else if (len > 0.0 && std::isfinite(len)) {
          nw /= len;
        }
      }
      if (!normals_from_file) {
        // Assimp leaves a vertex in no face (or only in degenerate ones) without a normal.
        if (!(std::fabs(glm::length(nw) - 1.0) <= 1e-3))
          return Result::failure(name + ": vertex " + std::to_string(base + v) +
                                 " has no normal: it is in no face, or only in degenerate ones");
        ++loaded.computed_normals;
      }
      for (int c = 0; c < 3; ++c) {
        m.position[c].push_back(static_cast<float>(pw[c]));
        m.normal[c].push_back(static_cast<float>(nw[c]));
      }
      const aiVector3D uv =
          mesh->mTextureCoords[0] != nullptr ? mesh->mTextureCoords[0][v] : aiVector3D(0, 0, 0);
      m.texcoord[0].push_back(uv.x);
      m.texcoord[1].push_back(uv.y);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines of a mixed mesh
      for (unsigned c = 0; c < 3; ++c) {
        if (face.mIndices[c] >= n)
          return Result::failure(name + ": face " + std::to_string(f) + " indexes vertex " +
                                 std::to_string(face.mIndices[c]) + " of " + std::to_string(n));
        m.triangles.push_back(base + face.mIndices[c]);
      }
    }
    if (!skinned) continue;
    influences.resize(m.vertexCount());
    if (mesh->mNumBones == 0) {
      // A boneless mesh in a skinned file follows its node rigidly.
      const uint32_t b = palette.add(inst.node->mName.C_Str(), glm::dmat4(1.0));
      for (unsigned v = 0; v < n; ++v) influences[base + v].push_back({b, 1.0f});
      ++skin.rigid_meshes;
      continue;
    }
    for (unsigned bi = 0; bi < mesh->mNumBones; ++bi) {
      const aiBone* bone = mesh->mBones[bi];
      if (bone == nullptr) continue;
      glm::dmat4 unused;
      if (!rest.global(bone->mName.C_Str(), &unused))
        return Result::failure(name + ": bone '" + bone->mName.C_Str() +
                               "' has no node in the hierarchy");
      const uint32_t b = palette.add(bone->mName.C_Str(), toGlm(bone->mOffsetMatrix));
      for (unsigned w = 0; w < bone->mNumWeights; ++w) {
        const aiVertexWeight& vw = bone->mWeights[w];
        if (vw.mVertexId >= n)
          return Result::failure(name + ": bone '" + bone->mName.C_Str() + "' weights vertex " +
                                 std::to_string(vw.mVertexId) + " of " + std::to_string(n));
        if (!(vw.mWeight > 0.0f)) continue;  // zero (or NaN) weights carry no influence
        influences[base + vw.mVertexId].push_back({b, vw.mWeight});
      }
    }
    // Vertices the skin leaves unweighted follow the mesh's node, as if the mesh were rigid.
    for (unsigned v = 0; v < n; ++v) {
      if (influences[base + v].empty()) {
        const uint32_t b = palette.add(inst.node->mName.C_Str(), glm::dmat4(1.0));
        influences[base + v].push_back({b, 1.0f});
      }
    }
  }

  loaded.normals_from_file = loaded.computed_normals == 0;
  loaded.texcoords_from_file = loaded.missing_texcoords == 0;
  if (skinned) {
    if (palette.size() > 65536)
      return Result::failure(name + ": " + std::to_string(palette.size()) +
                             " bones, more than 65536");
    m.bone_count = static_cast<uint32_t>(palette.size());
    detail::keepLargestInfluences(&influences, &loaded);
    for (size_t b = 0; b < palette.size(); ++b) {
      glm::dmat4 bind(1.0), now(1.0);
      rest.global(palette.names()[b], &bind);
      pose.global(palette.names()[b], &now);
      skin.bone_names.push_back(palette.names()[b]);
      skin.offsets.emplace_back(palette.offsets()[b]);
      skin.bind_pose.emplace_back(bind);
      m.palette.emplace_back(now * palette.offsets()[b]);
    }
    if (animation != nullptr) {
      skin.animation_name = animation->mName.C_Str();
      const double rate = animation->mTicksPerSecond > 0.0 ? animation->mTicksPerSecond : 25.0;
      skin.animation_seconds = animation->mDuration / rate;
    }
    skin.animation_count = scene->mNumAnimations;
  }
  *out = std::move(loaded);
  return Result::success();
}

}  // namespace

namespace detail {

Result loadWithAssimp(const char* data, size_t size, const std::string& path,
                      const std::string& name, const std::string& extension,
                      const LoadOptions& options, LoadedMesh* out) {
  try {
    // Assimp logs nothing unless a logger is created (DefaultLogger stays the null logger).
    Assimp::Importer importer;
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                                aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    // The 8-influence limit is applied here, with a report, not by Assimp's LimitBoneWeights.
    // Normals are generated in a second step, so that the meshes whose normals are the file's
    // are known.
    const unsigned flags =
        aiProcess_Triangulate | aiProcess_SortByPType | aiProcess_ValidateDataStructure;
    const aiScene* scene = path.empty()
                               ? importer.ReadFileFromMemory(data, size, flags, extension.c_str())
                               : importer.ReadFile(path, flags);
    const auto failure = [&]() {
      std::string reason = importer.GetErrorString();
      if (reason.empty()) reason = "Assimp could not read the file";
      return Result::failure(name + ": " + reason);
    };
    if (scene == nullptr) return failure();
    if ((scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0)
      return Result::failure(name + ": the file is incomplete (no meshes, or a partial scene)");
    std::set<const aiMesh*> file_normals;
    const bool recompute = options.normals == Normals::kRecompute;
    for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
      const aiMesh* mesh = scene->mMeshes[i];
      if (mesh != nullptr && mesh->mNormals != nullptr && !recompute) file_normals.insert(mesh);
    }
    // Smooth normals for the meshes without (every mesh with ForceGenNormals).
    const unsigned normal_flags =
        aiProcess_GenSmoothNormals | (recompute ? unsigned{aiProcess_ForceGenNormals} : 0u);
    scene = importer.ApplyPostProcessing(normal_flags);
    if (scene == nullptr) return failure();
    return fromScene(scene, name, options, file_normals, out);
  } catch (const std::exception& e) {
    return Result::failure(name + ": " + e.what());
  }
}

}  // namespace detail
}  // namespace vertexpipe::io
