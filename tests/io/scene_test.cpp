// SPDX-License-Identifier: MIT
// Scene files: what they set, errors with the key's JSON pointer, the scenes of meshes/, and a
// skinned scene run through the plan agreeing with the double reference.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

#include "io_test_util.h"
#include "run_scene.h"
#include "scene.h"
#include "tube.h"
#include "vertexpipe/reference.h"
#include "vertexpipe/spheremap.h"

namespace vertexpipe::io {
namespace {

using test::workDir;
using test::writeText;

SceneSpec parseOk(const std::string& text) {
  SceneSpec spec;
  const Result r = parseScene(text, "scene.json", &spec);
  EXPECT_TRUE(r.ok()) << r.error;
  return spec;
}

void expectError(const std::string& text, const std::string& message) {
  SceneSpec spec;
  const Result r = parseScene(text, "dir/scene.json", &spec);
  ASSERT_FALSE(r.ok()) << text;
  EXPECT_EQ(r.error, "dir/scene.json: " + message);
}

TEST(SceneParse, ReadsEveryField) {
  const SceneSpec spec = parseOk(R"({
    "mesh": "tube.glb", "time": 0.75, "handedness": "right",
    "world": {"translate": [1, 2, 3], "scale": 2},
    "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0]},
    "projection": {"type": "perspective", "fov_y_degrees": 60, "aspect": 1.5, "near": 0.1,
                   "far": 50},
    "skinning": {"influences": 2, "weights": "implicit_last", "index_type": "u16",
                 "normal_matrix": "bone_matrix"},
    "normalize": false,
    "texgen": {"mode": "sphere_map", "viewer": "orthogonal"},
    "texture": {"sphere_map": {"trim": {"texels": 256}, "atlas": {"columns": 2, "rows": 1,
                "column": 1, "row": 0}}, "count": 3, "projected": true,
                "divide_per_vertex": true},
    "outputs": ["position", "clip", "normal", "texcoord"],
    "precision": "deterministic", "isa": "scalar"
  })");
  EXPECT_EQ(spec.mesh_path, "tube.glb");
  EXPECT_EQ(spec.time_seconds, 0.75);
  const SceneDesc& s = spec.scene;
  EXPECT_EQ(s.handedness, Handedness::kRight);
  EXPECT_FALSE(spec.influences_from_mesh);
  EXPECT_EQ(s.influences, 2u);
  EXPECT_EQ(s.weight_mode, WeightMode::kImplicitLast);
  EXPECT_EQ(s.index_type, IndexType::kU16);
  EXPECT_EQ(s.normal_matrix, NormalMatrixMode::kBoneMatrix);
  EXPECT_FALSE(s.normalize);
  EXPECT_EQ(s.texgen, TexGen::kSphereMap);
  EXPECT_EQ(s.viewer, Viewer::kOrthogonal);
  EXPECT_EQ(s.texcoord_count, 3u);
  EXPECT_TRUE(s.projected && s.divide_per_vertex);
  EXPECT_EQ(s.outputs, kOutputPosition | kOutputClip | kOutputNormal | kOutputTexcoord);
  EXPECT_EQ(s.precision, Precision::kDeterministic);
  EXPECT_EQ(spec.options.isa, Isa::kScalar);
  // Right-handed camera at +z looking at the origin: the origin is 5 units down -z.
  const glm::vec4 origin = spec.view * glm::vec4(0, 0, 0, 1);
  EXPECT_NEAR(origin.z, -5.0f, 1e-6f);
  EXPECT_NEAR((spec.world * glm::vec4(1, 1, 1, 1)).x, 3.0f, 1e-6f);
  // The sphere-map layout goes through the library's helper.
  SphereMapLayout layout;
  layout.source = SphereMapSource::kExact;
  layout.handedness = Handedness::kRight;
  layout.trim = sphereMapTrim(256);
  layout.atlas_columns = 2;
  layout.cell_column = 1;
  glm::mat4 expected;
  ASSERT_TRUE(sphereMapMatrix(layout, &expected));
  EXPECT_EQ(spec.texture, expected);
}

TEST(SceneParse, RawMatricesAreColumnMajor) {
  const SceneSpec spec = parseOk(R"({"mesh": "builtin:torus",
      "camera": {"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 7,8,9,1]},
      "texture": {"matrix": [0.5,0,0,0, 0,-0.5,0,0, 0,0,1,0, 0.5,0.5,0,1]},
      "texgen": {"mode": "camera_normal"}, "outputs": ["texcoord"]})");
  EXPECT_EQ(spec.view[3][0], 7.0f);
  EXPECT_EQ(spec.view[3][2], 9.0f);
  EXPECT_EQ(spec.texture[1][1], -0.5f);
  EXPECT_EQ(spec.texture[3][1], 0.5f);
  EXPECT_TRUE(spec.influences_from_mesh);
}

TEST(SceneParse, ResolvesTheMeshAgainstTheSceneDirectory) {
  SceneSpec spec;
  ASSERT_TRUE(parseScene(R"({"mesh": "m/tube.glb"})", "scenes/a.json", &spec).ok());
  EXPECT_EQ(spec.mesh_path, "scenes/m/tube.glb");
  ASSERT_TRUE(parseScene(R"({"mesh": "/abs/tube.glb"})", "scenes/a.json", &spec).ok());
  EXPECT_EQ(spec.mesh_path, "/abs/tube.glb");
}

TEST(SceneParse, ErrorsNameTheJsonPointer) {
  const std::string mesh = R"("mesh": "builtin:torus", )";
  expectError("{" + mesh + R"("camera": {"eye": [0, "x", 0], "target": [0, 0, 0]}})",
              "/camera/eye/1: expected a number");
  expectError("{" + mesh + R"("camera": {"eye": [0, 0], "target": [0, 0, 0]}})",
              "/camera/eye: expected an array of 3 numbers");
  expectError("{" + mesh + R"("camera": {"eye": [0, 0, 1], "target": [0, 0, 1]}})",
              "/camera: eye and target coincide");
  expectError("{" + mesh + R"("colour": 3})",
              "/colour: unknown key (expected one of: mesh, time, animation, handedness, world, "
              "camera, projection, skinning, normals, normalize, texgen, texture, tangents, "
              "morph, outputs, precision, isa)");
  expectError("{" + mesh + R"("texgen": {"mode": "sphere", "viewer": "local"}})",
              "/texgen/mode: unknown value 'sphere' (expected one of: none, pass_through, "
              "camera_normal, camera_position, reflection, sphere_map)");
  expectError("{" + mesh + R"("texgen": {"mod": "none"}})",
              "/texgen/mod: unknown key (expected one of: mode, viewer)");
  expectError("{" + mesh + R"("skinning": {"influences": 9}})",
              "/skinning/influences: expected an integer in [0, 8], got 9");
  expectError("{" + mesh + R"("tangents": {"sign": "keep"}})",
              "/tangents/sign: unknown value 'keep' (expected one of: flip, copy)");
  expectError("{" + mesh + R"("tangents": {"orthogonalize": true}})",
              "/tangents/orthogonalize: needs a 'tangent' or 'bitangent' output");
  expectError("{" + mesh + R"("morph": {"weights": [0.5, "a"]}})",
              "/morph/weights/1: expected a number");
  expectError("{" + mesh + R"("morph": {"renormalise": true}})",
              "/morph/renormalise: unknown key (expected one of: renormalize, weights)");
  expectError("{" + mesh + R"("skinning": {"influences": 1.5}})",
              "/skinning/influences: expected an integer");
  expectError("{" + mesh + R"("normalize": "yes"})", "/normalize: expected true or false");
  expectError("{" + mesh + R"("texture": {"count": 1}})",
              "/texture/count: expected an integer in [2, 4], got 1");
  expectError("{" + mesh + R"("texture": {"matrix": [1, 2, 3]}})",
              "/texture/matrix: expected an array of 16 numbers");
  expectError("{" + mesh + R"("texture": {"sphere_map": {"atlas": {"columns": 2, "rows": 2,
              "column": 2, "row": 0}}}})",
              "/texture/sphere_map/atlas/column: expected an integer in [0, 1], got 2");
  expectError("{" + mesh + R"("texture": {"divide_per_vertex": true}})",
              "/texture/divide_per_vertex: needs \"projected\": true");
  expectError("{" + mesh + R"("outputs": ["texcoord"]})",
              "/outputs: 'texcoord' needs a texgen mode other than none");
  expectError("{" + mesh + R"("outputs": ["position", "position"]})", "/outputs/1: listed twice");
  expectError("{" + mesh + R"("outputs": []})",
              "/outputs: expected a non-empty array of output names");
  expectError("{" + mesh + R"("precision": "exactish"})",
              "/precision: unknown precision 'exactish' (expected fast, refined, exact or "
              "deterministic)");
  expectError("{" + mesh + R"("isa": "neon"})",
              "/isa: unknown ISA 'neon' (expected auto, scalar, sse4.1, avx2 or avx512)");
  expectError("{" + mesh + R"("projection": {"type": "perspective", "fov_y_degrees": 60,
              "aspect": 1, "near": 0.1}})",
              "/projection/far: missing");
  expectError("{" + mesh + R"("world": {"rotate": {"axis": [0, 0, 0], "degrees": 3}}})",
              "/world/rotate/axis: the axis must not be zero");
  expectError(R"({"time": 1})", "/mesh: missing (a path relative to the scene, or builtin:NAME)");
  expectError(R"({"mesh": "builtin:cube"})",
              "/mesh: unknown builtin 'cube' (expected torus, sphere or tube)");
  expectError(R"([1, 2])", "/: expected an object");
  expectError(R"({"a/b": 1, "mesh": "x.obj"})",
              "/a~1b: unknown key (expected one of: mesh, time, animation, handedness, world, "
              "camera, projection, skinning, normals, normalize, texgen, texture, tangents, "
              "morph, outputs, precision, isa)");
  SceneSpec spec;
  const Result r = parseScene("{\"mesh\": ", "bad.json", &spec);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error.rfind("bad.json: invalid JSON: parse error at line 1, column 10", 0), 0u)
      << r.error;
}

