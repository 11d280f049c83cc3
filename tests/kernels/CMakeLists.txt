# SPDX-License-Identifier: MIT
# The fused kernels on every ISA this CPU runs (through the public Plan API) against the double
# reference: every stage combination, deterministic bit equality, tails, guard pages, clamping.
vertexpipe_add_test(vertexpipe_kernel_tests
                    SOURCES kernel_test_util.cpp test_combinations.cpp test_bounds.cpp test_palettes.cpp
                    LIBS vertexpipe::vertexpipe vertexpipe::reference vertexpipe_meshdata
                    LABELS kernels)
