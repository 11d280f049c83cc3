#!/usr/bin/env bash
# The whole test suite: installs what is missing, then builds and runs the tests in five
# configurations: the normal build (warnings as errors, every ISA this CPU has), AddressSanitizer
# plus UndefinedBehaviorSanitizer, the scalar-only build, ThreadSanitizer over the threaded
# tests, and the libFuzzer targets (clang) each run for a bounded time. .ci/run calls exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh

jobs=$(nproc)
# run_leg NAME "CTEST ARGS" CMAKE ARGS...: configure, build and test one configuration.
run_leg() {
  local name=$1 ctest_args=$2; shift 2
  echo "=== test leg: ${name} ==="
  local start=$SECONDS
  cmake -S . -B "build/${name}" -G Ninja -DVERTEXPIPE_WERROR=ON "$@" >/dev/null
  cmake --build "build/${name}" -j "${jobs}"
  # shellcheck disable=SC2086 # ctest_args is a list of words
  ctest --test-dir "build/${name}" --output-on-failure -j "${jobs}" ${ctest_args}
  echo "=== test leg ${name}: $((SECONDS - start)) s ==="
}

# Line tables only (-g1) and assertions on (no NDEBUG): full debug info for the stage
# instantiations costs build time and buys nothing a failing test needs. The measuring tools
# built on request only (port_limits, blend_floor, format_floor) are built here too, so that
# they keep compiling warning-free; they have no tests (their output is timings).
run_leg test "" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1" \
  "-DVERTEXPIPE_TOOLS=vertexpipe;accuracy;tessellation;port_limits;blend_floor;format_floor"
# The plan, the loaders, the tools and every test under ASan+UBSan, with every ISA's stages.
# The stage objects themselves are built uninstrumented (VERTEXPIPE_SANITIZE_KERNELS=OFF:
# instrumented, they take 560 CPU seconds, half of this leg, and the whole command past 20
# minutes on two cores); the guard-page tests check their bounds in every leg, and the fuzz leg
# runs the scalar stages instrumented. -O1 halves the build; the consumer projects (packaging,
# checked in the leg above) are not built again, nor are the accuracy and tessellation tools,
# which no test runs (the leg above builds them with warnings as errors).
run_leg sanitize "-LE consumer" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" "-DVERTEXPIPE_SANITIZE=address;undefined" \
  -DVERTEXPIPE_SANITIZE_KERNELS=OFF -DVERTEXPIPE_BUILD_BENCH=OFF -DVERTEXPIPE_TOOLS=vertexpipe
# The portable kernel alone, as a machine without SSE4.1 would run it: kernels, plan, reference
# and accuracy suites. The loaders do not depend on the ISA and ran above: neither the mesh I/O
# library nor its tests are built here (VERTEXPIPE_BUILD_IO=OFF).
run_leg scalar "-LE consumer" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1" -DVERTEXPIPE_SCALAR_ONLY=ON \
  -DVERTEXPIPE_BUILD_BENCH=OFF -DVERTEXPIPE_BUILD_TOOLS=OFF -DVERTEXPIPE_BUILD_IO=OFF

# ThreadSanitizer over the tests labelled `threads` (many poses of one plan on eight threads,
# runParallel): only those executables are built, scalar stages only (the stages are pure
# functions of their block; what TSan checks is the plan, the poses and the thread code).
echo "=== test leg: tsan ==="
tsan_start=$SECONDS
cmake -S . -B build/tsan -G Ninja -DVERTEXPIPE_WERROR=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DVERTEXPIPE_SANITIZE=thread \
  -DVERTEXPIPE_SCALAR_ONLY=ON -DVERTEXPIPE_BUILD_BENCH=OFF -DVERTEXPIPE_BUILD_TOOLS=OFF >/dev/null
cmake --build build/tsan --target vertexpipe_pose_tests vertexpipe_plan_tests -j "${jobs}"
TSAN_OPTIONS="halt_on_error=1" ctest --test-dir build/tsan -L '^threads$' --output-on-failure \
  -j "${jobs}"
echo "=== test leg tsan: $((SECONDS - tsan_start)) s ==="

# Fuzz leg (docs/fuzzing.md): clang + libFuzzer + ASan/UBSan. Only the fuzz targets and what
# they link are built, and each runs for VERTEXPIPE_FUZZ_SECONDS from its seed corpus and its
# regressions. Scalar kernels only: clang's ASan makes each SIMD kernel file minutes to build,
# and the sanitizer leg above already runs the SIMD kernels under ASan.
echo "=== test leg: fuzz ==="
fuzz_start=$SECONDS
cmake -S . -B build/fuzz -G Ninja -DVERTEXPIPE_WERROR=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCMAKE_CXX_COMPILER=clang++ -DVERTEXPIPE_BUILD_FUZZERS=ON -DVERTEXPIPE_SCALAR_ONLY=ON \
  -DVERTEXPIPE_BUILD_BENCH=OFF -DVERTEXPIPE_BUILD_TOOLS=OFF >/dev/null
cmake --build build/fuzz --target vertexpipe_fuzzers -j "${jobs}"
ctest --test-dir build/fuzz -L '^fuzz$' --output-on-failure -j "${jobs}"
echo "=== test leg fuzz: $((SECONDS - fuzz_start)) s ==="