// A finite number beyond the float range used to become an infinity in the matrices, and every
// output NaN; it is an error naming the field, whatever kind of float field it is.
TEST(SceneParse, NumbersBeyondTheFloatRangeAreErrors) {
  const std::string mesh = R"("mesh": "builtin:torus", )";
  expectError("{" + mesh + R"("camera": {"eye": [1e39, 0, 5], "target": [0, 0, 0]}})",
              "/camera/eye/0: 1e+39 is outside the float range");
  expectError("{" + mesh + R"("camera": {"eye": [0, 0, 5], "target": [0, 0, 0],
              "up": [0, -3.5e38, 0]}})",
              "/camera/up/1: -3.5e+38 is outside the float range");
  expectError("{" + mesh + R"("world": {"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,1e39,1]}})",
              "/world/matrix/14: 1e+39 is outside the float range");
  expectError("{" + mesh + R"("world": {"translate": [0, 1e300, 0]}})",
              "/world/translate/1: 1e+300 is outside the float range");
  expectError("{" + mesh + R"("world": {"scale": 1e39}})",
              "/world/scale: 1e+39 is outside the float range");
  expectError("{" + mesh + R"("world": {"rotate": {"axis": [0, 1, 0], "degrees": 1e39}}})",
              "/world/rotate/degrees: 1e+39 is outside the float range");
  expectError("{" + mesh + R"("projection": {"type": "orthographic", "left": -1e39, "right": 1,
              "bottom": -1, "top": 1, "near": 0, "far": 1}})",
              "/projection/left: -1e+39 is outside the float range");
  expectError("{" + mesh + R"("projection": {"type": "perspective", "fov_y_degrees": 50,
              "aspect": 1, "near": 0.1, "far": 1e39}})",
              "/projection/far: 1e+39 is outside the float range");
  expectError("{" + mesh + R"("texture": {"matrix": [1e39,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]}})",
              "/texture/matrix/0: 1e+39 is outside the float range");
  expectError("{" + mesh + R"("texgen": {"mode": "reflection"}, "outputs": ["texcoord"],
              "texture": {"sphere_map": {"ellipse": [1e39, 1]}}})",
              "/texture/sphere_map/ellipse/0: 1e+39 is outside the float range");
  expectError("{" + mesh + R"("time": 1e39})", "/time: 1e+39 is outside the float range");
  // Beyond the double range too: nlohmann::json refuses those itself, and the message still
  // names the place.
  expectError("{" + mesh + R"("camera": {"eye": [0, 0, -1e400], "target": [0, 0, 0]}})",
              "/camera/eye/2: -1e400 is outside the float range");
  expectError("{" + mesh + R"("a/b": [{"c": 1e999}]})",
              "/a~1b/0/c: 1e999 is outside the float range");
  expectError("1e400", "/: 1e400 is outside the float range");
  // FLT_MAX as printed (3.4028235e38) is a little above it as a double, and rounds to it.
  const SceneSpec largest = parseOk("{" + mesh + R"("world": {"scale": 3.4028235e38}})");
  EXPECT_EQ(largest.world[0][0], std::numeric_limits<float>::max());
  expectError("{" + mesh + R"("world": {"scale": 3.40282357e38}})",
              "/world/scale: 3.40282357e+38 is outside the float range");
}

