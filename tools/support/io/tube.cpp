// SPDX-License-Identifier: MIT
#include "tube.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <memory>
#include <sstream>

#include <assimp/scene.h>
#include <assimp/Exporter.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "gltf_model.h"
#include "loaders.h"
#include "mesh_io.h"

namespace vertexpipe::io {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string boneName(uint32_t b) { return "bone" + std::to_string(b); }

// Weight of bone b at height y (before normalisation): a tent around the bone's middle, so a
// vertex near a joint follows the bones on both sides; the ends follow their bone alone.
float tentWeight(const TubeOptions& o, uint32_t b, float y) {
  const float middle = (static_cast<float>(b) + 0.5f) * o.bone_length;
  if ((b == 0 && y <= middle) || (b + 1 == o.bones && y >= middle)) return 1.0f;
  return std::max(0.0f, 1.0f - std::fabs(y - middle) / (o.blend_bones * o.bone_length));
}

// The joint angle of the animation at `seconds`: the keys' angles, linear between keys (slerp
// about one axis), clamped to the first and last key.
double bendAt(const TubeOptions& o, double seconds) {
  const uint32_t keys = std::max(o.keys, 2u);
  const double step = o.duration_seconds / (keys - 1);
  const double clamped = std::min(std::max(seconds, 0.0), o.duration_seconds);
  const double k = std::min(std::floor(clamped / step), static_cast<double>(keys - 2));
  const double f = (clamped - k * step) / step;
  return tubeBendRadians(o, k * step) * (1.0 - f) + tubeBendRadians(o, (k + 1) * step) * f;
}

// Global transform of each bone with every joint turned by `angle` about +z: bone b sits one
// bone length up bone b - 1.
std::vector<glm::dmat4> boneGlobals(const TubeOptions& o, double angle) {
  std::vector<glm::dmat4> globals;
  glm::dmat4 global(1.0);
  for (uint32_t b = 0; b < o.bones; ++b) {
    const glm::dvec3 up(0.0, b == 0 ? 0.0 : o.bone_length, 0.0);
    global = global * glm::rotate(glm::translate(glm::dmat4(1.0), up), angle, glm::dvec3(0, 0, 1));
    globals.push_back(global);
  }
  return globals;
}

glm::dmat4 inverseBind(const TubeOptions& o, uint32_t b) {
  return glm::translate(glm::dmat4(1.0),
                        glm::dvec3(0.0, -static_cast<double>(b) * o.bone_length, 0.0));
}

aiMatrix4x4 translationY(float y) {
  aiMatrix4x4 m;
  m.b4 = y;
  return m;
}

aiMatrix4x4 toAssimp(const glm::mat4& m) {
  aiMatrix4x4 a;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) a[r][c] = m[c][r];
  return a;
}

