// SPDX-License-Identifier: MIT
// How one ISA's KernelTable is put together. The fused body of each influence count is built in
// its own object (the same kernel_<isa>.cpp compiled with -DVERTEXPIPE_KERNEL_INFLUENCES=k and
// the ISA's flags), which keeps every compile short; each exports its slice of the table. The
// table object (kernel_<isa>.cpp without that define) is built with baseline flags and only
// copies the slices' function pointers, so looking up the table of an ISA the CPU lacks never
// executes one of its instructions.
#pragma once

#include "kernels/kernel_table.h"

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

struct InfluenceSlice {
  KernelFn fn[kNormalStages][kTexGenStages][kPrecisions];
};

template <int kInfluences>
const InfluenceSlice& influenceSlice();
template <>
const InfluenceSlice& influenceSlice<0>();
template <>
const InfluenceSlice& influenceSlice<1>();
template <>
const InfluenceSlice& influenceSlice<2>();
template <>
const InfluenceSlice& influenceSlice<3>();
template <>
const InfluenceSlice& influenceSlice<4>();

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
