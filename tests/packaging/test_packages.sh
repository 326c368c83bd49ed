#!/usr/bin/env bash
# test_packages.sh BUILD_DIR SCRATCH: builds the Debian packages with CPack, unpacks them into a clean prefix,
# and checks they work there: parallax-cli --version, a run on the installed sample clip (no generation:
# HOME points to an empty folder), the man pages, the Slurm sweep scripts, the presets, the docs, and the desktop entry
# (desktop-file-validate).
set -euo pipefail
build=$1 tmp=$2
rm -rf "$tmp" && mkdir -p "$tmp" && cd "$tmp"
cmake --build "$build" --target sample_clip >/dev/null
cpack --config "$build/CPackConfig.cmake" -B "$tmp/debs" >/dev/null
engine=$(ls debs/parallax-engine_*.deb) gui=$(ls debs/parallax_*.deb)
echo "built: $(basename "$engine") $(basename "$gui")"
dpkg-deb -f "$engine" Depends | grep -q libopencv || { echo "FAIL: parallax-engine must depend on OpenCV"; exit 1; }
if dpkg-deb -f "$engine" Depends | grep -qiE 'libqt|libvtk|libpcl'; then echo "FAIL: the engine package must not need Qt, VTK or PCL"; exit 1; fi
dpkg-deb -f "$gui" Depends | grep -q "parallax-engine (= " || { echo "FAIL: parallax must depend on parallax-engine"; exit 1; }
mkdir -p root
dpkg-deb -x "$engine" root
dpkg-deb -x "$gui" root
root/usr/bin/parallax-cli --version | grep -q "parallax-cli" || { echo "FAIL: --version"; exit 1; }
[ -f root/usr/share/man/man1/parallax-cli.1 ] && [ -f root/usr/share/man/man1/parallax.1 ] || { echo "FAIL: man pages"; exit 1; }
for f in submit.sh sweep-array.sbatch sweep-merge.sbatch; do
  [ -x "root/usr/share/parallax/slurm/$f" ] || { echo "FAIL: the Slurm script $f is not installed executable"; exit 1; }
done
[ -f root/usr/share/parallax/sample/clip.json ] || { echo "FAIL: the sample clip is not installed"; exit 1; }
mkdir -p home
HOME="$tmp/home" XDG_CACHE_HOME="" root/usr/bin/parallax-cli run --source sample: --frames 3 --out out \
  --config root/usr/share/parallax/sample-flight.yaml > run.txt 2>&1 || { cat run.txt; echo "FAIL: run on the installed sample"; exit 1; }
grep -q "root/usr/share/parallax/sample" run.txt || { cat run.txt; echo "FAIL: the installed sample must be used"; exit 1; }
if grep -q "generating" run.txt; then echo "FAIL: the sample was generated instead of read from the package"; exit 1; fi
[ "$(wc -l < out/obstacles.jsonl)" -eq 3 ] || { echo "FAIL: obstacles.jsonl"; exit 1; }
# The shipped presets run as configs from where the engine package puts them; the docs Help opens are installed.
for p in fast accurate road indoor; do
  HOME="$tmp/home" root/usr/bin/parallax-cli run --source sample: --frames 2 --out "out-$p" \
    --config "root/usr/share/parallax/presets/$p.yaml" > "run-$p.txt" 2>&1 || { cat "run-$p.txt"; echo "FAIL: the preset $p"; exit 1; }
done
[ -f root/usr/share/doc/parallax/README.md ] && [ -f root/usr/share/doc/parallax/docs/tuning.md ] || { echo "FAIL: the docs Help opens"; exit 1; }
desktop-file-validate root/usr/share/applications/parallax.desktop
echo "ok: packages install and run"