// The tube as an Assimp mesh (for the Collada, .x and FBX files), from its bind pose.
aiMesh* buildMesh(const TubeOptions& o, const LoadedMesh& bind) {
  const meshdata::MeshData& m = bind.mesh;
  auto mesh = std::make_unique<aiMesh>();
  mesh->mName = "tube";
  mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  mesh->mMaterialIndex = 0;
  const auto n = static_cast<unsigned>(m.vertexCount());
  mesh->mNumVertices = n;
  mesh->mVertices = new aiVector3D[n];
  mesh->mNormals = new aiVector3D[n];
  mesh->mTextureCoords[0] = new aiVector3D[n];
  mesh->mNumUVComponents[0] = 2;
  for (unsigned i = 0; i < n; ++i) {
    mesh->mVertices[i] = aiVector3D(m.position[0][i], m.position[1][i], m.position[2][i]);
    mesh->mNormals[i] = aiVector3D(m.normal[0][i], m.normal[1][i], m.normal[2][i]);
    mesh->mTextureCoords[0][i] = aiVector3D(m.texcoord[0][i], m.texcoord[1][i], 0.0f);
  }
  mesh->mNumFaces = static_cast<unsigned>(m.triangles.size() / 3);
  mesh->mFaces = new aiFace[mesh->mNumFaces];
  for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
    aiFace& face = mesh->mFaces[f];
    face.mNumIndices = 3;
    face.mIndices =
        new unsigned[3]{m.triangles[3 * f], m.triangles[3 * f + 1], m.triangles[3 * f + 2]};
  }
  mesh->mNumBones = o.bones;
  mesh->mBones = new aiBone*[o.bones];
  for (uint32_t b = 0; b < o.bones; ++b) mesh->mBones[b] = nullptr;
  for (uint32_t b = 0; b < o.bones; ++b) {
    auto bone = std::make_unique<aiBone>();
    bone->mName = boneName(b);
    bone->mOffsetMatrix = toAssimp(bind.skinning.offsets[b]);
    std::vector<aiVertexWeight> weights;
    for (unsigned i = 0; i < n; ++i)
      for (uint32_t j = 0; j < m.influences; ++j)
        if (m.index_u16[j][i] == b && m.weight[j][i] > 0.0f)
          weights.emplace_back(i, m.weight[j][i]);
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
  // One tick per second: Assimp's Collada exporter writes tick values as seconds.
  animation->mTicksPerSecond = 1.0;
  animation->mDuration = o.duration_seconds;
  animation->mNumChannels = o.bones;
  animation->mChannels = new aiNodeAnim*[o.bones];
  for (uint32_t b = 0; b < o.bones; ++b) animation->mChannels[b] = nullptr;
  const uint32_t keys = std::max(o.keys, 2u);
  for (uint32_t b = 0; b < o.bones; ++b) {
    auto channel = std::make_unique<aiNodeAnim>();
    channel->mNodeName = boneName(b);
    // Every kind of key at every key time: Assimp's Collada exporter writes a channel's
    // samplers only when the three key counts agree.
    channel->mNumPositionKeys = keys;
    channel->mNumRotationKeys = keys;
    channel->mNumScalingKeys = keys;
    channel->mPositionKeys = new aiVectorKey[keys];
    channel->mRotationKeys = new aiQuatKey[keys];
    channel->mScalingKeys = new aiVectorKey[keys];
    const aiVector3D offset(0.0f, b == 0 ? 0.0f : o.bone_length, 0.0f);
    for (uint32_t k = 0; k < keys; ++k) {
      const double seconds = o.duration_seconds * k / (keys - 1);
      const double ticks = seconds;
      const auto angle = static_cast<float>(tubeBendRadians(o, seconds));
      channel->mPositionKeys[k] = aiVectorKey(ticks, offset);
      channel->mRotationKeys[k] =
          aiQuatKey(ticks, aiQuaternion(aiVector3D(0.0f, 0.0f, 1.0f), angle));
      channel->mScalingKeys[k] = aiVectorKey(ticks, aiVector3D(1.0f, 1.0f, 1.0f));
    }
    animation->mChannels[b] = channel.release();
  }
  return animation.release();
}

std::unique_ptr<aiScene> buildScene(const TubeOptions& o, const LoadedMesh& bind) {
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
  root->mChildren = new aiNode* [2] { mesh_node, chain };
  aiNode* parent = chain;
  for (uint32_t b = 1; b < o.bones; ++b) {
    aiNode* bone = new aiNode(boneName(b));
    bone->mTransformation = translationY(o.bone_length);
    bone->mParent = parent;
    parent->mNumChildren = 1;
    parent->mChildren = new aiNode* [1] { bone };
    parent = bone;
  }
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial* [1] { new aiMaterial() };
  scene->mNumMeshes = 1;
  scene->mMeshes = new aiMesh* [1] { buildMesh(o, bind) };
  scene->mNumAnimations = 1;
  scene->mAnimations = new aiAnimation* [1] { buildAnimation(o) };
  return scene;
}

// DirectX .x text writer: Assimp's own .x exporter drops the skin and the animation. A .x file
// is left-handed and Assimp's importer converts it to right-handed (z mirrored, winding and v
// flipped), so the tube is written mirrored here and reads back as built.

class XWriter {
 public:
  explicit XWriter(std::ostream& out) : out_(out) {
    // Assimp's .x parser wants a decimal point in every float.
    out_.precision(9);
    out_ << std::showpoint;
  }

  void write(const aiScene& scene) {
    out_ << "xof 0303txt 0032\n\nAnimTicksPerSecond {\n 1000;\n}\n\n";
    node(*scene.mRootNode, scene, 0);
    if (scene.mNumAnimations > 0) animation(*scene.mAnimations[0]);
  }

