// SPDX-License-Identifier: MIT
// The Assimp formats on the generated tube: glTF (.glb and .gltf + .bin), Collada, FBX and
// DirectX .x give the same skin, and the palette at a time agrees with the tube's animation
// computed here by hand. The influence limit, and malformed files of each format.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <glm/ext/matrix_transform.hpp>

#include "io_test_util.h"
#include "loaders.h"
#include "mesh_io.h"
#include "tube.h"

namespace vertexpipe::io {
namespace {

using test::expectConsistent;
using test::readBytes;
using test::workDir;
using test::writeBytes;
using test::writeText;

// The tube's palette at `seconds`, from its definition: every joint turns by the same angle
// about +z, the keys' angles interpolated linearly (slerp about one axis), bone b sits one bone
// length up bone b-1, and its offset undoes its bind translation.
std::vector<glm::dmat4> expectedPalette(const TubeOptions& o, double seconds) {
  const double step = o.duration_seconds / (o.keys - 1);
  const double clamped = std::min(std::max(seconds, 0.0), o.duration_seconds);
  const double k = std::min(std::floor(clamped / step), static_cast<double>(o.keys - 2));
  const double f = (clamped - k * step) / step;
  const double angle =
      tubeBendRadians(o, k * step) * (1.0 - f) + tubeBendRadians(o, (k + 1) * step) * f;
  std::vector<glm::dmat4> palette;
  glm::dmat4 global(1.0);
  for (uint32_t b = 0; b < o.bones; ++b) {
    const glm::dmat4 local =
        glm::rotate(glm::translate(glm::dmat4(1.0), glm::dvec3(0, b == 0 ? 0 : o.bone_length, 0)),
                    angle, glm::dvec3(0, 0, 1));
    global = global * local;
    palette.push_back(global *
                      glm::translate(glm::dmat4(1.0), glm::dvec3(0, -o.bone_length * b, 0)));
  }
  return palette;
}

void expectPalette(const LoadedMesh& loaded, const TubeOptions& o, double seconds) {
  const std::vector<glm::dmat4> expected = expectedPalette(o, seconds);
  ASSERT_EQ(loaded.mesh.palette.size(), expected.size());
  for (size_t b = 0; b < expected.size(); ++b) {
    EXPECT_EQ(loaded.skinning.bone_names[b], "bone" + std::to_string(b));
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        EXPECT_NEAR(loaded.mesh.palette[b][c][r], expected[b][c][r], 2e-5)
            << "bone " << b << " [" << c << "][" << r << "] at " << seconds << " s";
  }
}

LoadedMesh loadAt(const std::string& path, double seconds) {
  LoadOptions options;
  options.time_seconds = seconds;
  LoadedMesh loaded;
  const Result r = loadMesh(path, options, &loaded);
  EXPECT_TRUE(r.ok()) << r.error;
  return loaded;
}

class SkinnedFormats : public ::testing::TestWithParam<const char*> {};

TEST_P(SkinnedFormats, TubePaletteFollowsTheAnimation) {
  const TubeOptions tube;
  const std::string path = workDir() + "/tube." + GetParam();
  ASSERT_TRUE(writeTube(tube, path).ok());
  // t = 0 (bind pose), on a key, between keys, and past the end (clamped to the last key).
  for (const double seconds : {0.0, 0.25, 0.6, 1.37, 5.0}) {
    const LoadedMesh loaded = loadAt(path, seconds);
    const std::string format = GetParam();
    EXPECT_EQ(loaded.loader, format == "glb" || format == "gltf" ? "gltf" : "assimp");
    EXPECT_EQ(loaded.mesh.influences, 2u);
    EXPECT_EQ(loaded.mesh.bone_count, tube.bones);
    EXPECT_EQ(loaded.skinning.vertices_over_limit, 0u);
    EXPECT_EQ(loaded.skinning.animation_count, 1u);
    EXPECT_NEAR(loaded.skinning.animation_seconds, tube.duration_seconds, 1e-6);
    expectConsistent(loaded.mesh);
    expectPalette(loaded, tube, seconds);
  }
}

TEST_P(SkinnedFormats, SameSkinAsTheGlb) {
  const std::string dir = workDir();
  ASSERT_TRUE(writeTube(TubeOptions{}, dir + "/tube.glb").ok());
  ASSERT_TRUE(writeTube(TubeOptions{}, dir + "/other." + GetParam()).ok());
  const LoadedMesh glb = loadAt(dir + "/tube.glb", 0.8);
  const LoadedMesh other = loadAt(dir + "/other." + GetParam(), 0.8);
  // Some importers split vertices per face corner: compare the skinned bind positions per
  // vertex through the palette instead of by index: every vertex of `other` must be a vertex
  // of the glb with the same weights.
  const auto skinned = [](const meshdata::MeshData& m, size_t i) {
    glm::dvec4 p(0.0);
    for (uint32_t j = 0; j < m.influences; ++j)
      p += double(m.weight[j][i]) *
           (glm::dmat4(m.palette[m.index_u16[j][i]]) *
            glm::dvec4(m.position[0][i], m.position[1][i], m.position[2][i], 1.0));
    return glm::dvec3(p);
  };
  for (size_t i = 0; i < other.mesh.vertexCount(); i += 7) {
    const glm::dvec3 p = skinned(other.mesh, i);
    double best = 1e30;
    for (size_t k = 0; k < glb.mesh.vertexCount(); ++k)
      best = std::min(best, glm::length(skinned(glb.mesh, k) - p));
    ASSERT_LT(best, 1e-5) << "vertex " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, SkinnedFormats,
                         ::testing::Values("glb", "gltf", "dae", "fbx", "x"));

// A one-triangle glTF document with positions and `normals`, its buffer in a data URI.
std::string triangleWithNormals(const float (&normals)[9]) {
  float data[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::copy(std::begin(normals), std::end(normals), data + 9);
  const auto* bytes = reinterpret_cast<const unsigned char*>(data);
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string base64;
  for (size_t i = 0; i < sizeof(data); i += 3) {  // 72 bytes: no padding
    const uint32_t v = (uint32_t{bytes[i]} << 16) | (uint32_t{bytes[i + 1]} << 8) | bytes[i + 2];
    for (int k = 18; k >= 0; k -= 6) base64 += kAlphabet[(v >> k) & 63];
  }
  return R"({"asset":{"version":"2.0"},)"
         R"("buffers":[{"byteLength":72,"uri":"data:application/octet-stream;base64,)" +
         base64 +
         R"("}],"bufferViews":[{"buffer":0,"byteLength":72}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"},)"
         R"({"bufferView":0,"byteOffset":36,"componentType":5126,"count":3,"type":"VEC3"}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"NORMAL":1},"mode":4}]}],)"
         R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
}

// A file's normals are kept as they are, zero and unnormalised ones too, and computed only when
// the file has none or when asked (the glTF loader here; the Assimp one follows the same rule).
TEST(GltfNormals, TheFileNormalsAreKeptAsTheyAre) {
  const std::string doc = triangleWithNormals({0, 0, 0, 0, 0, 2, 0, 0, 1});
  LoadedMesh kept;
  Result r = loadMeshFromMemory(doc.data(), doc.size(), "zero.gltf", {}, &kept);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_TRUE(kept.normals_from_file);
  EXPECT_EQ(kept.computed_normals, 0u);
  EXPECT_FALSE(kept.texcoords_from_file);
  EXPECT_EQ(kept.missing_texcoords, 3u);
  const float expected_z[3] = {0.0f, 2.0f, 1.0f};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(kept.mesh.normal[0][i], 0.0f) << i;
    EXPECT_EQ(kept.mesh.normal[1][i], 0.0f) << i;
    EXPECT_EQ(kept.mesh.normal[2][i], expected_z[i]) << i;
  }
  LoadOptions recompute;
  recompute.normals = Normals::kRecompute;
  LoadedMesh computed;
  r = loadMeshFromMemory(doc.data(), doc.size(), "zero.gltf", recompute, &computed);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_FALSE(computed.normals_from_file);
  EXPECT_EQ(computed.computed_normals, 3u);
  for (size_t i = 0; i < 3; ++i) EXPECT_NEAR(computed.mesh.normal[2][i], 1.0f, 1e-6f) << i;

  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::string bad = triangleWithNormals({0, 0, 1, 0, 0, 1, nan, 0, 1});
  r = loadMeshFromMemory(bad.data(), bad.size(), "nan.gltf", {}, &computed);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error, "nan.gltf: vertex 2: the file's normal (nan, 0, 1) is not finite");
  r = loadMeshFromMemory(bad.data(), bad.size(), "nan.gltf", recompute, &computed);
  EXPECT_TRUE(r.ok()) << r.error;
}

