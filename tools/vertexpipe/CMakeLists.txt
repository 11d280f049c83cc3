# SPDX-License-Identifier: MIT
# The vertexpipe command-line tool: run, info, describe, generate, and render when the renderer
# (render*.cpp, OSMesa + libpng) is in the tree.
find_package(CLI11 CONFIG REQUIRED)

add_executable(vertexpipe_tool main.cpp)
set_target_properties(vertexpipe_tool PROPERTIES OUTPUT_NAME vertexpipe)
target_link_libraries(vertexpipe_tool PRIVATE vertexpipe_io vertexpipe_meshdata
                      vertexpipe::vertexpipe CLI11::CLI11 vertexpipe_warnings)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render.cpp)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
  find_package(PNG REQUIRED)
  file(GLOB _vp_render_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/render*.cpp)
  target_sources(vertexpipe_tool PRIVATE ${_vp_render_sources})
  target_link_libraries(vertexpipe_tool PRIVATE PkgConfig::OSMESA PNG::PNG)
  target_compile_definitions(vertexpipe_tool PRIVATE VERTEXPIPE_HAVE_RENDER=1)
endif()
