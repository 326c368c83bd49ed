#!/usr/bin/env bash
# The engine on arm64: cross-compiles core, parallax-cli and their tests with Debian 12's cross compiler against
# an arm64 sysroot, then runs the unit tests and the CLI under qemu-user (Cortex-A72: NEON, the Highway target a
# Raspberry Pi 4 class computer dispatches to). No GUI: the drone runs the headless engine only.
#   bash packaging/arm64/cross-check.sh [BUILD_DIR]      (default build/arm64)
# The sysroot (Debian 12 arm64 -dev packages: about 470 packages, 1.5 GB unpacked) is made once with debootstrap's first stage (download
# and unpack only, nothing runs) into $PARALLAX_ARM64_SYSROOT (default ~/.cache/parallax/arm64-sysroot).
# With PARALLAX_PARITY_REFERENCE=DIR (packaging/check.sh gives the release build's) the parity test also compares
# the arm64 build's obstacles.jsonl with DIR/obstacles.jsonl byte for byte: the drone computes what the desk does.
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$here/build/arm64}"
sysroot="${PARALLAX_ARM64_SYSROOT:-$HOME/.cache/parallax/arm64-sysroot}"
packages=libopencv-dev,libyaml-cpp-dev,libhwy-dev,libssl-dev,libgtest-dev,libeigen3-dev,libcli11-dev,nlohmann-json3-dev

for tool in aarch64-linux-gnu-g++ qemu-aarch64 debootstrap; do
  command -v "$tool" >/dev/null || { echo "cross-check: $tool missing (bash packaging/install-deps.sh --arm64)"; exit 1; }
done

if [ ! -f "$sysroot/.parallax-sysroot-ok" ]; then
  echo "cross-check: making the arm64 sysroot in $sysroot (first time only)"
  rm -rf "$sysroot"
  debootstrap --foreign --arch=arm64 --variant=minbase --include="$packages" bookworm "$sysroot" http://deb.debian.org/debian
  # The first stage unpacks only the base system; the other packages it downloaded are unpacked here (their
  # maintainer scripts would need to run on arm64, and a sysroot does not need them).
  for deb in "$sysroot"/var/cache/apt/archives/*.deb; do dpkg-deb -x "$deb" "$sysroot"; done
  rm -f "$sysroot"/var/cache/apt/archives/*.deb
  # Absolute symlinks inside the sysroot would point into the host: make them relative.
  find "$sysroot" -type l -lname '/*' | while read -r link; do
    target="$(readlink "$link")"
    ln -sfn "$(realpath -m --relative-to="$(dirname "$link")" "$sysroot$target")" "$link"
  done
  # What update-alternatives would have linked (BLAS and LAPACK, which OpenCV's libraries need).
  for lib in "$sysroot"/usr/lib/aarch64-linux-gnu/{blas,lapack}/lib*.so*; do
    ln -sfn "$(basename "$(dirname "$lib")")/$(basename "$lib")" "$sysroot/usr/lib/aarch64-linux-gnu/$(basename "$lib")"
  done
  touch "$sysroot/.parallax-sysroot-ok"
fi

cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_TOOLCHAIN_FILE="$here/packaging/arm64/toolchain.cmake" \
      -DPARALLAX_ARM64_SYSROOT="$sysroot" -DPARALLAX_BUILD_GUI=OFF -DPARALLAX_WERROR=ON
cmake --build "$build"
file "$build/bin/parallax-cli" | grep -q "ARM aarch64" || { echo "cross-check: parallax-cli is not an arm64 binary"; exit 1; }

run() { qemu-aarch64 -cpu cortex-a72 -L "$sysroot" "$@"; }
info="$(run "$build/bin/parallax-cli" info)"
echo "$info"
echo "$info" | grep -q "SIMD targets:.*NEON" || { echo "cross-check: Highway offers no NEON target"; exit 1; }
# The unit tests under qemu: every GoogleTest binary (the CLI scripts, soak, packaging, the Slurm cluster and the MAVLink round trip
# need host tools beside the emulated binary and stay in the native runs), and parity.desk_run_fly, which runs the
# arm64 parallax-cli through the same emulator.
ctest --test-dir "$build" -j2 --output-on-failure -E '^(cli|soak|packaging|mavlink|arch|fuzz|slurm)\.'
echo "cross-check: arm64 build and tests passed"
