// SPDX-License-Identifier: MIT
// Internal: what this CPU and OS can run, and which kernel tables this library was built with.
#pragma once

#include "kernels/stage_table.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::detail {

// The CPU has the instructions and the OS saves the register state the ISA needs. Says
// nothing about whether the library was built with that ISA (see stageTable()).
bool cpuRunsIsa(Isa isa);

// The table of `isa` if this library was built with it, else nullptr. kAuto gives nullptr.
const kernels::StageTable* stageTable(Isa isa);

}  // namespace vertexpipe::detail