// Matrices computed in double from numbers inside the float range can leave it.
TEST(SceneParse, ComputedMatricesBeyondTheFloatRangeAreErrors) {
  const std::string mesh = R"("mesh": "builtin:torus", )";
  expectError("{" + mesh + R"("camera": {"eye": [3e38, 3e38, 3e38], "target": [0, 0, 0]}})",
              "/camera: the view matrix is outside the float range (column 3, row 2: "
              "5.196152422706633e+38)");
  expectError("{" + mesh + R"("projection": {"type": "orthographic", "left": 0, "right": 1e-45,
              "bottom": 0, "top": 1, "near": 0, "far": 1}})",
              "/projection: the projection matrix is outside the float range (column 0, row 0: "
              "2.0000000000000002e+45)");
  expectError("{" + mesh + R"("texgen": {"mode": "reflection"}, "outputs": ["texcoord"],
              "texture": {"sphere_map": {"ellipse": [3e38, 1], "scale": 1e6}}})",
              "/texture/sphere_map: the sphere-map matrix is outside the float range (column 0, "
              "row 0: inf)");
}

TEST(SceneBuild, InfluencesBeyondTheMeshAreAnError) {
  SceneSpec spec = parseOk(R"({"mesh": "builtin:torus", "skinning": {"influences": 2}})");
  LoadedScene scene;
  const Result r = buildScene(spec, "scene.json", &scene);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error,
            "scene.json: /skinning/influences: the scene asks for 2 influences, builtin:torus "
            "has 0");
}

