# SPDX-License-Identifier: MIT
# vertexpipe-bench: timers, roofline micro-kernels, the naive baseline, reports.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# Everything but main() is a library, so that tests/bench can check the accuracy rules and the
# choice of meshes without running a benchmark.
add_library(vertexpipe_bench_core STATIC
  cases.cpp workload.cpp sections.cpp naive.cpp pool.cpp timer.cpp machine.cpp report.cpp
  rounds.cpp engine.cpp morph.cpp influences.cpp roofline.cpp roofline_scalar.cpp)
target_include_directories(vertexpipe_bench_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vertexpipe_bench_core PUBLIC
  vertexpipe::vertexpipe vertexpipe_reference vertexpipe_meshdata vertexpipe_metrics
  nlohmann_json::nlohmann_json Threads::Threads PRIVATE vertexpipe_warnings)

add_executable(vertexpipe-bench main.cpp)
target_link_libraries(vertexpipe-bench PRIVATE vertexpipe_bench_core CLI11::CLI11
                      vertexpipe_warnings)

# The roofline's SIMD micro-kernels: one translation unit per ISA with that ISA's flags,
# called only where vertexpipe::isaSupported() says the CPU runs it.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" AND NOT MSVC)
  foreach(_entry "sse41=-msse4.1" "avx2=-mavx2 -mfma" "avx512=-mavx512f")
    string(REPLACE "=" ";" _entry "${_entry}")
    list(GET _entry 0 _isa)
    list(GET _entry 1 _flags)
    separate_arguments(_flags UNIX_COMMAND "${_flags}")
    target_sources(vertexpipe_bench_core PRIVATE roofline_${_isa}.cpp)
    set_source_files_properties(roofline_${_isa}.cpp PROPERTIES COMPILE_OPTIONS "${_flags}")
  endforeach()
  target_compile_definitions(vertexpipe_bench_core PRIVATE VERTEXPIPE_BENCH_X86_KERNELS=1)
endif()

# --peer ozz: ozz-animation's SkinningJob in the same process (off by default; peer_ozz.cmake).
if(VERTEXPIPE_BENCH_OZZ)
  include(${CMAKE_CURRENT_SOURCE_DIR}/peer_ozz.cmake)
endif()

# Scene files, when the I/O library is part of the build.
if(TARGET vertexpipe_io)
  target_link_libraries(vertexpipe-bench PRIVATE vertexpipe_io)
  target_compile_definitions(vertexpipe-bench PRIVATE VERTEXPIPE_BENCH_HAVE_IO=1)
endif()

# What the JSON and CSV report as the build: type and flags of this configuration.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _vp_build_type)
set(_vp_bench_flags "${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_vp_build_type}}")
string(STRIP "${_vp_bench_flags}" _vp_bench_flags)
target_compile_definitions(vertexpipe_bench_core PRIVATE
  "VERTEXPIPE_BENCH_FLAGS=\"${_vp_bench_flags}\"")
