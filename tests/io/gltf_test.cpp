// SPDX-License-Identifier: MIT
// The glTF 2.0 loader (tinygltf, then vertexpipe's validation): what it reads (tangents, up to 8
// influences, morph targets, sparse accessors, STEP and CUBICSPLINE keys), and every reference
// checked before a byte of a buffer is read, each refusal naming the file and the JSON path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "io_test_util.h"
#include "mesh_io.h"
#include "tube.h"

namespace vertexpipe::io {
namespace {

using test::expectConsistent;
using test::workDir;
using test::writeText;

std::string base64(const std::string& bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    uint32_t v = 0;
    for (size_t k = 0; k < 3; ++k)
      v = (v << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += n > 1 ? kAlphabet[(v >> 6) & 63] : '=';
    out += n > 2 ? kAlphabet[v & 63] : '=';
  }
  return out;
}

template <class T>
std::string bytesOf(std::initializer_list<T> values) {
  std::string bytes;
  for (const T v : values) bytes.append(reinterpret_cast<const char*>(&v), sizeof(T));
  return bytes;
}

// A triangle: buffer = 3 float positions (36 bytes) + `extra`; `body` is the rest of the
// document after the buffers; `edits` replace the first occurrence of a substring.
std::string document(const std::string& extra, const std::string& body,
                     std::initializer_list<std::pair<std::string, std::string>> edits = {}) {
  const std::string buffer = bytesOf<float>({0, 0, 0, 1, 0, 0, 0, 1, 0}) + extra;
  std::string doc =
      R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":)" + std::to_string(buffer.size()) +
      R"(,"uri":"data:application/octet-stream;base64,)" + base64(buffer) + R"("}],)" + body + "}";
  for (const auto& [from, to] : edits) {
    const size_t at = doc.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) doc.replace(at, from.size(), to);
  }
  return doc;
}

const char* const kTriangle =
    R"("bufferViews":[{"buffer":0,"byteLength":36}],)"
    R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],)"
    R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"mode":4}]}],)"
    R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0)";

std::string triangle(std::initializer_list<std::pair<std::string, std::string>> edits = {}) {
  return document("", kTriangle, edits);
}

Result load(const std::string& doc, LoadedMesh* out, const LoadOptions& options = {}) {
  return loadMeshFromMemory(doc.data(), doc.size(), "doc.gltf", options, out);
}

void expectRefused(const std::string& doc, const std::string& problem) {
  LoadedMesh loaded;
  const Result r = load(doc, &loaded);
  ASSERT_FALSE(r.ok()) << problem;
  EXPECT_EQ(r.error.rfind("doc.gltf: ", 0), 0u) << r.error;
  EXPECT_NE(r.error.find(problem), std::string::npos) << r.error;
}

TEST(Gltf, ReadsTheTriangle) {
  LoadedMesh loaded;
  const Result r = load(triangle(), &loaded);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(loaded.loader, "gltf");
  EXPECT_EQ(loaded.mesh.vertexCount(), 3u);
  EXPECT_EQ(loaded.mesh.triangles, (std::vector<uint32_t>{0, 1, 2}));
  EXPECT_EQ(loaded.computed_normals, 3u);
  EXPECT_NEAR(loaded.mesh.normal[2][0], 1.0f, 1e-6f);
}

