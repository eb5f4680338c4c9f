#!/usr/bin/env bash
# Installs, builds and runs every test (GoogleTest through CTest). Vulkan tests run on the
# first Vulkan device (lavapipe where there is no GPU) with the Khronos validation layer on.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 900
