# SPDX-License-Identifier: MIT
# The generated meshes (label "meshes"): which way the procedural torus and sphere and the
# skinned tube face, that the tube's glTF files hold no stray bytes, and that the committed
# files of meshes/ are exactly what meshes/regenerate.cmake makes with the vertexpipe tool.
set(_vp_meshes_sources winding_test.cpp)
set(_vp_meshes_libs vertexpipe_meshdata)
if(TARGET vertexpipe_io)
  find_package(nlohmann_json 3 REQUIRED)
  list(APPEND _vp_meshes_sources tube_bytes_test.cpp)
  list(APPEND _vp_meshes_libs vertexpipe_io nlohmann_json::nlohmann_json)
endif()
vertexpipe_add_test(meshes_tests SOURCES ${_vp_meshes_sources} LIBS ${_vp_meshes_libs}
                    LABELS meshes)
if(TARGET vertexpipe_io)
  target_compile_definitions(meshes_tests PRIVATE VERTEXPIPE_MESHES_TEST_IO=1)
  # Assimp 5.2's own leaks (tests/fuzz/lsan.supp covers allocations inside libassimp only).
  set_tests_properties(meshes_tests PROPERTIES ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/fuzz/lsan.supp")
endif()

if(TARGET vertexpipe_tool)
  add_test(NAME meshes_regenerate
           COMMAND ${CMAKE_COMMAND} -DVERTEXPIPE=$<TARGET_FILE:vertexpipe_tool>
                   -DCHECK_DIR=${CMAKE_CURRENT_BINARY_DIR}/regenerated
                   -P ${PROJECT_SOURCE_DIR}/meshes/regenerate.cmake)
  set_tests_properties(meshes_regenerate PROPERTIES LABELS meshes ENVIRONMENT
    "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/fuzz/lsan.supp")
endif()
