// SPDX-License-Identifier: MIT
//
// vertexpipe: fused SIMD vertex processing on structure-of-arrays buffers.
//
// One pass over a mesh does, for each vertex and only as far as the scene asks:
//   1. linear-blend skinning with 0..4 bone influences (Direct3D vertex blending semantics),
//   2. the normal transform (inverse transpose) and optional normalization,
//   3. a generated texture coordinate (camera-space normal, camera-space position, reflection
//      vector with a local or an orthogonal viewer, exact sphere map, or pass-through),
//   4. the 4x4 texture matrix on that coordinate, and the camera- and clip-space position.
// docs/semantics.md fixes every formula, sign and edge case; this header is the contract.
//
// Usage: build a Plan once when a mesh is loaded (it validates the scene and picks the ISA and
// the specialised kernel), give it the frame's matrices once per frame (setFrame), then run it
// over the vertex buffers, whole or in ranges from several threads:
//
//   vertexpipe::SceneDesc scene;                 // what this mesh needs
//   scene.influences = 4;
//   scene.texgen = vertexpipe::TexGen::kSphereMap;
//   vertexpipe::Plan plan;
//   if (vertexpipe::Status s = vertexpipe::Plan::create(scene, {}, &plan); !s) { log(s.message); }
//   ...per frame...
//   plan.setFrame(frame);                        // O(bones)
//   plan.run(streams, vertex_count);             // or bind() once, then run(binding, first, n)
//
// Matrices. Every matrix is a glm::mat4: column vectors, M * v, column-major storage. The 16
// floats of a Direct3D D3DMATRIX (row vectors, v * M, row-major storage) are the same 16 floats
// in the same order, so a D3D matrix can be passed unchanged (memcpy it into a glm::mat4): the
// two transpositions cancel. A D3D world-view product World * View is GLM's view * world.
// Bone, world and view matrices must be affine (last row 0 0 0 1); their last row is ignored.
//
// Errors. Every call that can fail returns a Status. Nothing in the library throws on the
// per-frame path, prints, or aborts; a failed call leaves the output buffers untouched.
//
// Threads. A Plan is immutable while run() executes: run() may be called concurrently on
// disjoint vertex ranges. setFrame() must not run concurrently with run() on the same plan.
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/mat4x4.hpp>

#include "vertexpipe/export.h"

#define VERTEXPIPE_VERSION_MAJOR 0
#define VERTEXPIPE_VERSION_MINOR 1
#define VERTEXPIPE_VERSION_PATCH 0

namespace vertexpipe {

// ---------------------------------------------------------------------------------------------
// Status: what went wrong, and where.

enum class ErrorCode : uint8_t {
  kOk = 0,
  kNullStream,         // a stream the scene needs has a null pointer
  kShortStream,        // a stream holds fewer elements than the vertex count
  kUnexpectedStream,   // a stream was given that the scene does not use (usually a setup bug)
  kAliasing,           // an output stream overlaps an input stream or another output
  kInvalidScene,       // a SceneDesc field is out of range or inconsistent
  kInvalidFrame,       // FrameConstants do not match the scene (palette size, null palette)
  kInvalidRange,       // first + count exceeds the bound vertex count, or overflows
  kSizeOverflow,       // a vertex count whose byte size does not fit in size_t
  kIsaUnavailable,     // the requested ISA is not supported by this CPU/OS or not built
  kPlanNotReady,       // run() before create() succeeded, or before the first setFrame()
  kOutOfMemory,        // create() could not allocate the per-frame palette storage
};

// Returned by value; converts to true on success. `field` names the offending field in C++
// syntax ("in.normal[2]", "scene.influences"); `message` says what is wrong. Both point
// to static strings: a Status never owns memory. `value` carries the number involved where
// one helps (the short stream's size, the bad bone count), otherwise 0.
struct Status {
  ErrorCode code = ErrorCode::kOk;
  const char* field = "";
  const char* message = "ok";
  uint64_t value = 0;

