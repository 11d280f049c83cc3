// SPDX-License-Identifier: MIT
// The body of every kernel_<isa>.cpp, which defines VERTEXPIPE_KERNEL_NAMESPACE (the ISA's
// namespace), VERTEXPIPE_KERNEL_LANE (its lane header), VERTEXPIPE_KERNEL_TABLE (the getter
// declared in stage_table.h) and VERTEXPIPE_KERNEL_ISA (its vertexpipe::Isa value).
// Compiled with -DVERTEXPIPE_KERNEL_PART=p: the stages of part p (ISA flags); without: the
// table (baseline flags). See kernel_slices.h.
#include "kernels/kernel_slices.h"

#ifdef VERTEXPIPE_KERNEL_PART
#include VERTEXPIPE_KERNEL_LANE
#include "kernels/stage_bounds.h"
#include "kernels/stage_format.h"
#include "kernels/stage_morph.h"
#include "kernels/stage_shading.h"
#include "kernels/stage_tangent.h"
#include "kernels/stage_transform.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

// A lane type without FMA builds one variant where others build a fused and an unfused one, and
// its exact mode is its deterministic mode.
constexpr bool fused(int fma) { return fma != 0 && Lane::kHasFma; }
constexpr PrecisionMode distinctPrecision(int p) {
  const auto precision = static_cast<PrecisionMode>(p);
  return !Lane::kHasFma && precision == PrecisionMode::kExact ? PrecisionMode::kDeterministic
                                                              : precision;
}

static_assert(kShadingPart == 6, "the part numbers below and in CMakeLists.txt");
#if VERTEXPIPE_KERNEL_PART < 6  // transform slot VERTEXPIPE_KERNEL_PART (transformSlot())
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
#else  // the shading stage
// The precision a shading variant is built with: without a root or a divide the mode changes
// nothing but fusing, so those variants are built exact (or deterministic) only.
constexpr PrecisionMode shadingPrecision(int texgen, int normalize, int p) {
  const auto precision = distinctPrecision(p);
  if (shadingTakesRoot(static_cast<TexGenStage>(texgen), normalize != 0) ||
      precision == PrecisionMode::kDeterministic) {
    return precision;
  }
  return distinctPrecision(static_cast<int>(PrecisionMode::kExact));
}
template <int kTexGen, int kNormalize, int... kP>
constexpr void fillShading(ShadingSlice& slice, std::integer_sequence<int, kP...>) {
  ((slice.fn[kTexGen][kNormalize][kP] =
        &ShadingStage<Lane, static_cast<TexGenStage>(kTexGen), kNormalize != 0,
                      shadingPrecision(kTexGen, kNormalize, kP)>::run),
   ...);
}
template <int... kT>
constexpr void fillTexGens(ShadingSlice& slice, std::integer_sequence<int, kT...>) {
  const auto precisions = std::make_integer_sequence<int, kPrecisions>{};
  ((fillShading<kT, 0>(slice, precisions), fillShading<kT, 1>(slice, precisions)), ...);
}
template <int... kW>
constexpr void fillFormats(ShadingSlice& slice, std::integer_sequence<int, kW...>) {
  static_assert(Lane::kSpanWords <= kMaxGroupWords, "the table holds every span");
  slice.span_words = Lane::kSpanWords;
  ((slice.unpack[kW] = &FormatStage<Lane, kW + 1>::unpack,
    slice.pack[kW] = &FormatStage<Lane, kW + 1>::pack,
    slice.span_bytes[kW] = Lane::template spanBytes<kW + 1>()),
   ...);
}
// The tangent stage's precisions, by the same rule: only its normalization takes a root.
constexpr PrecisionMode tangentPrecision(int normalize, int p) {
  const auto precision = distinctPrecision(p);
  if (tangentTakesRoot(normalize != 0) || precision == PrecisionMode::kDeterministic) {
    return precision;
  }
  return distinctPrecision(static_cast<int>(PrecisionMode::kExact));
}
template <int kOrthogonalize, int kNormalize, int... kP>
constexpr void fillTangent(ShadingSlice& slice, std::integer_sequence<int, kP...>) {
  ((slice.tangent[kOrthogonalize][kNormalize][kP] =
        &TangentStage<Lane, kOrthogonalize != 0, kNormalize != 0,
                      tangentPrecision(kNormalize, kP)>::run),
   ...);
}
constexpr ShadingSlice makeShadingSlice() {
  ShadingSlice slice{};
  slice.width = Lane::kWidth;
  fillTexGens(slice, std::make_integer_sequence<int, kTexGenStages>{});
  fillFormats(slice, std::make_integer_sequence<int, Lane::kSpanWords>{});
  slice.bounds = &BoundsStage<Lane>::run;
  slice.morph[0] = &MorphStage<Lane, fused(0)>::run;
  slice.morph[1] = &MorphStage<Lane, fused(1)>::run;
  const auto precisions = std::make_integer_sequence<int, kPrecisions>{};
  fillTangent<0, 0>(slice, precisions);
  fillTangent<0, 1>(slice, precisions);
  fillTangent<1, 0>(slice, precisions);
  fillTangent<1, 1>(slice, precisions);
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
  const TransformSlice* transforms[kTransformVariants] = {
      &transformSlice<0>(), &transformSlice<1>(), &transformSlice<2>(),
      &transformSlice<3>(), &transformSlice<4>(), &transformSlice<5>()};
  for (int k = 0; k < kTransformVariants; ++k) {
    for (int s = 0; s < kNormalSources; ++s) {
      for (int fma = 0; fma < 2; ++fma) table.transform[k][s][fma] = transforms[k]->fn[s][fma];
    }
  }
  const ShadingSlice& shading = shadingSlice();
  table.width = shading.width;
  for (int t = 0; t < kTexGenStages; ++t) {
    for (int n = 0; n < 2; ++n) {
      for (int p = 0; p < kPrecisions; ++p) table.shading[t][n][p] = shading.fn[t][n][p];
    }
  }
  table.span_words = shading.span_words;
  for (int w = 0; w < kMaxGroupWords; ++w) {
    table.unpack[w] = shading.unpack[w];
    table.pack[w] = shading.pack[w];
    table.span_bytes[w] = shading.span_bytes[w];
  }
  table.bounds = shading.bounds;
  table.morph[0] = shading.morph[0];
  table.morph[1] = shading.morph[1];
  for (int o = 0; o < 2; ++o) {
    for (int n = 0; n < 2; ++n) {
      for (int p = 0; p < kPrecisions; ++p) table.tangent[o][n][p] = shading.tangent[o][n][p];
    }
  }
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