TEST(Gltf, EveryReferenceIsCheckedAgainstWhatItNames) {
  expectRefused(triangle({{R"("count":3)", R"("count":4)"}}),
                "meshes[0].primitives[0].attributes.POSITION: accessor 0 (48 bytes from byte 0) "
                "reaches past bufferView 0 of 36 bytes");
  expectRefused(triangle({{R"("type":"VEC3"})", R"("type":"VEC3","byteOffset":4})"}}),
                "accessor 0 (36 bytes from byte 4) reaches past bufferView 0");
  expectRefused(triangle({{R"("buffer":0,"byteLength":36)", R"("buffer":0,"byteLength":48)"}}),
                "bufferViews[0]: bytes 0 + 48 reach past buffer 0 of 36 bytes");
  expectRefused(triangle({{R"("POSITION":0)", R"("POSITION":3)"}}),
                "meshes[0].primitives[0].attributes.POSITION: accessor 3 does not exist");
  expectRefused(triangle({{R"("bufferView":0,)", R"("bufferView":2,)"}}),
                "accessor 0 names bufferView 2, the file has 1");
  expectRefused(triangle({{R"("componentType":5126)", R"("componentType":5121)"}}),
                "accessor 0 is VEC3 of component type 5121, which this attribute cannot be");
  expectRefused(triangle({{R"("POSITION":0)", R"("POSITION":0,"TEXCOORD_0":0)"}}),
                "attributes.TEXCOORD_0: accessor 0 is VEC3 of component type 5126");
  expectRefused(triangle({{R"("version":"2.0")", R"("version":"1.0")"}}),
                "glTF version '1.0' is not 2.x");
  expectRefused(triangle({{R"("mesh":0})", R"("mesh":0,"children":[0]})"}}),
                "nodes[0].children[0]: node 0 is in a cycle of children");
  expectRefused(triangle({{R"("nodes":[{"mesh":0}])",
                           R"("nodes":[{"mesh":0,"children":[1]},{"children":[0]}])"}}),
                "is in a cycle of children");
  expectRefused(triangle({{R"("nodes":[{"mesh":0}])",
                           R"("nodes":[{"mesh":0,"children":[2]},{"children":[2]},{}])"}}),
                "nodes[1].children[0]: node 2 already has parent node 0");
  expectRefused(triangle({{R"("scenes":[{"nodes":[0]}])", R"("scenes":[{"nodes":[5]}])"}}),
                "scenes[0].nodes[0]: node 5 does not exist");
  expectRefused(triangle({{R"("mode":4)", R"("mode":6)"}, {R"("count":3)", R"("count":2)"}}),
                "2 vertices for primitive mode 6");
  expectRefused(triangle({{R"("nodes":[{"mesh":0}])", R"("nodes":[{"mesh":0,"matrix":[1,0,0]}])"}}),
                "nodes[0]: matrix has 3 numbers, not 16");
  expectRefused(triangle({{R"("scene":0)",
                           R"("scene":0,"extensionsRequired":["KHR_draco_mesh_compression"])"}}),
                "requires the extension KHR_draco_mesh_compression");
  expectRefused(triangle({{"data:application/octet-stream;base64,", "triangle.bin#"}}),
                "glTF: ");  // no file may be read for a document loaded from memory
  expectRefused(std::string(5000, '['), "glTF: ");
}

TEST(Gltf, PositionsAndNormalsMustBeFinite) {
  const float nan = std::nanf("");
  std::string doc = triangle();
  const std::string good = base64(bytesOf<float>({0, 0, 0, 1, 0, 0, 0, 1, 0}));
  doc.replace(doc.find(good), good.size(), base64(bytesOf<float>({0, 0, 0, nan, 0, 0, 0, 1, 0})));
  expectRefused(doc,
                "meshes[0].primitives[0].attributes.POSITION: accessor 0: element 1 is not finite");
}

TEST(Gltf, IndicesStayInsideTheVertices) {
  const std::string body =
      R"("bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],)"
      R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"},)"
      R"({"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],)"
      R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0)";
  LoadedMesh loaded;
  Result r = load(document(bytesOf<uint16_t>({2, 1, 0}) + std::string(2, '\0'), body), &loaded);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(loaded.mesh.triangles, (std::vector<uint32_t>{2, 1, 0}));
  expectRefused(document(bytesOf<uint16_t>({0, 7, 1}) + std::string(2, '\0'), body),
                "meshes[0].primitives[0].indices: index 7 (element 1) is past the 3 vertices");
  // Line primitives are not drawn, but their indices are checked all the same.
  std::string lines = body;
  lines.replace(lines.find(R"("indices":1)"), 11, R"("indices":1,"mode":2)");
  expectRefused(document(bytesOf<uint16_t>({0, 3, 1}) + std::string(2, '\0'), lines),
                "index 3 (element 1) is past the 3 vertices");
}

TEST(Gltf, SparseAccessorsSubstituteTheirValues) {
  // Positions from a zero-filled accessor whose element 1 and 2 come from the sparse values.
  const std::string values = bytesOf<float>({1, 0, 0, 0, 1, 0});
  const std::string body =
      R"("bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":4},)"
      R"({"buffer":0,"byteOffset":40,"byteLength":24}],)"
      R"("accessors":[{"componentType":5126,"count":3,"type":"VEC3","sparse":{"count":2,)"
      R"("indices":{"bufferView":1,"componentType":5123},"values":{"bufferView":2}}}],)"
      R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
      R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0)";
  LoadedMesh loaded;
  const Result r = load(document(bytesOf<uint16_t>({1, 2}) + values, body), &loaded);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(loaded.mesh.position[0], (std::vector<float>{0, 1, 0}));
  EXPECT_EQ(loaded.mesh.position[1], (std::vector<float>{0, 0, 1}));
  expectRefused(document(bytesOf<uint16_t>({2, 1}) + values, body),
                "sparse): index 1 (element 1) is not increasing or is past the 3 elements");
  expectRefused(document(bytesOf<uint16_t>({1, 3}) + values, body),
                "index 3 (element 1) is not increasing or is past the 3 elements");
}

