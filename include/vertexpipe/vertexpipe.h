// SPDX-License-Identifier: MIT
//
// vertexpipe: fused SIMD vertex processing on structure-of-arrays buffers.
//
// One pass over a mesh does, for each vertex and only as far as the scene asks:
//   0. morph targets (glTF blend shapes): position, normal and tangent deltas weighted per frame,
//   1. linear-blend skinning with 0..8 bone influences (Direct3D vertex blending semantics),
//   2. the normal transform (inverse transpose) and optional normalization,
//   3. a generated texture coordinate (camera-space normal, camera-space position, reflection
//      vector with a local or an orthogonal viewer, exact sphere map, or pass-through),
//   4. the 4x4 texture matrix on that coordinate, and the camera- and clip-space position,
//   5. optionally the axis-aligned box of the camera-space positions, for culling (Bounds).
//   6. optionally the camera-space tangent frame: tangent with its handedness, bitangent.
// docs/semantics.md fixes every formula, sign and edge case; this header is the contract.
//
// Usage: build a Plan once when a mesh is loaded (it validates the scene and picks the ISA and
// the specialised stages); it never changes afterwards. Each frame, prepare a Pose per instance
// (the instance's palette and matrices, O(bones)) and run the plan over the vertex buffers with
// it, whole or in ranges, from any number of threads:
//
//   vertexpipe::SceneDesc scene;                 // what this mesh needs
//   scene.influences = 4;
//   scene.texgen = vertexpipe::TexGen::kSphereMap;
//   vertexpipe::Plan plan;
//   if (vertexpipe::Status s = vertexpipe::Plan::create(scene, {}, &plan); !s) { log(s.message); }
//   vertexpipe::Binding mesh;                    // the streams, checked once
//   plan.bind(in, out, vertex_count, &mesh);
//   ...per frame, per instance...
//   plan.prepare(frame, &pose);                  // O(bones)
//   plan.run(pose, mesh, first, count);          // any mix of poses and disjoint output ranges
//
// One instance needs no Pose of its own: setFrame(frame) prepares the plan's built-in pose and
// run(binding, first, count) uses it (that pose must not be prepared while a run reads it).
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
// Threads. A Plan is immutable after create(); prepare() writes only the Pose it is given and
// run() only the output ranges it is given, so both may be called concurrently on one plan with
// any mix of poses and disjoint output ranges. Only the convenience pose is shared: setFrame()
// must not run concurrently with a run() that uses it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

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
  kNullStream,        // a stream the scene needs has a null pointer
  kShortStream,       // a stream holds fewer elements than the vertex count
  kUnexpectedStream,  // a stream was given that the scene does not use (usually a setup bug)
  kAliasing,          // an output stream overlaps an input stream or another output
  kInvalidScene,      // a SceneDesc field is out of range or inconsistent
  kInvalidFrame,      // FrameConstants do not match the scene (palette size, null palette)
  kInvalidRange,      // first + count exceeds the bound vertex count, or overflows
  kSizeOverflow,      // a vertex count whose byte size does not fit in size_t
  kIsaUnavailable,    // the requested ISA is not supported by this CPU/OS or not built
  kPlanNotReady,      // run() before create() succeeded, or with a pose not prepared for it
  kOutOfMemory,       // create() or prepare() could not allocate the palette storage
  kInvalidStride,     // a stream's stride is not a multiple of its element size
  kInvalidIndex,      // a sparse morph target's index is past the vertex count or out of order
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

// The most bone influences a vertex can have (SceneDesc::influences): glTF's JOINTS_0/WEIGHTS_0
// and JOINTS_1/WEIGHTS_1.
inline constexpr uint32_t kMaxInfluences = 8;

