# SPDX-License-Identifier: MIT
# Builds and runs one consumer project (cmake -P). Variables, set with -D:
#   MODE          install: install BUILD_DIR's "vertexpipe" component into a temporary prefix,
#                 then build find_package/ against it and, if pkg-config exists, build the same
#                 consumer by hand with `pkg-config --cflags --libs vertexpipe`;
#                 subdirectory: build subdirectory/, which add_subdirectory()s SOURCE_DIR.
#   SOURCE_DIR    the vertexpipe source tree;  BUILD_DIR  its build tree (install mode)
#   WORK_DIR      scratch directory, wiped first
#   GENERATOR, MAKE_PROGRAM, CXX_COMPILER, BUILD_TYPE, CXX_FLAGS (e.g. sanitizer flags)
#   SUBPROJECT_SHARED, SUBPROJECT_SCALAR_ONLY  VERTEXPIPE_SHARED / VERTEXPIPE_SCALAR_ONLY of the
#                 vertexpipe subproject (subdirectory mode; OFF when not given)
#   CHECK_TOOL    install mode: the library component alone installs no tool; then install the
#                 "tools" component into the same prefix and run bin/vertexpipe on a scene of the
#                 builtin torus (OFF when not given)
cmake_minimum_required(VERSION 3.25)

foreach(option SUBPROJECT_SHARED SUBPROJECT_SCALAR_ONLY CHECK_TOOL)
  if(NOT ${option})
    set(${option} OFF)
  endif()
endforeach()
foreach(var MODE SOURCE_DIR WORK_DIR GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run_consumer.cmake: -D${var}=... is required")
  endif()
endforeach()

function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result)
  if(NOT result EQUAL 0)
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "consumer step failed (${result}): ${command}")
  endif()
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
set(consumer_dir ${SOURCE_DIR}/tests/consumer)
set(common_options -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
                   -DCMAKE_BUILD_TYPE=${BUILD_TYPE} "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
                   "-DCMAKE_EXE_LINKER_FLAGS=${CXX_FLAGS}" "-DCMAKE_SHARED_LINKER_FLAGS=${CXX_FLAGS}")
if(MAKE_PROGRAM)
  list(APPEND common_options -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
endif()

if(MODE STREQUAL "install")
  set(prefix ${WORK_DIR}/prefix)
  step(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --component vertexpipe)
  if(EXISTS ${prefix}/bin/vertexpipe)
    message(FATAL_ERROR "--component vertexpipe installed the tool (it belongs to \"tools\")")
  endif()

  # The package must not leak the kernels' ISA flags or the internal headers to consumers.
  file(GLOB_RECURSE package_files ${prefix}/*.cmake ${prefix}/*.pc)
  foreach(f ${package_files})
    file(READ ${f} text)
    if(text MATCHES "-m(sse|avx|fma)|-ffp-contract|vertexpipe_isa_|vertexpipe_warnings")
      message(FATAL_ERROR "${f} exports a build-only flag or target: ${CMAKE_MATCH_0}")
    endif()
  endforeach()
  foreach(internal stage_table.h scene_validation.h stream_checks.h pose.h cpu.h)
    file(GLOB_RECURSE leaked ${prefix}/include/*${internal})
    if(leaked)
      message(FATAL_ERROR "internal header installed: ${leaked}")
    endif()
  endforeach()

  step(${CMAKE_COMMAND} -S ${consumer_dir}/find_package -B ${WORK_DIR}/build ${common_options}
       -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON)
  step(${CMAKE_COMMAND} --build ${WORK_DIR}/build --parallel 2)
  step(${WORK_DIR}/build/vertexpipe_consumer)

  if(CHECK_TOOL)
    # What users run: the installed tool, on a scene that needs no mesh file.
    step(${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix} --component tools)
    if(NOT EXISTS ${prefix}/bin/vertexpipe)
      message(FATAL_ERROR "--component tools installed no ${prefix}/bin/vertexpipe")
    endif()
    file(WRITE ${WORK_DIR}/torus.json
         "{\"mesh\": \"builtin:torus\", \"outputs\": [\"position\", \"clip\"]}\n")
    step(${prefix}/bin/vertexpipe run ${WORK_DIR}/torus.json --out ${WORK_DIR}/torus.csv)
    file(STRINGS ${WORK_DIR}/torus.csv csv_header LIMIT_COUNT 1)
    if(NOT csv_header STREQUAL "index,px,py,pz,cx,cy,cz,cw")
      message(FATAL_ERROR "the installed tool wrote '${csv_header}' as the CSV header")
    endif()
  endif()

  find_program(PKG_CONFIG_EXECUTABLE pkg-config)
  file(GLOB_RECURSE pc_file ${prefix}/vertexpipe.pc)
  if(NOT pc_file)
    message(FATAL_ERROR "no vertexpipe.pc under ${prefix}")
  endif()
  if(NOT PKG_CONFIG_EXECUTABLE)
    message(STATUS "SKIPPED the pkg-config consumer: pkg-config not found")
    return()
  endif()
  get_filename_component(pc_dir ${pc_file} DIRECTORY)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PKG_CONFIG_PATH=${pc_dir}
                          ${PKG_CONFIG_EXECUTABLE} --cflags --libs vertexpipe-reference vertexpipe
                  OUTPUT_VARIABLE pc_flags OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE result)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "pkg-config --cflags --libs vertexpipe-reference vertexpipe failed")
  endif()
  message(STATUS "pkg-config vertexpipe: ${pc_flags}")
  separate_arguments(pc_flags UNIX_COMMAND "${pc_flags}")
  separate_arguments(extra_flags UNIX_COMMAND "${CXX_FLAGS}")
  step(${CXX_COMPILER} -std=c++17 ${extra_flags} ${consumer_dir}/consumer.cpp ${pc_flags}
       -o ${WORK_DIR}/vertexpipe_consumer_pkgconfig)
  step(${WORK_DIR}/vertexpipe_consumer_pkgconfig)
elseif(MODE STREQUAL "subdirectory")
  step(${CMAKE_COMMAND} -S ${consumer_dir}/subdirectory -B ${WORK_DIR}/build ${common_options}
       -DVERTEXPIPE_SOURCE_DIR=${SOURCE_DIR} -DVERTEXPIPE_SHARED=${SUBPROJECT_SHARED}
       -DVERTEXPIPE_SCALAR_ONLY=${SUBPROJECT_SCALAR_ONLY})
  step(${CMAKE_COMMAND} --build ${WORK_DIR}/build --parallel 2)
  if(SUBPROJECT_SHARED)
    # The consumer must really link the shared library (and find it at run time via RPATH).
    file(GLOB_RECURSE shared_libs ${WORK_DIR}/build/vertexpipe/*libvertexpipe.so*)
    if(NOT shared_libs)
      message(FATAL_ERROR "VERTEXPIPE_SHARED=ON built no libvertexpipe.so")
    endif()
  endif()
  step(${WORK_DIR}/build/vertexpipe_consumer)
else()
  message(FATAL_ERROR "MODE must be install or subdirectory, not '${MODE}'")
endif()
