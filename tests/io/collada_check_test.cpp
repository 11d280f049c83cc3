// SPDX-License-Identifier: MIT
// The Collada check (tools/support/io/collada_check.cpp): the inputs that crashed or hung Assimp 5.2's
// Collada importer under the fuzzer are refused with their reason, each cross-reference Assimp
// follows is refused when it points outside what it names, and valid files written in other
// ways the XML allows still load.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "io_test_util.h"
#include "mesh_io.h"
#include "tube.h"

namespace vertexpipe::io {
namespace {

std::string tubeDae() {
  std::vector<unsigned char> blob;
  EXPECT_TRUE(tubeBlob(TubeOptions{}, "dae", &blob).ok());
  return std::string(blob.begin(), blob.end());
}

Result loadText(const std::string& text, LoadedMesh* loaded) {
  return loadMeshFromMemory(text.data(), text.size(), "tube.dae", LoadOptions{}, loaded);
}

// `text` with the first `from` replaced by `to`.
std::string edited(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

void expectRefused(const std::string& text, const std::string& problem) {
  LoadedMesh loaded;
  const Result r = loadText(text, &loaded);
  ASSERT_FALSE(r.ok()) << "accepted; expected: " << problem;
  EXPECT_EQ(r.error.rfind("tube.dae: ", 0), 0u) << r.error;
  EXPECT_NE(r.error.find(problem), std::string::npos) << r.error;
}

TEST(ColladaCheck, FuzzRegressionsAreRefusedWithTheirReason) {
  const std::string dir = std::string(VERTEXPIPE_FUZZ_REGRESSIONS_DIR) + "/fuzz_mesh_dae/";
  const auto refused = [&](const std::string& file, const std::string& problem) {
    const std::string path = dir + file;
    LoadedMesh loaded;
    const Result r = loadMesh(path, LoadOptions{}, &loaded);
    ASSERT_FALSE(r.ok()) << path;
    EXPECT_EQ(r.error.rfind(path + ": ", 0), 0u) << r.error;
    EXPECT_NE(r.error.find(problem), std::string::npos) << r.error;
  };
  refused("animation_accessor_stride_past_its_array_assert.dae",
          "line 260: <accessor> of source 'bone4_matrix-output': count 3 x stride 27 + offset 0 = "
          "81 values, but array 'bone4_matrix-output-array' holds 48");
  refused("fewer_vertex_weights_than_vertices_segv.dae",
          "line 110: <vertex_weights>: count 15, but mesh 'tube' has 30 vertices");
  refused("joint_index_past_the_joints_segv.dae",
          "line 114: <v>: joint index 5 (pair 11) past the 5 joints");
  refused("joint_name_array_without_count_holds_no_joints_segv.dae",
          "<accessor> of source 'tube-skin-joints': count 2 x stride 1 + offset 0 = 2 values, but "
          "array 'tube-skin-joints-array' holds 0");
  refused("word_in_polygon_index_list_loops_forever.dae",
          "line 68: <p>: index 97 '$mat.opacity25' is not a non-negative integer");
}

TEST(ColladaCheck, AccessorsAndInputsStayInsideWhatTheyName) {
  const std::string dae = tubeDae();
  expectRefused(edited(dae, "<accessor count=\"221\" offset=\"0\" source=\"#tube-positions-array\"",
                       "<accessor count=\"222\" offset=\"0\" source=\"#tube-positions-array\""),
                "count 222 x stride 3 + offset 0 = 666 values, but array "
                "'tube-positions-array' holds 663");
  expectRefused(edited(dae, "source=\"#bone0_matrix-output-array\" stride=\"16\"",
                       "source=\"#bone0_matrix-output-array\" stride=\"17\""),
                "count 9 x stride 17 + offset 0 = 153 values, but array "
                "'bone0_matrix-output-array' holds 144");
  expectRefused(edited(dae, "semantic=\"NORMAL\" source=\"#tube-normals\"",
                       "semantic=\"NORMAL\" source=\"#tube-nowhere\""),
                "source 'tube-nowhere' is not a <source> with an accessor");
  expectRefused(edited(dae, "<input semantic=\"INPUT\" source=\"#bone0_matrix-input\"/>",
                       "<input semantic=\"INPUT\" source=\"#bone0_matrix-inputs\"/>"),
                "source 'bone0_matrix-inputs' is not a <source> with an accessor");
  expectRefused(edited(dae, "<input semantic=\"INV_BIND_MATRIX\" source=\"#tube-skin-bind_poses\"",
                       "<input semantic=\"INV_BIND_MATRIX\" source=\"#tube-skin-joints\""),
                "source 'tube-skin-joints' holds names, numbers are needed");
  expectRefused(edited(dae, "<float_array id=\"tube-positions-array\" count=\"663\"",
                       "<float_array id=\"tube-positions-array\" count=\"0x297\""),
                "count '0x297' is not a decimal number below 2^31");
}

TEST(ColladaCheck, PolygonListsMatchTheirCountsAndInputs) {
  const std::string dae = tubeDae();
  expectRefused(edited(dae, "<p>0 13 1 ", "<p>0 x13 1 "),
                "index 1 'x13' is not a non-negative integer");
  expectRefused(edited(dae, "<p>0 13 1 ", "<p>0 221 1 "),
                "index 1 is 221, past the 221 elements of input VERTEX");
  expectRefused(edited(dae, "offset=\"0\" semantic=\"NORMAL\"", "offset=\"1\" semantic=\"NORMAL\""),
                "1152 indices, 1152 vertices of 2 indices each expected");
  expectRefused(edited(dae, "<polylist count=\"384\"", "<polylist count=\"385\""),
                "384 vertex counts for count 385");
  expectRefused(edited(dae, "<polylist count=\"384\"", "<polylist count=\"4000000000\""),
                "count '4000000000' is not a decimal number below 2^31");
  expectRefused(edited(dae, "<vcount>3 3 ", "<vcount>0 3 "), "a polygon of 0 vertices");
  // Assimp reads only the first text run of <p>: a comment cuts the list.
  expectRefused(edited(dae, "<p>0 13 1 ", "<p>0 13 <!-- cut -->1 "),
                "2 indices, 1152 vertices of 1 indices each expected");
  expectRefused(edited(dae, "<vcount>3 3 ", "<vcount>4 3 "),
                "1152 indices, 1153 vertices of 1 indices each expected");
}

TEST(ColladaCheck, SkinsMatchTheirMeshSourcesAndNodes) {
  const std::string dae = tubeDae();
  expectRefused(edited(dae, "<vertex_weights count=\"221\">", "<vertex_weights count=\"220\">"),
                "count 220, but mesh 'tube' has 221 vertices");
  expectRefused(edited(dae, "<v>0 0 0 1 ", "<v>4 0 0 1 "),
                "joint index 4 (pair 0) past the 4 joints");
  expectRefused(edited(dae, "<v>0 0 0 1 ", "<v>0 338 0 1 "),
                "weight index 338 (pair 0) past the 338 weights");
  expectRefused(edited(dae, "<v>0 0 0 1 ", "<v>0 0 0 1 0 "), "joint-weight pairs");
  expectRefused(edited(dae, "<vcount>1 1 ", "<vcount>2 1 "), "joint-weight pairs");
  expectRefused(
      edited(dae, "bone0 bone1 bone2 bone3 </Name_array>", "bone0 bone1 bone9 bone3 </Name_array>"),
      "joint 2 'bone9' is no node's id, name or sid");
  expectRefused(edited(dae, "<skin source=\"#tube\">", "<skin source=\"#tube-skin\">"),
                "the skin's source 'tube-skin' is not a <geometry>");
}

TEST(ColladaCheck, XmlIsReadSafely) {
  const std::string dae = tubeDae();
  expectRefused(edited(dae, "<asset>", "<asset>" + std::string(10, '\0')), "a NUL byte at offset");
  std::string deep;
  for (int k = 0; k < 300; ++k) deep += "<extra>";
  for (int k = 0; k < 300; ++k) deep += "</extra>";
  expectRefused(edited(dae, "<asset>", "<asset>" + deep), "elements nested deeper than 256");
  expectRefused(edited(dae, "</asset>", "</assets>"), "</assets> closes no open element");
  expectRefused(edited(dae, "<node id=\"bone1\"", "<node id=\"bone0\""),
                "id 'bone0' is also the id of the element on line");
  expectRefused(
      edited(dae, "<node id=\"bone1\"", "<instance_node url=\"#bone0\"/><node id=\"bone1\""),
      "node instancing makes a cycle through this element");
  // Twenty levels of two instances each: a million nodes built from a few lines.
  std::string library = "<library_nodes><node id=\"n0\"/>";
  for (int k = 1; k <= 20; ++k) {
    const std::string prev = "#n" + std::to_string(k - 1);
    library += "<node id=\"n" + std::to_string(k) + "\"><instance_node url=\"" + prev +
               "\"/><instance_node url=\"" + prev + "\"/></node>";
  }
  library += "</library_nodes>";
  expectRefused(edited(dae, "<library_visual_scenes>", library + "<library_visual_scenes>"),
                "node instancing builds more than 100000 nodes");
  expectRefused("<?xml version=\"1.0\"?>\n<scene/>\n",
                "the root element is <scene>, not <COLLADA>");
  expectRefused("<COLLADA><!DOCTYPE x></COLLADA>", "DOCTYPE");
  // A .zae (zip) goes to the same importer, which opens the archive and reads the .dae inside.
  const std::string zip("PK\x03\x04\x14\x00\x00\x00", 8);
  LoadedMesh loaded;
  const Result r = loadMeshFromMemory(zip.data(), zip.size(), "tube.zae", LoadOptions{}, &loaded);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error, "tube.zae: a NUL byte at offset 5 (a Collada file is text)");
  // Assimp picks its Collada importer by content for an extension no importer claims.
  const std::string bad = edited(dae, "<v>0 0 0 1 ", "<v>4 0 0 1 ");
  for (const char* name : {"tube.xml", "tube.txt"}) {
    LoadedMesh sniffed;
    const Result s = loadMeshFromMemory(bad.data(), bad.size(), name, LoadOptions{}, &sniffed);
    ASSERT_FALSE(s.ok()) << name;
    EXPECT_NE(s.error.find("joint index 4 (pair 0) past the 4 joints"), std::string::npos)
        << s.error;
  }
}

// The check reads the XML as Assimp's reader does: comments, CRLF line ends and character
// references in attributes do not change what a valid file says.
TEST(ColladaCheck, ValidFilesWrittenOtherwiseStillLoad) {
  const std::string dae = tubeDae();
  LoadedMesh plain;
  ASSERT_TRUE(loadText(dae, &plain).ok());
  std::string crlf;
  for (const char c : dae) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const std::string variants[] = {
      crlf,
      edited(edited(dae, "<p>", "<p><![CDATA["), "</p>", "]]></p>"),
      edited(dae, "<library_geometries>", "<!-- a comment --><library_geometries><?pi x?>"),
      edited(dae, "<node id=\"bone0\" sid=\"bone0\" name=\"bone0\"",
             "<node id=\"&#x62;one0\" sid=\"bone&#48;\" name=\"b&#111;ne0\""),
      // A node instanced twice under bone0 (an extra, meshless subtree).
      edited(edited(dae, "<library_visual_scenes>",
                    "<library_nodes><node id=\"prop\" name=\"prop\"><node id=\"part\"/></node>"
                    "</library_nodes><library_visual_scenes>"),
             "<node id=\"bone1\"",
             "<instance_node url=\"#prop\"/><instance_node url=\"#prop\"/><node id=\"bone1\""),
  };
  for (const std::string& text : variants) {
    LoadedMesh loaded;
    const Result r = loadText(text, &loaded);
    ASSERT_TRUE(r.ok()) << r.error;
    EXPECT_EQ(loaded.mesh.vertexCount(), plain.mesh.vertexCount());
    EXPECT_EQ(loaded.mesh.influences, plain.mesh.influences);
    EXPECT_EQ(loaded.skinning.bone_names, plain.skinning.bone_names);
    test::expectConsistent(loaded.mesh);
  }
}

}  // namespace
}  // namespace vertexpipe::io
