// SPDX-License-Identifier: MIT
// Internal: the Status every check of the library returns. Field and message are static strings.
#pragma once

#include <cstdint>

#include "vertexpipe/vertexpipe.h"

namespace vertexpipe::detail {

constexpr Status fail(ErrorCode code, const char* field, const char* message, uint64_t value = 0) {
  return Status{code, field, message, value};
}

inline constexpr Status kOkStatus{};

}  // namespace vertexpipe::detail