  constexpr bool ok() const { return code == ErrorCode::kOk; }
  constexpr explicit operator bool() const { return ok(); }
};

VERTEXPIPE_API const char* errorCodeName(ErrorCode code);

// ---------------------------------------------------------------------------------------------
// Streams: structure of arrays, one contiguous float array per component.
//
// A stream is a pointer and the number of elements it holds; the library never touches an
// element at or past `size`, and only elements [first, first + count) of a run. Streams need
// no alignment; 64-byte aligned streams avoid split cache lines and are slightly faster.
// Where the streams start within their pages matters more on large meshes: MeshBuffers
// (vertexpipe/mesh_buffers.h) allocates a scene's streams staggered in one block, and its
// header says how to place streams you allocate yourself.

template <class T>
struct Stream {
  T* data = nullptr;
  size_t size = 0;  // elements, not bytes
};

// Inputs. Which ones must be present depends on the scene (see SceneDesc); a stream the
// scene does not use must be left empty (null, 0), so a missing setup step shows as an error.
struct InputStreams {
  Stream<const float> position[3];       // object space x, y, z. Always required.
  Stream<const float> normal[3];         // object space; required when the scene needs normals
  Stream<const float> texcoord[2];       // u, v; required for TexGen::kPassThrough only
  // Bone indices of influence j, for j < SceneDesc::influences; one of the two widths, as
  // SceneDesc::index_type says. An index >= the palette size is clamped to the last bone.
  Stream<const uint8_t> bone_index_u8[4];
  Stream<const uint16_t> bone_index_u16[4];
  // Weights of influence j: j < influences (explicit) or j < influences - 1 (implicit last).
  Stream<const float> weight[4];
};

// Outputs. Every output the scene asks for must be present, and nothing else. Outputs must
// not overlap each other or any input: the kernel reads all of a block's inputs before it
// writes, but the guarantee is not worth the subtle bugs, so overlap is rejected by bind().
struct OutputStreams {
  Stream<float> position[3];  // camera-space position P_c (Output::kPosition)
  Stream<float> clip[4];      // clip-space position Proj * [P_c, 1] (Output::kClip)
  Stream<float> normal[3];    // camera-space normal N_c, normalized if asked (Output::kNormal)
  // Texture coordinate after the texture matrix: components 0..texcoord_count-1 are written
  // (Output::kTexcoord); the rest must be empty.
  Stream<float> texcoord[4];
};

// ---------------------------------------------------------------------------------------------
// The scene: what a mesh needs. Fixed for the lifetime of a plan.

enum class WeightMode : uint8_t {
  kExplicit,      // `influences` weights stored per vertex (glTF style)
  kImplicitLast,  // influences - 1 stored; the last is 1 - sum(others) (D3DVBF_nWEIGHTS style)
};

enum class IndexType : uint8_t { kU8, kU16 };

enum class NormalMatrixMode : uint8_t {
  // Inverse transpose of each bone's (view * bone) 3x3: right under non-uniform scale. A
  // singular 3x3 uses its cofactor matrix (same direction, defined everywhere).
  kInverseTranspose,
  // The bone's own 3x3, as Wine, DXVK, Gallium Nine and ozz-animation's SkinningJob use: right
  // only for rotations with uniform scale. The faster mode: the blend reads 12 floats per
  // influence (the 3x4 matrix, one cache line) instead of 24, and the normal is transformed by
  // the blended matrix's own 3x3.
  kBoneMatrix,
};

enum class TexGen : uint8_t {
  kNone,                 // no texture coordinate output
  kPassThrough,          // (u, v, 1, 0) from InputStreams::texcoord
  kCameraSpaceNormal,    // (N_c, 1)
  kCameraSpacePosition,  // (P_c, 1)
  kReflection,           // (R, 1), R per SceneDesc::viewer
  kSphereMap,            // exact sphere map (s, t, 0, 1) of R, per SceneDesc::viewer
};

enum class Viewer : uint8_t {
  kLocal,       // R = reflect(nrm(P_c), N_c): the eye-to-vertex direction reflected
  kOrthogonal,  // R = reflect(f, N_c): one view direction f for every vertex (cheaper)
};

// View-space handedness. Left: Direct3D, camera looks down +z, forward f = (0,0,1), sphere-map
// t grows downward. Right: OpenGL/GLM, camera looks down -z, f = (0,0,-1), t grows upward.
enum class Handedness : uint8_t { kLeft, kRight };

enum class Precision : uint8_t {
  // Hardware reciprocal-square-root estimate (rsqrtps: 12 bits; AVX-512 rsqrt14: 14 bits),
  // FMA where the ISA has it. Flush-to-zero and denormals-are-zero on during the call.
  // Valid for vector lengths in [1e-18, 1e18]; zero still gives zero.
  kFast,
  // The estimate plus one Newton-Raphson step (about 22 bits). FTZ/DAZ on; same range as kFast.
  kRefined,
  // IEEE sqrt and divide with power-of-two prescaling: unit length over the whole finite float
  // range, denormals included. FMA where the ISA has it. FTZ/DAZ off during the call.
  kExact,
  // kExact without FMA and in one fixed order of operations: bit-identical output on scalar,
  // SSE4.1, AVX2 and AVX-512. FTZ/DAZ off during the call.
  kDeterministic,
};

// Which outputs a scene wants; OR them together.
enum Output : uint32_t {
  kOutputPosition = 1u << 0,  // OutputStreams::position
  kOutputClip = 1u << 1,      // OutputStreams::clip
  kOutputNormal = 1u << 2,    // OutputStreams::normal
  kOutputTexcoord = 1u << 3,  // OutputStreams::texcoord (exactly when texgen != kNone)
};

struct SceneDesc {
  // Bone influences per vertex, 0..4. 0 means one world matrix for the whole mesh.
  uint32_t influences = 0;
  WeightMode weight_mode = WeightMode::kExplicit;
  IndexType index_type = IndexType::kU8;
  // Palette size for influences > 0: 1..256 with kU8 indices, 1..65536 with kU16. setFrame()
  // must pass exactly this many bones. Ignored (must be 0) when influences == 0.
  uint32_t bone_count = 0;
  NormalMatrixMode normal_matrix = NormalMatrixMode::kInverseTranspose;
  // Normalize N_c after the transform and the blend (D3DRS_NORMALIZENORMALS, GL_NORMALIZE).
  // A zero normal stays zero. Reflection without normalization uses the raw normal.
  bool normalize = true;
  TexGen texgen = TexGen::kNone;
  Viewer viewer = Viewer::kLocal;  // used by kReflection and kSphereMap only
  Handedness handedness = Handedness::kLeft;
  // Texture-matrix output: the first `texcoord_count` components of T * t (D3DTTFF_COUNTn).
  uint32_t texcoord_count = 2;  // 2, 3 or 4
  // D3DTTFF_PROJECTED: the last written component is the divisor. By default it is emitted
  // for the rasterizer's per-pixel divide (the values are those of the unprojected output).
  bool projected = false;
  // With `projected`: divide components 0..n-2 by component n-1 per vertex, and write 1 in
  // component n-1. Not perspective correct across a triangle. IEEE division in every precision
  // mode: a zero divisor gives +-Inf or NaN, as the hardware would.
  bool divide_per_vertex = false;
  uint32_t outputs = kOutputPosition;  // a combination of Output bits, at least one
  Precision precision = Precision::kRefined;
};

// ---------------------------------------------------------------------------------------------
// Per-frame constants.

struct FrameConstants {
  // influences > 0: `bone_count` object-to-world bone matrices (the palette), read during
  // setFrame() only (the plan keeps its own prepared copy). Must equal SceneDesc::bone_count.
  const glm::mat4* bones = nullptr;
  size_t bone_count = 0;
  glm::mat4 world{1.0f};       // influences == 0: object to world
  glm::mat4 view{1.0f};        // world to camera
  glm::mat4 projection{1.0f};  // camera to clip (Output::kClip)
  glm::mat4 texture{1.0f};     // applied to the generated coordinate t (texgen != kNone)
};

// ---------------------------------------------------------------------------------------------
// ISA selection.

enum class Isa : uint8_t {
  kAuto,    // the best one this CPU and OS support (honours VERTEXPIPE_ISA, see PlanOptions)
  kScalar,  // portable C++, one lane
  kSse41,   // 4 lanes
  kAvx2,    // 8 lanes, AVX2 + FMA
  kAvx512,  // 16 lanes, AVX-512F (+ masked tails)
};

VERTEXPIPE_API const char* isaName(Isa isa);  // "scalar", "sse4.1", "avx2", "avx512"
VERTEXPIPE_API bool isaSupported(Isa isa);    // built into this library and usable on this CPU
VERTEXPIPE_API Isa bestIsa();                 // what kAuto picks, ignoring VERTEXPIPE_ISA
// Parses "scalar", "sse4.1" (or "sse41"), "avx2", "avx512", "auto". Returns false otherwise.
VERTEXPIPE_API bool parseIsa(const char* name, Isa* out);

VERTEXPIPE_API const char* precisionName(Precision p);  // "fast", "refined", ...
VERTEXPIPE_API bool parsePrecision(const char* name, Precision* out);

struct PlanOptions {
  Isa isa = Isa::kAuto;
  // With isa == kAuto, the environment variable VERTEXPIPE_ISA (same names as parseIsa), if
  // set and not empty, chooses the ISA instead; an unknown or unsupported name is an error.
  bool honour_environment = true;
};

// ---------------------------------------------------------------------------------------------
// The plan.

// Streams checked once against a plan and a vertex count (see Plan::bind). Plain data; valid
// as long as the buffers it points to are.
struct Binding {
  InputStreams in;
  OutputStreams out;
  size_t vertex_count = 0;
  uint64_t plan_id = 0;  // the plan that checked it; run() rejects another plan's binding
                         // (kPlanNotReady, field "binding.plan_id")
};

class VERTEXPIPE_API Plan {
 public:
  Plan();
  ~Plan();
  Plan(Plan&&) noexcept;
  Plan& operator=(Plan&&) noexcept;
  Plan(const Plan&) = delete;
  Plan& operator=(const Plan&) = delete;

