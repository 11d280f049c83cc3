// SPDX-License-Identifier: MIT
#include "machine.h"

#include <ctime>
#include <fstream>

#include "timer.h"
#include "vertexpipe/vertexpipe.h"

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#define VERTEXPIPE_BENCH_X86 1
#endif
#if defined(__unix__)
#include <sys/utsname.h>
#endif

#ifndef VERTEXPIPE_BENCH_FLAGS
#define VERTEXPIPE_BENCH_FLAGS "unknown"
#endif

namespace vertexpipe::bench {
namespace {

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t");
  const size_t e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) return trim(line.substr(colon + 1));
    }
  }
#if defined(VERTEXPIPE_BENCH_X86)
  unsigned regs[12] = {};
  unsigned max_ext = __get_cpuid_max(0x80000000u, nullptr);
  if (max_ext >= 0x80000004u) {
    for (unsigned i = 0; i < 3; ++i)
      __get_cpuid(0x80000002u + i, &regs[4 * i], &regs[4 * i + 1], &regs[4 * i + 2],
                  &regs[4 * i + 3]);
    return trim(std::string(reinterpret_cast<const char*>(regs), sizeof regs).c_str());
  }
#endif
  return "unknown";
}

// Deterministic cache parameters: leaf 4 on Intel, 0x8000001D on AMD (same layout). A VM may
// hide them; then the sizes stay 0 and the bench falls back to fixed mesh sizes.
void cacheSizes(Machine* m) {
#if defined(VERTEXPIPE_BENCH_X86)
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  __get_cpuid(0, &eax, &ebx, &ecx, &edx);
  const bool amd = ebx == 0x68747541u;  // "Auth"enticAMD
  const unsigned leaf = amd ? 0x8000001Du : 4u;
  const unsigned max_ext = __get_cpuid_max(0x80000000u, nullptr);
  if ((amd && max_ext < leaf) || (!amd && eax < leaf)) return;
  for (unsigned sub = 0; sub < 16; ++sub) {
    __cpuid_count(leaf, sub, eax, ebx, ecx, edx);
    const unsigned type = eax & 0x1f;  // 0 none, 1 data, 2 instruction, 3 unified
    if (type == 0) break;
    if (type == 2) continue;
    const unsigned level = (eax >> 5) & 7;
    const size_t bytes = static_cast<size_t>((ebx >> 22) + 1) * (((ebx >> 12) & 0x3ff) + 1) *
                         ((ebx & 0xfff) + 1) * (static_cast<size_t>(ecx) + 1);
    if (level == 1) m->l1d_bytes = bytes;
    if (level == 2) m->l2_bytes = bytes;
    if (level == 3) m->l3_bytes = bytes;
  }
  // Hypervisors often zero the deterministic leaves; AMD's legacy leaf 0x80000006 still gives
  // the L2 size (ECX[31:16] KiB). Its L3 field is the whole package's (508 MiB on this EPYC),
  // not what one core can use, so the L3 stays unknown and callers assume 32 MiB.
  if (m->l2_bytes == 0 && max_ext >= 0x80000006u) {
    __get_cpuid(0x80000006u, &eax, &ebx, &ecx, &edx);
    m->l2_bytes = static_cast<size_t>(ecx >> 16) << 10;
  }
#else
  (void)m;
#endif
}

std::string compilerName() {
#if defined(__clang__)
  return std::string("Clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("GCC ") + __VERSION__;
#elif defined(_MSC_VER)
  return "MSVC " + std::to_string(_MSC_VER);
#else
  return "unknown";
#endif
}

}  // namespace

Machine describeMachine() {
  Machine m;
  m.cpu_model = cpuModel();
#if defined(__unix__)
  utsname u{};
  if (uname(&u) == 0) m.os = std::string(u.sysname) + " " + u.release + " " + u.machine;
#endif
  m.online_cpus = static_cast<int>(onlineCpus().size());
  for (Isa isa : {Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512})
    if (isaSupported(isa)) m.isas.emplace_back(isaName(isa));
  cacheSizes(&m);
  m.compiler = compilerName();
  m.flags = VERTEXPIPE_BENCH_FLAGS;
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", &utc);
  m.date_utc = date;
  return m;
}

}  // namespace vertexpipe::bench
