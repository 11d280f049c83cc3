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

// The ISA a plan runs: options.isa, or under kAuto the best this CPU runs (or VERTEXPIPE_ISA
// when options.honour_environment), checked against the tables built and the CPU.
Status chooseIsa(const PlanOptions& options, Isa* chosen);

}  // namespace vertexpipe::detail
