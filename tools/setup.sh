#!/usr/bin/env bash
# Installs what anyrig needs on a fresh Debian machine (as root, or with sudo) and builds it
# into build/. Safe to run again: it installs only what is missing and rebuilds what changed.
# Arguments are passed to CMake's configure step (tools/test.sh passes -DANYRIG_WERROR=ON).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  cmake g++ make                    # toolchain
  libeigen3-dev                     # the CPU (reference) backend
  nlohmann-json3-dev                # model files and --json reports
  libcli11-dev                      # command-line parsing
  libgtest-dev libbenchmark-dev     # tests and benchmarks
  libvulkan-dev glslang-tools       # the Vulkan backend: loader and headers, GLSL -> SPIR-V
  mesa-vulkan-drivers               # lavapipe: a Vulkan device on machines without a GPU
  vulkan-validationlayers           # the Khronos validation layer, on in the tests
  vulkan-tools                      # vulkaninfo, for diagnosing the device
  blender python3                   # the test that the generated BVH imports in Blender
  libcairo2-dev pkg-config          # the figures of anyrig reproduce --plots
  libtinygltf-dev                   # glTF rigs in and out (header-only, compiled in src/rig/tinygltf.cpp)
  libjs-three                       # three.js and its loaders, inlined in anyrig preview pages
  python3-numpy                     # Blender's glTF add-on imports numpy (the glTF import test)
  nodejs chromium                   # the glTF test's other clients: three.js in Node, the preview page in a browser
  clang libclang-rt-14-dev          # the fuzz targets (libFuzzer) of tools/test.sh
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$(nproc)"
