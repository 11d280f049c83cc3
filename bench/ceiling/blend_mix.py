#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes the x86-64 assembly of one blend read pattern (see README.md in this directory).

One loop iteration is one block of `lanes` vertices with 4 influences: for each lane and
influence, the record offset read as a 32-bit scalar, the weight broadcast from memory, and one
multiply-add per record chunk with the chunk as its memory operand, exactly the instruction mix
of version 0.1's blend (src/kernels/fused_body.h, since replaced by the stages), minus the transposes and the SoA math. The
accumulators are rotated so that no chain limits the rate: what is left is the cost of the
reads and the multiply-adds themselves.

usage: blend_mix.py ISA CHUNKS PASSES [no-offsets] [no-broadcasts] > pattern.S
  ISA     avx512 (16 lanes), avx2 (8), sse41 (4)
  CHUNKS  record chunks per lane per pass; for avx512, "full" = one 64-byte and one 32-byte
          chunk (the 24-float record with normals), "positions" = one 64-byte chunk
  PASSES  passes over the lanes (each reads the offsets and weights again, as fused_body.h's
          blendPass does when the accumulators do not fit the register file)
"""
import sys

isa, chunks, passes = sys.argv[1], sys.argv[2], int(sys.argv[3])
no_offsets = 'no-offsets' in sys.argv[4:]
no_broadcasts = 'no-broadcasts' in sys.argv[4:]
lanes = {'avx512': 16, 'avx2': 8, 'sse41': 4}[isa]
influences = 4
index_registers = [('eax', 'rax'), ('r9d', 'r9'), ('r10d', 'r10'), ('r11d', 'r11')]

if isa == 'avx512':
    # (register prefix, bytes) per chunk. As in lane_avx512.h, registers used at 256 bits are
    # ymm0-15 (ymm16-31 would need AVX-512VL): full accumulators zmm16-23, half accumulators
    # ymm0-7, weights zmm8-15.
    parts = [('zmm', 64)] if chunks == 'positions' else [('zmm', 64), ('ymm', 32)]
    accumulators, weight_base = 8, 8
else:
    width = 'ymm' if isa == 'avx2' else 'xmm'
    parts = [(width, lanes * 4)] * int(chunks)
    accumulators, weight_base = 12, 15  # 12 accumulators, the weight in register 15

lines = ['.intel_syntax noprefix', '.text', '.globl blend_mix', '.type blend_mix, @function',
         # rdi = iterations, rsi = offsets (u32 [4][16]), rdx = weights (f32 [4][16]),
         # rcx = palette (records 128 bytes apart)
         'blend_mix:', 'xor r8d, r8d', '1:']
chain = 0
for p in range(passes):
    for lane in range(lanes):
        weight = weight_base + (lane % 8 if isa == 'avx512' else 0)
        for j in range(influences):
            r32, r64 = index_registers[j]
            slot = 4 * (16 * j + lane)
            if no_offsets:
                base = f'rcx + {128 * ((lane * influences + j) % 64)}'
            else:
                lines.append(f'mov {r32}, dword ptr [rsi + {slot}]')
                base = f'rcx + {r64}*4'
            if no_broadcasts:
                weight = 15 if isa == 'avx512' else 14  # whatever the register holds
            else:
                lines.append(f'vbroadcastss zmm{weight}, dword ptr [rdx + {slot}]'
                             if isa == 'avx512' else
                             f'vbroadcastss {parts[0][0]}{weight}, dword ptr [rdx + {slot}]')
            offset = 0
            for c, (reg, size) in enumerate(parts):
                chunk_offset = offset + (p * len(parts) * size if isa != 'avx512' else 0)
                if isa == 'avx512':
                    acc = 16 + lane % 8 if c == 0 else lane % 8
                else:
                    acc = chain % accumulators
                    chain += 1
                lines.append(f'vfmadd231ps {reg}{acc}, {reg}{weight}, '
                             f'{"zmm" if size == 64 else reg}word ptr [{base} + {chunk_offset}]')
                offset += size
lines += ['inc r8', 'cmp r8, rdi', 'jb 1b', 'vzeroupper', 'ret',
          '.section .note.GNU-stack,"",@progbits']
print('\n'.join(lines))
