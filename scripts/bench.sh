#!/usr/bin/env bash
# Installs what is missing, builds in Release and runs the benchmark on the default scene.
# Extra arguments go to vertexpipe-bench (try --help).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DVERTEXPIPE_BUILD_TESTS=OFF >/dev/null
cmake --build build/release -j "$(nproc)"
exec build/release/bench/vertexpipe-bench "$@"
