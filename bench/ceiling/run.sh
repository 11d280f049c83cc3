#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds and times every blend read pattern of README.md on core 1 (taskset); needs python3,
# g++ and a CPU with AVX-512F (the avx512 rows) and AVX2 + FMA (the avx2 rows).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%-34s %6s %12s %18s\n' pattern lanes "loads/block" "cycles/block"
row() {
  local name=$1 lanes=$2 loads=$3; shift 3
  python3 "$here/blend_mix.py" "$@" > "$work/$name.S"
  g++ -O2 "$here/main.cpp" "$work/$name.S" -o "$work/$name"
  printf '%-34s %6s %12s %18s\n' "$name" "$lanes" "$loads" "$(taskset -c 1 "$work/$name")"
}
# loads per block: lanes x 4 influences x (offset + broadcast + chunks) x passes
row avx512-positions 16 192 avx512 positions 1
row avx512-positions-no-offsets 16 128 avx512 positions 1 no-offsets
row avx512-positions-no-broadcasts 16 128 avx512 positions 1 no-broadcasts
row avx512-positions-chunks-only 16 64 avx512 positions 1 no-offsets no-broadcasts
row avx512-full 16 256 avx512 full 1
row avx512-full-no-offsets 16 192 avx512 full 1 no-offsets
row avx512-full-no-broadcasts 16 192 avx512 full 1 no-broadcasts
row avx512-full-chunks-only 16 128 avx512 full 1 no-offsets no-broadcasts
row avx2-full-3-passes 8 288 avx2 1 3
row avx2-full-1-pass 8 160 avx2 3 1
row sse41-full-2-passes 4 160 sse41 3 2
row sse41-full-1-pass 4 128 sse41 6 1