TEST(GltfNormals, ComputedWhenTheFileHasNoneOrWhenAsked) {
  const std::string dir = workDir();
  ASSERT_TRUE(writeTube(TubeOptions{}, dir + "/tube.glb").ok());
  const LoadedMesh file = loadAt(dir + "/tube.glb", 0.0);
  EXPECT_TRUE(file.normals_from_file);
  EXPECT_TRUE(file.texcoords_from_file);
  LoadOptions recompute;
  recompute.normals = Normals::kRecompute;
  LoadedMesh computed;
  const Result r = loadMesh(dir + "/tube.glb", recompute, &computed);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_FALSE(computed.normals_from_file);
  EXPECT_EQ(computed.computed_normals, computed.mesh.vertexCount());
  expectConsistent(computed.mesh);
  // The smooth normals of the tube's side point out from its axis, as the file's do.
  ASSERT_EQ(computed.mesh.vertexCount(), file.mesh.vertexCount());
  for (size_t i = 0; i < file.mesh.vertexCount(); ++i) {
    const double along = double(computed.mesh.normal[0][i]) * file.mesh.normal[0][i] +
                         double(computed.mesh.normal[2][i]) * file.mesh.normal[2][i];
    ASSERT_GT(along, 0.5) << "vertex " << i;
  }
}