  // Validates the scene, picks the ISA and the specialised kernel, and allocates the per-frame
  // palette storage (96 bytes per bone: the 3x4 matrix and the padded normal matrix). Not for
  // the per-frame path.
  static Status create(const SceneDesc& scene, const PlanOptions& options, Plan* out);

  // Folds the view into the palette, computes normal matrices in double precision and the
  // texture-matrix rows. O(bone_count); allocates nothing. Call once per frame before run().
  Status setFrame(const FrameConstants& frame);

  // Checks every stream the scene needs (present, long enough, nothing extra, no overlap)
  // for `vertex_count` vertices and fills `out`. O(number of streams).
  Status bind(const InputStreams& in, const OutputStreams& out, size_t vertex_count,
              Binding* binding) const;

  // Processes vertices [first, first + count) of a bound mesh. Allocates nothing, locks nothing;
  // safe concurrently on disjoint ranges. Saves the caller's MXCSR, sets the mode's FTZ/DAZ
  // (with round-to-nearest and every exception masked, so the caller's rounding mode or traps
  // never change a result) and restores it, sticky flags included, before returning.
  Status run(const Binding& binding, size_t first, size_t count) const;

  // bind() and run() over the whole mesh in one call.
  Status run(const InputStreams& in, const OutputStreams& out, size_t vertex_count) const;

