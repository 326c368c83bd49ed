#!/usr/bin/env bash
# Installs dependencies, builds with warnings as errors, and runs the whole test suite through ctest; then the
# whole suite again under AddressSanitizer + UndefinedBehaviorSanitizer (Debug), the engine's threading
# tests under ThreadSanitizer, and the engine cross-compiled for arm64 with its unit tests under qemu-user
# (PARALLAX_SKIP_ARM64=1 skips that last stage). This is the command README calls the test command; .ci/run calls exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
bash packaging/install-deps.sh
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
step() { echo "check: $1 ($(( $(date +%s) - start )) s)"; }
start=$(date +%s)
cmake --preset ci
cmake --build --preset ci
ctest --preset ci
step "release suite passed"
# Every test but the soak and the package build, with ASan + UBSan + LeakSanitizer (tests/sanitizers/lsan.supp).
cmake --preset debug-asan
cmake --build --preset debug-asan
ctest --preset debug-asan
step "AddressSanitizer suite passed"
# Pipelined frames and parameter updates from other threads (suppressions: tests/sanitizers/tsan.supp).
cmake --preset tsan
cmake --build --preset tsan
ctest --preset tsan
step "ThreadSanitizer tests passed"
# The drone's engine: core + parallax-cli cross-compiled for arm64, unit tests under qemu (Cortex-A72, NEON).
if [ "${PARALLAX_SKIP_ARM64:-0}" != 1 ]; then
  # The arm64 build's parity test also compares its obstacles.jsonl with the release build's, byte for byte.
  PARALLAX_PARITY_REFERENCE="$PWD/build/ci/tests/cli/tmp/parity/desk" bash packaging/arm64/cross-check.sh build/arm64
  step "arm64 cross build and its tests under qemu passed"
fi
