# SPDX-License-Identifier: MIT
# The per-ISA stages. Each kernel_<isa>.cpp is the stage bodies instantiated over one lane type
# and compiled with that ISA's flags only, as object libraries folded into vertexpipe. The
# scalar one is always built; the SIMD ones unless VERTEXPIPE_SCALAR_ONLY, each only if the
# compiler takes its flags. -ffp-contract=off everywhere: FMA is used only where a lane type's
# madd() asks for it, never where the compiler would contract on its own (deterministic mode).
include(CheckCXXCompilerFlag)

# vertexpipe_isa_<isa> is the table (baseline flags: it only copies pointers); the parts hold
# the stages with the ISA's flags: vertexpipe_isa_<isa>_k<n> transform variant n (0..4
# influences, 5 the run-time count of 5..8),
# vertexpipe_isa_<isa>_shading the stages after it (part numbers as in kernel_slices.h).
function(vertexpipe_kernel_library isa)
  cmake_parse_arguments(ARG "" "" "FLAGS" ${ARGN})
  set(parts table)
  foreach(influences RANGE 5)
    list(APPEND parts k${influences})
  endforeach()
  list(APPEND parts shading)
  foreach(part IN LISTS parts)
    if(part STREQUAL "table")
      set(target vertexpipe_isa_${isa})
    else()
      set(target vertexpipe_isa_${isa}_${part})
    endif()
    add_library(${target} OBJECT kernel_${isa}.cpp)
    target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_compile_features(${target} PRIVATE cxx_std_17)
    # Aligned functions and loops: the top-level CMakeLists.txt says why.
    target_compile_options(${target} PRIVATE -ffp-contract=off ${VERTEXPIPE_ALIGNED_CODE_FLAGS})
    if(VERTEXPIPE_SANITIZE AND NOT VERTEXPIPE_SANITIZE_KERNELS)
      target_compile_options(${target} PRIVATE -fno-sanitize=all)
    endif()
    if(part STREQUAL "shading")
      set(number 6)
    elseif(NOT part STREQUAL "table")
      string(SUBSTRING ${part} 1 -1 number)
    endif()
    if(NOT part STREQUAL "table")
      target_compile_options(${target} PRIVATE ${ARG_FLAGS})
      target_compile_definitions(${target} PRIVATE VERTEXPIPE_KERNEL_PART=${number})
    endif()
    target_link_libraries(${target} PRIVATE vertexpipe_warnings)
    set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    if(VERTEXPIPE_SHARED)
      set_target_properties(${target} PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                 VISIBILITY_INLINES_HIDDEN ON)
    endif()
    target_sources(vertexpipe PRIVATE $<TARGET_OBJECTS:${target}>)
  endforeach()
endfunction()

vertexpipe_kernel_library(scalar)

if(NOT VERTEXPIPE_SCALAR_ONLY)
  set(_vp_isas sse41 avx2)
  set(_vp_flags_sse41 -msse4.1)
  set(_vp_flags_avx2 -mavx2 -mfma)
  if(VERTEXPIPE_ENABLE_AVX512)
    list(APPEND _vp_isas avx512)
    # -mfma: the half-vector (256-bit) multiply-adds of the AVX-512 blend. Every AVX-512F CPU
    # has FMA, and the plan picks AVX-512 only where AVX2 and FMA are present too (cpu.cpp).
    # GCC 12's own _mm512_undefined_ps() trips -W(maybe-)uninitialized once inlined (GCC bug
    # 105593), which -Werror turns into a build failure; the warning says nothing about our code.
    set(_vp_flags_avx512 -mavx512f -mfma
        $<$<CXX_COMPILER_ID:GNU>:-Wno-uninitialized$<SEMICOLON>-Wno-maybe-uninitialized>)
  endif()
  foreach(isa IN LISTS _vp_isas)
    set(CMAKE_REQUIRED_QUIET ON)
    # Every ISA flag must be accepted (the generator-expression warning switches are not checked).
    set(_vp_check ${_vp_flags_${isa}})
    list(FILTER _vp_check EXCLUDE REGEX "^\\$<")
    list(JOIN _vp_check " " _vp_flag_string)
    check_cxx_compiler_flag("${_vp_flag_string}" VERTEXPIPE_COMPILER_HAS_${isa})
    if(VERTEXPIPE_COMPILER_HAS_${isa})
      vertexpipe_kernel_library(${isa} FLAGS ${_vp_flags_${isa}})
      string(TOUPPER ${isa} _vp_upper)
      target_compile_definitions(vertexpipe PRIVATE VERTEXPIPE_HAVE_${_vp_upper}=1)
    else()
      message(STATUS "vertexpipe: the compiler lacks ${_vp_flags_${isa}}: no ${isa} kernel")
    endif()
  endforeach()
endif()
