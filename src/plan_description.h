// SPDX-License-Identifier: MIT
// Internal: the one-line summary Plan::describe() returns.
#pragma once

#include <cstddef>

#include "pipeline.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::detail {

// Writes "avx2 exact: skin4(u8,explicit,64 bones) normal(...) ..." for the stages `key` chose;
// truncates to `capacity` bytes.
void describePlan(const SceneDesc& scene, Isa isa, const StageKey& key, char* buffer,
                  size_t capacity);

}  // namespace vertexpipe::detail
