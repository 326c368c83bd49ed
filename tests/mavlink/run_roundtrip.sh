#!/usr/bin/env bash
# run_roundtrip.sh CLI SOURCE_DIR SCRATCH: fly on a generated clip, decoded by node-mavlink. Exit 77 = skipped.
set -euo pipefail
cli=$1 src=$2 tmp=$3
if ! command -v node >/dev/null || [ ! -d "$src/tests/mavlink/node_modules/node-mavlink" ]; then
  echo "SKIP: node or node-mavlink missing (packaging/install-deps.sh installs them into tests/mavlink)"; exit 77
fi
rm -rf "$tmp" && mkdir -p "$tmp" && cd "$tmp"
confirm=2 hold=2  # the sector filter on, both halves, so that the decoder's re-implementation checks it
"$cli" sample --out clip --frames 40 >/dev/null
"$cli" export --config "$src/samples/sample-flight.yaml" --calibration clip/calibration.yaml --out bundle \
  --set mavlink.obstacle_distance_3d=true --set mavlink.sector_confirm_frames=$confirm --set mavlink.sector_hold_frames=$hold >/dev/null
NODE_PATH="$src/tests/mavlink/node_modules" node "$src/tests/mavlink/fly_roundtrip.cjs" "$cli" bundle sample:clip clip $confirm $hold
