#!/usr/bin/env bash
# Quick start: install dependencies, build, and run Parallax on the bundled sample clip.
# With a display it opens the GUI on the sample; without one it runs parallax-cli and says where the results are.
set -euo pipefail
cd "$(dirname "$0")/.."
bash packaging/install-deps.sh
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
cmake --preset release
cmake --build --preset release
if [ -n "${DISPLAY:-}" ]; then
  echo "opening the Parallax GUI on the sample clip"
  exec build/release/bin/parallax sample: --config samples/sample-flight.yaml
else
  echo "no display: running the headless engine on the sample clip"
  build/release/bin/parallax-cli run --source sample: --config samples/sample-flight.yaml --out out/sample
fi
