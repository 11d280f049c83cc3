// SPDX-License-Identifier: MIT
// Link self-check (embree's getISA idea): each kernel table built into the library reports the
// ISA its slot stands for, and the CPU check agrees with isaSupported(). Uses the library's
// internal header, so it is built against the static library only.
#include <gtest/gtest.h>

#include <cstdio>

#include "cpu.h"
#include "kernels/stage_table.h"
#include "vertexpipe/vertexpipe.h"

namespace vertexpipe {
namespace {

TEST(KernelTables, EachBuiltTableReportsItsIsa) {
  int built = 0;
  for (Isa isa : {Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512}) {
    const kernels::StageTable* table = detail::stageTable(isa);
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
  EXPECT_EQ(detail::stageTable(Isa::kAuto), nullptr);
}

// Every slot of every built table holds a stage: the plan looks stages up without checking.
TEST(KernelTables, EveryBuiltTableIsComplete) {
  for (Isa isa : {Isa::kScalar, Isa::kSse41, Isa::kAvx2, Isa::kAvx512}) {
    const kernels::StageTable* table = detail::stageTable(isa);
    if (table == nullptr) continue;
    SCOPED_TRACE(isaName(isa));
    EXPECT_TRUE(table->width == 1 || table->width == 4 || table->width == 8 || table->width == 16);
    for (const auto& by_influences : table->transform) {
      for (const auto& by_source : by_influences) {
        for (kernels::StageFn fn : by_source) EXPECT_NE(fn, nullptr);
      }
    }
    for (const auto& by_texgen : table->shading) {
      for (const auto& by_normalize : by_texgen) {
        for (kernels::StageFn fn : by_normalize) EXPECT_NE(fn, nullptr);
      }
    }
  }
}

}  // namespace
}  // namespace vertexpipe
