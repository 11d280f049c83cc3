// SPDX-License-Identifier: MIT
// Internal: what this CPU and OS can run, and which kernel tables this library was built with.
#pragma once

#include "kernels/kernel_table.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::detail {

// The CPU has the instructions and the OS saves the register state the ISA needs. Says
// nothing about whether the library was built with that ISA (see kernelTable()).
bool cpuRunsIsa(Isa isa);

// The table of `isa` if this library was built with it, else nullptr. kAuto gives nullptr.
const kernels::KernelTable* kernelTable(Isa isa);

}  // namespace vertexpipe::detail
