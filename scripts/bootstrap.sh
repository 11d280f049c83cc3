#!/usr/bin/env bash
# Installs every Debian 12 package the build, the tests, the benchmark and the tools need.
# Idempotent and quiet when everything is already there; needs root (or sudo) only to install.
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config
  libglm-dev                       # public matrix types, reference kernels
  libopenmesh-dev                  # mesh I/O (tools, tests, bench)
  libassimp-dev                    # skinned meshes (FBX, Collada, .x), in a child process
  libtinygltf-dev                  # glTF 2.0 (header only: compiled into vertexpipe_io)
  libgtest-dev libgmock-dev        # tests
  libcli11-dev                     # command-line parsing (bench, tool)
  nlohmann-json3-dev               # scene files
  libosmesa6-dev libpng-dev        # off-screen OpenGL rendering, PNG output
  gnuplot-nox                      # bench --plot
  clang libclang-rt-14-dev         # libFuzzer targets, second compiler
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "bootstrap: installing ${missing[*]}" >&2
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