 private:
  static aiMatrix4x4 mirror(const aiMatrix4x4& m) {
    aiMatrix4x4 s;
    s.c3 = -1.0f;
    return s * m * s;
  }
  void indent(int depth) { out_ << std::string(static_cast<size_t>(depth) * 2, ' '); }
  // D3D order: the 16 floats of the column-vector matrix read column by column.
  void matrix(const aiMatrix4x4& m) {
    const aiMatrix4x4 x = mirror(m);
    const float* rows[4] = {x[0], x[1], x[2], x[3]};
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) out_ << rows[r][c] << (c == 3 && r == 3 ? ";;" : ",");
  }
  void node(const aiNode& n, const aiScene& scene, int depth) {
    indent(depth);
    out_ << "Frame " << n.mName.C_Str() << " {\n";
    indent(depth + 1);
    out_ << "FrameTransformMatrix { ";
    matrix(n.mTransformation);
    out_ << " }\n";
    for (unsigned i = 0; i < n.mNumMeshes; ++i) mesh(*scene.mMeshes[n.mMeshes[i]], depth + 1);
    for (unsigned i = 0; i < n.mNumChildren; ++i) node(*n.mChildren[i], scene, depth + 1);
    indent(depth);
    out_ << "}\n";
  }
  template <class Item>
  void list(unsigned count, const Item& item) {
    out_ << count << ";\n";
    for (unsigned i = 0; i < count; ++i) {
      item(i);
      out_ << (i + 1 == count ? ";\n" : ",\n");
    }
  }
  void faces(const aiMesh& m) {
    list(m.mNumFaces, [&](unsigned f) {
      const unsigned* v = m.mFaces[f].mIndices;
      out_ << "3;" << v[0] << "," << v[2] << "," << v[1] << ";";
    });
  }
  void mesh(const aiMesh& m, int depth) {
    indent(depth);
    out_ << "Mesh " << m.mName.C_Str() << " {\n";
    list(m.mNumVertices, [&](unsigned i) {
      const aiVector3D& p = m.mVertices[i];
      out_ << p.x << ";" << p.y << ";" << -p.z << ";";
    });
    faces(m);
    out_ << "MeshNormals {\n";
    list(m.mNumVertices, [&](unsigned i) {
      const aiVector3D& q = m.mNormals[i];
      out_ << q.x << ";" << q.y << ";" << -q.z << ";";
    });
    faces(m);
    out_ << "}\nMeshTextureCoords {\n";
    list(m.mNumVertices, [&](unsigned i) {
      const aiVector3D& t = m.mTextureCoords[0][i];
      out_ << t.x << ";" << 1.0f - t.y << ";";
    });
    out_ << "}\nXSkinMeshHeader {\n 4;\n 12;\n " << m.mNumBones << ";\n}\n";
    for (unsigned b = 0; b < m.mNumBones; ++b) {
      const aiBone& bone = *m.mBones[b];
      out_ << "SkinWeights {\n\"" << bone.mName.C_Str() << "\";\n" << bone.mNumWeights << ";\n";
      for (unsigned w = 0; w < bone.mNumWeights; ++w)
        out_ << bone.mWeights[w].mVertexId << (w + 1 == bone.mNumWeights ? ";\n" : ",");
      for (unsigned w = 0; w < bone.mNumWeights; ++w)
        out_ << bone.mWeights[w].mWeight << (w + 1 == bone.mNumWeights ? ";\n" : ",");
      matrix(bone.mOffsetMatrix);
      out_ << "\n}\n";
    }
    indent(depth);
    out_ << "}\n";
  }
  static long long ticks(double t) { return std::llround(t); }
  void animation(const aiAnimation& a) {
    // Key times are integers in .x: milliseconds, with AnimTicksPerSecond 1000 above.
    const double to_ms = 1000.0 / (a.mTicksPerSecond > 0.0 ? a.mTicksPerSecond : 1.0);
    out_ << "AnimationSet " << a.mName.C_Str() << " {\n";
    for (unsigned c = 0; c < a.mNumChannels; ++c) {
      const aiNodeAnim& ch = *a.mChannels[c];
      out_ << " Animation {\n  {" << ch.mNodeName.C_Str() << "}\n  AnimationKey {\n   0;\n";
      list(ch.mNumRotationKeys, [&](unsigned k) {
        const aiQuatKey& key = ch.mRotationKeys[k];
        // Mirrored (x, y, -z) and conjugated: Assimp reads .x quaternions as D3DX ones.
        out_ << ticks(key.mTime * to_ms) << ";4;" << key.mValue.w << "," << key.mValue.x << ","
             << key.mValue.y << "," << -key.mValue.z << ";;";
      });
      out_ << "  }\n  AnimationKey {\n   2;\n";
      list(ch.mNumPositionKeys, [&](unsigned k) {
        const aiVectorKey& key = ch.mPositionKeys[k];
        out_ << ticks(key.mTime * to_ms) << ";3;" << key.mValue.x << "," << key.mValue.y << ","
             << -key.mValue.z << ";;";
      });
      out_ << "  }\n }\n";
    }
    out_ << "}\n";
  }

  std::ostream& out_;
};

