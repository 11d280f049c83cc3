# SPDX-License-Identifier: MIT
# The benchmark's own rules, without timing anything: how the float baselines and the kernels
# are judged, how failures are named, which meshes the size sweep and the thread table run, and
# the two stream placements.
if(TARGET vertexpipe_bench_core)
  vertexpipe_add_test(vertexpipe_bench_tests SOURCES test_bench_rules.cpp
                      LIBS vertexpipe_bench_core LABELS bench)
endif()
