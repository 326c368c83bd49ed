#!/usr/bin/env bash
# Installs every Debian 12 package that Parallax needs to build, test and run its GUI tests.
# Idempotent: packages already installed are skipped, and apt is not touched when nothing is missing.
set -euo pipefail

packages=(
  # toolchain
  cmake ninja-build g++ ccache pkg-config
  # engine
  libopencv-dev libopencv-contrib-dev libeigen3-dev libyaml-cpp-dev libhwy-dev libcli11-dev nlohmann-json3-dev libssl-dev
  # point clouds (core/cloud)
  libpcl-dev
  # desktop app
  qtbase5-dev libqt5opengl5-dev libvtk9-dev libvtk9-qt-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # GUI tests under a virtual display, GStreamer test sources, screenshots
  xvfb xauth libgl1-mesa-dri gstreamer1.0-plugins-base imagemagick
  # packages: dpkg-shlibdeps and the desktop entry check
  dpkg-dev desktop-file-utils
  # MAVLink round-trip tests decode with the npm package node-mavlink (tests/mavlink)
  nodejs
  # the arm64 cross build and its tests under emulation (packaging/arm64/cross-check.sh)
  g++-aarch64-linux-gnu qemu-user debootstrap file
  # sweeps: a real single-node Slurm cluster for tests/cli/sweep_slurm.sh, GNU parallel for a lab without Slurm
  slurm-wlm munge parallel
)

# node-mavlink for the MAVLink round-trip test, pinned by tests/mavlink/package-lock.json (test-only folder).
install_node_modules() {
  local here
  here="$(cd "$(dirname "$0")/.." && pwd)"
  if command -v npm >/dev/null && [ ! -d "$here/tests/mavlink/node_modules/node-mavlink" ]; then
    (cd "$here/tests/mavlink" && npm ci --no-audit --no-fund --loglevel=error) || echo "install-deps: npm ci failed; the MAVLink round-trip test will skip"
  fi
}

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  install_node_modules
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q -o DPkg::Lock::Timeout=600 --no-install-recommends "${missing[@]}"

install_node_modules