// ---- The tube as glTF 2.0, written by tinygltf.

class GltfBuilder {
 public:
  // A bufferView over `bytes` appended to the one buffer (4-byte aligned, zero padded), and an
  // accessor of it.
  int accessor(const void* bytes, size_t size, int component_type, int type, size_t count,
               bool vertex_attribute) {
    std::vector<unsigned char>& data = buffer().data;
    const size_t offset = data.size();
    const auto* p = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), p, p + size);
    data.resize((data.size() + 3) / 4 * 4, 0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = offset;
    view.byteLength = size;
    view.target =
        vertex_attribute ? TINYGLTF_TARGET_ARRAY_BUFFER : TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
    if (!vertex_attribute) view.target = 0;
    model.bufferViews.push_back(view);
    tinygltf::Accessor a;
    a.bufferView = static_cast<int>(model.bufferViews.size() - 1);
    a.componentType = component_type;
    a.type = type;
    a.count = count;
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size() - 1);
  }
  // Float vectors of `width` from per-component arrays; min and max (POSITION needs them).
  int floats(const std::vector<float>* arrays, int width, int type, bool bounds, bool attribute) {
    const size_t n = arrays[0].size();
    std::vector<float> packed(n * static_cast<size_t>(width));
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < width; ++c) packed[i * width + c] = arrays[c][i];
    const int a = accessor(packed.data(), packed.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT, type, n,
                           attribute);
    if (bounds) {
      tinygltf::Accessor& acc = model.accessors[static_cast<size_t>(a)];
      for (int c = 0; c < width; ++c) {
        const auto [lo, hi] = std::minmax_element(arrays[c].begin(), arrays[c].end());
        acc.minValues.push_back(*lo);
        acc.maxValues.push_back(*hi);
      }
    }
    return a;
  }

  tinygltf::Model model;

 private:
  tinygltf::Buffer& buffer() {
    if (model.buffers.empty()) model.buffers.emplace_back();
    return model.buffers[0];
  }
};

