#!/usr/bin/env bash
# Installs every Debian 12 package that Parallax needs to build, test and run its GUI tests.
# Idempotent: packages already installed are skipped, and apt is not touched when nothing is missing.
set -euo pipefail

packages=(
  # toolchain
  cmake ninja-build g++ ccache pkg-config
  # engine
  libopencv-dev libopencv-contrib-dev libeigen3-dev libyaml-cpp-dev libhwy-dev libcli11-dev nlohmann-json3-dev
  # point clouds (core/cloud)
  libpcl-dev
  # desktop app
  qtbase5-dev libqt5opengl5-dev libvtk9-dev libvtk9-qt-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # GUI tests under a virtual display, GStreamer test sources, screenshots
  xvfb xauth libgl1-mesa-dri gstreamer1.0-plugins-base imagemagick
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q -o DPkg::Lock::Timeout=600 --no-install-recommends "${missing[@]}"
