#!/usr/bin/env bash
# Quick start, command 2: set everything up, then run every test — the Release build and the
# sanitizer build (address + undefined).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh build
(cd build && ctest --output-on-failure -j"$(nproc)")
# LibTorch is left out of the sanitizer build (its prebuilt libraries are not instrumented, and
# it doubles the build time); the TorchScript backend is tested in the Release build above.
scripts/setup.sh build-asan -DG2N_SANITIZE=ON -DG2N_BUILD_BENCH=OFF -DG2N_WITH_TORCH=OFF
(cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --output-on-failure -j"$(nproc)" -LE browser)