tinygltf::Model tubeModel(const TubeOptions& o, const LoadedMesh& bind) {
  const meshdata::MeshData& m = bind.mesh;
  GltfBuilder g;
  g.model.asset.version = "2.0";
  g.model.asset.generator = "vertexpipe generate tube";
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] = g.floats(m.position, 3, TINYGLTF_TYPE_VEC3, true, true);
  primitive.attributes["NORMAL"] = g.floats(m.normal, 3, TINYGLTF_TYPE_VEC3, false, true);
  primitive.attributes["TANGENT"] = g.floats(m.tangent, 4, TINYGLTF_TYPE_VEC4, false, true);
  primitive.attributes["TEXCOORD_0"] = g.floats(m.texcoord, 2, TINYGLTF_TYPE_VEC2, false, true);
  // JOINTS_0/WEIGHTS_0, and JOINTS_1/WEIGHTS_1 when a vertex has more than 4 influences.
  const size_t n = m.vertexCount();
  for (uint32_t set = 0; set * 4 < m.influences; ++set) {
    std::vector<uint16_t> joints(4 * n, 0);
    std::vector<float> weights(4 * n, 0.0f);
    for (size_t i = 0; i < n; ++i)
      for (uint32_t k = 0; k < 4 && 4 * set + k < m.influences; ++k) {
        joints[4 * i + k] = m.index_u16[4 * set + k][i];
        weights[4 * i + k] = m.weight[4 * set + k][i];
      }
    primitive.attributes["JOINTS_" + std::to_string(set)] =
        g.accessor(joints.data(), joints.size() * 2, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                   TINYGLTF_TYPE_VEC4, n, true);
    primitive.attributes["WEIGHTS_" + std::to_string(set)] =
        g.accessor(weights.data(), weights.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT,
                   TINYGLTF_TYPE_VEC4, n, true);
  }
  for (const meshdata::MeshData::MorphTarget& target : m.morph_targets)
    primitive.targets.push_back(
        {{"POSITION", g.floats(target.position, 3, TINYGLTF_TYPE_VEC3, true, true)}});
  primitive.indices =
      g.accessor(m.triangles.data(), m.triangles.size() * 4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                 TINYGLTF_TYPE_SCALAR, m.triangles.size(), false);
  tinygltf::Mesh mesh;
  mesh.name = "tube";
  mesh.primitives.push_back(primitive);
  for (const float w : m.morph_weights) mesh.weights.push_back(w);
  g.model.meshes.push_back(mesh);

  // Nodes: the root, the mesh node, then the chain bone0 .. bone(n-1).
  tinygltf::Node root, mesh_node;
  root.name = "tube_root";
  root.children = {1, 2};
  mesh_node.name = "tube_mesh";
  mesh_node.mesh = 0;
  mesh_node.skin = 0;
  g.model.nodes = {root, mesh_node};
  tinygltf::Skin skin;
  std::vector<float> inverse_binds;
  for (uint32_t b = 0; b < o.bones; ++b) {
    tinygltf::Node bone;
    bone.name = boneName(b);
    if (b > 0) bone.translation = {0.0, o.bone_length, 0.0};
    if (b + 1 < o.bones) bone.children = {static_cast<int>(3 + b)};
    g.model.nodes.push_back(bone);
    skin.joints.push_back(static_cast<int>(2 + b));
    const glm::mat4 inverse(inverseBind(o, b));
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) inverse_binds.push_back(inverse[c][r]);
  }
  skin.inverseBindMatrices =
      g.accessor(inverse_binds.data(), inverse_binds.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT,
                 TINYGLTF_TYPE_MAT4, o.bones, false);
  g.model.skins.push_back(skin);

  // The animation: each joint's rotation about +z at the keys, linear between them.
  const uint32_t keys = std::max(o.keys, 2u);
  std::vector<float> times, rotations;
  for (uint32_t k = 0; k < keys; ++k) {
    const double seconds = o.duration_seconds * k / (keys - 1);
    times.push_back(static_cast<float>(seconds));
    const double half = tubeBendRadians(o, seconds) / 2.0;
    rotations.insert(rotations.end(), {0.0f, 0.0f, static_cast<float>(std::sin(half)),
                                       static_cast<float>(std::cos(half))});
  }
  const int input = g.accessor(times.data(), times.size() * 4, TINYGLTF_COMPONENT_TYPE_FLOAT,
                               TINYGLTF_TYPE_SCALAR, keys, false);
  g.model.accessors[static_cast<size_t>(input)].minValues = {times.front()};
  g.model.accessors[static_cast<size_t>(input)].maxValues = {times.back()};
  const int output = g.accessor(rotations.data(), rotations.size() * 4,
                                TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, keys, false);
  tinygltf::Animation animation;
  animation.name = "bend";
  tinygltf::AnimationSampler sampler;
  sampler.input = input;
  sampler.output = output;
  sampler.interpolation = "LINEAR";
  animation.samplers.push_back(sampler);
  for (uint32_t b = 0; b < o.bones; ++b) {
    tinygltf::AnimationChannel channel;
    channel.sampler = 0;
    channel.target_node = static_cast<int>(2 + b);
    channel.target_path = "rotation";
    animation.channels.push_back(channel);
  }
  g.model.animations.push_back(animation);
  tinygltf::Scene scene;
  scene.nodes = {0};
  g.model.scenes.push_back(scene);
  g.model.defaultScene = 0;
  return std::move(g.model);
}

