// SPDX-License-Identifier: MIT
// The avx512 kernels: lane_avx512.h and the stage bodies (kernel_instance.h explains the build).
#define VERTEXPIPE_KERNEL_NAMESPACE avx512
#define VERTEXPIPE_KERNEL_LANE "kernels/lane_avx512.h"
#define VERTEXPIPE_KERNEL_TABLE tableAvx512
#define VERTEXPIPE_KERNEL_ISA 4  // vertexpipe::Isa::kAvx512
#include "kernels/kernel_instance.h"