  // One line: ISA, precision, and the stages the chosen kernel runs, e.g.
  // "avx512 refined: skin4(u8,explicit) normal(inverse-transpose)+normalize reflect(local)
  //  sphere-map(left) texmatrix(2) out:position". Empty before create(). Owned by the plan.
  const char* describe() const;

  bool valid() const;  // create() succeeded
  Isa isa() const;
  const SceneDesc& scene() const;

  struct Impl;

 private:
  Impl* impl_ = nullptr;
};

// ---------------------------------------------------------------------------------------------
// Threads: split a run across an engine's workers.

// Called by runParallel() for each job; the engine runs job(context, i) for i in [0, job_count)
// on its workers, in any order and on any threads, and returns when all have finished.
using JobSubmitter = void (*)(void* user, size_t job_count, void (*job)(void* context, size_t i),
                              void* context);

// Splits [0, binding.vertex_count) into up to `job_count` ranges aligned to 64 vertices and runs
// them through `submit` (or, with submit == nullptr, on std::threads created for the call, the
// calling thread taking the first range). job_count 0 counts as 1. The output is byte-for-byte
// that of one run(). Returns the error of the first failing range (in vertex order); a job the
// submitter never ran is an error too (field "submit").
// The threads created without a submitter may run on every CPU the process had at start-up,
// not only on the caller's: a caller pinned to one CPU would otherwise have every thread share
// that CPU and gain nothing. On Linux that is the affinity of the thread that loaded the
// library (the main thread before main(), unless the library was dlopen()ed): what taskset,
// numactl or a container gave the process. The calling thread keeps its own affinity. To
// choose the CPUs (or to stay within CPUs narrowed after start-up), pass a submitter that runs
// the jobs on threads of your own.
VERTEXPIPE_API Status runParallel(const Plan& plan, const Binding& binding, size_t job_count,
                                  JobSubmitter submit = nullptr, void* user = nullptr);

// ---------------------------------------------------------------------------------------------
// Load-time checking of skinning data: run once per mesh, not per frame. The kernels clamp bad
// indices and never renormalize weights; this finds the data bugs they would hide.

struct SkinningReport {
  size_t vertices = 0;
  size_t out_of_range_indices = 0;  // indices >= bone_count (the kernel clamps them)
  size_t negative_weights = 0;      // stored or implied weights below 0
  size_t non_finite_weights = 0;    // NaN or Inf weights
  size_t bad_weight_sums = 0;       // |sum - 1| > tolerance (explicit mode only)
  size_t first_bad_vertex = SIZE_MAX;  // the first vertex counted above, or SIZE_MAX
  bool clean() const {
    return out_of_range_indices == 0 && negative_weights == 0 && non_finite_weights == 0 &&
           bad_weight_sums == 0;
  }
};

// Scans `vertex_count` vertices of `in` as `scene` describes them. The streams are checked as
// bind() would check them. `sum_tolerance` bounds |sum of weights - 1| in explicit mode.
VERTEXPIPE_API Status scanSkinning(const SceneDesc& scene, const InputStreams& in,
                                   size_t vertex_count, SkinningReport* report,
                                   float sum_tolerance = 1e-3f);

}  // namespace vertexpipe