TEST(Skinned, KeepsUpToEightInfluencesSorted) {
  TubeOptions wide;
  wide.bones = 8;
  wide.blend_bones = 3.0f;  // 3 to 6 bones per vertex
  const std::string path = workDir() + "/wide.dae";
  ASSERT_TRUE(writeTube(wide, path).ok());
  const LoadedMesh loaded = loadAt(path, 0.0);
  expectConsistent(loaded.mesh);
  EXPECT_EQ(loaded.mesh.influences, 6u);
  EXPECT_EQ(loaded.skinning.vertices_over_limit, 0u);
  EXPECT_GT(loaded.skinning.influence_histogram[6], 0u);
  EXPECT_GT(loaded.skinning.influence_histogram[3], 0u);
  // Sorted, largest first; a narrower vertex has zeros in the slots past its own count.
  const meshdata::MeshData& m = loaded.mesh;
  size_t padded = 0;
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    double sum = 0.0;
    for (uint32_t j = 0; j < m.influences; ++j) {
      if (j > 0) {
        ASSERT_GE(m.weight[j - 1][i], m.weight[j][i]);
      }
      sum += m.weight[j][i];
    }
    ASSERT_NEAR(sum, 1.0, 1e-6) << i;
    padded += m.weight[m.influences - 1][i] == 0.0f;
  }
  EXPECT_GT(padded, 0u);
}

