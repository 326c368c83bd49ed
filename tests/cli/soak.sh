#!/usr/bin/env bash
# soak.sh CLI SCRATCH FRAMES: parallax-cli run --loop over a short clip; resident memory must stay flat after
# warm-up (within 5 %), and open file descriptors and threads must not grow. Sampled from outside, /proc.
set -euo pipefail
cli=$1 tmp=$2 frames=${3:-2000}
rm -rf "$tmp" && mkdir -p "$tmp" && cd "$tmp"
"$cli" sample --out clip --frames 20 >/dev/null
"$cli" run --source sample:clip --loop --frames "$frames" --out out > run.out 2> run.err &
pid=$!
: > samples.txt
while kill -0 "$pid" 2>/dev/null; do
  if [ -r "/proc/$pid/status" ]; then
    rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
    threads=$(awk '/^Threads:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
    fds=$(ls "/proc/$pid/fd" 2>/dev/null | wc -l || true)  # the process may end between the check and here
    lines=0
    [ -f out/obstacles.jsonl ] && lines=$(wc -l < out/obstacles.jsonl)
    [ -n "$rss" ] && echo "$lines $rss $threads $fds" >> samples.txt
  fi
  sleep 0.25
done
wait "$pid" || { cat run.err; echo "FAIL: run exited non-zero"; exit 1; }
grep -q "processed $frames frames" run.out || { cat run.out; echo "FAIL: not all $frames frames processed"; exit 1; }
python3 - "$frames" samples.txt <<'PY'
import sys
frames = int(sys.argv[1])
rows = [list(map(int, l.split())) for l in open(sys.argv[2]) if len(l.split()) == 4]
warm = [r for r in rows if r[0] >= frames * 0.2]   # after warm-up: the first fifth of the frames
assert len(warm) >= 8, f"only {len(warm)} samples after warm-up"
base = sorted(r[1] for r in warm[:4])[1]            # a median-ish RSS right after warm-up
last = sorted(r[1] for r in warm[-4:])[1]
growth = (last - base) / base
# Threads and descriptors come and go (the engine's threads per pass of the loop, an image file being read at
# the moment of a sample), so a single sample says little and the levels flicker by one or two. A leak raises the
# floor: every later sample carries it, and over the 100 passes of the loop a leak per pass or per frame lifts the
# floor by tens. So the floor (minimum) of the last quarter must stay within the first quarter's range, and its peak
# may stand above the first quarter's by at most the one or two transient opens of a frame read.
quarter = max(2, len(warm) // 4)
first, final = warm[:quarter], warm[-quarter:]
peak = lambda rows, i: max(r[i] for r in rows)
floor = lambda rows, i: min(r[i] for r in rows)
print(f"soak: {frames} frames, RSS {base} kB -> {last} kB ({100 * growth:+.1f} %), "
      f"threads {floor(first, 2)}..{peak(first, 2)} -> {floor(final, 2)}..{peak(final, 2)}, "
      f"fds {floor(first, 3)}..{peak(first, 3)} -> {floor(final, 3)}..{peak(final, 3)} (floor..peak)")
assert growth <= 0.05, f"resident memory grew {100 * growth:.1f} % after warm-up"
assert floor(final, 2) <= peak(first, 2), "thread count grew (floor)"
assert floor(final, 3) <= peak(first, 3), "open file descriptors grew (floor)"
assert peak(final, 2) <= peak(first, 2) + 1, "thread count peaks grew"
assert peak(final, 3) <= peak(first, 3) + 2, "open file descriptor peaks grew"
PY