// Pass-through outputs the mesh's texture coordinates: a mesh without them used to run with
// zeros and succeed.
TEST(SceneBuild, PassThroughNeedsTheMeshTexcoords) {
  const std::string dir = workDir();
  const std::string cube = std::string(VERTEXPIPE_IO_DATA_DIR) + "/cube.obj";
  const auto build = [&](const std::string& mesh, LoadedScene* scene) {
    writeText(dir + "/scene.json", R"({"mesh": ")" + mesh + R"(",
        "texgen": {"mode": "pass_through"}, "outputs": ["texcoord"]})");
    return loadScene(dir + "/scene.json", scene);
  };
  LoadedScene scene;
  Result r = build(cube, &scene);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error, dir +
                         "/scene.json: /texgen/mode: pass_through outputs the mesh's texture "
                         "coordinates, and " +
                         cube + " has none");
  // Through Assimp: a glTF triangle of positions only (its buffer in a data URI).
  writeText(dir + "/triangle.gltf",
            R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,)"
            R"("uri":"data:application/octet-stream;base64,)"
            R"(AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],)"
            R"("bufferViews":[{"buffer":0,"byteLength":36}],)"
            R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],)"
            R"("meshes":[{"primitives":[{"attributes":{"POSITION":0},"mode":4}]}],)"
            R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})");
  r = build("triangle.gltf", &scene);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error.find(dir + "/triangle.gltf has none"), std::string::npos) << r.error;
  // An OBJ gives texture coordinates only to the vertices its face corners name them for.
  writeText(dir + "/partial.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0.5 0.5\nf 1/1 2/1 3/1\nf 2 4 3\n");
  r = build("partial.obj", &scene);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error.find(dir + "/partial.obj gives 1 of its 4 vertices none"), std::string::npos)
      << r.error;
  // Meshes that have them: a file's, and the builtin generators'.
  ASSERT_TRUE(writeTube(TubeOptions{}, dir + "/tube.glb").ok());
  EXPECT_TRUE(build("tube.glb", &scene).ok());
  EXPECT_TRUE(build("builtin:torus", &scene).ok());
  EXPECT_TRUE(build("builtin:sphere", &scene).ok());
  EXPECT_TRUE(build("builtin:tube", &scene).ok());
}

