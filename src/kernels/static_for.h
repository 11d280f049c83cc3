// SPDX-License-Identifier: MIT
// Compile-time loops for the kernels. GCC's -O2 leaves short constant-trip loops rolled, and a
// rolled loop over an array of vectors sends the array through the stack; staticFor<N>(fn)
// expands to fn(0) ... fn(N-1) with each index a std::integral_constant, so every array of
// vectors is indexed by constants only and lives in registers. Included after the lane header
// (inside the ISA's namespace like everything else in kernel files).
#pragma once

#include <type_traits>
#include <utility>

namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE {

template <class Fn, int... kI>
[[gnu::always_inline]] inline void staticForEach(Fn&& fn, std::integer_sequence<int, kI...>) {
  (fn(std::integral_constant<int, kI>{}), ...);
}

template <int kCount, class Fn>
[[gnu::always_inline]] inline void staticFor(Fn&& fn) {
  staticForEach(fn, std::make_integer_sequence<int, kCount>{});
}

}  // namespace vertexpipe::kernels::VERTEXPIPE_KERNEL_NAMESPACE
