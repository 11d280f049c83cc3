// SPDX-License-Identifier: MIT
// CPU detection (cpuid plus the OS's XSAVE state), the list of built kernel tables and the
// ISA choice of Plan::create().
#include "cpu.h"

#include "status_helpers.h"

#include <cctype>
#include <cstdlib>
#include <initializer_list>

#if defined(__x86_64__) || defined(__i386__) || defined(_M_X64) || defined(_M_IX86)
#define VERTEXPIPE_X86 1
#if defined(_MSC_VER) && !defined(__clang__)
#include <immintrin.h>
#include <intrin.h>
#else
#include <cpuid.h>
#endif
#endif

namespace vertexpipe {
namespace {

struct CpuFeatures {
  bool sse41 = false;
  bool avx2 = false;    // AVX, AVX2 and FMA instructions, YMM state enabled by the OS
  bool avx512 = false;  // AVX-512F instructions, opmask and ZMM state enabled by the OS
};

#if defined(VERTEXPIPE_X86)
struct CpuidRegs {
  uint32_t eax = 0, ebx = 0, ecx = 0, edx = 0;
};

CpuidRegs cpuid(uint32_t leaf, uint32_t subleaf) {
  CpuidRegs r;
#if defined(_MSC_VER) && !defined(__clang__)
  int regs[4];
  __cpuidex(regs, static_cast<int>(leaf), static_cast<int>(subleaf));
  r.eax = static_cast<uint32_t>(regs[0]);
  r.ebx = static_cast<uint32_t>(regs[1]);
  r.ecx = static_cast<uint32_t>(regs[2]);
  r.edx = static_cast<uint32_t>(regs[3]);
#else
  __cpuid_count(leaf, subleaf, r.eax, r.ebx, r.ecx, r.edx);
#endif
  return r;
}

// XCR0 via inline assembly: the _xgetbv intrinsic needs -mxsave on GCC, and this file is built
// with baseline flags on purpose. Only called once cpuid reported OSXSAVE.
uint64_t readXcr0() {
#if defined(_MSC_VER) && !defined(__clang__)
  return _xgetbv(0);
#else
  uint32_t lo = 0, hi = 0;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (static_cast<uint64_t>(hi) << 32) | lo;
#endif
}

constexpr bool bit(uint32_t reg, int n) { return ((reg >> n) & 1u) != 0; }

CpuFeatures detect() {
  CpuFeatures f;
  const uint32_t max_leaf = cpuid(0, 0).eax;
  if (max_leaf < 1) return f;
  const CpuidRegs l1 = cpuid(1, 0);
  f.sse41 = bit(l1.ecx, 19);
  // AVX state is only usable when the OS enabled XSAVE and saves the YMM (and, for AVX-512,
  // the opmask and ZMM) registers on a context switch; the instructions alone are not enough.
  if (!bit(l1.ecx, 27) || max_leaf < 7) return f;
  const uint64_t xcr0 = readXcr0();
  constexpr uint64_t kYmmState = 0x6;         // XMM | YMM
  constexpr uint64_t kZmmState = 0xE0 | 0x6;  // opmask | ZMM_Hi256 | Hi16_ZMM, plus YMM
  const CpuidRegs l7 = cpuid(7, 0);
  const bool avx = bit(l1.ecx, 28);
  const bool fma = bit(l1.ecx, 12);
  const bool ymm_enabled = (xcr0 & kYmmState) == kYmmState;
  f.avx2 = f.sse41 && avx && fma && bit(l7.ebx, 5) && ymm_enabled;
  f.avx512 = f.avx2 && bit(l7.ebx, 16) && (xcr0 & kZmmState) == kZmmState;
  return f;
}
#else
CpuFeatures detect() { return {}; }
#endif

const CpuFeatures& features() {
  static const CpuFeatures cached = detect();
  return cached;
}

bool equalsIgnoringCase(const char* a, const char* b) {
  for (; *a != '\0' && *b != '\0'; ++a, ++b) {
    if (std::tolower(static_cast<unsigned char>(*a)) !=
        std::tolower(static_cast<unsigned char>(*b))) {
      return false;
    }
  }
  return *a == *b;
}

}  // namespace

namespace detail {

bool cpuRunsIsa(Isa isa) {
  switch (isa) {
    case Isa::kAuto:
    case Isa::kScalar:
      return true;
    case Isa::kSse41:
      return features().sse41;
    case Isa::kAvx2:
      return features().avx2;
    case Isa::kAvx512:
      return features().avx512;
  }
  return false;
}

const kernels::StageTable* stageTable(Isa isa) {
  switch (isa) {
    case Isa::kScalar:
      return &kernels::tableScalar();
#if defined(VERTEXPIPE_HAVE_SSE41)
    case Isa::kSse41:
      return &kernels::tableSse41();
#endif
#if defined(VERTEXPIPE_HAVE_AVX2)
    case Isa::kAvx2:
      return &kernels::tableAvx2();
#endif
#if defined(VERTEXPIPE_HAVE_AVX512)
    case Isa::kAvx512:
      return &kernels::tableAvx512();
#endif
    default:
      return nullptr;
  }
}

Status chooseIsa(const PlanOptions& options, Isa* chosen) {
  if (static_cast<unsigned>(options.isa) > static_cast<unsigned>(Isa::kAvx512)) {
    return fail(ErrorCode::kIsaUnavailable, "options.isa", "unknown Isa",
                static_cast<uint64_t>(options.isa));
  }
  Isa wanted = options.isa;
  const char* field = "options.isa";
  if (wanted == Isa::kAuto && options.honour_environment) {
    const char* env = std::getenv("VERTEXPIPE_ISA");
    if (env != nullptr && env[0] != '\0') {
      field = "VERTEXPIPE_ISA";
      if (!parseIsa(env, &wanted)) {
        return fail(ErrorCode::kIsaUnavailable, field,
                    "unknown ISA name (scalar, sse4.1, avx2, avx512, auto)");
      }
    }
  }
  if (wanted == Isa::kAuto) wanted = bestIsa();
  const kernels::StageTable* table = stageTable(wanted);
  if (table == nullptr) {
    return fail(ErrorCode::kIsaUnavailable, field, "ISA not built into this library",
                static_cast<uint64_t>(wanted));
  }
  if (!cpuRunsIsa(wanted)) {
    return fail(ErrorCode::kIsaUnavailable, field, "ISA not supported by this CPU or OS",
                static_cast<uint64_t>(wanted));
  }
  // Link self-check: a table compiled for another ISA here means the build mixed up its
  // object files, and running it could fault on this CPU.
  if (table->isa != wanted) {
    return fail(ErrorCode::kIsaUnavailable, field, "kernel table reports another ISA (build error)",
                static_cast<uint64_t>(table->isa));
  }
  *chosen = wanted;
  return kOkStatus;
}

}  // namespace detail

const char* isaName(Isa isa) {
  switch (isa) {
    case Isa::kAuto:
      return "auto";
    case Isa::kScalar:
      return "scalar";
    case Isa::kSse41:
      return "sse4.1";
    case Isa::kAvx2:
      return "avx2";
    case Isa::kAvx512:
      return "avx512";
  }
  return "unknown";
}

bool isaSupported(Isa isa) {
  if (isa == Isa::kAuto) return true;
  return detail::stageTable(isa) != nullptr && detail::cpuRunsIsa(isa);
}

Isa bestIsa() {
  for (Isa isa : {Isa::kAvx512, Isa::kAvx2, Isa::kSse41}) {
    if (isaSupported(isa)) return isa;
  }
  return Isa::kScalar;
}

bool parseIsa(const char* name, Isa* out) {
  if (name == nullptr || out == nullptr) return false;
  struct Entry {
    const char* name;
    Isa isa;
  };
  static constexpr Entry kNames[] = {
      {"auto", Isa::kAuto},   {"scalar", Isa::kScalar}, {"sse4.1", Isa::kSse41},
      {"sse41", Isa::kSse41}, {"avx2", Isa::kAvx2},     {"avx512", Isa::kAvx512},
  };
  for (const Entry& e : kNames) {
    if (equalsIgnoringCase(name, e.name)) {
      *out = e.isa;
      return true;
    }
  }
  return false;
}

}  // namespace vertexpipe