// A mesh file's normals reach the library as they are, a zero one too (the scene's normalize
// keeps it zero, semantics.md), unless the scene asks for normals computed from the faces.
TEST(SceneBuild, NormalsAreTheFileUnlessTheSceneAsksToRecompute) {
  const std::string dir = workDir();
  writeText(dir + "/zero.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nvn 0 0 2\nvn 0 0 1\nf 1//1 2//2 3//3\n");
  const auto run = [&](const std::string& mesh, const std::string& normals, LoadedScene* scene,
                       meshdata::OutputData* out) {
    writeText(dir + "/scene.json", R"({"mesh": ")" + mesh + R"(", )" + normals +
                                       R"("normalize": false, "outputs": ["normal"]})");
    const Result loaded = loadScene(dir + "/scene.json", scene);
    ASSERT_TRUE(loaded.ok()) << loaded.error;
    Plan plan;
    const Result ran = runScene(*scene, &plan, out);
    ASSERT_TRUE(ran.ok()) << ran.error;
  };
  LoadedScene scene;
  meshdata::OutputData out;
  for (const std::string normals : {"", R"("normals": "file", )"}) {
    run("zero.obj", normals, &scene, &out);
    EXPECT_EQ(scene.spec.normals, Normals::kFile);
    EXPECT_EQ(out.normal[2][0], 0.0f);
    EXPECT_EQ(out.normal[2][1], 2.0f);  // normalize off: the file's length
    EXPECT_EQ(out.normal[2][2], 1.0f);
  }
  run("zero.obj", R"("normals": "recompute", )", &scene, &out);
  EXPECT_EQ(scene.spec.normals, Normals::kRecompute);
  for (size_t i = 0; i < 3; ++i) EXPECT_NEAR(out.normal[2][i], 1.0f, 1e-6f) << i;
  // The builtin generators' exact normals, or the loader's computed from their faces.
  run("builtin:torus", "", &scene, &out);
  const meshdata::MeshData exact = scene.workload.mesh;
  run("builtin:torus", R"("normals": "recompute", )", &scene, &out);
  EXPECT_EQ(scene.loader, "builtin");
  ASSERT_EQ(scene.workload.mesh.vertexCount(), exact.vertexCount());
  double worst = 0.0;
  for (size_t i = 0; i < exact.vertexCount(); ++i) {
    double dot = 0.0;
    for (int c = 0; c < 3; ++c) dot += double(exact.normal[c][i]) * out.normal[c][i];
    worst = std::max(worst, std::acos(std::min(dot, 1.0)));
  }
  EXPECT_GT(worst, 0.0);  // computed, not copied
  EXPECT_LT(worst, 0.2);  // but close to the exact ones (the seam sees half its faces)
  expectError(R"({"mesh": "builtin:torus", "normals": "computed"})",
              "/normals: unknown value 'computed' (expected one of: file, recompute)");
}

TEST(SceneBuild, MissingMeshFileNamesTheFile) {
  const std::string dir = workDir();
  writeText(dir + "/scene.json", R"({"mesh": "absent.obj"})");
  LoadedScene scene;
  const Result r = loadScene(dir + "/scene.json", &scene);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error, dir + "/absent.obj: cannot open the file");
}

