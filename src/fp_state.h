// SPDX-License-Identifier: MIT
// Internal: the floating-point state run() gives the kernels.
#pragma once

#if defined(__SSE__) || defined(_M_X64)
#include <xmmintrin.h>
#define VERTEXPIPE_HAVE_MXCSR 1
#endif

namespace vertexpipe::detail {

// MXCSR: the kernels' results must not depend on the caller's floating-point state, so run()
// sets a known state (round to nearest, exceptions masked, FTZ/DAZ per precision) and puts the
// caller's back afterwards, sticky flags included.

#if defined(VERTEXPIPE_HAVE_MXCSR)
constexpr unsigned kMxcsrDefault = 0x1F80;  // all exceptions masked, round to nearest
constexpr unsigned kMxcsrFtzDaz = 0x8040;   // flush-to-zero (bit 15), denormals-are-zero (bit 6)

class ScopedMxcsr {
 public:
  explicit ScopedMxcsr(bool flush_denormals) : saved_(_mm_getcsr()) {
    const unsigned wanted = kMxcsrDefault | (flush_denormals ? kMxcsrFtzDaz : 0u);
    if ((saved_ & ~0x3Fu) != wanted) _mm_setcsr(wanted);
  }
  ~ScopedMxcsr() { _mm_setcsr(saved_); }
  ScopedMxcsr(const ScopedMxcsr&) = delete;
  ScopedMxcsr& operator=(const ScopedMxcsr&) = delete;

 private:
  unsigned saved_;
};
#else
class ScopedMxcsr {
 public:
  explicit ScopedMxcsr(bool) {}
};
#endif

}  // namespace vertexpipe::detail
