// SPDX-License-Identifier: MIT
// The stage choice and the block loop. Built with baseline flags: it only moves pointers and
// copies tails; every stage it calls was compiled for the ISA the plan chose.
#include "pipeline.h"

#include <algorithm>
#include <cstring>

namespace vertexpipe::detail {

using kernels::NormalSource;
using kernels::PrecisionStage;
using kernels::TexGenStage;

StageKey stageKey(const SceneDesc& scene) {
  StageKey key;
  key.influences = scene.influences;
  const bool reflects = scene.texgen == TexGen::kReflection || scene.texgen == TexGen::kSphereMap;
  const bool local = scene.viewer == Viewer::kLocal;
  const bool normals = (scene.outputs & kOutputNormal) != 0 || reflects ||
                       scene.texgen == TexGen::kCameraSpaceNormal;
  if (normals) {
    key.normal_source = scene.normal_matrix == NormalMatrixMode::kBoneMatrix
                            ? NormalSource::kBoneMatrix
                            : NormalSource::kNormalMatrix;
    key.normalize = scene.normalize;
  }
  key.clip = (scene.outputs & kOutputClip) != 0;
  key.position_needed = (scene.outputs & kOutputPosition) != 0 || key.clip ||
                        scene.texgen == TexGen::kCameraSpacePosition || (reflects && local);
  switch (scene.texgen) {
    case TexGen::kNone:
      key.texgen = TexGenStage::kNone;
      break;
    case TexGen::kPassThrough:
      key.texgen = TexGenStage::kPassThrough;
      break;
    case TexGen::kCameraSpaceNormal:
      key.texgen = TexGenStage::kCameraNormal;
      break;
    case TexGen::kCameraSpacePosition:
      key.texgen = TexGenStage::kCameraPosition;
      break;
    case TexGen::kReflection:
      key.texgen = local ? TexGenStage::kReflectLocal : TexGenStage::kReflectOrthogonal;
      break;
    case TexGen::kSphereMap:
      key.texgen = local ? TexGenStage::kSphereLocal : TexGenStage::kSphereOrthogonal;
      break;
  }
  key.shading = key.normalize || key.clip || key.texgen != TexGenStage::kNone;
  const bool root = kernels::shadingTakesRoot(key.texgen, key.normalize);
  const auto requested = static_cast<PrecisionStage>(scene.precision);
  key.precision =
      root || requested == PrecisionStage::kDeterministic ? requested : PrecisionStage::kExact;
  key.fma = key.precision != PrecisionStage::kDeterministic;
  return key;
}

Pipeline makePipeline(const kernels::StageTable& table, const StageKey& key,
                      const SceneDesc& scene) {
  Pipeline p;
  p.width = table.width;
  p.key = key;
  const int fma = key.fma ? 1 : 0;
  const int precision = static_cast<int>(key.precision);
  // A scene that reads neither P_c nor N_c (a pass-through texture coordinate alone) needs no
  // transform.
  if (key.position_needed || key.normal_source != NormalSource::kNone) {
    p.transform = table.transform[key.influences][static_cast<int>(key.normal_source)][fma];
  }
  if (key.shading) {
    p.shading = table.shading[static_cast<int>(key.texgen)][key.normalize ? 1 : 0][precision];
  }
  p.texcoord_count = scene.texcoord_count;
  if (scene.influences > 0) {
    if (scene.index_type == IndexType::kU16) p.flags |= kernels::kFlagIndexU16;
    if (scene.weight_mode == WeightMode::kImplicitLast) p.flags |= kernels::kFlagImplicitLast;
  }
  if (scene.handedness == Handedness::kRight) p.flags |= kernels::kFlagRightHanded;
  if (scene.projected && scene.divide_per_vertex) p.flags |= kernels::kFlagDividePerVertex;
  if ((scene.outputs & kOutputNormal) != 0) p.flags |= kernels::kFlagWriteNormal;
  return p;
}

namespace {

// Intermediate arrays of one block, for the results no output stream holds.
struct BlockScratch {
  alignas(64) float camera_position[3][kBlockVertices];
  alignas(64) float camera_normal[3][kBlockVertices];
};

template <class T, size_t N>
void offsetInto(const Stream<T> (&from)[N], size_t first, T* (&to)[N]) {
  for (size_t c = 0; c < N; ++c) to[c] = from[c].data == nullptr ? nullptr : from[c].data + first;
}

// The block [first, first + count): inputs and outputs offset into the caller's streams,
// P_c and N_c written straight into the output streams when the scene outputs them (the shading
// stage reads them back from there, still in L1), else into the scratch.
kernels::BlockArgs blockArgs(const Pipeline& p, const InputStreams& in, const OutputStreams& out,
                             BlockScratch& scratch, size_t first, size_t count) {
  kernels::BlockArgs b;
  offsetInto(in.position, first, b.position);
  offsetInto(in.normal, first, b.normal);
  offsetInto(in.texcoord, first, b.texcoord);
  offsetInto(in.bone_index_u8, first, b.index_u8);
  offsetInto(in.bone_index_u16, first, b.index_u16);
  offsetInto(in.weight, first, b.weight);
  offsetInto(out.clip, first, b.out_clip);
  offsetInto(out.texcoord, first, b.out_texcoord);
  float* out_position[3];
  float* out_normal[3];
  offsetInto(out.position, first, out_position);
  offsetInto(out.normal, first, out_normal);
  for (int c = 0; c < 3; ++c) {
    if (p.key.position_needed) {
      b.camera_position[c] =
          out_position[c] != nullptr ? out_position[c] : scratch.camera_position[c];
    }
    if (p.key.normal_source != NormalSource::kNone) {
      b.camera_normal[c] = out_normal[c] != nullptr ? out_normal[c] : scratch.camera_normal[c];
    }
  }
  b.count = count;
  b.texcoord_count = p.texcoord_count;
  b.flags = p.flags;
  return b;
}

void runStages(const Pipeline& p, const kernels::FrameData& frame, const kernels::BlockArgs& b) {
  if (p.transform != nullptr) p.transform(frame, b);
  if (p.shading != nullptr) p.shading(frame, b);
}

inline constexpr size_t kMaxWidth = 16;

// The last count % width vertices: their inputs are copied into a zeroed lane group, the
// stages run on it as on any block, and only the valid results are copied out. Padding lanes
// read index 0 and weight 0 (finite values) and their results are dropped.
void runTail(const Pipeline& p, const kernels::FrameData& frame, const InputStreams& in,
             const OutputStreams& out, size_t first, size_t valid, BlockScratch& scratch) {
  struct TailScratch {
    float position[3][kMaxWidth], normal[3][kMaxWidth], texcoord[2][kMaxWidth];
    float weight[kernels::kMaxInfluences][kMaxWidth];
    uint8_t index_u8[kernels::kMaxInfluences][kMaxWidth];
    uint16_t index_u16[kernels::kMaxInfluences][kMaxWidth];
    float out_position[3][kMaxWidth], out_clip[4][kMaxWidth], out_normal[3][kMaxWidth];
    float out_texcoord[4][kMaxWidth];
  } tail{};
  InputStreams padded_in;
  OutputStreams padded_out;
  auto copyIn = [&](const auto* from, auto* to, auto(*buffer)[kMaxWidth], int n) {
    for (int c = 0; c < n; ++c) {
      if (from[c].data == nullptr) continue;
      std::memcpy(buffer[c], from[c].data + first, valid * sizeof(buffer[c][0]));
      to[c] = {buffer[c], kMaxWidth};
    }
  };
  copyIn(in.position, padded_in.position, tail.position, 3);
  copyIn(in.normal, padded_in.normal, tail.normal, 3);
  copyIn(in.texcoord, padded_in.texcoord, tail.texcoord, 2);
  copyIn(in.weight, padded_in.weight, tail.weight, kernels::kMaxInfluences);
  copyIn(in.bone_index_u8, padded_in.bone_index_u8, tail.index_u8, kernels::kMaxInfluences);
  copyIn(in.bone_index_u16, padded_in.bone_index_u16, tail.index_u16, kernels::kMaxInfluences);
  auto redirect = [&](const Stream<float>* to, Stream<float>* padded, float(*buffer)[kMaxWidth],
                      int n) {
    for (int c = 0; c < n; ++c) {
      if (to[c].data != nullptr) padded[c] = {buffer[c], kMaxWidth};
    }
  };
  redirect(out.position, padded_out.position, tail.out_position, 3);
  redirect(out.clip, padded_out.clip, tail.out_clip, 4);
  redirect(out.normal, padded_out.normal, tail.out_normal, 3);
  redirect(out.texcoord, padded_out.texcoord, tail.out_texcoord, 4);
  runStages(p, frame,
            blockArgs(p, padded_in, padded_out, scratch, 0, static_cast<size_t>(p.width)));
  auto copyOut = [&](const Stream<float>* to, const float(*buffer)[kMaxWidth], int n) {
    for (int c = 0; c < n; ++c) {
      if (to[c].data != nullptr) std::memcpy(to[c].data + first, buffer[c], valid * sizeof(float));
    }
  };
  copyOut(out.position, tail.out_position, 3);
  copyOut(out.clip, tail.out_clip, 4);
  copyOut(out.normal, tail.out_normal, 3);
  copyOut(out.texcoord, tail.out_texcoord, 4);
}

}  // namespace

void runPipeline(const Pipeline& p, const kernels::FrameData& frame, const InputStreams& in,
                 const OutputStreams& out, size_t first, size_t count) {
  static_assert(kBlockVertices % kMaxWidth == 0, "blocks hold whole lane groups of every ISA");
  BlockScratch scratch;
  const size_t width = static_cast<size_t>(p.width);
  const size_t full = count - count % width;
  // A transform alone writes only output streams: it needs no blocks, and their setup would be
  // a fifth of the fastest paths' time.
  const size_t block = p.shading != nullptr ? kBlockVertices : full;
  for (size_t done = 0; done < full; done += block) {
    const size_t n = std::min(block, full - done);
    runStages(p, frame, blockArgs(p, in, out, scratch, first + done, n));
  }
  if (full < count) runTail(p, frame, in, out, first + full, count - full, scratch);
}

}  // namespace vertexpipe::detail