// More than 8 influences: the 8 largest, renormalised, and the report of what was dropped.
TEST(Skinned, ReducesMoreThanEightInfluencesToTheEightLargest) {
  LoadedMesh loaded;
  loaded.mesh.bone_count = 16;
  std::vector<std::vector<detail::Influence>> lists(2);
  for (uint32_t b = 0; b < 10; ++b) lists[0].push_back({b, 0.01f * static_cast<float>(b + 1)});
  lists[1] = {{3, 0.25f}, {5, 0.75f}};
  detail::keepLargestInfluences(&lists, &loaded);
  const meshdata::MeshData& m = loaded.mesh;
  EXPECT_EQ(m.influences, 8u);
  EXPECT_EQ(loaded.skinning.vertices_over_limit, 1u);
  EXPECT_FLOAT_EQ(loaded.skinning.largest_dropped_weight, 0.02f);
  EXPECT_EQ(loaded.skinning.influence_histogram[8], 1u);
  EXPECT_EQ(loaded.skinning.influence_histogram[2], 1u);
  // Vertex 0 keeps bones 9 down to 2 (weights 0.10 .. 0.03 of 0.52 in all).
  for (uint32_t j = 0; j < 8; ++j) {
    EXPECT_EQ(m.index_u16[j][0], 9 - j) << j;
    EXPECT_EQ(m.index_u8[j][0], 9 - j) << j;
    EXPECT_NEAR(m.weight[j][0], 0.01 * (10 - j) / 0.52, 1e-6) << j;
  }
  EXPECT_EQ(m.index_u16[0][1], 5u);
  EXPECT_FLOAT_EQ(m.weight[0][1], 0.75f);
  EXPECT_FLOAT_EQ(m.weight[1][1], 0.25f);
  for (uint32_t j = 2; j < 8; ++j) EXPECT_EQ(m.weight[j][1], 0.0f) << j;
}

TEST(Skinned, AnimationOutOfRangeIsAnError) {
  const std::string path = workDir() + "/tube.glb";
  ASSERT_TRUE(writeTube(TubeOptions{}, path).ok());
  LoadOptions options;
  options.animation = 3;
  LoadedMesh loaded;
  const Result r = loadMesh(path, options, &loaded);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error.find("animation 3 requested, the file has 1"), std::string::npos) << r.error;
}

// Limits short enough for a test to wait out a reader that hangs on a corrupt file.
LoadOptions shortLimits() {
  LoadOptions options;
  options.loader_cpu_seconds = 2.0;
  options.loader_wall_seconds = 5.0;
  options.loader_memory_bytes = size_t{1} << 30;
  return options;
}

void expectRejected(const std::string& path) {
  LoadedMesh loaded;
  const Result r = loadMesh(path, shortLimits(), &loaded);
  ASSERT_FALSE(r.ok()) << path << " was accepted";
  EXPECT_EQ(r.error.rfind(path + ": ", 0), 0u) << r.error;
  EXPECT_GT(r.error.size(), path.size() + 4) << "no reason given";
}

TEST(SkinnedMalformed, GltfWithoutItsBuffer) {
  const std::string dir = workDir();
  ASSERT_TRUE(writeTube(TubeOptions{}, dir + "/tube.gltf").ok());
  std::filesystem::remove(dir + "/tube.bin");
  expectRejected(dir + "/tube.gltf");
  // The same document from memory has no way to reach a file next to it.
  ASSERT_TRUE(writeTube(TubeOptions{}, dir + "/again.gltf").ok());
  const std::vector<char> bytes = readBytes(dir + "/again.gltf");
  LoadedMesh loaded;
  EXPECT_FALSE(loadMeshFromMemory(bytes.data(), bytes.size(), "again.gltf", {}, &loaded).ok());
}

