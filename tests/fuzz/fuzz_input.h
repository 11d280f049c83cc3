// SPDX-License-Identifier: MIT
// Helpers shared by the fuzz targets: a reader that turns the fuzzer's bytes into typed values,
// and a check that crashes loudly (libFuzzer and the replay driver both report a crash, with the
// message, and keep the input).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <type_traits>

namespace vertexpipe::fuzz {

// Reads the input front to back. Reading past the end yields zero bytes, so every input,
// however short, maps to exactly one case, and an empty input is the all-defaults case.
class FuzzInput {
 public:
  FuzzInput(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  template <class T>
  T take() {
    static_assert(std::is_trivially_copyable_v<T>);
    unsigned char bytes[sizeof(T)] = {};
    const size_t n = sizeof(T) < remaining() ? sizeof(T) : remaining();
    if (n > 0) std::memcpy(bytes, data_ + pos_, n);
    pos_ += n;
    T value;
    std::memcpy(&value, bytes, sizeof(T));
    return value;
  }

  uint8_t byte() { return take<uint8_t>(); }
  bool flag() { return (byte() & 1) != 0; }
  // [0, n) for n > 0, from one byte when n <= 256 so small choices stay one mutation apart.
  uint32_t below(uint32_t n) { return n <= 256 ? uint32_t{byte()} % n : take<uint32_t>() % n; }

  size_t remaining() const { return size_ - pos_; }
  const uint8_t* rest() const { return data_ + pos_; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

}  // namespace vertexpipe::fuzz

// A broken invariant: print what and where, then abort so the fuzzer records the input.
#define VERTEXPIPE_FUZZ_CHECK(condition, what)                                              \
  do {                                                                                      \
    if (!(condition)) {                                                                     \
      std::fprintf(stderr, "%s:%d: fuzz check failed: %s (%s)\n", __FILE__, __LINE__, what, \
                   #condition);                                                             \
      std::abort();                                                                         \
    }                                                                                       \
  } while (0)
