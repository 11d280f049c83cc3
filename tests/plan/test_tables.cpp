// SPDX-License-Identifier: MIT
// Link self-check (embree's getISA idea): each kernel table built into the library reports the
// ISA its slot stands for, and the CPU check agrees with isaSupported(). Uses the library's
// internal header, so it is built against the static library only.
#include <gtest/gtest.h>

#include <cstdio>

#include "cpu.h"
#include "kernels/kernel_table.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

TEST(KernelTables, EachBuiltTableReportsItsIsa) {
  int built = 0;
  for (Isa isa : {Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512}) {
    const kernels::KernelTable* table = detail::kernelTable(isa);
    if (table == nullptr) {
      std::printf("SKIPPED %s (not built into this library)\n", isaName(isa));
      EXPECT_FALSE(isaSupported(isa));
      continue;
    }
    ++built;
    EXPECT_EQ(table->isa, isa) << isaName(isa);
    EXPECT_EQ(isaSupported(isa), detail::cpuRunsIsa(isa)) << isaName(isa);
  }
  EXPECT_GE(built, 1);
  EXPECT_EQ(detail::kernelTable(Isa::kAuto), nullptr);
}

TEST(KernelTables, ScalarTableCoversEveryValidCombination) {
  const kernels::KernelTable& t = *detail::kernelTable(Isa::kScalar);
  for (int k = 0; k <= kernels::kMaxInfluences; ++k) {
    for (int n = 0; n < kernels::kNormalStages; ++n) {
      for (int g = 0; g < kernels::kTexGenStages; ++g) {
        for (int p = 0; p < kernels::kPrecisions; ++p) {
          const bool valid = kernels::validCombination(static_cast<kernels::NormalStage>(n),
                                                       static_cast<kernels::TexGenStage>(g));
          EXPECT_EQ(t.fn[k][n][g][p] != nullptr, valid) << k << " " << n << " " << g << " " << p;
        }
      }
    }
  }
}

}  // namespace
}  // namespace vertexpipe
