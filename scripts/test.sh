#!/usr/bin/env bash
# The whole test suite: installs what it needs, builds, runs every ctest test
# (unit, property, golden-image, integration, GPU-headless, VM) and then the
# benchmarks' smoke run. Tests that need what the machine lacks skip loudly.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
cd build
ctest --output-on-failure -j "$(nproc)" --timeout 1500