Result checkOptions(const TubeOptions& o) {
  if (o.bones < 1 || o.bones > 64) return Result::failure("tube: bones must be 1..64");
  if (o.segments_per_bone < 1 || o.segments_per_bone > 64)
    return Result::failure("tube: segments per bone must be 1..64");
  if (o.sides < 3 || o.sides > 256) return Result::failure("tube: sides must be 3..256");
  if (!(o.radius > 0.0f) || !(o.bone_length > 0.0f))
    return Result::failure("tube: radius and bone length must be positive");
  if (!(o.blend_bones > 0.0f) || o.blend_bones > 4.0f)
    return Result::failure("tube: blend must be in (0, 4] bone lengths (at most 8 influences)");
  if (!(o.duration_seconds > 0.0)) return Result::failure("tube: duration must be positive");
  if (!std::isfinite(o.morph_weight))
    return Result::failure("tube: the morph weight must be finite");
  return Result::success();
}

// The tube's bytes as `extension`: glb through tinygltf, dae and fbx through Assimp's exporters,
// x through XWriter. Failures name the problem only: the callers say where.
Result tubeBytes(const TubeOptions& options, const std::string& extension,
                 std::vector<unsigned char>* out) {
  LoadedMesh bind;
  if (Result r = tubeMesh(options, LoadOptions{}, &bind); !r) return r;
  if (extension == "glb") {
    tinygltf::TinyGLTF writer;
    std::ostringstream stream(std::ios::binary);
    const tinygltf::Model model = tubeModel(options, bind);
    if (!writer.WriteGltfSceneToStream(&model, stream, false, true))
      return Result::failure("tinygltf could not write the glb");
    const std::string bytes = stream.str();
    out->assign(bytes.begin(), bytes.end());
    return Result::success();
  }
  const std::unique_ptr<aiScene> scene = buildScene(options, bind);
  if (extension == "x") {
    std::ostringstream text;
    XWriter(text).write(*scene);
    const std::string bytes = text.str();
    out->assign(bytes.begin(), bytes.end());
    return Result::success();
  }
  const char* id = extension == "dae" ? "collada" : extension == "fbx" ? "fbxa" : nullptr;
  if (id == nullptr) return Result::failure("the tube is written as glb, gltf, dae, x or fbx");
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), id);
  if (blob == nullptr) return Result::failure(exporter.GetErrorString());
  const auto* bytes = static_cast<const unsigned char*>(blob->data);
  out->assign(bytes, bytes + blob->size);
  return Result::success();
}

}  // namespace

double tubeBendRadians(const TubeOptions& options, double key_seconds) {
  return options.bend_degrees * kPi / 180.0 *
         std::sin(2.0 * kPi * key_seconds / options.duration_seconds);
}

