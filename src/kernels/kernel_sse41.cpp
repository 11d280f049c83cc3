// SPDX-License-Identifier: MIT
// The sse41 kernels: lane_sse41.h and the stage bodies (kernel_instance.h explains the build).
#define VERTEXPIPE_KERNEL_NAMESPACE sse41
#define VERTEXPIPE_KERNEL_LANE "kernels/lane_sse41.h"
#define VERTEXPIPE_KERNEL_TABLE tableSse41
#define VERTEXPIPE_KERNEL_ISA 2  // vertexpipe::Isa::kSse41
#include "kernels/kernel_instance.h"
