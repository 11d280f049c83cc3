// SPDX-License-Identifier: MIT
#include "tube.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>

#include "mesh_io.h"

namespace vertexpipe::io {
namespace {

constexpr double kPi = 3.14159265358979323846;

const char* exporterId(const std::string& extension) {
  if (extension == "glb") return "glb2";
  if (extension == "gltf") return "gltf2";
  if (extension == "dae") return "collada";
  if (extension == "x") return "x";
  if (extension == "fbx") return "fbx";
  return nullptr;
}

std::string boneName(uint32_t b) { return "bone" + std::to_string(b); }

// Weight of bone b at height y (before normalisation): a tent around the bone's middle, so a
// vertex near a joint follows the bones on both sides; the ends follow their bone alone.
float tentWeight(const TubeOptions& o, uint32_t b, float y) {
  const float middle = (static_cast<float>(b) + 0.5f) * o.bone_length;
  if ((b == 0 && y <= middle) || (b + 1 == o.bones && y >= middle)) return 1.0f;
  return std::max(0.0f, 1.0f - std::fabs(y - middle) / (o.blend_bones * o.bone_length));
}

aiMatrix4x4 translationY(float y) {
  aiMatrix4x4 m;
  m.b4 = y;
  return m;
}

aiMesh* buildMesh(const TubeOptions& o) {
  auto mesh = std::make_unique<aiMesh>();
  mesh->mName = "tube";
  mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  mesh->mMaterialIndex = 0;
  const uint32_t rings = o.bones * o.segments_per_bone + 1;
  const uint32_t per_ring = o.sides + 1;  // the seam is duplicated so u runs 0..1
  const uint32_t n = rings * per_ring;
  mesh->mNumVertices = n;
  mesh->mVertices = new aiVector3D[n];
  mesh->mNormals = new aiVector3D[n];
  mesh->mTextureCoords[0] = new aiVector3D[n];
  mesh->mNumUVComponents[0] = 2;
  const float height = static_cast<float>(o.bones) * o.bone_length;
  for (uint32_t r = 0; r < rings; ++r) {
    const float v = static_cast<float>(r) / static_cast<float>(rings - 1);
    for (uint32_t s = 0; s < per_ring; ++s) {
      const float u = static_cast<float>(s) / static_cast<float>(o.sides);
      const float a = static_cast<float>(2.0 * kPi) * u;
      const uint32_t i = r * per_ring + s;
      mesh->mNormals[i] = aiVector3D(std::cos(a), 0.0f, std::sin(a));
      mesh->mVertices[i] =
          aiVector3D(o.radius * std::cos(a), v * height, o.radius * std::sin(a));
      mesh->mTextureCoords[0][i] = aiVector3D(u, v, 0.0f);
    }
  }
  mesh->mNumFaces = 2 * (rings - 1) * o.sides;
  mesh->mFaces = new aiFace[mesh->mNumFaces];
  uint32_t f = 0;
  for (uint32_t r = 0; r + 1 < rings; ++r) {
    for (uint32_t s = 0; s < o.sides; ++s) {
      const uint32_t a = r * per_ring + s, b = a + 1, c = a + per_ring, d = c + 1;
      const uint32_t quads[2][3] = {{a, c, b}, {b, c, d}};
      for (const auto& tri : quads) {
        aiFace& face = mesh->mFaces[f++];
        face.mNumIndices = 3;
        face.mIndices = new unsigned[3]{tri[0], tri[1], tri[2]};
      }
    }
  }
  mesh->mNumBones = o.bones;
  mesh->mBones = new aiBone*[o.bones];
  for (uint32_t b = 0; b < o.bones; ++b) mesh->mBones[b] = nullptr;
  for (uint32_t b = 0; b < o.bones; ++b) {
    auto bone = std::make_unique<aiBone>();
    bone->mName = boneName(b);
    // The bind pose of bone b is a translation up the tube; the offset undoes it.
    bone->mOffsetMatrix = translationY(-static_cast<float>(b) * o.bone_length);
    std::vector<aiVertexWeight> weights;
    for (uint32_t i = 0; i < n; ++i) {
      const float y = mesh->mVertices[i].y;
      float sum = 0.0f;
      for (uint32_t k = 0; k < o.bones; ++k) sum += tentWeight(o, k, y);
      const float w = tentWeight(o, b, y) / sum;
      if (w > 0.0f) weights.emplace_back(i, w);
    }
    bone->mNumWeights = static_cast<unsigned>(weights.size());
    bone->mWeights = new aiVertexWeight[weights.size()];
    std::copy(weights.begin(), weights.end(), bone->mWeights);
    mesh->mBones[b] = bone.release();
  }
  return mesh.release();
}

aiAnimation* buildAnimation(const TubeOptions& o) {
  auto animation = std::make_unique<aiAnimation>();
  animation->mName = "bend";
  // One tick per millisecond, as Assimp's glTF importer reports.
  animation->mTicksPerSecond = 1000.0;
  animation->mDuration = o.duration_seconds * 1000.0;
  animation->mNumChannels = o.bones;
  animation->mChannels = new aiNodeAnim*[o.bones];
  for (uint32_t b = 0; b < o.bones; ++b) animation->mChannels[b] = nullptr;
  const uint32_t keys = std::max(o.keys, 2u);
  for (uint32_t b = 0; b < o.bones; ++b) {
    auto channel = std::make_unique<aiNodeAnim>();
    channel->mNodeName = boneName(b);
    channel->mNumPositionKeys = 1;
    channel->mPositionKeys = new aiVectorKey[1];
    channel->mPositionKeys[0] =
        aiVectorKey(0.0, aiVector3D(0.0f, b == 0 ? 0.0f : o.bone_length, 0.0f));
    channel->mNumScalingKeys = 1;
    channel->mScalingKeys = new aiVectorKey[1];
    channel->mScalingKeys[0] = aiVectorKey(0.0, aiVector3D(1.0f, 1.0f, 1.0f));
    channel->mNumRotationKeys = keys;
    channel->mRotationKeys = new aiQuatKey[keys];
    for (uint32_t k = 0; k < keys; ++k) {
      const double seconds = o.duration_seconds * k / (keys - 1);
      const double angle = tubeBendRadians(o, seconds);
      channel->mRotationKeys[k] =
          aiQuatKey(seconds * 1000.0, aiQuaternion(aiVector3D(0.0f, 0.0f, 1.0f),
                                                   static_cast<float>(angle)));
    }
    animation->mChannels[b] = channel.release();
  }
  return animation.release();
}

std::unique_ptr<aiScene> buildScene(const TubeOptions& o) {
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode("tube_root");
  aiNode* root = scene->mRootNode;
  aiNode* mesh_node = new aiNode("tube_mesh");
  mesh_node->mParent = root;
  mesh_node->mNumMeshes = 1;
  mesh_node->mMeshes = new unsigned[1]{0};
  // The chain: bone0 at the origin, each next bone one bone length up its parent.
  aiNode* chain = new aiNode(boneName(0));
  chain->mParent = root;
  root->mNumChildren = 2;
  root->mChildren = new aiNode*[2]{mesh_node, chain};
  aiNode* parent = chain;
  for (uint32_t b = 1; b < o.bones; ++b) {
    aiNode* bone = new aiNode(boneName(b));
    bone->mTransformation = translationY(o.bone_length);
    bone->mParent = parent;
    parent->mNumChildren = 1;
    parent->mChildren = new aiNode*[1]{bone};
    parent = bone;
  }
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial*[1]{new aiMaterial()};
  scene->mNumMeshes = 1;
  scene->mMeshes = new aiMesh*[1]{buildMesh(o)};
  scene->mNumAnimations = 1;
  scene->mAnimations = new aiAnimation*[1]{buildAnimation(o)};
  return scene;
}

Result checkOptions(const TubeOptions& o) {
  if (o.bones < 1 || o.bones > 64) return Result::failure("tube: bones must be 1..64");
  if (o.segments_per_bone < 1 || o.segments_per_bone > 64)
    return Result::failure("tube: segments per bone must be 1..64");
  if (o.sides < 3 || o.sides > 256) return Result::failure("tube: sides must be 3..256");
  if (!(o.radius > 0.0f) || !(o.bone_length > 0.0f))
    return Result::failure("tube: radius and bone length must be positive");
  if (!(o.blend_bones > 0.0f)) return Result::failure("tube: blend must be positive");
  if (!(o.duration_seconds > 0.0)) return Result::failure("tube: duration must be positive");
  return Result::success();
}

}  // namespace

double tubeBendRadians(const TubeOptions& options, double key_seconds) {
  return options.bend_degrees * kPi / 180.0 *
         std::sin(2.0 * kPi * key_seconds / options.duration_seconds);
}

Result writeTube(const TubeOptions& options, const std::string& path) {
  if (Result r = checkOptions(options); !r) return r;
  const char* id = exporterId(extensionOf(path));
  if (id == nullptr)
    return Result::failure(path + ": the tube is written as glb, gltf, dae, x or fbx");
  try {
    const std::unique_ptr<aiScene> scene = buildScene(options);
    Assimp::Exporter exporter;
    if (exporter.Export(scene.get(), id, path) != aiReturn_SUCCESS)
      return Result::failure(path + ": " + exporter.GetErrorString());
  } catch (const std::exception& e) {
    return Result::failure(path + ": " + e.what());
  }
  return Result::success();
}

Result tubeBlob(const TubeOptions& options, const std::string& extension,
                std::vector<unsigned char>* out) {
  if (Result r = checkOptions(options); !r) return r;
  const char* id = exporterId(extension);
  if (id == nullptr || extension == "gltf")
    return Result::failure("tube: in memory the tube is written as glb, dae, x or fbx");
  try {
    const std::unique_ptr<aiScene> scene = buildScene(options);
    Assimp::Exporter exporter;
    const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), id);
    if (blob == nullptr) return Result::failure(std::string("tube: ") + exporter.GetErrorString());
    const auto* bytes = static_cast<const unsigned char*>(blob->data);
    out->assign(bytes, bytes + blob->size);
  } catch (const std::exception& e) {
    return Result::failure(std::string("tube: ") + e.what());
  }
  return Result::success();
}

}  // namespace vertexpipe::io
