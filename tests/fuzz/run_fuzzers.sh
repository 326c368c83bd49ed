#!/usr/bin/env bash
# run_fuzzers.sh [SECONDS] [TARGET...]: builds the `fuzz` preset (clang libFuzzer + ASan + UBSan) and runs each
# target for SECONDS (default 600), two at a time, seeded from tests/fuzz/corpus and ../shared/data.
# Logs, grown corpora and crash artifacts go to build/fuzz/{logs,corpus,artifacts}; a summary line per
# target (executions, coverage, duration) is printed at the end for docs/fuzzing.md. Crashes found become
# regression inputs: copy the artifact to tests/fuzz/regressions/TARGET/ once fixed.
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
seconds=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(config bundle ground_truth calibration v4l2_decode mavlink uri plausibility)
cd "$here"
cmake --preset fuzz >/dev/null && cmake --build --preset fuzz >/dev/null
shared="$here/../shared/data"
seed() {  # target -> corpus folder with the repo seeds plus real files from the shared data
  local t=$1 dir="build/fuzz/corpus/$1"
  mkdir -p "$dir" "build/fuzz/artifacts/$t" build/fuzz/logs
  cp -n tests/fuzz/corpus/"$t"/* "$dir"/ 2>/dev/null || true
  [ -d "$shared" ] || return 0
  case $t in
    ground_truth)
      for f in "$shared"/middlebury2001/venus/disp2.pgm "$shared"/middlebury_eval3/TeddyH/disp0GT.pfm "$shared"/kitti2015/000005_10/gt_disparity.png; do
        [ -f "$f" ] || continue
        case $f in *.pfm) p='\x00' ;; *.pgm) p='\x01' ;; *) p='\x02' ;; esac
        { printf "$p"; cat "$f"; } > "$dir/shared_$(basename "$f")"
      done ;;
    calibration)
      [ ! -f "$shared/opencv_samples/stereo_calib_chessboard/stereo_calib.xml" ] ||
        { printf '\x01'; cat "$shared/opencv_samples/stereo_calib_chessboard/stereo_calib.xml"; } > "$dir/shared_stereo_calib.xml"
      e="$shared/euroc_mav/V1_01_easy_frames065-094/mav0"
      [ ! -f "$e/cam0/sensor.yaml" ] || { printf '\x02'; cat "$e/cam0/sensor.yaml"; printf '\n----\n'; cat "$e/cam1/sensor.yaml"; } > "$dir/shared_euroc" ;;
  esac
  return 0
}
run() {
  local t=$1
  seed "$t"
  build/fuzz/bin/fuzz_"$t" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
    -artifact_prefix="build/fuzz/artifacts/$t/" "build/fuzz/corpus/$t" > "build/fuzz/logs/$t.log" 2>&1 || true
}
running=0
for t in "${targets[@]}"; do
  run "$t" &
  running=$((running + 1))
  if [ $running -ge 2 ]; then wait -n || true; running=$((running - 1)); fi
done
wait || true
for t in "${targets[@]}"; do
  log="build/fuzz/logs/$t.log"
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | awk '{print $2}' | tail -1 || true)
  cov=$(grep -oE '#[0-9]+.*cov: [0-9]+' "$log" | tail -1 | grep -oE 'cov: [0-9]+' | awk '{print $2}' || true)
  secs=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$log" | awk '{print $5}' | tail -1 || true)
  crashes=$(ls "build/fuzz/artifacts/$t" 2>/dev/null | wc -l)
  echo "| $t | ${execs:-?} | ${cov:-?} | ${secs:-?} | $crashes |"
done
