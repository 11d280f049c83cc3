// SPDX-License-Identifier: MIT
// Helpers of the kernel tests: the compile-time stage space as SceneDescs, a well-conditioned
// random mesh and frame, a Plan run with the ISA forced, and the comparison against the double
// reference with the tolerances of tolerances.h. Unsupported ISAs skip loudly.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/mat4x4.hpp>

#include "tolerances.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::kernel_test {

inline constexpr Isa kAllIsas[] = {Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512};
inline constexpr Precision kAllPrecisions[] = {Precision::kFast, Precision::kRefined,
                                               Precision::kExact, Precision::kDeterministic};

// The kernels' compile-time stages, as the plan maps a scene onto them.
enum class NormalKind { kNone, kTransform, kTransformNormalize };
enum class TexGenKind {
  kNone,
  kPassThrough,
  kCameraNormal,
  kCameraPosition,
  kReflectLocal,
  kReflectOrthogonal,
  kSphereLocal,
  kSphereOrthogonal,
};
bool texGenReadsNormal(TexGenKind t);
bool validStages(NormalKind n, TexGenKind t);
const char* texGenKindName(TexGenKind t);

// Run-time switches of a call, drawn from `rng_state` (a fixed-seed sequence).
struct RuntimeSwitches {
  bool index_u16 = false;
  bool implicit_last = false;
  bool right_handed = false;
  uint32_t texcoord_count = 2;
  bool divide_per_vertex = false;
  bool out_position = true;
  bool out_clip = false;
  // Normals by each bone's own 3x3 (NormalMatrixMode::kBoneMatrix): a transform stage of its
  // own (12-float records), so the combinations test enumerates it rather than sampling it.
  bool bone_matrix = false;
};
RuntimeSwitches sampleSwitches(uint64_t* rng_state);

// The SceneDesc whose plan runs exactly these stages and switches.
SceneDesc makeScene(uint32_t influences, NormalKind n, TexGenKind t, Precision p,
                    const RuntimeSwitches& s, uint32_t bone_count);

// Inputs for `count` vertices: SoA arrays with every stream filled, and a frame. The geometry
// keeps every output well conditioned (see tolerances.h).
struct TestMesh {
  std::vector<float> position[3], normal[3], texcoord[2], weight[kMaxInfluences];
  std::vector<uint8_t> index_u8[kMaxInfluences];
  std::vector<uint16_t> index_u16[kMaxInfluences];
  std::vector<float> tangent[4];  // unit, perpendicular to the normal, w = +-1
  std::vector<glm::mat4> bones;
  glm::mat4 world{1.0f}, view{1.0f}, projection{1.0f}, texture{1.0f};
  size_t count = 0;

  InputStreams streams(const SceneDesc& scene) const;
  FrameConstants frame(const SceneDesc& scene) const;  // bones only for a skinned scene
};
TestMesh makeMesh(size_t count, uint32_t bone_count, bool right_handed, uint64_t seed);

// Morph targets for `count` vertices: position, normal and tangent deltas of every target
// (dense: one per vertex; sparse: about a third of the vertices, random), and one weight per
// target (0, negative and above 1 among them). attach() points a scene's inputs and frame at
// the deltas the scene uses.
struct MorphData {
  struct Target {
    std::vector<uint32_t> index;
    std::vector<float> position[3], normal[3], tangent[3];
  };
  std::vector<Target> targets;
  std::vector<MorphTarget> streams;
  std::vector<float> weights;

  void attach(const SceneDesc& scene, InputStreams* in, FrameConstants* frame);
};
MorphData makeMorph(size_t count, uint32_t targets, MorphForm form, uint64_t seed);

// Output storage in float, every stream the scene asks for, `count` elements each.
struct Outputs {
  std::vector<float> position[3], clip[4], normal[3], texcoord[4], tangent[4], bitangent[3];
  size_t count = 0;  // the streams' size (the vectors hold at least one element)
  void allocate(const SceneDesc& scene, size_t count);
  OutputStreams streams();
};

// Builds the plan for `isa` (no environment override), sets the frame and runs it. A failure
// is a test failure.
void runPlan(const SceneDesc& scene, Isa isa, const TestMesh& mesh, Outputs* out);
// Same over caller-provided streams (guard pages, misaligned bases).
void runPlanStreams(const SceneDesc& scene, Isa isa, const FrameConstants& frame,
                    const InputStreams& in, const OutputStreams& out, size_t count);

// Largest error of each output against reference::run<double> (the measure of tolerances.h).
OutputTolerance measureErrors(const SceneDesc& scene, const TestMesh& mesh, const Outputs& out);
// The same for any inputs and frame (morph targets, caller-built streams) of `count` vertices.
OutputTolerance measureErrors(const SceneDesc& scene, const InputStreams& in,
                              const FrameConstants& frame, size_t count, const Outputs& out);
// EXPECTs every error within kernelTolerance(scene.precision); `what` names the case.
void expectWithinTolerance(const SceneDesc& scene, const TestMesh& mesh, const Outputs& out,
                           const std::string& what);

// Why `isa` cannot run here ("not supported by this CPU", "not built into this library"), or
// nullptr when it can.
const char* isaUnavailableReason(Isa isa);

// A region whose usable part ends exactly at a PROT_NONE page: any access past the end faults.
class GuardedRegion {
 public:
  explicit GuardedRegion(size_t bytes) {
    const size_t page = static_cast<size_t>(sysconf(_SC_PAGESIZE));
    const size_t usable_pages = (bytes + page - 1) / page;
    size_ = (usable_pages + 1) * page;
    void* base = mmap(nullptr, size_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (base == MAP_FAILED) return;
    base_ = static_cast<unsigned char*>(base);
    if (mprotect(base_ + usable_pages * page, page, PROT_NONE) != 0) return;
    data_ = base_ + usable_pages * page - bytes;
  }
  ~GuardedRegion() {
    if (base_ != nullptr) munmap(base_, size_);
  }
  GuardedRegion(const GuardedRegion&) = delete;
  GuardedRegion& operator=(const GuardedRegion&) = delete;
  void* data() const { return data_; }

 private:
  unsigned char* base_ = nullptr;
  unsigned char* data_ = nullptr;
  size_t size_ = 0;
};

// gtest parameter: one ISA. Skips loudly (stderr too, so --gtest_brief still shows it).
class PerIsa : public ::testing::TestWithParam<Isa> {
 protected:
  Isa isa() const { return GetParam(); }
  void SetUp() override;
};
std::string isaParamName(const ::testing::TestParamInfo<Isa>& info);

}  // namespace vertexpipe::kernel_test
