// SPDX-License-Identifier: MIT
#include "tube.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>
#include <nlohmann/json.hpp>

#include "mesh_io.h"

namespace vertexpipe::io {
namespace {

constexpr double kPi = 3.14159265358979323846;

const char* exporterId(const std::string& extension) {
  if (extension == "glb") return "glb2";
  if (extension == "gltf") return "gltf2";
  if (extension == "dae") return "collada";
  if (extension == "x") return "x";  // written by XWriter below
  if (extension == "fbx") return "fbxa";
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
      channel->mRotationKeys[k] = aiQuatKey(ticks, aiQuaternion(aiVector3D(0.0f, 0.0f, 1.0f), angle));
      channel->mScalingKeys[k] = aiVectorKey(ticks, aiVector3D(1.0f, 1.0f, 1.0f));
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

// Assimp 5.2's glTF 2.0 exporter writes the joint indices as floats, then converts them to
// uint16 through a scratch array as long as the floats, fills only its first half and copies
// all of it back over the floats: the buffer keeps a hole, referenced by no buffer view, of
// uninitialised heap bytes, so the same tube gave files differing there from run to run. Every
// byte of buffer `buffer` that no view of `gltf` covers is zeroed (the glTF padding value).
void zeroUnviewedBytes(const nlohmann::json& gltf, size_t buffer, unsigned char* data,
                       size_t size) {
  std::vector<bool> viewed(size, false);
  for (const nlohmann::json& view : gltf.value("bufferViews", nlohmann::json::array())) {
    if (view.value("buffer", size_t{0}) != buffer) continue;
    const size_t offset = view.value("byteOffset", size_t{0});
    const size_t length = view.value("byteLength", size_t{0});
    for (size_t i = offset; i < size && i - offset < length; ++i) viewed[i] = true;
  }
  for (size_t i = 0; i < size; ++i)
    if (!viewed[i]) data[i] = 0;
}

uint32_t readU32(const unsigned char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);  // little-endian by the format; so is x86
  return v;
}

// The .glb container: 12-byte header, a JSON chunk, then the BIN chunk (buffer 0).
Result zeroUnviewedGlbBytes(std::vector<unsigned char>* glb) {
  const size_t size = glb->size();
  unsigned char* bytes = glb->data();
  if (size < 20 || std::memcmp(bytes, "glTF", 4) != 0)
    return Result::failure("the glb exporter wrote no glTF header");
  const size_t json_length = readU32(bytes + 12);
  const size_t bin_header = 20 + json_length;
  if (std::memcmp(bytes + 16, "JSON", 4) != 0 || bin_header + 8 > size ||
      std::memcmp(bytes + bin_header + 4, "BIN", 4) != 0)
    return Result::failure("the glb exporter wrote no JSON and BIN chunks");
  const size_t bin_length = std::min<size_t>(readU32(bytes + bin_header), size - bin_header - 8);
  const auto gltf = nlohmann::json::parse(bytes + 20, bytes + bin_header);
  zeroUnviewedBytes(gltf, 0, bytes + bin_header + 8, bin_length);
  return Result::success();
}

// A .gltf file and the .bin files its buffers name, next to it.
Result zeroUnviewedGltfBytes(const std::string& path) {
  std::ifstream text(path, std::ios::binary);
  if (!text) return Result::failure("cannot read back what the exporter wrote");
  const auto gltf = nlohmann::json::parse(text);
  const std::string directory = path.substr(0, path.find_last_of('/') + 1);
  const nlohmann::json buffers = gltf.value("buffers", nlohmann::json::array());
  for (size_t b = 0; b < buffers.size(); ++b) {
    const std::string uri = buffers[b].value("uri", std::string());
    if (uri.empty() || uri.rfind("data:", 0) == 0) continue;
    const std::string bin_path = directory + uri;
    std::vector<unsigned char> bin;
    {
      std::ifstream in(bin_path, std::ios::binary);
      bin.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      if (!in.good() && !in.eof()) return Result::failure(bin_path + ": read error");
    }
    zeroUnviewedBytes(gltf, b, bin.data(), bin.size());
    std::ofstream out(bin_path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
    out.close();
    if (!out) return Result::failure(bin_path + ": write error");
  }
  return Result::success();
}

// The tube's bytes for exporter `id` ("x": XWriter; any Assimp exporter but "gltf2", whose
// .bin would be a second blob that the JSON names after a file that does not exist). Failures
// name the problem only: the callers say where.
Result tubeBytes(const TubeOptions& options, const char* id, std::vector<unsigned char>* out) {
  const std::unique_ptr<aiScene> scene = buildScene(options);
  if (std::string(id) == "x") {
    std::ostringstream text;
    XWriter(text).write(*scene);
    const std::string bytes = text.str();
    out->assign(bytes.begin(), bytes.end());
    return Result::success();
  }
  Assimp::Exporter exporter;
  const aiExportDataBlob* blob = exporter.ExportToBlob(scene.get(), id);
  if (blob == nullptr) return Result::failure(exporter.GetErrorString());
  const auto* bytes = static_cast<const unsigned char*>(blob->data);
  out->assign(bytes, bytes + blob->size);
  if (std::string(id) == "glb2") return zeroUnviewedGlbBytes(out);
  return Result::success();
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
  const std::string extension = extensionOf(path);
  const char* id = exporterId(extension);
  if (id == nullptr)
    return Result::failure(path + ": the tube is written as glb, gltf, dae, x or fbx");
  try {
    // The files of meshes/ are made in memory and written unchanged, so a test can compare.
    if (extension == "x" || extension == "glb") {
      std::vector<unsigned char> bytes;
      if (Result r = tubeBytes(options, id, &bytes); !r)
        return Result::failure(path + ": " + r.error);
      std::ofstream file(path, std::ios::binary | std::ios::trunc);
      file.write(reinterpret_cast<const char*>(bytes.data()),
                 static_cast<std::streamsize>(bytes.size()));
      file.close();
      if (!file) return Result::failure(path + ": write error");
      return Result::success();
    }
    const std::unique_ptr<aiScene> scene = buildScene(options);
    Assimp::Exporter exporter;
    if (exporter.Export(scene.get(), id, path) != aiReturn_SUCCESS)
      return Result::failure(path + ": " + exporter.GetErrorString());
    if (std::string(id) == "gltf2") {
      if (Result r = zeroUnviewedGltfBytes(path); !r) return Result::failure(path + ": " + r.error);
    }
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
    if (Result r = tubeBytes(options, id, out); !r) return Result::failure("tube: " + r.error);
  } catch (const std::exception& e) {
    return Result::failure(std::string("tube: ") + e.what());
  }
  return Result::success();
}

}  // namespace vertexpipe::io
