#!/usr/bin/env bash
# Installs dependencies, builds with warnings as errors, and runs the whole test suite through ctest.
# This is the command README calls the test command; .ci/run calls exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
bash packaging/install-deps.sh
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
cmake --preset ci
cmake --build --preset ci
ctest --preset ci