// A triangle and an indexed line loop over its corners: one 48-byte buffer, the positions then
// three uint32 indices (lineLoopBin), at `uri` (empty: the .glb's BIN chunk). The loader keeps
// the triangle only, and checks the line loop's indices all the same (fuzz-found: Assimp 5.2
// crashed on an indexed line loop none of whose segments it could keep).
std::string lineLoopGltf(const std::string& uri) {
  std::string buffer = R"({"byteLength":48)";
  if (!uri.empty()) buffer += R"(,"uri":")" + uri + R"(")";
  return R"({"asset":{"version":"2.0"},"buffers":[)" + buffer +
         R"(}],"bufferViews":[{"buffer":0,"byteLength":36},)"
         R"({"buffer":0,"byteOffset":36,"byteLength":12}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"},)"
         R"({"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"mode":4},)"
         R"({"attributes":{"POSITION":0},"indices":1,"mode":2}]}],)"
         R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
}

std::string lineLoopBin(const std::vector<uint32_t>& loop) {
  const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  std::string bytes(reinterpret_cast<const char*>(positions), sizeof(positions));
  bytes.append(reinterpret_cast<const char*>(loop.data()), loop.size() * sizeof(uint32_t));
  return bytes;
}

std::string lineLoopGlb(const std::vector<uint32_t>& loop) {
  std::string json = lineLoopGltf("");
  json.resize((json.size() + 3) / 4 * 4, ' ');
  const std::string bin = lineLoopBin(loop);
  const auto word = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const uint32_t total = static_cast<uint32_t>(12 + 8 + json.size() + 8 + bin.size());
  return "glTF" + word(2) + word(total) + word(static_cast<uint32_t>(json.size())) + "JSON" + json +
         word(static_cast<uint32_t>(bin.size())) + std::string("BIN\0", 4) + bin;
}

TEST(SkinnedMalformed, LineLoopIndicesPastTheVerticesAreRefused) {
  const std::vector<uint32_t> in_range = {0, 1, 2}, past = {0, 3, 1};
  const std::string message =
      "meshes[0].primitives[1].indices: index 3 (element 1) is past the 3 vertices";
  // In the BIN chunk of a .glb.
  for (const auto& loop : {in_range, past}) {
    const std::string glb = lineLoopGlb(loop);
    LoadedMesh loaded;
    const Result r = loadMeshFromMemory(glb.data(), glb.size(), "loop.glb", {}, &loaded);
    if (loop == in_range) {
      ASSERT_TRUE(r.ok()) << r.error;
      EXPECT_EQ(loaded.mesh.vertexCount(), 3u);
      EXPECT_EQ(loaded.mesh.triangles.size(), 3u);
    } else {
      ASSERT_FALSE(r.ok());
      EXPECT_EQ(r.error, "loop.glb: " + message);
    }
  }
  // In a file next to the .gltf.
  const std::string dir = workDir();
  for (const auto& loop : {in_range, past}) {
    writeText(dir + "/loop.bin", lineLoopBin(loop));
    writeText(dir + "/loop.gltf", lineLoopGltf("loop.bin"));
    LoadedMesh loaded;
    const Result r = loadMesh(dir + "/loop.gltf", LoadOptions{}, &loaded);
    if (loop == in_range) {
      ASSERT_TRUE(r.ok()) << r.error;
      EXPECT_EQ(loaded.mesh.triangles.size(), 3u);
    } else {
      ASSERT_FALSE(r.ok());
      EXPECT_NE(r.error.find(message), std::string::npos) << r.error;
    }
  }
}

