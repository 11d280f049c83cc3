// SPDX-License-Identifier: MIT
// The body of every kernel_<isa>.cpp, which defines VERTEXPIPE_KERNEL_NAMESPACE (the ISA's
// namespace), VERTEXPIPE_KERNEL_LANE (its lane header), VERTEXPIPE_KERNEL_TABLE (the getter
// declared in kernel_table.h) and VERTEXPIPE_KERNEL_ISA (its vertexpipe::Isa value).
// Compiled with -DVERTEXPIPE_KERNEL_INFLUENCES=k: the kernels of k influences (ISA flags);
// without: the table (baseline flags). See kernel_slices.h.
#include "kernels/kernel_slices.h"

#ifdef VERTEXPIPE_KERNEL_INFLUENCES
#include VERTEXPIPE_KERNEL_LANE
#include "kernels/fused_body.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {
template <>
const InfluenceSlice& influenceSlice<VERTEXPIPE_KERNEL_INFLUENCES>() {
  static constexpr InfluenceSlice kSlice = makeSlice<VERTEXPIPE_KERNEL_INFLUENCES>();
  return kSlice;
}
}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE

#else
namespace vertexpipe::kernels {
namespace VERTEXPIPE_KERNEL_NAMESPACE {
namespace {
KernelTable assembleTable() {
  KernelTable table{static_cast<Isa>(VERTEXPIPE_KERNEL_ISA), {}};
  const InfluenceSlice* slices[kMaxInfluences + 1] = {&influenceSlice<0>(), &influenceSlice<1>(),
                                                      &influenceSlice<2>(), &influenceSlice<3>(),
                                                      &influenceSlice<4>()};
  for (int k = 0; k <= kMaxInfluences; ++k) {
    for (int n = 0; n < kNormalStages; ++n) {
      for (int t = 0; t < kTexGenStages; ++t) {
        for (int p = 0; p < kPrecisions; ++p) table.fn[k][n][t][p] = slices[k]->fn[n][t][p];
      }
    }
  }
  return table;
}
}  // namespace
}  // namespace VERTEXPIPE_KERNEL_NAMESPACE

const KernelTable& VERTEXPIPE_KERNEL_TABLE() {
  static const KernelTable table = VERTEXPIPE_KERNEL_NAMESPACE::assembleTable();
  return table;
}
}  // namespace vertexpipe::kernels
#endif
