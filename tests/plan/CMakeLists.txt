# SPDX-License-Identifier: MIT
# The plan layer: validation (one case per field), dispatch, describe(), floating-point state,
# frame preparation, runParallel, scanSkinning and MeshBuffers.
set(_vp_plan_sources plan_test_util.cpp test_scene_validity.cpp test_stream_validity.cpp
                     test_run_validity.cpp test_dispatch.cpp test_fp_state.cpp test_frame.cpp
                     test_threads.cpp test_scan.cpp test_mesh_buffers.cpp test_morph_validity.cpp)
# The table self-check reads the library's internal header; a shared library hides those symbols.
if(NOT VERTEXPIPE_SHARED)
  list(APPEND _vp_plan_sources test_tables.cpp)
endif()
vertexpipe_add_test(vertexpipe_plan_tests SOURCES ${_vp_plan_sources} LIBS vertexpipe::vertexpipe
                    LABELS plan threads)
target_include_directories(vertexpipe_plan_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
