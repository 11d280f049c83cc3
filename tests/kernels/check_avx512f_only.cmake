# SPDX-License-Identifier: MIT
# cmake -DOBJDUMP=... -DOBJECTS="a.o|b.o|..." -P check_avx512f_only.cmake
# Fails if any instruction of the objects is a 128- or 256-bit packed operation on xmm16-31 or
# ymm16-31, which only AVX-512VL encodes.
if(NOT OBJDUMP OR NOT EXISTS "${OBJDUMP}")
  message(FATAL_ERROR "objdump not found (CMAKE_OBJDUMP='${OBJDUMP}'): cannot check the kernels")
endif()
string(REPLACE "|" ";" objects "${OBJECTS}")
list(LENGTH objects count)
if(count EQUAL 0)
  message(FATAL_ERROR "no AVX-512 kernel objects given")
endif()
set(instructions 0)
foreach(object IN LISTS objects)
  execute_process(COMMAND "${OBJDUMP}" -d --no-show-raw-insn "${object}"
                  OUTPUT_VARIABLE listing RESULT_VARIABLE status)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "objdump failed on ${object}")
  endif()
  string(REGEX MATCHALL "\n[ ]*[0-9a-f]+:\t" lines "${listing}")
  list(LENGTH lines n)
  math(EXPR instructions "${instructions} + ${n}")
  # Candidates: instructions naming xmm16-31 or ymm16-31. Those with a zmm operand are 512-bit
  # (AVX-512F, e.g. vinsertf64x4 of a ymm16 into a zmm), and scalar ones (..ss, ..sd, vmovd,
  # vmovq, vinsertps, vextractps) are AVX-512F on every register: the others are 128- or
  # 256-bit packed operations, which AVX-512F alone cannot encode on those registers.
  string(REGEX MATCHALL "[^\n]*%[xy]mm(1[6-9]|2[0-9]|3[01])[^\n]*" candidates "${listing}")
  foreach(line IN LISTS candidates)
    if(line MATCHES "%zmm")
      continue()
    endif()
    string(REGEX MATCH "\t(v[a-z0-9]+)" mnemonic "${line}")
    set(mnemonic "${CMAKE_MATCH_1}")
    if(mnemonic MATCHES "(ss|sd)$" OR mnemonic MATCHES "^(vmovd|vmovq|vinsertps|vextractps)$")
      continue()
    endif()
    message(FATAL_ERROR "${object}: an instruction that needs AVX-512VL:${line}")
  endforeach()
endforeach()
if(instructions LESS 1000)
  message(FATAL_ERROR "only ${instructions} instructions in ${count} objects: not the kernels?")
endif()
message(STATUS "${count} AVX-512 kernel objects, ${instructions} instructions, none needs AVX-512VL")
