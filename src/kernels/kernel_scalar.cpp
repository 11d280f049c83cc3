// SPDX-License-Identifier: MIT
// The scalar kernels: lane_scalar.h and the stage bodies (kernel_instance.h explains the build).
#define VERTEXPIPE_KERNEL_NAMESPACE scalar
#define VERTEXPIPE_KERNEL_LANE "kernels/lane_scalar.h"
#define VERTEXPIPE_KERNEL_TABLE tableScalar
#define VERTEXPIPE_KERNEL_ISA 1  // vertexpipe::Isa::kScalar
#include "kernels/kernel_instance.h"
