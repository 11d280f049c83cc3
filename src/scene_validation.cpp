// SPDX-License-Identifier: MIT
// SceneDesc validation (scene_validation.h).
#include "scene_validation.h"

#include <cmath>

#include "pipeline.h"
#include "status_helpers.h"

namespace vertexpipe::detail {
namespace {

constexpr uint32_t kKnownOutputs = kOutputPosition | kOutputClip | kOutputNormal | kOutputTexcoord |
                                   kOutputTangent | kOutputBitangent;

// The morph fields, once the rest of the scene is known to be valid (stageKey() needs it).
Status validateMorph(const SceneDesc& s) {
  const MorphDesc& m = s.morph;
  if (m.targets > kMaxMorphTargets) {
    return fail(ErrorCode::kInvalidScene, "scene.morph.targets", "must be 0..kMaxMorphTargets (64)",
                m.targets);
  }
  if (static_cast<unsigned>(m.form) > static_cast<unsigned>(MorphForm::kSparse)) {
    return fail(ErrorCode::kInvalidScene, "scene.morph.form", "unknown MorphForm",
                static_cast<uint64_t>(m.form));
  }
  if (m.targets == 0) {
    // Deltas or a renormalization without targets is a half-finished setup, not a request.
    if (m.normals || m.tangents || m.renormalize || m.form != MorphForm::kDense) {
      const char* field = m.normals       ? "scene.morph.normals"
                          : m.tangents    ? "scene.morph.tangents"
                          : m.renormalize ? "scene.morph.renormalize"
                                          : "scene.morph.form";
      return fail(ErrorCode::kInvalidScene, field,
                  "set without morph targets (morph.targets is 0)");
    }
    return kOkStatus;
  }
  const StageKey key = stageKey(s);
  const bool scene_normals = key.normal_source != kernels::NormalSource::kNone;
  if (m.positions && !key.position_needed) {
    return fail(ErrorCode::kInvalidScene, "scene.morph.positions",
                "position deltas for a scene that uses no position (no position or clip output, "
                "no texgen reading it, no bounds)");
  }
  if (m.normals && !scene_normals) {
    return fail(ErrorCode::kInvalidScene, "scene.morph.normals",
                "normal deltas for a scene that computes no normal (no normal output or texgen "
                "reading it)");
  }
  if (m.tangents && !key.tangent) {
    return fail(ErrorCode::kInvalidScene, "scene.morph.tangents",
                "tangent deltas for a scene without tangents (no tangent or bitangent output)");
  }
  if (m.renormalize && !m.normals && !m.tangents) {
    return fail(ErrorCode::kInvalidScene, "scene.morph.renormalize",
                "renormalization without normal or tangent deltas (morph.normals and "
                "morph.tangents are false)");
  }
  if (!m.positions && !m.normals && !m.tangents) {
    return fail(ErrorCode::kInvalidScene, "scene.morph.positions",
                "morph targets with no position, normal or tangent deltas");
  }
  return kOkStatus;
}

}  // namespace

Status validateScene(const SceneDesc& s) {
  if (s.influences > kMaxInfluences) {
    return fail(ErrorCode::kInvalidScene, "scene.influences", "must be 0..8", s.influences);
  }
  if (static_cast<unsigned>(s.weight_mode) > static_cast<unsigned>(WeightMode::kImplicitLast)) {
    return fail(ErrorCode::kInvalidScene, "scene.weight_mode", "unknown WeightMode",
                static_cast<uint64_t>(s.weight_mode));
  }
  if (static_cast<unsigned>(s.index_type) > static_cast<unsigned>(IndexType::kU16)) {
    return fail(ErrorCode::kInvalidScene, "scene.index_type", "unknown IndexType",
                static_cast<uint64_t>(s.index_type));
  }
  if (s.influences == 0) {
    if (s.bone_count != 0) {
      return fail(ErrorCode::kInvalidScene, "scene.bone_count",
                  "must be 0 without skinning (influences == 0)", s.bone_count);
    }
  } else {
    const uint32_t max_bones = s.index_type == IndexType::kU8 ? 256u : 65536u;
    if (s.bone_count == 0 || s.bone_count > max_bones) {
      return fail(ErrorCode::kInvalidScene, "scene.bone_count",
                  s.index_type == IndexType::kU8 ? "must be 1..256 with uint8 indices"
                                                 : "must be 1..65536 with uint16 indices",
                  s.bone_count);
    }
  }
  if (static_cast<unsigned>(s.normal_matrix) >
      static_cast<unsigned>(NormalMatrixMode::kBoneMatrix)) {
    return fail(ErrorCode::kInvalidScene, "scene.normal_matrix", "unknown NormalMatrixMode",
                static_cast<uint64_t>(s.normal_matrix));
  }
  if (static_cast<unsigned>(s.texgen) > static_cast<unsigned>(TexGen::kSphereMap)) {
    return fail(ErrorCode::kInvalidScene, "scene.texgen", "unknown TexGen",
                static_cast<uint64_t>(s.texgen));
  }
  if (static_cast<unsigned>(s.viewer) > static_cast<unsigned>(Viewer::kOrthogonal)) {
    return fail(ErrorCode::kInvalidScene, "scene.viewer", "unknown Viewer",
                static_cast<uint64_t>(s.viewer));
  }
  if (static_cast<unsigned>(s.handedness) > static_cast<unsigned>(Handedness::kRight)) {
    return fail(ErrorCode::kInvalidScene, "scene.handedness", "unknown Handedness",
                static_cast<uint64_t>(s.handedness));
  }
  if (s.texcoord_count < 2 || s.texcoord_count > 4) {
    return fail(ErrorCode::kInvalidScene, "scene.texcoord_count", "must be 2, 3 or 4",
                s.texcoord_count);
  }
  if (s.projected && s.texgen == TexGen::kNone) {
    return fail(ErrorCode::kInvalidScene, "scene.projected",
                "projected texcoords need a texgen mode (texgen is kNone)");
  }
  if (s.divide_per_vertex && !s.projected) {
    return fail(ErrorCode::kInvalidScene, "scene.divide_per_vertex",
                "divide_per_vertex needs projected");
  }
  if (s.outputs == 0) {
    return fail(ErrorCode::kInvalidScene, "scene.outputs", "no output requested");
  }
  if ((s.outputs & ~kKnownOutputs) != 0) {
    return fail(ErrorCode::kInvalidScene, "scene.outputs", "unknown Output bits",
                s.outputs & ~kKnownOutputs);
  }
  const bool texcoord_out = (s.outputs & kOutputTexcoord) != 0;
  if (texcoord_out && s.texgen == TexGen::kNone) {
    return fail(ErrorCode::kInvalidScene, "scene.texgen",
                "kOutputTexcoord needs a texgen mode (texgen is kNone)");
  }
  // A texgen whose result is never written would be wasted work, and is usually a forgotten
  // output bit: reject it rather than guess.
  if (!texcoord_out && s.texgen != TexGen::kNone) {
    return fail(ErrorCode::kInvalidScene, "scene.outputs",
                "texgen is set but kOutputTexcoord is not requested");
  }
  if (static_cast<unsigned>(s.precision) > static_cast<unsigned>(Precision::kDeterministic)) {
    return fail(ErrorCode::kInvalidScene, "scene.precision", "unknown Precision",
                static_cast<uint64_t>(s.precision));
  }
  if (static_cast<unsigned>(s.bounds) > static_cast<unsigned>(BoundsSpace::kCamera)) {
    return fail(ErrorCode::kInvalidScene, "scene.bounds", "unknown BoundsSpace",
                static_cast<uint64_t>(s.bounds));
  }
  if (static_cast<unsigned>(s.tangent_sign) > static_cast<unsigned>(TangentSign::kCopy)) {
    return fail(ErrorCode::kInvalidScene, "scene.tangent_sign", "unknown TangentSign",
                static_cast<uint64_t>(s.tangent_sign));
  }
  // As with texgen: an orthogonalization whose result is never written is a forgotten output.
  if (s.orthogonalize_tangent && (s.outputs & (kOutputTangent | kOutputBitangent)) == 0) {
    return fail(ErrorCode::kInvalidScene, "scene.orthogonalize_tangent",
                "orthogonalize_tangent is set but neither kOutputTangent nor kOutputBitangent is "
                "requested");
  }
  return validateMorph(s);
}

uint32_t storedWeights(const SceneDesc& scene) {
  if (scene.influences == 0) return 0;
  return scene.weight_mode == WeightMode::kImplicitLast ? scene.influences - 1 : scene.influences;
}

}  // namespace vertexpipe::detail
