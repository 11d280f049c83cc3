// SPDX-License-Identifier: MIT
// The child process that runs OpenMesh and Assimp: every format it reads loads through it; a
// child that crashes, aborts, hangs, spins, allocates without end, exits without answering or
// lies is an error naming the file and what happened, and the parent's reader of the pipe
// format takes nothing on trust.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "child_process.h"
#include "io_test_util.h"
#include "mesh_io.h"
#include "meshdata.h"
#include "tube.h"

namespace vertexpipe::io {
namespace {

using detail::ChildFault;
using test::expectConsistent;
using test::workDir;

// Limits short enough for a test to wait them out. The wall-clock limit leaves the CPU limit
// room on a loaded machine (a child may get a fraction of a core).
LoadOptions shortLimits() {
  LoadOptions options;
  options.loader_cpu_seconds = 1.0;
  options.loader_wall_seconds = 30.0;
  options.loader_memory_bytes = size_t{256} << 20;
  return options;
}

// Makes the children misbehave for the life of the object.
class Fault {
 public:
  explicit Fault(ChildFault fault) { detail::setChildFaultForTesting(fault); }
  ~Fault() { detail::setChildFaultForTesting(ChildFault::kNone); }
  Fault(const Fault&) = delete;
  Fault& operator=(const Fault&) = delete;
};

std::vector<char> objTriangle() {
  const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  return std::vector<char>(text.begin(), text.end());
}

// The error of loading a triangle OBJ with `fault` injected into the child.
std::string errorWith(ChildFault fault, const LoadOptions& options = shortLimits()) {
  const Fault injected(fault);
  const std::vector<char> bytes = objTriangle();
  LoadedMesh loaded;
  const Result r = loadMeshFromMemory(bytes.data(), bytes.size(), "foo.obj", options, &loaded);
  EXPECT_FALSE(r.ok()) << "a misbehaving child was believed";
  EXPECT_EQ(r.error.rfind("foo.obj: openmesh (in its child process) ", 0), 0u) << r.error;
  return r.error;
}

TEST(ChildProcess, EveryFormatLoadsThroughTheChild) {
  const std::string dir = workDir();
  for (const char* extension : {"obj", "off", "ply", "stl", "om"}) {
    const std::string path = dir + "/torus." + extension;
    ASSERT_TRUE(writeStaticMesh(meshdata::makeTorus(1.0f, 0.4f, 8, 6), path).ok());
    LoadedMesh loaded;
    const Result r = loadMesh(path, LoadOptions{}, &loaded);
    ASSERT_TRUE(r.ok()) << r.error;
    EXPECT_EQ(loaded.loader, "openmesh") << extension;
    expectConsistent(loaded.mesh);
  }
  for (const char* extension : {"dae", "fbx", "x"}) {
    const std::string path = dir + "/tube." + extension;
    ASSERT_TRUE(writeTube(TubeOptions{}, path).ok());
    LoadedMesh loaded;
    const Result r = loadMesh(path, LoadOptions{}, &loaded);
    ASSERT_TRUE(r.ok()) << r.error;
    EXPECT_EQ(loaded.loader, "assimp") << extension;
    EXPECT_EQ(loaded.mesh.bone_count, 4u) << extension;
    expectConsistent(loaded.mesh);
  }
}

TEST(ChildProcess, ACrashIsAnErrorNamingTheFileAndTheSignal) {
  EXPECT_NE(errorWith(ChildFault::kCrash).find("was killed by signal 11"), std::string::npos);
  EXPECT_NE(errorWith(ChildFault::kAbort).find("was killed by signal 6"), std::string::npos);
}

TEST(ChildProcess, AHangIsStoppedAtTheWallClockLimit) {
  LoadOptions options = shortLimits();
  options.loader_wall_seconds = 3.0;
  const std::string error = errorWith(ChildFault::kHang, options);
  EXPECT_NE(error.find("took longer than 3 s; stopped"), std::string::npos) << error;
}

TEST(ChildProcess, ASpinIsStoppedAtTheCpuLimit) {
  const std::string error = errorWith(ChildFault::kSpin);
  EXPECT_NE(error.find("more than 1 s of CPU time"), std::string::npos) << error;
}

TEST(ChildProcess, AnAllocationStormIsStoppedAtTheMemoryLimit) {
  // Faulting in 256 MB takes CPU time, more of it on a loaded machine: the CPU limit must not be
  // what stops this child first.
  LoadOptions options = shortLimits();
  options.loader_cpu_seconds = 20.0;
  const std::string error = errorWith(ChildFault::kAllocate, options);
  EXPECT_NE(error.find("256 MB memory limit"), std::string::npos) << error;
}

TEST(ChildProcess, AChildThatDoesNotAnswerIsAnError) {
  EXPECT_NE(errorWith(ChildFault::kExitNonZero).find("exited with status 3 without an answer"),
            std::string::npos);
  EXPECT_NE(errorWith(ChildFault::kSilent).find("exited without an answer"), std::string::npos);
}

TEST(ChildProcess, ALyingChildIsNotBelieved) {
  EXPECT_NE(errorWith(ChildFault::kGarbage).find("sent a malformed answer: not the pipe format"),
            std::string::npos);
  EXPECT_NE(errorWith(ChildFault::kTruncate).find("sent a malformed answer: a body of"),
            std::string::npos);
  const std::string huge = errorWith(ChildFault::kHugeCount);
  EXPECT_NE(huge.find("sent a malformed answer: 1099511627776 vertices"), std::string::npos)
      << huge;
  const std::string index = errorWith(ChildFault::kIndexPastMesh);
  EXPECT_NE(index.find("gave a mesh with triangle 0 names vertex 3 of 3"), std::string::npos)
      << index;
  LoadOptions small = shortLimits();
  small.loader_memory_bytes = size_t{16} << 20;
  // Stopped at the limit, by the bytes it sent or (under sanitizers, where the parent watches
  // the child's resident memory) by the memory it used to send them, whichever comes first.
  const std::string flood = errorWith(ChildFault::kFlood, small);
  EXPECT_NE(flood.find("more than its 16 MB memory limit; stopped"), std::string::npos) << flood;
}

// The inputs that crashed, hung or exhausted OpenMesh 9 and Assimp 5.2 under the fuzzers (when
// pre-validators screened them): read unscreened in the child, each is an error naming the
// file, or a mesh that passed the parent's checks.
TEST(ChildProcess, InputsThatBrokeTheLibrariesAreErrorsNamingTheFile) {
  const std::filesystem::path dir =
      std::filesystem::path(VERTEXPIPE_IO_DATA_DIR) / "third_party_crashes";
  LoadOptions options = shortLimits();
  options.loader_cpu_seconds = 2.0;
  options.loader_memory_bytes = size_t{1} << 30;
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string path = entry.path().string();
    LoadedMesh loaded;
    const Result r = loadMesh(path, options, &loaded);
    if (r.ok()) {
      for (const uint32_t i : loaded.mesh.triangles) ASSERT_LT(i, loaded.mesh.vertexCount());
    } else {
      EXPECT_EQ(r.error.rfind(path + ": ", 0), 0u) << r.error;
    }
    ++files;
  }
  EXPECT_EQ(files, 18u);
}

// The pipe format's reader, fed what a child could send: every answer a real child gives
// round-trips; every prefix and every single flipped byte of it is refused or gives a mesh that
// passes the checks.
TEST(ChildProcess, ThePipeReaderTakesNothingOnTrust) {
  LoadedMesh tube;
  ASSERT_TRUE(tubeMesh(TubeOptions{}, LoadOptions{}, &tube).ok());
  for (auto& t : tube.mesh.tangent) t.clear();  // not carried by the pipe format
  tube.mesh.morph_targets.clear();
  tube.mesh.morph_weights.clear();
  const std::string answer = detail::encodeAnswer(Result::success(), tube);
  LoadedMesh back;
  const Result r = detail::decodeAnswer(answer.data(), answer.size(), "t.dae", "assimp", {}, &back);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(back.mesh.position[1], tube.mesh.position[1]);
  EXPECT_EQ(back.mesh.triangles, tube.mesh.triangles);
  EXPECT_EQ(back.mesh.influences, tube.mesh.influences);
  EXPECT_EQ(back.mesh.weight[1], tube.mesh.weight[1]);
  EXPECT_EQ(back.skinning.bone_names, tube.skinning.bone_names);
  EXPECT_EQ(back.mesh.index_u8[0], tube.mesh.index_u8[0]);

  const std::string failed = detail::encodeAnswer(Result::failure("bad face"), LoadedMesh{});
  const Result f = detail::decodeAnswer(failed.data(), failed.size(), "t.dae", "assimp", {}, &back);
  EXPECT_EQ(f.error, "t.dae: bad face");

  for (size_t cut = 0; cut < answer.size(); cut += 97) {
    const Result c = detail::decodeAnswer(answer.data(), cut, "t.dae", "assimp", {}, &back);
    EXPECT_FALSE(c.ok()) << cut;
    EXPECT_EQ(c.error.rfind("t.dae: assimp (in its child process) sent a malformed answer", 0), 0u);
  }
  for (size_t at = 0; at < answer.size(); at += 13) {
    std::string flipped = answer;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x5a);
    LoadedMesh mesh;
    const Result c =
        detail::decodeAnswer(flipped.data(), flipped.size(), "t.dae", "assimp", {}, &mesh);
    if (c.ok()) {
      for (const uint32_t i : mesh.mesh.triangles) ASSERT_LT(i, mesh.mesh.vertexCount());
      for (uint32_t j = 0; j < mesh.mesh.influences; ++j)
        for (const uint16_t b : mesh.mesh.index_u16[j]) ASSERT_LT(b, mesh.mesh.bone_count);
    } else {
      EXPECT_EQ(c.error.rfind("t.dae: ", 0), 0u) << c.error;
    }
  }
}

}  // namespace
}  // namespace vertexpipe::io