// One joint, animated by a sampler of `interpolation` with key times {0, 1} and the given
// translations (3 per key, 9 for CUBICSPLINE: in-tangent, value, out-tangent).
std::string animated(const std::string& interpolation, const std::vector<float>& outputs,
                     const std::vector<float>& times = {0, 1}, uint16_t first_joint = 0) {
  std::string extra;  // 36..: joints (4 x u16 per vertex), weights, times, outputs
  extra += bytesOf<uint16_t>({first_joint, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
  extra += bytesOf<float>({1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0});
  for (const float t : times) extra += bytesOf<float>({t});
  for (const float v : outputs) extra += bytesOf<float>({v});
  const size_t times_at = 36 + 24 + 48, outputs_at = times_at + 4 * times.size();
  return document(
      extra,
      R"("bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":24},)"
      R"({"buffer":0,"byteOffset":60,"byteLength":48},{"buffer":0,"byteOffset":)" +
          std::to_string(times_at) + R"(,"byteLength":)" + std::to_string(4 * times.size()) +
          R"(},{"buffer":0,"byteOffset":)" + std::to_string(outputs_at) + R"(,"byteLength":)" +
          std::to_string(4 * outputs.size()) +
          R"(}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"},)"
          R"({"bufferView":1,"componentType":5123,"count":3,"type":"VEC4"},)"
          R"({"bufferView":2,"componentType":5126,"count":3,"type":"VEC4"},)"
          R"({"bufferView":3,"componentType":5126,"count":)" +
          std::to_string(times.size()) +
          R"(,"type":"SCALAR"},{"bufferView":4,"componentType":5126,"count":)" +
          std::to_string(outputs.size() / 3) +
          R"(,"type":"VEC3"}],"meshes":[{"primitives":[{"attributes":{"POSITION":0,"JOINTS_0":1,)"
          R"("WEIGHTS_0":2}}]}],"skins":[{"joints":[1]}],)"
          R"("nodes":[{"mesh":0,"skin":0},{"name":"joint"}],"scenes":[{"nodes":[0,1]}],"scene":0,)"
          R"("animations":[{"samplers":[{"input":3,"output":4,"interpolation":")" +
          interpolation +
          R"("}],"channels":[{"sampler":0,"target":{"node":1,"path":"translation"}}]}])");
}

float jointXAt(const std::string& doc, double seconds) {
  LoadOptions options;
  options.time_seconds = seconds;
  LoadedMesh loaded;
  const Result r = load(doc, &loaded, options);
  EXPECT_TRUE(r.ok()) << r.error;
  if (!r.ok()) return std::nanf("");
  EXPECT_EQ(loaded.skinning.bone_names, (std::vector<std::string>{"joint"}));
  return loaded.mesh.palette[0][3][0];  // no inverseBindMatrices: the identity
}

TEST(Gltf, SamplesLinearStepAndCubicKeysAndClampsOutsideThem) {
  const std::string linear = animated("LINEAR", {0, 0, 0, 2, 0, 0});
  EXPECT_FLOAT_EQ(jointXAt(linear, 0.25), 0.5f);
  EXPECT_FLOAT_EQ(jointXAt(linear, -1.0), 0.0f);
  EXPECT_FLOAT_EQ(jointXAt(linear, 7.0), 2.0f);
  const std::string step = animated("STEP", {0, 0, 0, 2, 0, 0});
  EXPECT_FLOAT_EQ(jointXAt(step, 0.75), 0.0f);
  EXPECT_FLOAT_EQ(jointXAt(step, 1.0), 2.0f);
  // Hermite from 0 to 2 with zero tangents: 3f^2 - 2f^3 of the way at f = 0.25.
  const std::string cubic = animated("CUBICSPLINE", {9, 9, 9, 0, 0, 0, 0, 0, 0,  //
                                                     0, 0, 0, 2, 0, 0, 9, 9, 9});
  EXPECT_FLOAT_EQ(jointXAt(cubic, 0.25), 2.0f * (3 * 0.0625f - 2 * 0.015625f));
  expectRefused(animated("LINEAR", {0, 0, 0, 2, 0, 0}, {1, 1}),
                "animations[0].samplers[0].input: key times do not increase at key 1");
  expectRefused(animated("LINEAR", {0, 0, 0, 2, 0, 0, 4, 0, 0}),
                "animations[0].samplers[0].output: 9 values for 2 keys of 3");
  expectRefused(animated("SMOOTH", {0, 0, 0, 2, 0, 0}), "unknown interpolation 'SMOOTH'");
}

