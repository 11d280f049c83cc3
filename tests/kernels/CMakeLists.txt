# SPDX-License-Identifier: MIT
# The stages on every ISA this CPU runs (through the public Plan API) against the double
# reference: every stage combination, deterministic bit equality, tails, guard pages, clamping.
vertexpipe_add_test(vertexpipe_kernel_tests
                    SOURCES kernel_test_util.cpp test_combinations.cpp test_bounds.cpp test_palettes.cpp
                            test_strided.cpp test_culling_bounds.cpp
                            test_influence_ranges.cpp test_morph.cpp test_tangents.cpp
                    LIBS vertexpipe::vertexpipe vertexpipe::reference vertexpipe_meshdata
                    LABELS kernels)
target_include_directories(vertexpipe_kernel_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)

# The plan picks AVX-512 on any CPU with AVX-512F (plus AVX2 and FMA): no instruction of those
# kernels may need AVX-512VL, BW or DQ. The compiler keeps to AVX-512F under -mavx512f, but the
# asm blend steps of lane_avx512.h name registers themselves; 128- or 256-bit operations on
# xmm16-31 / ymm16-31 are the VL instructions such asm can produce, and this test looks for them
# in every AVX-512 kernel object.
if(TARGET vertexpipe_isa_avx512_shading)
  set(_vp_avx512_objects "$<TARGET_OBJECTS:vertexpipe_isa_avx512_shading>")
  foreach(influences RANGE 5)  # the transform parts: 0..4 influences and the run-time count
    list(APPEND _vp_avx512_objects "$<TARGET_OBJECTS:vertexpipe_isa_avx512_k${influences}>")
  endforeach()
  list(JOIN _vp_avx512_objects "|" _vp_avx512_objects)
  add_test(NAME avx512_kernels_need_avx512f_only
           COMMAND ${CMAKE_COMMAND} "-DOBJDUMP=${CMAKE_OBJDUMP}" "-DOBJECTS=${_vp_avx512_objects}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_avx512f_only.cmake)
  set_tests_properties(avx512_kernels_need_avx512f_only PROPERTIES LABELS kernels)
endif()

# One plan, many poses, many threads: its own executable so that the test command's thread
# sanitizer leg builds only this and the plan tests (label `threads`).
vertexpipe_add_test(vertexpipe_pose_tests SOURCES kernel_test_util.cpp test_poses.cpp
                    LIBS vertexpipe::vertexpipe vertexpipe::reference vertexpipe_meshdata
                    LABELS kernels threads)