// Every scene of meshes/ loads and runs.
TEST(SceneBuild, MeshesDirectoryScenesRun) {
  size_t scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(VERTEXPIPE_MESHES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    ++scenes;
    LoadedScene scene;
    const Result loaded = loadScene(entry.path().string(), &scene);
    ASSERT_TRUE(loaded.ok()) << loaded.error;
    Plan plan;
    meshdata::OutputData outputs;
    const Result ran = runScene(scene, &plan, &outputs);
    ASSERT_TRUE(ran.ok()) << ran.error;
  }
  EXPECT_GE(scenes, 6u);  // one per texgen mode at least
}

// A skinned file at a time, through the plan, against the double reference on the same data.
class SkinnedSceneAgainstReference : public ::testing::TestWithParam<const char*> {};

TEST_P(SkinnedSceneAgainstReference, OutputsAgree) {
  const std::string dir = workDir();
  const std::string mesh = std::string("tube.") + GetParam();
  ASSERT_TRUE(writeTube(TubeOptions{}, dir + "/" + mesh).ok());
  writeText(dir + "/scene.json", R"({"mesh": ")" + mesh + R"(", "time": 0.6,
      "camera": {"eye": [3, 2, -6], "target": [0, 2, 0]},
      "projection": {"type": "perspective", "fov_y_degrees": 50, "aspect": 1, "near": 0.1,
                     "far": 100},
      "texgen": {"mode": "sphere_map"}, "texture": {"sphere_map": {"trim": 0.98}},
      "outputs": ["position", "clip", "normal", "texcoord"], "precision": "exact"})");
  LoadedScene scene;
  const Result loaded = loadScene(dir + "/scene.json", &scene);
  ASSERT_TRUE(loaded.ok()) << loaded.error;
  ASSERT_EQ(scene.workload.scene.influences, 2u);
  Plan plan;
  meshdata::OutputData out;
  const Result ran = runScene(scene, &plan, &out);
  ASSERT_TRUE(ran.ok()) << ran.error;

  const meshdata::Workload& w = scene.workload;
  const size_t n = w.mesh.vertexCount();
  const auto frame = reference::prepareFrame<double>(w.scene, w.frame());
  reference::OutputBuffers<double> expected;
  expected.allocate(w.scene, n);
  std::vector<MorphTarget> targets;  // the tube's morph target, at weight 0
  reference::run<double>(w.scene, frame, w.mesh.streams(w.scene, &targets), 0, n,
                         expected.arrays());
  double worst_position = 0, worst_normal = 0, worst_uv = 0;
  for (size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      worst_position =
          std::max(worst_position, std::fabs(out.position[c][i] - expected.position[c][i]));
      worst_normal = std::max(worst_normal, std::fabs(out.normal[c][i] - expected.normal[c][i]));
    }
    for (int c = 0; c < 2; ++c)
      worst_uv = std::max(worst_uv, std::fabs(out.texcoord[c][i] - expected.texcoord[c][i]));
  }
  EXPECT_LT(worst_position, 1e-5);  // positions within a few units of the camera
  EXPECT_LT(worst_normal, 1e-5);
  EXPECT_LT(worst_uv, 1e-5);
  // And the skinning itself, computed here from the palette: position = sum w (V B) p.
  for (size_t i = 0; i < n; i += 13) {
    glm::dvec4 p(0.0);
    for (uint32_t j = 0; j < w.mesh.influences; ++j)
      p += double(w.mesh.weight[j][i]) *
           (glm::dmat4(w.view) * glm::dmat4(w.mesh.palette[w.mesh.index_u16[j][i]]) *
            glm::dvec4(w.mesh.position[0][i], w.mesh.position[1][i], w.mesh.position[2][i], 1));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(out.position[c][i], p[c], 1e-5) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, SkinnedSceneAgainstReference, ::testing::Values("glb", "x"));

}  // namespace
}  // namespace vertexpipe::io
