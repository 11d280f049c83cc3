#!/usr/bin/env bash
# The whole test suite: installs what is missing, then builds and runs the tests in three
# configurations: the normal build (warnings as errors, every ISA this CPU has), AddressSanitizer
# plus UndefinedBehaviorSanitizer, and the scalar-only build. .ci/run calls exactly this.
# A fourth leg builds the libFuzzer targets with clang and runs each for a bounded time.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh

jobs=$(nproc)
run_leg() {
  local name=$1; shift
  echo "=== test leg: ${name} ==="
  cmake -S . -B "build/${name}" -G Ninja -DVERTEXPIPE_WERROR=ON "$@" >/dev/null
  cmake --build "build/${name}" -j "${jobs}"
  ctest --test-dir "build/${name}" --output-on-failure -j "${jobs}"
}

run_leg test -DCMAKE_BUILD_TYPE=RelWithDebInfo
run_leg sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DVERTEXPIPE_SANITIZE=address;undefined" \
  -DVERTEXPIPE_BUILD_BENCH=OFF
run_leg scalar -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVERTEXPIPE_SCALAR_ONLY=ON \
  -DVERTEXPIPE_BUILD_BENCH=OFF

# Fuzz leg (docs/fuzzing.md): clang + libFuzzer + ASan/UBSan. Only the fuzz targets and what
# they link are built, and each runs for VERTEXPIPE_FUZZ_SECONDS from its seed corpus and its
# regressions. Scalar kernels only: clang's ASan makes each SIMD kernel file minutes to build,
# and the sanitizer leg above already runs the SIMD kernels under ASan.
echo "=== test leg: fuzz ==="
cmake -S . -B build/fuzz -G Ninja -DVERTEXPIPE_WERROR=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ -DVERTEXPIPE_BUILD_FUZZERS=ON -DVERTEXPIPE_SCALAR_ONLY=ON \
  -DVERTEXPIPE_BUILD_BENCH=OFF -DVERTEXPIPE_BUILD_TOOLS=OFF >/dev/null
cmake --build build/fuzz --target vertexpipe_fuzzers -j "${jobs}"
ctest --test-dir build/fuzz -L '^fuzz$' --output-on-failure -j "${jobs}"