Result tubeMesh(const TubeOptions& o, const LoadOptions& load, LoadedMesh* out) {
  if (Result r = checkOptions(o); !r) return r;
  LoadedMesh loaded;
  loaded.loader = "builtin";
  meshdata::MeshData& m = loaded.mesh;
  m.name = "tube";
  const uint32_t rings = o.bones * o.segments_per_bone + 1;
  const uint32_t per_ring = o.sides + 1;  // the seam is duplicated so u runs 0..1
  const float height = static_cast<float>(o.bones) * o.bone_length;
  meshdata::MeshData::MorphTarget bulge;
  std::vector<std::vector<detail::Influence>> influences;
  for (uint32_t r = 0; r < rings; ++r) {
    const float v = static_cast<float>(r) / static_cast<float>(rings - 1);
    const float y = v * height;
    for (uint32_t s = 0; s < per_ring; ++s) {
      const float u = static_cast<float>(s) / static_cast<float>(o.sides);
      const float a = static_cast<float>(2.0 * kPi) * u;
      const float c = std::cos(a), sn = std::sin(a);
      const float position[3] = {o.radius * c, y, o.radius * sn};
      const float normal[3] = {c, 0.0f, sn};
      // Along increasing u; w = -1 makes cross(normal, tangent) * w point along +v (+y).
      const float tangent[4] = {-sn, 0.0f, c, -1.0f};
      // The morph target swells the middle of the tube out along the normal.
      const float swell = 0.5f * o.radius * std::sin(static_cast<float>(kPi) * v);
      for (int k = 0; k < 3; ++k) {
        m.position[k].push_back(position[k]);
        m.normal[k].push_back(normal[k]);
        bulge.position[k].push_back(swell * normal[k]);
      }
      for (int k = 0; k < 4; ++k) m.tangent[k].push_back(tangent[k]);
      m.texcoord[0].push_back(u);
      m.texcoord[1].push_back(v);
      float sum = 0.0f;
      for (uint32_t b = 0; b < o.bones; ++b) sum += tentWeight(o, b, y);
      std::vector<detail::Influence> list;
      for (uint32_t b = 0; b < o.bones; ++b) {
        const float w = tentWeight(o, b, y) / sum;
        if (w > 0.0f) list.push_back({b, w});
      }
      influences.push_back(std::move(list));
    }
  }
  m.morph_targets.push_back(std::move(bulge));
  m.morph_weights.push_back(o.morph_weight);
  for (uint32_t r = 0; r + 1 < rings; ++r) {
    for (uint32_t s = 0; s < o.sides; ++s) {
      const uint32_t a = r * per_ring + s, b = a + 1, c = a + per_ring, d = c + 1;
      m.triangles.insert(m.triangles.end(), {a, c, b, b, c, d});
    }
  }
  if (load.normals == Normals::kRecompute) {
    std::vector<double> positions;
    for (size_t i = 0; i < m.vertexCount(); ++i)
      for (int k = 0; k < 3; ++k) positions.push_back(m.position[k][i]);
    const std::vector<glm::dvec3> sums =
        detail::smoothNormals(positions, m.triangles, m.vertexCount());
    for (size_t i = 0; i < m.vertexCount(); ++i) {
      const glm::dvec3 unit = glm::normalize(sums[i]);
      for (int k = 0; k < 3; ++k) m.normal[k][i] = static_cast<float>(unit[k]);
    }
    loaded.computed_normals = m.vertexCount();
  }
  loaded.normals_from_file = loaded.computed_normals == 0;
  loaded.texcoords_from_file = true;

  m.bone_count = o.bones;
  detail::keepLargestInfluences(&influences, &loaded);
  Skinning& skin = loaded.skinning;
  const std::vector<glm::dmat4> rest = boneGlobals(o, 0.0);
  const std::vector<glm::dmat4> now = boneGlobals(o, bendAt(o, load.time_seconds));
  for (uint32_t b = 0; b < o.bones; ++b) {
    skin.bone_names.push_back(boneName(b));
    skin.offsets.emplace_back(inverseBind(o, b));
    skin.bind_pose.emplace_back(rest[b]);
    m.palette.emplace_back(now[b] * inverseBind(o, b));
  }
  skin.animation_name = "bend";
  skin.animation_seconds = o.duration_seconds;
  skin.animation_count = 1;
  if (load.animation != 0)
    return Result::failure("builtin:tube: animation " + std::to_string(load.animation) +
                           " requested, the tube has 1");
  *out = std::move(loaded);
  return Result::success();
}

Result writeTube(const TubeOptions& options, const std::string& path) {
  const std::string extension = extensionOf(path);
  try {
    if (extension == "gltf") {
      LoadedMesh bind;
      if (Result r = tubeMesh(options, LoadOptions{}, &bind); !r)
        return Result::failure(path + ": " + r.error);
      tinygltf::TinyGLTF writer;
      const tinygltf::Model model = tubeModel(options, bind);
      // The buffer goes to <stem>.bin next to the file.
      if (!writer.WriteGltfSceneToFile(&model, path, false, false, true, false))
        return Result::failure(path + ": tinygltf could not write the file");
      return Result::success();
    }
    // The files of meshes/ are made in memory and written unchanged, so a test can compare.
    std::vector<unsigned char> bytes;
    if (Result r = tubeBytes(options, extension, &bytes); !r)
      return Result::failure(path + ": " + r.error);
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
    file.close();
    if (!file) return Result::failure(path + ": write error");
  } catch (const std::exception& e) {
    return Result::failure(path + ": " + e.what());
  }
  return Result::success();
}

Result tubeBlob(const TubeOptions& options, const std::string& extension,
                std::vector<unsigned char>* out) {
  if (extension == "gltf")
    return Result::failure("tube: in memory the tube is written as glb, dae, x or fbx");
  try {
    if (Result r = tubeBytes(options, extension, out); !r)
      return Result::failure("tube: " + r.error);
  } catch (const std::exception& e) {
    return Result::failure(std::string("tube: ") + e.what());
  }
  return Result::success();
}

}  // namespace vertexpipe::io
