// SPDX-License-Identifier: MIT
// What the figures were measured on: CPU, caches, ISAs, compiler and flags, date, clock.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace vertexpipe::bench {

struct Machine {
  std::string cpu_model;  // /proc/cpuinfo "model name", or the cpuid brand string
  std::string os;         // uname: system, release, machine
  int online_cpus = 1;
  std::vector<std::string> isas;                     // vertexpipe ISAs this build and CPU can run
  size_t l1d_bytes = 0, l2_bytes = 0, l3_bytes = 0;  // per cache instance (0 if unknown)
  std::string compiler;                              // e.g. "GCC 12.2.0"
  std::string flags;                                 // the bench's build type and flags
  std::string date_utc;                              // ISO 8601
  std::string clock;                                 // Clock::describe()
  std::string pinning;                               // where the measuring thread runs
};

// Fills everything but `clock` and `pinning`.
Machine describeMachine();

}  // namespace vertexpipe::bench
