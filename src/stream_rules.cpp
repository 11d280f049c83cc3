// SPDX-License-Identifier: MIT
// Which streams a scene reads and writes: the one rule behind Plan::bind(), MeshBuffers, and
// every tool, test and benchmark that sets up streams (requiredStreams() in vertexpipe.h).
#include "pipeline.h"
#include "scene_validation.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {

StreamSet requiredStreams(const SceneDesc& scene) {
  StreamSet need;
  if (!detail::validateScene(scene)) return need;
  StreamSet::Inputs& in = need.in;
  const bool normals = detail::stageKey(scene).normal_source != kernels::NormalSource::kNone;
  const bool u16 = scene.index_type == IndexType::kU16;
  const uint32_t weights = detail::storedWeights(scene);
  for (int c = 0; c < 3; ++c) in.position[c] = true;
  for (int c = 0; c < 3; ++c) in.normal[c] = normals;
  for (int c = 0; c < 2; ++c) in.texcoord[c] = scene.texgen == TexGen::kPassThrough;
  for (uint32_t j = 0; j < kMaxInfluences; ++j) {
    in.bone_index_u8[j] = !u16 && j < scene.influences;
    in.bone_index_u16[j] = u16 && j < scene.influences;
    in.weight[j] = j < weights;
  }
  const MorphDesc& morph = scene.morph;
  in.morph_index = morph.targets > 0 && morph.form == MorphForm::kSparse;
  for (int c = 0; c < 3; ++c) {
    in.morph_position[c] = morph.targets > 0 && morph.positions;
    in.morph_normal[c] = morph.targets > 0 && morph.normals;
    in.morph_tangent[c] = morph.targets > 0 && morph.tangents;
  }
  const bool tangents = (scene.outputs & (kOutputTangent | kOutputBitangent)) != 0;
  for (int c = 0; c < 4; ++c) in.tangent[c] = tangents;

  StreamSet::Outputs& out = need.out;
  const uint32_t o = scene.outputs;
  for (int c = 0; c < 3; ++c) out.position[c] = (o & kOutputPosition) != 0;
  for (int c = 0; c < 4; ++c) out.clip[c] = (o & kOutputClip) != 0;
  for (int c = 0; c < 3; ++c) out.normal[c] = (o & kOutputNormal) != 0;
  for (uint32_t c = 0; c < 4; ++c) {
    out.texcoord[c] = (o & kOutputTexcoord) != 0 && c < scene.texcoord_count;
  }
  for (int c = 0; c < 4; ++c) out.tangent[c] = (o & kOutputTangent) != 0;
  for (int c = 0; c < 3; ++c) out.bitangent[c] = (o & kOutputBitangent) != 0;
  return need;
}

size_t streamNames(const StreamSet& streams, const char** names, size_t capacity) {
  size_t count = 0;
  auto visit = [&](const bool* flags, const char* const* labels, int n) {
    for (int c = 0; c < n; ++c) {
      if (!flags[c]) continue;
      if (count < capacity && names != nullptr) names[count] = labels[c];
      ++count;
    }
  };
  static const char* const kInPosition[] = {"in.position[0]", "in.position[1]", "in.position[2]"};
  static const char* const kInNormal[] = {"in.normal[0]", "in.normal[1]", "in.normal[2]"};
  static const char* const kInTexcoord[] = {"in.texcoord[0]", "in.texcoord[1]"};
  static_assert(kMaxInfluences == 8, "a name for every influence's streams");
  static const char* const kInIndexU8[] = {
      "in.bone_index_u8[0]", "in.bone_index_u8[1]", "in.bone_index_u8[2]", "in.bone_index_u8[3]",
      "in.bone_index_u8[4]", "in.bone_index_u8[5]", "in.bone_index_u8[6]", "in.bone_index_u8[7]"};
  static const char* const kInIndexU16[] = {"in.bone_index_u16[0]", "in.bone_index_u16[1]",
                                            "in.bone_index_u16[2]", "in.bone_index_u16[3]",
                                            "in.bone_index_u16[4]", "in.bone_index_u16[5]",
                                            "in.bone_index_u16[6]", "in.bone_index_u16[7]"};
  static const char* const kInWeight[] = {"in.weight[0]", "in.weight[1]", "in.weight[2]",
                                          "in.weight[3]", "in.weight[4]", "in.weight[5]",
                                          "in.weight[6]", "in.weight[7]"};
  static const char* const kMorphIndex[] = {"in.morph_targets[k].index"};
  static const char* const kMorphPosition[] = {"in.morph_targets[k].position[0]",
                                               "in.morph_targets[k].position[1]",
                                               "in.morph_targets[k].position[2]"};
  static const char* const kMorphNormal[] = {"in.morph_targets[k].normal[0]",
                                             "in.morph_targets[k].normal[1]",
                                             "in.morph_targets[k].normal[2]"};
  static const char* const kMorphTangent[] = {"in.morph_targets[k].tangent[0]",
                                              "in.morph_targets[k].tangent[1]",
                                              "in.morph_targets[k].tangent[2]"};
  static const char* const kInTangent[] = {"in.tangent[0]", "in.tangent[1]", "in.tangent[2]",
                                           "in.tangent[3]"};
  static const char* const kOutPosition[] = {"out.position[0]", "out.position[1]",
                                             "out.position[2]"};
  static const char* const kOutClip[] = {"out.clip[0]", "out.clip[1]", "out.clip[2]",
                                         "out.clip[3]"};
  static const char* const kOutNormal[] = {"out.normal[0]", "out.normal[1]", "out.normal[2]"};
  static const char* const kOutTexcoord[] = {"out.texcoord[0]", "out.texcoord[1]",
                                             "out.texcoord[2]", "out.texcoord[3]"};
  static const char* const kOutTangent[] = {"out.tangent[0]", "out.tangent[1]", "out.tangent[2]",
                                            "out.tangent[3]"};
  static const char* const kOutBitangent[] = {"out.bitangent[0]", "out.bitangent[1]",
                                              "out.bitangent[2]"};
  visit(streams.in.position, kInPosition, 3);
  visit(streams.in.normal, kInNormal, 3);
  visit(streams.in.texcoord, kInTexcoord, 2);
  visit(streams.in.bone_index_u8, kInIndexU8, kMaxInfluences);
  visit(streams.in.bone_index_u16, kInIndexU16, kMaxInfluences);
  visit(streams.in.weight, kInWeight, kMaxInfluences);
  visit(&streams.in.morph_index, kMorphIndex, 1);
  visit(streams.in.morph_position, kMorphPosition, 3);
  visit(streams.in.morph_normal, kMorphNormal, 3);
  visit(streams.in.morph_tangent, kMorphTangent, 3);
  visit(streams.in.tangent, kInTangent, 4);
  visit(streams.out.position, kOutPosition, 3);
  visit(streams.out.clip, kOutClip, 4);
  visit(streams.out.normal, kOutNormal, 3);
  visit(streams.out.texcoord, kOutTexcoord, 4);
  visit(streams.out.tangent, kOutTangent, 4);
  visit(streams.out.bitangent, kOutBitangent, 3);
  return count;
}

}  // namespace vertexpipe
