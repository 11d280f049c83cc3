# SPDX-License-Identifier: MIT
# Writes the generated meshes of meshes/ with the vertexpipe tool. From the repository root:
#   cmake -DVERTEXPIPE=build/tools/vertexpipe/vertexpipe -P meshes/regenerate.cmake
# regenerates them in place; with -DCHECK_DIR=DIR they are written to DIR instead and the
# script fails unless each is byte for byte the committed file (the test meshes_regenerate).
if(NOT VERTEXPIPE)
  message(FATAL_ERROR "usage: cmake -DVERTEXPIPE=<vertexpipe tool> [-DCHECK_DIR=<dir>] -P ${CMAKE_CURRENT_LIST_FILE}")
endif()
get_filename_component(_meshes ${CMAKE_CURRENT_LIST_FILE} DIRECTORY)
if(CHECK_DIR)
  file(REMOVE_RECURSE ${CHECK_DIR})
  file(MAKE_DIRECTORY ${CHECK_DIR})
  set(_out ${CHECK_DIR})
else()
  set(_out ${_meshes})
endif()

# file name | the arguments of `vertexpipe generate` before --out
set(_meshes_generated
  "torus.ply|torus --rings 48 --sides 24"
  "sphere.obj|sphere --stacks 12 --slices 24"
  "tube.glb|tube"
  "tube.x|tube"
  "character.glb|tube --bones 8 --blend 3 --morph-weight 0.5")

set(_differ "")
foreach(_entry IN LISTS _meshes_generated)
  string(REPLACE "|" ";" _pair "${_entry}")
  list(GET _pair 0 _file)
  list(GET _pair 1 _args)
  separate_arguments(_args UNIX_COMMAND "${_args}")
  execute_process(COMMAND ${VERTEXPIPE} generate ${_args} --out ${_out}/${_file}
                  RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "vertexpipe generate ${_args} --out ${_out}/${_file} failed: ${_rc}")
  endif()
  if(CHECK_DIR)
    execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${_out}/${_file} ${_meshes}/${_file}
                    RESULT_VARIABLE _same)
    if(_same EQUAL 0)
      message(STATUS "${_file}: identical")
    else()
      list(APPEND _differ ${_file})
    endif()
  else()
    message(STATUS "wrote ${_out}/${_file}")
  endif()
endforeach()
if(_differ)
  message(FATAL_ERROR "regenerated meshes differ from meshes/: ${_differ} (see ${CHECK_DIR}; "
                      "regenerate with cmake -DVERTEXPIPE=<tool> -P meshes/regenerate.cmake)")
endif()
