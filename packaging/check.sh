#!/usr/bin/env bash
# Installs dependencies, builds with warnings as errors, and runs the whole test suite through ctest,
# then the engine's threading tests again under ThreadSanitizer.
# This is the command README calls the test command; .ci/run calls exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
bash packaging/install-deps.sh
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
cmake --preset ci
cmake --build --preset ci
ctest --preset ci
# Pipelined frames and parameter updates from other threads (suppressions: tests/sanitizers/tsan.supp).
cmake --preset tsan
cmake --build --preset tsan
ctest --preset tsan