TEST(Gltf, JointIndicesStayInsideTheSkin) {
  // The first vertex's first joint: 1, past the skin's one joint.
  expectRefused(animated("LINEAR", {0, 0, 0, 2, 0, 0}, {0, 1}, 1),
                "meshes[0].primitives[0].attributes.JOINTS_0: element 0 names joint 1, skin 0 "
                "has 1");
}

// The tube as glTF: what the glTF path reads beyond the other formats.
TEST(Gltf, TubeCarriesTangentsEightInfluencesAndAMorphTarget) {
  TubeOptions wide;
  wide.bones = 8;
  wide.blend_bones = 3.0f;  // up to 6 bones per vertex: JOINTS_1/WEIGHTS_1
  wide.morph_weight = 0.5f;
  const std::string path = workDir() + "/character.glb";
  ASSERT_TRUE(writeTube(wide, path).ok());
  LoadedMesh loaded;
  const Result r = loadMesh(path, LoadOptions{}, &loaded);
  ASSERT_TRUE(r.ok()) << r.error;
  const meshdata::MeshData& m = loaded.mesh;
  expectConsistent(m);
  LoadedMesh built;
  ASSERT_TRUE(tubeMesh(wide, LoadOptions{}, &built).ok());
  const meshdata::MeshData& b = built.mesh;
  ASSERT_EQ(m.vertexCount(), b.vertexCount());
  for (int c = 0; c < 4; ++c) EXPECT_EQ(m.tangent[c], b.tangent[c]) << c;
  // More than 4 influences: all of them (up to 8) stream.
  EXPECT_EQ(m.influences, 6u);
  EXPECT_EQ(loaded.skinning.vertices_over_limit, 0u);
  for (uint32_t j = 0; j < 6; ++j) {
    EXPECT_EQ(m.index_u16[j], b.index_u16[j]) << j;
    EXPECT_EQ(m.index_u8[j], b.index_u8[j]) << j;
    for (size_t i = 0; i < m.vertexCount(); ++i)
      ASSERT_NEAR(m.weight[j][i], b.weight[j][i], 1e-6f) << j << " " << i;
  }
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    double sum = 0.0;
    for (uint32_t j = 0; j < 6; ++j) sum += m.weight[j][i];
    ASSERT_NEAR(sum, 1.0, 1e-5) << i;
  }
  ASSERT_EQ(m.morph_targets.size(), 1u);
  EXPECT_EQ(m.morph_weights, (std::vector<float>{0.5f}));
  for (int c = 0; c < 3; ++c)
    EXPECT_EQ(m.morph_targets[0].position[c], b.morph_targets[0].position[c]);
  EXPECT_TRUE(m.morph_targets[0].normal[0].empty());
  // The palette matches the one built directly, at a time between keys.
  LoadOptions later;
  later.time_seconds = 0.6;
  ASSERT_TRUE(loadMesh(path, later, &loaded).ok());
  ASSERT_TRUE(tubeMesh(wide, later, &built).ok());
  for (size_t bone = 0; bone < wide.bones; ++bone)
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(loaded.mesh.palette[bone][c][k], built.mesh.palette[bone][c][k], 2e-5);
}

TEST(Gltf, ExternalBuffersOnlyFromTheFilesDirectory) {
  const std::string dir = workDir();
  writeText(dir + "/triangle.bin", bytesOf<float>({0, 0, 0, 1, 0, 0, 0, 1, 0}));
  const auto with_uri = [](const std::string& uri) {
    std::string doc = triangle();
    const size_t start = doc.find("data:");
    doc.replace(start, doc.find('"', start) - start, uri);
    return doc;
  };
  writeText(dir + "/inside.gltf", with_uri("triangle.bin"));
  LoadedMesh loaded;
  Result r = loadMesh(dir + "/inside.gltf", {}, &loaded);
  ASSERT_TRUE(r.ok()) << r.error;
  std::filesystem::create_directories(dir + "/sub");
  writeText(dir + "/sub/outside.gltf", with_uri("../triangle.bin"));
  r = loadMesh(dir + "/sub/outside.gltf", {}, &loaded);
  EXPECT_FALSE(r.ok());
  writeText(dir + "/absolute.gltf", with_uri(dir + "/triangle.bin"));
  r = loadMesh(dir + "/absolute.gltf", {}, &loaded);
  EXPECT_FALSE(r.ok()) << "an absolute URI";
}

}  // namespace
}  // namespace vertexpipe::io