// The inputs that crashed Assimp or the old glTF pre-check under the fuzzers
// (tests/fuzz/regressions). The glTF ones are read by tinygltf and the glTF validation, in
// process: each is refused with its reason, or loads (a skin without inverseBindMatrices is valid
// glTF: the identity). (Those of the child's formats: child_process_test.cpp.)
TEST(SkinnedMalformed, FuzzRegressions) {
  const std::string dir = VERTEXPIPE_FUZZ_REGRESSIONS_DIR;
  const auto rejected = [](const std::string& path, const std::string& problem) {
    LoadedMesh loaded;
    const Result r = loadMesh(path, LoadOptions{}, &loaded);
    ASSERT_FALSE(r.ok()) << path;
    EXPECT_EQ(r.error.rfind(path + ": ", 0), 0u) << r.error;
    EXPECT_NE(r.error.find(problem), std::string::npos) << r.error;
  };
  for (const char* file :
       {"fuzz_mesh_gltf/skin_without_inverse_bind_matrices_segv.gltf",
        "fuzz_mesh_gltf/mutated_keys_skin_without_inverse_bind_matrices_segv.gltf"}) {
    LoadedMesh loaded;
    const Result r = loadMesh(dir + "/" + file, LoadOptions{}, &loaded);
    if (r.ok()) {
      expectConsistent(loaded.mesh);
    } else {
      EXPECT_EQ(r.error.rfind(dir + "/" + file + ": ", 0), 0u) << r.error;
    }
  }
  rejected(dir + "/fuzz_mesh_gltf/number_beyond_double_range_throws_from_json_parser.gltf",
           "glTF: ");
  rejected(dir + "/fuzz_mesh_glb/invalid_utf8_key_segv.glb", "glTF: ");
  rejected(dir + "/fuzz_mesh_glb/number_beyond_double_range_throws_from_json_parser.glb", "glTF: ");
  rejected(dir + "/fuzz_mesh_glb/total_length_below_header_size_read_past_the_file.glb",
           "glTF: Too short data size for glTF Binary");
  rejected(dir + "/fuzz_mesh_glb/json_chunk_length_4gb_allocation.glb",
           "glTF: Invalid glTF binary");
  // A mutation wrote text over the tube's data and made its primitive a line loop: the first
  // problem the validation meets is in the animation's key times.
  rejected(dir + "/fuzz_mesh_glb/line_loop_indices_past_the_vertices_null_face_segv.glb",
           "animations[0].samplers[0].input: key times do not increase at key 2");
  rejected(dir + "/fuzz_mesh_glb/nan_animation_key_times_read_past_the_keys.glb",
           "skins[0].inverseBindMatrices: accessor 6: element 0 is not finite");
}

class SkinnedTruncation : public ::testing::TestWithParam<const char*> {};

TEST_P(SkinnedTruncation, TruncatedAndGarbageFilesAreRejected) {
  const std::string extension = GetParam();
  const std::string dir = workDir();
  std::vector<unsigned char> blob;
  ASSERT_TRUE(tubeBlob(TubeOptions{}, extension, &blob).ok());
  for (const double fraction : {0.0, 0.05, 0.3, 0.6}) {
    const std::string path = dir + "/cut" + std::to_string(int(fraction * 100)) + "." + extension;
    writeBytes(path, blob.data(), static_cast<size_t>(blob.size() * fraction));
    expectRejected(path);
  }
  meshdata::Rng rng(7);
  std::string garbage(4096, '\0');
  for (char& c : garbage) c = static_cast<char>(rng.next());
  writeText(dir + "/garbage." + extension, garbage);
  expectRejected(dir + "/garbage." + extension);
  // Flipped bytes: a clean result either way, and nothing read outside.
  for (int trial = 0; trial < 24; ++trial) {
    std::vector<unsigned char> corrupt = blob;
    for (int k = 0; k < 8; ++k)
      corrupt[rng.below(static_cast<uint32_t>(corrupt.size()))] =
          static_cast<unsigned char>(rng.next());
    LoadedMesh loaded;
    const Result r = loadMeshFromMemory(corrupt.data(), corrupt.size(), "corrupt." + extension,
                                        shortLimits(), &loaded);
    if (r.ok()) {
      for (const uint32_t i : loaded.mesh.triangles) ASSERT_LT(i, loaded.mesh.vertexCount());
    } else {
      EXPECT_EQ(r.error.rfind("corrupt." + extension + ": ", 0), 0u) << r.error;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, SkinnedTruncation, ::testing::Values("glb", "dae", "fbx", "x"));

}  // namespace
}  // namespace vertexpipe::io
