// SPDX-License-Identifier: MIT
// The avx2 kernels: lane_avx2.h and the stage bodies (kernel_instance.h explains the build).
#define VERTEXPIPE_KERNEL_NAMESPACE avx2
#define VERTEXPIPE_KERNEL_LANE "kernels/lane_avx2.h"
#define VERTEXPIPE_KERNEL_TABLE tableAvx2
#define VERTEXPIPE_KERNEL_ISA 3  // vertexpipe::Isa::kAvx2
#include "kernels/kernel_instance.h"
