#!/usr/bin/env bash
# Installs dependencies, builds with warnings as errors, and runs the whole test suite through ctest; then the
# whole suite again under AddressSanitizer + UndefinedBehaviorSanitizer (Debug), and the engine's threading
# tests under ThreadSanitizer. This is the command README calls the test command; .ci/run calls exactly this.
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
