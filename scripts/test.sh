#!/usr/bin/env bash
# The whole test suite: installs what is missing, then builds and runs the tests in three
# configurations: the normal build (warnings as errors, every ISA this CPU has), AddressSanitizer
# plus UndefinedBehaviorSanitizer, and the scalar-only build. .ci/run calls exactly this.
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
