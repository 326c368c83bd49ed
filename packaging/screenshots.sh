#!/usr/bin/env bash
# Takes the desk app's screenshots for docs/images under Xvfb: the bundled sample playing (a frame about 8 s in), at
# each screen size given (default 1280x720 1920x1080 3840x2160), into docs/images/parallax-WIDTHxHEIGHT.png.
# Usage: bash packaging/screenshots.sh [BUILD_DIR] [WxH ...]   (needs xvfb-run and ImageMagick's import)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/ci}
shift || true
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(1280x720 1920x1080 3840x2160)
settings=$(mktemp -d)  # a fresh settings folder: the default layout, no remembered one
trap 'rm -rf "$settings"' EXIT
for size in "${sizes[@]}"; do
  out="docs/images/parallax-$size.png"
  dpi=96
  [ "${size%%x*}" -ge 3000 ] && dpi=192  # a 4K monitor: twice the pixels per point (Qt scales by the screen's dpi)
  XDG_CONFIG_HOME="$settings" xvfb-run -a -s "-screen 0 ${size}x24 -dpi $dpi" bash -c "
    '$build/bin/parallax' sample: --view 3d & app=\$!
    sleep 12
    import -window root '$out'
    kill \$app; wait \$app 2>/dev/null || true"
  echo "wrote $out"
done
