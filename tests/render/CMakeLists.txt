# SPDX-License-Identifier: MIT
# The off-screen renderer of `vertexpipe render` (OSMesa + libpng): its sources are compiled
# into the test directly, so the test does not depend on the tool's target.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(VP_OSMESA QUIET IMPORTED_TARGET osmesa)
endif()
find_package(PNG QUIET)
if(NOT VP_OSMESA_FOUND OR NOT PNG_FOUND)
  message(WARNING "tests/render SKIPPED: needs OSMesa (libosmesa6-dev) and libpng (libpng-dev)")
  return()
endif()

set(_vp_render_dir ${PROJECT_SOURCE_DIR}/tools/vertexpipe)
vertexpipe_add_test(vertexpipe_render_tests
  SOURCES test_render.cpp ${_vp_render_dir}/render_image.cpp ${_vp_render_dir}/render_gl.cpp
          ${_vp_render_dir}/render_scene.cpp
  LIBS vertexpipe_meshdata PkgConfig::VP_OSMESA PNG::PNG
  LABELS render)
target_include_directories(vertexpipe_render_tests PRIVATE ${_vp_render_dir})

# Mesa is not built with AddressSanitizer: LeakSanitizer reports allocations that Mesa and LLVM
# keep until exit (driver screens, JIT state) as leaks, with stacks inside libOSMesa/libLLVM
# that no code of ours can free. The suppressions match only leaks allocated inside those
# libraries, so a leak in our code still fails the test (detect_leaks=0 would hide it).
set_tests_properties(vertexpipe_render_tests PROPERTIES ENVIRONMENT
  "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
