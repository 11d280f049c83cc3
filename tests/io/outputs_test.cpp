// SPDX-License-Identifier: MIT
// The CSV and PLY writers: columns, header, 9 significant digits, binary layout.
#include <gtest/gtest.h>

#include <cstring>
#include <sstream>
#include <string>

#include "outputs.h"

namespace vertexpipe::io {
namespace {

meshdata::OutputData sample(const SceneDesc& scene) {
  meshdata::OutputData out;
  out.allocate(scene, 2);
  for (auto* group : {out.position, out.normal}) {
    group[0] = {0.1f, -2.0f};
    group[1] = {1.0f / 3.0f, 5e-10f};
    group[2] = {3e8f, 0.0f};
  }
  for (auto& c : out.clip) c = {1.5f, -1.5f};
  for (size_t c = 0; c < scene.texcoord_count; ++c) out.texcoord[c] = {0.25f, 0.75f};
  return out;
}

TEST(Outputs, ColumnsFollowTheScene) {
  SceneDesc scene;
  scene.outputs = kOutputPosition | kOutputTexcoord;
  scene.texgen = TexGen::kSphereMap;
  scene.texcoord_count = 2;
  EXPECT_EQ(outputColumns(scene), (std::vector<std::string>{"px", "py", "pz", "s", "t"}));
  scene.outputs = kOutputClip | kOutputNormal | kOutputTexcoord;
  scene.texcoord_count = 4;
  EXPECT_EQ(outputColumns(scene), (std::vector<std::string>{"cx", "cy", "cz", "cw", "nx", "ny",
                                                            "nz", "s", "t", "r", "q"}));
}

TEST(Outputs, CsvHasTheHeaderAndNineSignificantDigits) {
  SceneDesc scene;
  scene.outputs = kOutputPosition | kOutputTexcoord;
  scene.texgen = TexGen::kReflection;
  const meshdata::OutputData out = sample(scene);
  std::ostringstream text;
  ASSERT_TRUE(writeOutputs(scene, out, 2, OutputFormat::kCsv, text).ok());
  // Nine significant digits print the float itself: 5e-10f is 4.99999986e-10, 0.1f is
  // 0.100000001.
  EXPECT_EQ(text.str(),
            "index,px,py,pz,s,t\n"
            "0,0.100000001,0.333333343,300000000,0.25,0.25\n"
            "1,-2,4.99999986e-10,0,0.75,0.75\n");
}

TEST(Outputs, PlyIsBinaryLittleEndianFloats) {
  SceneDesc scene;
  scene.outputs = kOutputClip;
  const meshdata::OutputData out = sample(scene);
  std::ostringstream bytes;
  ASSERT_TRUE(writeOutputs(scene, out, 2, OutputFormat::kPly, bytes).ok());
  const std::string s = bytes.str();
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment vertexpipe run outputs\n"
      "element vertex 2\nproperty float cx\nproperty float cy\nproperty float cz\n"
      "property float cw\nend_header\n";
  ASSERT_EQ(s.size(), header.size() + 2 * 4 * 4);
  EXPECT_EQ(s.substr(0, header.size()), header);
  float second_vertex_cw = 0;
  std::memcpy(&second_vertex_cw, s.data() + header.size() + (4 + 3) * 4, 4);
  EXPECT_EQ(second_vertex_cw, -1.5f);
}

TEST(Outputs, ShortColumnsAreAnError) {
  SceneDesc scene;
  scene.outputs = kOutputNormal;
  const meshdata::OutputData out = sample(scene);
  std::ostringstream text;
  const Result r = writeOutputs(scene, out, 3, OutputFormat::kCsv, text);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error, "output column nx holds 2 values, 3 needed");
}

TEST(Outputs, FormatNames) {
  OutputFormat f = OutputFormat::kCsv;
  EXPECT_TRUE(parseOutputFormat("PLY", &f));
  EXPECT_EQ(f, OutputFormat::kPly);
  EXPECT_FALSE(parseOutputFormat("txt", &f));
}

}  // namespace
}  // namespace vertexpipe::io
