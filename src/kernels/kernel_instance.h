// SPDX-License-Identifier: MIT
// The body of every kernel_<isa>.cpp, which defines VERTEXPIPE_KERNEL_NAMESPACE (the ISA's
// namespace), VERTEXPIPE_KERNEL_LANE (its lane header), VERTEXPIPE_KERNEL_TABLE (the getter
// declared in stage_table.h) and VERTEXPIPE_KERNEL_ISA (its vertexpipe::Isa value).
// Compiled with -DVERTEXPIPE_KERNEL_PART=p: the stages of part p (ISA flags); without: the
// table (baseline flags). See kernel_slices.h.
#include "kernels/kernel_slices.h"

#ifdef VERTEXPIPE_KERNEL_PART
#include VERTEXPIPE_KERNEL_LANE
#include "kernels/stage_shading.h"
#include "kernels/stage_transform.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

// A lane type without FMA builds one variant where others build a fused and an unfused one, and
// its exact mode is its deterministic mode.
constexpr bool fused(int fma) { return fma != 0 && Lane::kHasFma; }
constexpr PrecisionStage distinctPrecision(int p) {
  const auto precision = static_cast<PrecisionStage>(p);
  return !Lane::kHasFma && precision == PrecisionStage::kExact ? PrecisionStage::kDeterministic
                                                               : precision;
}

static_assert(kShadingPart == 5, "the part numbers below and in CMakeLists.txt");
#if VERTEXPIPE_KERNEL_PART < 5  // the transform of VERTEXPIPE_KERNEL_PART influences
template <int kInfluences, int kSource, int kFma>
constexpr StageFn transformVariant() {
  constexpr auto source = static_cast<NormalSource>(kSource);
  return &TransformStage<Lane, kInfluences, source, fused(kFma)>::run;
}

template <>
const TransformSlice& transformSlice<VERTEXPIPE_KERNEL_PART>() {
  constexpr int k = VERTEXPIPE_KERNEL_PART;
  static constexpr TransformSlice kSlice = {{
      {transformVariant<k, 0, 0>(), transformVariant<k, 0, 1>()},
      {transformVariant<k, 1, 0>(), transformVariant<k, 1, 1>()},
      {transformVariant<k, 2, 0>(), transformVariant<k, 2, 1>()},
  }};
  return kSlice;
}
#else  // the shading stages
template <int kMode, int... kP>
constexpr void fillReflection(ShadingSlice& slice, std::integer_sequence<int, kP...>) {
  ((slice.reflection[kMode][kP] =
        &ReflectionStageKernel<Lane, static_cast<ReflectionStage>(kMode),
                               distinctPrecision(kP)>::run),
   ...);
}
template <int... kP>
constexpr void fillNormalize(ShadingSlice& slice, std::integer_sequence<int, kP...>) {
  ((slice.normalize[kP] = &NormalizeStage<Lane, distinctPrecision(kP)>::run), ...);
}
template <int kInput>
constexpr void fillTextureMatrix(ShadingSlice& slice) {
  constexpr auto input = static_cast<TextureInput>(kInput);
  slice.texture_matrix[kInput][0] = &TextureMatrixStage<Lane, input, fused(0)>::run;
  slice.texture_matrix[kInput][1] = &TextureMatrixStage<Lane, input, fused(1)>::run;
}
constexpr ShadingSlice makeShadingSlice() {
  ShadingSlice slice{};
  slice.width = Lane::kWidth;
  const auto precisions = std::make_integer_sequence<int, kPrecisions>{};
  fillNormalize(slice, precisions);
  fillReflection<0>(slice, precisions);
  fillReflection<1>(slice, precisions);
  fillReflection<2>(slice, precisions);
  fillReflection<3>(slice, precisions);
  fillTextureMatrix<0>(slice);
  fillTextureMatrix<1>(slice);
  fillTextureMatrix<2>(slice);
  slice.clip[0] = &ClipStage<Lane, fused(0)>::run;
  slice.clip[1] = &ClipStage<Lane, fused(1)>::run;
  return slice;
}

const ShadingSlice& shadingSlice() {
  static constexpr ShadingSlice kSlice = makeShadingSlice();
  return kSlice;
}
#endif

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE

#else
namespace vertexpipe::kernels {
namespace VERTEXPIPE_KERNEL_NAMESPACE {
namespace {
StageTable assembleTable() {
  StageTable table{};
  table.isa = static_cast<Isa>(VERTEXPIPE_KERNEL_ISA);
  const TransformSlice* transforms[kMaxInfluences + 1] = {
      &transformSlice<0>(), &transformSlice<1>(), &transformSlice<2>(), &transformSlice<3>(),
      &transformSlice<4>()};
  for (int k = 0; k <= kMaxInfluences; ++k) {
    for (int s = 0; s < kNormalSources; ++s) {
      for (int fma = 0; fma < 2; ++fma) table.transform[k][s][fma] = transforms[k]->fn[s][fma];
    }
  }
  const ShadingSlice& shading = shadingSlice();
  table.width = shading.width;
  for (int p = 0; p < kPrecisions; ++p) {
    table.normalize[p] = shading.normalize[p];
    for (int m = 0; m < kReflectionStages; ++m) table.reflection[m][p] = shading.reflection[m][p];
  }
  for (int i = 0; i < kTextureInputs; ++i) {
    for (int fma = 0; fma < 2; ++fma) table.texture_matrix[i][fma] = shading.texture_matrix[i][fma];
  }
  for (int fma = 0; fma < 2; ++fma) table.clip[fma] = shading.clip[fma];
  return table;
}
}  // namespace
}  // namespace VERTEXPIPE_KERNEL_NAMESPACE

const StageTable& VERTEXPIPE_KERNEL_TABLE() {
  static const StageTable table = VERTEXPIPE_KERNEL_NAMESPACE::assembleTable();
  return table;
}
}  // namespace vertexpipe::kernels
#endif