// ---------------------------------------------------------------------------------------------
// Streams: one array per component, packed (structure of arrays, the fast path) or strided.
//
// A stream is a pointer, the number of elements it holds, and the byte distance between
// consecutive elements (0: the element size, a packed array). A stride lets interleaved
// vertices go in and out directly: the streams of one vertex struct point at its members and
// share its size as their stride, in any order (position[0..2] at offsetof(V, px) + 0/4/8...).
// The stride must be a multiple of the element size. Element i occupies the bytes
// [data + i * stride, data + i * stride + sizeof(T)); the library writes only the elements of
// the range it runs, and reads only within [data, data + (size - 1) * stride + sizeof(T)): the
// bytes between elements of an input stream (the rest of an interleaved vertex) may be loaded
// and discarded, never written. Streams need no alignment; 64-byte aligned packed streams avoid
// split cache lines and are slightly faster. Where packed streams start within their pages
// matters on large meshes: MeshBuffers (vertexpipe/mesh_buffers.h) allocates a scene's streams
// staggered in one block, and its header says how to place streams you allocate yourself.

template <class T>
struct Stream {
  T* data = nullptr;
  size_t size = 0;    // elements, not bytes
  size_t stride = 0;  // bytes from one element to the next; 0 means sizeof(T)

  // Element i (i < size), for code that walks a stream element by element.
  T& operator[](size_t i) const {
    using Byte = std::conditional_t<std::is_const_v<T>, const unsigned char, unsigned char>;
    return *reinterpret_cast<T*>(reinterpret_cast<Byte*>(data) +
                                 i * (stride == 0 ? sizeof(T) : stride));
  }
};

// The most morph targets a scene may have (SceneDesc::morph.targets). A bound, so that run()
// keeps its per-target state on the stack; only the targets of non-zero weight cost anything.
inline constexpr uint32_t kMaxMorphTargets = 64;

// One morph target (a glTF mesh.primitives[].targets[] entry): the deltas it adds, weighted by
// FrameConstants::morph_weights, to the object-space position, normal and tangent before
// skinning.
// Dense (MorphForm::kDense): delta streams of vertex_count elements, element i moving vertex i;
// `index` empty. Sparse (MorphForm::kSparse): `index` lists the vertices the target moves,
// strictly increasing and below vertex_count (bind() checks every index: kInvalidIndex), and
// element e of each delta stream moves vertex index[e] (the streams hold index.size elements
// or more). Delta streams must be packed (stride 0 or 4 bytes; glTF's sparse values are).
// Which deltas are present follows SceneDesc::morph: position when `positions`, normal when
// `normals`, tangent when `tangents`; the others stay empty.
struct MorphTarget {
  Stream<const uint32_t> index;     // sparse only: the vertices this target moves
  Stream<const float> position[3];  // dP x, y, z
  Stream<const float> normal[3];    // dN x, y, z
  // dT x, y, z (glTF's TANGENT deltas are vec3: the handedness w is never morphed)
  Stream<const float> tangent[3];
};

// Inputs. Which ones must be present depends on the scene (see SceneDesc); a stream the
// scene does not use must be left empty (null, 0), so a missing setup step shows as an error.
struct InputStreams {
  Stream<const float> position[3];  // object space x, y, z. Always required.
  Stream<const float> normal[3];    // object space; required when the scene needs normals
  Stream<const float> texcoord[2];  // u, v; required for TexGen::kPassThrough only
  // Bone indices of influence j, for j < SceneDesc::influences; one of the two widths, as
  // SceneDesc::index_type says. An index >= the palette size is clamped to the last bone.
  Stream<const uint8_t> bone_index_u8[kMaxInfluences];
  Stream<const uint16_t> bone_index_u16[kMaxInfluences];
  // Weights of influence j: j < influences (explicit) or j < influences - 1 (implicit last).
  Stream<const float> weight[kMaxInfluences];
  // SceneDesc::morph.targets targets, in the order of FrameConstants::morph_weights (null and 0
  // without morph targets). Read by every run(): the array, like the streams it points to, must
  // stay valid as long as the Binding is used.
  const MorphTarget* morph_targets = nullptr;
  size_t morph_target_count = 0;
  // Object-space tangent x, y, z and its handedness w = +-1 (glTF TANGENT, MikkTSpace): required
  // when the scene outputs a tangent or a bitangent (Output::kTangent, kBitangent).
  Stream<const float> tangent[4];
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
  // Camera-space tangent T_c and its handedness w (Output::kTangent), per SceneDesc's tangent
  // options; the bitangent cross(N_c, T_c) * w (Output::kBitangent).
  Stream<float> tangent[4];
  Stream<float> bitangent[3];
  // Where the outputs go: ordinary memory, or memory written once and never read.
  enum class Memory : uint8_t {
    kCached,  // ordinary stores, block by block
    // A write-combined GPU upload buffer (or any destination the CPU will not read back): the
    // library writes each output cache line once, whole, with non-temporal stores, in strictly
    // increasing addresses, and fences before run() returns. That needs every byte of the
    // vertex stride written by some output stream (one interleaved vertex with no gaps, all
    // output streams sharing one stride) and is otherwise the kCached path; a range's first
    // and last partial cache lines are written with ordinary stores. Binding::whole_lines
    // says which path a binding takes.
    kWriteOnce,
  };
  Memory memory = Memory::kCached;
};

