# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)

# vertexpipe_add_test(NAME SOURCES ... [LIBS ...] [LABELS ...]): one GoogleTest executable,
# registered as one CTest test (one process per group keeps sanitizer runs fast).
function(vertexpipe_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main
                        vertexpipe_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  add_test(NAME ${name} COMMAND ${name} --gtest_brief=1)
  if(ARG_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

foreach(area reference kernels plan accuracy io consumer fuzz render meshes bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
