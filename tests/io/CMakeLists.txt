# SPDX-License-Identifier: MIT
# Mesh loaders, scene files, output writers and the vertexpipe tool (label "io").
if(NOT TARGET vertexpipe_io)
  return()
endif()

set(_vp_io_work ${CMAKE_CURRENT_BINARY_DIR}/work)
file(MAKE_DIRECTORY ${_vp_io_work})
vertexpipe_add_test(io_tests
  SOURCES static_mesh_test.cpp skinned_mesh_test.cpp scene_test.cpp outputs_test.cpp
          gltf_test.cpp child_process_test.cpp character_test.cpp
  LIBS vertexpipe_io vertexpipe_meshdata vertexpipe::reference vertexpipe::vertexpipe
  LABELS io)
# Assimp 5.2 leaks inside its importers when they throw on the malformed files these tests feed
# it; the suppressions cover allocations made by libassimp only (tests/fuzz/lsan.supp).
set_tests_properties(io_tests PROPERTIES ENVIRONMENT
  "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/fuzz/lsan.supp")
target_compile_definitions(io_tests PRIVATE
  VERTEXPIPE_IO_WORK_DIR="${_vp_io_work}"
  VERTEXPIPE_IO_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  VERTEXPIPE_FUZZ_REGRESSIONS_DIR="${PROJECT_SOURCE_DIR}/tests/fuzz/regressions"
  VERTEXPIPE_MESHES_DIR="${PROJECT_SOURCE_DIR}/meshes")

# The tool end to end: every scene of meshes/ runs and writes CSV and PLY; describe works; a
# bad scene fails with a message naming the file.
if(TARGET vertexpipe_tool)
  file(GLOB _vp_scenes CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/meshes/*.json)
  foreach(scene ${_vp_scenes})
    get_filename_component(stem ${scene} NAME_WE)
    add_test(NAME io_tool_run_${stem}
             COMMAND $<TARGET_FILE:vertexpipe_tool> run ${scene} --out ${_vp_io_work}/${stem}.csv)
    add_test(NAME io_tool_describe_${stem}
             COMMAND $<TARGET_FILE:vertexpipe_tool> describe ${scene} --isa scalar)
    set_tests_properties(io_tool_run_${stem} io_tool_describe_${stem} PROPERTIES LABELS io)
  endforeach()
  # Issue 15's character: the tangent and bitangent columns after the others.
  add_test(NAME io_tool_character_columns COMMAND $<TARGET_FILE:vertexpipe_tool> run
           ${PROJECT_SOURCE_DIR}/meshes/character.json --out /dev/stdout --format csv)
  set_tests_properties(io_tool_character_columns PROPERTIES LABELS io PASS_REGULAR_EXPRESSION
                       "^index,px,py,pz,cx,cy,cz,cw,nx,ny,nz,s,t,tx,ty,tz,tw,bx,by,bz\n0,")
  add_test(NAME io_tool_info_tube COMMAND $<TARGET_FILE:vertexpipe_tool> info
           ${PROJECT_SOURCE_DIR}/meshes/tube.glb)
  add_test(NAME io_tool_bad_scene COMMAND $<TARGET_FILE:vertexpipe_tool> run
           ${CMAKE_CURRENT_SOURCE_DIR}/data/bad-scene.json --out ${_vp_io_work}/bad.csv)
  set_tests_properties(io_tool_info_tube PROPERTIES LABELS io PASS_REGULAR_EXPRESSION "bones +4")
  set_tests_properties(io_tool_bad_scene PROPERTIES LABELS io
                       PASS_REGULAR_EXPRESSION "bad-scene.json: /camera/eye/1: expected a number")
  # A number beyond the float range is an error naming the field (it used to become an
  # infinity, every output NaN, with exit status 0): the message, and the failing exit status.
  add_test(NAME io_tool_float_range COMMAND $<TARGET_FILE:vertexpipe_tool> run
           ${CMAKE_CURRENT_SOURCE_DIR}/data/float-range-scene.json --out ${_vp_io_work}/range.csv)
  add_test(NAME io_tool_float_range_fails COMMAND $<TARGET_FILE:vertexpipe_tool> run
           ${CMAKE_CURRENT_SOURCE_DIR}/data/float-range-scene.json --out ${_vp_io_work}/range.csv)
  set_tests_properties(io_tool_float_range PROPERTIES LABELS io PASS_REGULAR_EXPRESSION
                       "float-range-scene.json: /camera/eye/0: 1e\\+39 is outside the float range")
  set_tests_properties(io_tool_float_range_fails PROPERTIES LABELS io WILL_FAIL TRUE)
  # texgen pass_through on a mesh without texture coordinates fails (it used to output zeros).
  add_test(NAME io_tool_pass_through_without_texcoords COMMAND $<TARGET_FILE:vertexpipe_tool> run
           ${CMAKE_CURRENT_SOURCE_DIR}/data/pass-through-cube.json --out ${_vp_io_work}/pt.csv)
  add_test(NAME io_tool_pass_through_without_texcoords_fails
           COMMAND $<TARGET_FILE:vertexpipe_tool> run
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/pass-through-cube.json
                   --out ${_vp_io_work}/pt.csv)
  set_tests_properties(io_tool_pass_through_without_texcoords PROPERTIES LABELS io
                       PASS_REGULAR_EXPRESSION
                       "pass-through-cube.json: /texgen/mode: pass_through outputs the mesh's texture coordinates, and [^\n]*/cube.obj has none")
  set_tests_properties(io_tool_pass_through_without_texcoords_fails PROPERTIES LABELS io
                       WILL_FAIL TRUE)
endif()