// Which streams a scene reads and writes, one flag per stream, laid out like InputStreams and
// OutputStreams. bind() requires exactly these: each present and long enough, every other one
// empty. Names are those bind() reports: "in.position[0]", "out.texcoord[1]".
struct StreamSet {
  struct Inputs {
    bool position[3] = {};
    bool normal[3] = {};
    bool texcoord[2] = {};
    bool bone_index_u8[kMaxInfluences] = {};
    bool bone_index_u16[kMaxInfluences] = {};
    bool weight[kMaxInfluences] = {};
    // The streams every one of the scene's morph targets needs (InputStreams::morph_targets;
    // names "in.morph_targets[k].index", ".position[c]", ".normal[c]", ".tangent[c]", k the
    // target).
    bool morph_index = false;
    bool morph_position[3] = {};
    bool morph_normal[3] = {};
    bool morph_tangent[3] = {};
    bool tangent[4] = {};
  } in;
  struct Outputs {
    bool position[3] = {};
    bool clip[4] = {};
    bool normal[3] = {};
    bool texcoord[4] = {};
    bool tangent[4] = {};
    bool bitangent[3] = {};
  } out;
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
  kOutputPosition = 1u << 0,   // OutputStreams::position
  kOutputClip = 1u << 1,       // OutputStreams::clip
  kOutputNormal = 1u << 2,     // OutputStreams::normal
  kOutputTexcoord = 1u << 3,   // OutputStreams::texcoord (exactly when texgen != kNone)
  kOutputTangent = 1u << 4,    // OutputStreams::tangent (xyz and w)
  kOutputBitangent = 1u << 5,  // OutputStreams::bitangent; needs the normal input
};

// What the tangent's handedness w becomes (docs/semantics.md, section 3a).
enum class TangentSign : uint8_t {
  // -w where the blended 3x3 (the one that transforms the tangent) has a negative determinant,
  // w elsewhere: a mirrored bone or instance keeps cross(N_c, T_c) * w the transformed
  // bitangent. The flip is a flip of the sign bit, exact for every w, NaN included.
  kFlipWhenMirrored,
  // w as stored, bit for bit, whatever the matrices (a shader that applies the instance's
  // mirroring itself, as Unity's unity_WorldTransformParams.w does).
  kCopy,
};

// Whether run() also returns the axis-aligned box of the positions it computed (struct Bounds),
// from the same pass, for culling.
enum class BoundsSpace : uint8_t {
  kNone,    // no box (the default; costs nothing)
  kCamera,  // the box of the camera-space positions P_c of the range run, whether or not P_c is
            // an output. A model-space box is not provided (docs/semantics.md says why).
};

// How a scene's morph targets store their deltas (MorphTarget).
enum class MorphForm : uint8_t {
  kDense,   // one delta per vertex per target
  kSparse,  // per target, the moved vertices' indices and their deltas (faces, correctives)
};

