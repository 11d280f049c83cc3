# SPDX-License-Identifier: MIT
# Install rules (VERTEXPIPE_INSTALL): the public headers, the library, the scalar reference
# pipeline (vertexpipe::reference, reference.h: the oracle an engine can check its own use of the
# library against), the CMake package (find_package(vertexpipe)) and a pkg-config file, in the
# component "vertexpipe", so `cmake --install <build> --component vertexpipe` installs the
# library alone; and the `vertexpipe` command-line tool, when it is built
# (VERTEXPIPE_BUILD_TOOLS), in the component "tools". `cmake --install <build>` installs both.
# The per-ISA kernels are object files inside the library and their flags are private: a
# consumer compiles with no special options.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(_vp_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/vertexpipe)

install(DIRECTORY include/vertexpipe DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT vertexpipe
        FILES_MATCHING PATTERN "*.h")

install(TARGETS vertexpipe vertexpipe_reference EXPORT vertexpipeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT vertexpipe
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT vertexpipe
                NAMELINK_COMPONENT vertexpipe
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT vertexpipe
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT vertexpipeTargets NAMESPACE vertexpipe:: DESTINATION ${_vp_cmake_dir}
        COMPONENT vertexpipe)

# glm::glm is part of the public interface (vertexpipe.h uses glm::mat4); Threads is a private
# link of the static library that the consumer's link line still needs.
file(WRITE ${PROJECT_BINARY_DIR}/vertexpipeConfig.cmake
"# SPDX-License-Identifier: MIT
# vertexpipe package: provides the imported targets vertexpipe::vertexpipe and
# vertexpipe::reference (the scalar reference pipeline of reference.h).
include(CMakeFindDependencyMacro)
find_dependency(glm CONFIG)
find_dependency(Threads)
include(\${CMAKE_CURRENT_LIST_DIR}/vertexpipeTargets.cmake)
")
# 0.x releases break the API between minor versions, so only the same minor version matches.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vertexpipeConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vertexpipeConfig.cmake
              ${PROJECT_BINARY_DIR}/vertexpipeConfigVersion.cmake
        DESTINATION ${_vp_cmake_dir} COMPONENT vertexpipe)

# pkg-config: the prefix is found relative to the .pc file, so the install stays relocatable.
file(RELATIVE_PATH VERTEXPIPE_PC_PREFIX_FROM_PCDIR
     /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" VERTEXPIPE_PC_PREFIX_FROM_PCDIR "${VERTEXPIPE_PC_PREFIX_FROM_PCDIR}")
set(VERTEXPIPE_PC_CFLAGS "")
if(VERTEXPIPE_SHARED)
  set(VERTEXPIPE_PC_CFLAGS " -DVERTEXPIPE_SHARED")
endif()
set(VERTEXPIPE_PC_LIBS_PRIVATE "${CMAKE_THREAD_LIBS_INIT}")
configure_file(${CMAKE_CURRENT_LIST_DIR}/vertexpipe.pc.in ${PROJECT_BINARY_DIR}/vertexpipe.pc
               @ONLY)
configure_file(${CMAKE_CURRENT_LIST_DIR}/vertexpipe-reference.pc.in
               ${PROJECT_BINARY_DIR}/vertexpipe-reference.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/vertexpipe.pc ${PROJECT_BINARY_DIR}/vertexpipe-reference.pc
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT vertexpipe)

# The tool links the mesh I/O statically and uses the system's OpenMesh, Assimp (and, with the
# renderer, OSMesa and libpng) shared libraries. Linked against a shared vertexpipe, it finds
# the one the "vertexpipe" component installs through a relative RPATH, so the prefix can move.
if(TARGET vertexpipe_tool)
  install(TARGETS vertexpipe_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT tools)
  if(VERTEXPIPE_SHARED)
    file(RELATIVE_PATH _vp_bin_to_lib /${CMAKE_INSTALL_BINDIR} /${CMAKE_INSTALL_LIBDIR})
    set_target_properties(vertexpipe_tool PROPERTIES INSTALL_RPATH "$ORIGIN/${_vp_bin_to_lib}")
  endif()
endif()