// Morph targets (glTF blend shapes), applied before skinning as glTF orders them:
// P' = P + sum_k w_k dP_k, N' = N + sum_k w_k dN_k and T'.xyz = T.xyz + sum_k w_k dT_k (w
// untouched), k ascending, then P', N' and T' go through the skinning (or the world matrix).
// docs/semantics.md section 2a.
struct MorphDesc {
  uint32_t targets = 0;                // 0..kMaxMorphTargets; 0: no morph stage (costs nothing)
  MorphForm form = MorphForm::kDense;  // every target of the scene the same
  bool positions = true;               // the targets carry position deltas
  // The targets carry normal deltas. Only for a scene that computes N_c (a normal output, a
  // reflection or a camera-normal texgen); without, the normal is not morphed.
  bool normals = false;
  // The targets carry tangent deltas (xyz). Only for a scene with tangents (a tangent or a
  // bitangent output).
  bool tangents = false;
  // Normalize the directions the targets morph, N' and T'.xyz, after the morph and before the
  // transform (exact normalization in every precision mode; zero stays zero). Needs normal or
  // tangent deltas. It changes the output only where that direction is not normalized
  // afterwards (SceneDesc::normalize, normalize_tangent off), or where the input is not unit:
  // the transform is linear, so a positive scale of N' or T' never turns N_c or T_c.
  bool renormalize = false;
};

struct SceneDesc {
  // Bone influences per vertex, 0..8 (kMaxInfluences). 0 means one world matrix for the whole
  // mesh.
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
  // kCamera: every run() of the plan takes a Bounds* and fills it (see Bounds).
  BoundsSpace bounds = BoundsSpace::kNone;
  MorphDesc morph;  // morph targets before skinning (none by default)
  // Tangents (Output::kTangent, kBitangent). T_c is the tangent transformed by the blended 3x3
  // itself (not its inverse transpose), then, in this order:
  // Gram-Schmidt against N_c (the normal as output, after `normalize`): T_c - (N.T / N.N) N,
  // and zero when what is left is shorter than 1e-6 |T_c| (a tangent along the normal). Needs
  // the normal input. Off by default: MikkTSpace tangents are perpendicular to the normal, and
  // the blended 3x3 and its inverse transpose keep them so (exactly for one bone).
  bool orthogonalize_tangent = false;
  // Normalize T_c, with the rules of `normalize` (a zero tangent stays zero).
  bool normalize_tangent = true;
  TangentSign tangent_sign = TangentSign::kFlipWhenMirrored;
};

// The axis-aligned box of the positions a run computed (SceneDesc::bounds), component by
// component: min[c] <= P_c[c] <= max[c] for every vertex of the range, and both are attained.
// Exactly the float minimum and maximum: no rounding, no margin. A NaN component is ignored
// (the other components of that vertex still count); +-Inf counts. A zero bound is +0, never
// -0. An empty range, or one whose every component c is NaN, gives min[c] = +Inf and
// max[c] = -Inf (empty() is then true), which contains nothing and merges as nothing.
struct Bounds {
  static constexpr float kInf = std::numeric_limits<float>::infinity();
  float min[3] = {kInf, kInf, kInf};
  float max[3] = {-kInf, -kInf, -kInf};

  // True when no vertex contributed to some axis (that axis has min > max).
  constexpr bool empty() const {
    return !(min[0] <= max[0] && min[1] <= max[1] && min[2] <= max[2]);
  }
  // Grows this box to contain `other` (the box of the union of both ranges).
  constexpr void merge(const Bounds& other) {
    for (int c = 0; c < 3; ++c) {
      if (other.min[c] < min[c]) min[c] = other.min[c];
      if (other.max[c] > max[c]) max[c] = other.max[c];
    }
  }
};

// The streams `scene` needs (all flags false if the scene is invalid: see Plan::create).
VERTEXPIPE_API StreamSet requiredStreams(const SceneDesc& scene);
// The bind() name of every flag set in `streams`, in InputStreams then OutputStreams order.
// Writes at most `capacity` names to `names` (static strings) and returns how many are set.
VERTEXPIPE_API size_t streamNames(const StreamSet& streams, const char** names, size_t capacity);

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
  // morph.targets > 0: one weight per target, in InputStreams::morph_targets order, read during
  // prepare() only. Must be finite (kInvalidFrame otherwise); any value, negative or above 1,
  // is used as given. A target of weight 0 is skipped: it costs nothing in run().
  const float* morph_weights = nullptr;
  size_t morph_weight_count = 0;  // must equal SceneDesc::morph.targets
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
  // Opt-in, for test and benchmark harnesses: with isa == kAuto, the environment variable
  // VERTEXPIPE_ISA (same names as parseIsa), if set and not empty, chooses the ISA instead; an
  // unknown or unsupported name is an error. Never applies to an explicit isa, and is off by
  // default so that a shipped program's choice cannot be changed from its environment.
  bool honour_environment = false;
};

// ---------------------------------------------------------------------------------------------
// The plan.

// One instance's per-frame state: the palette folded with the view (and its normal matrices),
// the world, projection and texture matrices, prepared by Plan::prepare() and read by run().
// Owns its 64-byte aligned storage, allocated by the first prepare() that needs it and reused
// after. A pose prepared by one plan serves every plan with the same palette layout (the same
// bone_count, normal_matrix, need for normals and morph target count), e.g. the meshes of one
// character.
class VERTEXPIPE_API Pose {
 public:
  Pose();
  ~Pose();
  Pose(Pose&&) noexcept;
  Pose& operator=(Pose&&) noexcept;
  Pose(const Pose&) = delete;
  Pose& operator=(const Pose&) = delete;

  bool ready() const;  // prepare() succeeded at least once

  struct Impl;

 private:
  friend class Plan;
  Impl* impl_ = nullptr;
};

// Streams checked once against a plan and a vertex count (see Plan::bind). Plain data; valid
// as long as the buffers it points to are.
struct Binding {
  InputStreams in;
  OutputStreams out;
  size_t vertex_count = 0;
  // out.memory is kWriteOnce and the outputs tile one interleaved vertex: run() writes whole
  // cache lines with non-temporal stores (else ordinary stores).
  bool whole_lines = false;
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
  // texture-matrix rows, and keeps the non-zero morph weights, into `pose`. O(bone_count);
  // allocates only when `pose` has no storage for this plan's palette layout yet (kOutOfMemory if
  // that fails). Writes nothing but *pose: any number of poses may be prepared concurrently. On
  // error *pose is unchanged.
  Status prepare(const FrameConstants& frame, Pose* pose) const;

  // prepare() into the plan's own pose, for the single-instance path run(binding, ...) below.
  Status setFrame(const FrameConstants& frame);

  // Checks every stream the scene needs (present, long enough, nothing extra, no overlap)
  // for `vertex_count` vertices and fills `out`. O(number of streams), plus one pass over the
  // indices of sparse morph targets (their range and order).
  Status bind(const InputStreams& in, const OutputStreams& out, size_t vertex_count,
              Binding* binding) const;

  // Processes vertices [first, first + count) of a bound mesh with a prepared pose. Allocates
  // nothing, locks nothing, writes only the outputs of that range: safe concurrently for any
  // mix of poses and disjoint output ranges. Saves the caller's MXCSR, sets the mode's FTZ/DAZ
  // (with round-to-nearest and every exception masked, so the caller's rounding mode or traps
  // never change a result) and restores it, sticky flags included, before returning. Uses up to
  // about 60 KiB of stack (the blocks the stages pass between them, kept in L1), more with morph
  // targets: fibers of a job system that call run() need stacks of 96 KiB or more.
  Status run(const Pose& pose, const Binding& binding, size_t first, size_t count) const;

  // run() of a scene with bounds (SceneDesc::bounds != kNone): also writes the box of the range's
  // positions to *bounds (an empty box for count 0). As with streams, what the scene asks for
  // must be given and nothing else: a null `bounds` for a scene with bounds (also the overload
  // above) is kNullStream, a non-null one for a scene without is kUnexpectedStream, both with
  // field "bounds". *bounds is written only on success.
  Status run(const Pose& pose, const Binding& binding, size_t first, size_t count,
             Bounds* bounds) const;

  // run() with the pose of the last setFrame().
  Status run(const Binding& binding, size_t first, size_t count) const;
  Status run(const Binding& binding, size_t first, size_t count, Bounds* bounds) const;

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
VERTEXPIPE_API Status runParallel(const Plan& plan, const Pose& pose, const Binding& binding,
                                  size_t job_count, JobSubmitter submit = nullptr,
                                  void* user = nullptr);
// runParallel() with the pose of the plan's last setFrame().
VERTEXPIPE_API Status runParallel(const Plan& plan, const Binding& binding, size_t job_count,
                                  JobSubmitter submit = nullptr, void* user = nullptr);
// runParallel() of a scene with bounds: each job computes the box of its range and the boxes
// are merged (Bounds::merge) into *bounds, which equals the box of one run() over the mesh
// bit for bit. `bounds` follows the rules of Plan::run(..., Bounds*).
VERTEXPIPE_API Status runParallel(const Plan& plan, const Pose& pose, const Binding& binding,
                                  size_t job_count, JobSubmitter submit, void* user,
                                  Bounds* bounds);
VERTEXPIPE_API Status runParallel(const Plan& plan, const Binding& binding, size_t job_count,
                                  JobSubmitter submit, void* user, Bounds* bounds);

// ---------------------------------------------------------------------------------------------
// Load-time checking of skinning data: run once per mesh, not per frame. The kernels clamp bad
// indices and never renormalize weights; this finds the data bugs they would hide.

struct SkinningReport {
  size_t vertices = 0;
  size_t out_of_range_indices = 0;     // indices >= bone_count (the kernel clamps them)
  size_t negative_weights = 0;         // stored or implied weights below 0
  size_t non_finite_weights = 0;       // NaN or Inf weights
  size_t bad_weight_sums = 0;          // |sum - 1| > tolerance (explicit mode only)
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

// ---------------------------------------------------------------------------------------------
// Meshes whose vertices have different influence counts (glTF stores JOINTS_1/WEIGHTS_1 for the
// whole mesh when a few vertices need more than four). A plan runs one count, so such a mesh is
// sorted once at load time into ranges of one count each, and each range runs with the plan of
// its count: a vertex pays for the influences it uses, and the plans share one Pose (same
// palette layout). docs/semantics.md (decision 14) says why this and not a kernel that skips zero
// weights.

// Vertices [first[k], first[k] + count[k]) of the sorted mesh run with k influences (k = 1..8;
// none with 0: a skinned vertex whose weights are all zero keeps one, and skins to zero). Every
// range starts at a multiple of kInfluenceRangeAlignment vertices, so its streams start where
// the mesh's are aligned: a range holds the vertices that use k influences and at most
// kInfluenceRangeAlignment - 1 of fewer, from the end of the count before it.
inline constexpr size_t kInfluenceRangeAlignment = 64;
struct InfluenceRanges {
  size_t first[kMaxInfluences + 1] = {};
  size_t count[kMaxInfluences + 1] = {};
};

// For a mesh of `scene.influences` explicit weights per vertex (WeightMode::kExplicit; an
// implicit last weight is never zero-trailing), the number a vertex uses is one past its last
// nonzero weight (at least 1). Writes `order` (vertex_count entries): order[i] is the vertex of
// `in` that goes to position i of the sorted mesh, vertices of fewer influences first, in their
// original order within a count; and the ranges (aligned as InfluenceRanges says). The caller
// reorders its vertex streams by `order` (and renumbers its triangles by its inverse), then runs
// range k with a plan of k influences whose streams are the first k of each. Each vertex gets the
// bits the `scene.influences` plan gives it whenever its dropped bones' records are finite (w = 0
// adds 0 * x, nothing, to every sum). The streams are checked as bind() checks them.
VERTEXPIPE_API Status sortByInfluenceCount(const SceneDesc& scene, const InputStreams& in,
                                           size_t vertex_count, uint32_t* order,
                                           InfluenceRanges* ranges);

}  // namespace vertexpipe
