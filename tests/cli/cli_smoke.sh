#!/usr/bin/env bash
# cli_smoke.sh CASE CLI SCRATCH SOURCE_DIR SHARED_DATA: one smoke test of parallax-cli. Exit 77 = skipped.
set -euo pipefail
case_name=$1 cli=$2 tmp=$3 src=$4 shared=$5
rm -rf "$tmp" && mkdir -p "$tmp"
cd "$tmp"

fail() { echo "FAIL: $*" >&2; exit 1; }
expect_in() { grep -qF -- "$1" "$2" || { echo "--- $2:"; cat "$2"; fail "expected '$1' in $2"; }; }
# run_expect CODE CMD...: runs CMD, checks its exit code, keeps stdout+stderr in out.txt
run_expect() {
  local want=$1; shift
  set +e; "$@" >out.txt 2>&1; local got=$?; set -e
  [ "$got" -eq "$want" ] || { cat out.txt; fail "exit code $got, expected $want: $*"; }
}

case "$case_name" in
  version)
    run_expect 0 "$cli" --version
    expect_in "parallax-cli " out.txt
    run_expect 0 "$cli" --help
    expect_in "sample:DIR" out.txt
    expect_in "v4l2:/dev/videoN" out.txt
    run_expect 2 "$cli" frobnicate
    expect_in "unknown subcommand 'frobnicate'" out.txt
    run_expect 2 "$cli" runn --source sample: --out x
    expect_in "unknown subcommand 'runn' (did you mean 'run'?)" out.txt ;;
  params)
    run_expect 0 "$cli" params
    expect_in "stereo.num_disparities  int  default 64  [1 .. 256]  px" out.txt
    run_expect 0 "$cli" params --yaml
    expect_in "schema_version: 1" out.txt ;;
  params_markdown_current)
    # docs/parameters.md is generated; it must match what the registry says now.
    run_expect 0 "$cli" params --markdown fresh.md
    diff -u "$src/docs/parameters.md" fresh.md || fail "docs/parameters.md is stale: run parallax-cli params --markdown docs/parameters.md"
    # Every table row has the header's 7 cells (an unescaped | inside a cell adds one).
    bad=$(awk '/^\|/ { line = $0; gsub(/\\\|/, "", line); n = gsub(/\|/, "|", line); if (n != 8) print NR ": " n - 1 " cells" }' fresh.md)
    [ -z "$bad" ] || fail "docs/parameters.md: rows with another number of cells than the header: $bad"
    grep -q 'sad \\| census' fresh.md || fail "docs/parameters.md: the choices of stereo.algorithm are not escaped" ;;
  sample_and_run)
    run_expect 0 "$cli" sample --out clip --frames 3 --seed 4 --width 160 --height 120
    expect_in "open it as sample:clip" out.txt
    [ -f clip/ground_truth.jsonl ] || fail "no ground_truth.jsonl"
    [ "$(wc -l < clip/ground_truth.jsonl)" -eq 3 ] || fail "ground_truth.jsonl must have one line per frame"
    run_expect 0 "$cli" run --source sample:clip --out out --set stereo.num_disparities=32 --set bm.block_size=16
    expect_in "processed 3 frames" out.txt
    expect_in "bm.block_size: 16 became 17" out.txt
    for f in 000000_left.png 000000_right.png 000002_disparity.pfm 000002_disparity.png; do
      [ -s "out/$f" ] || fail "missing output out/$f"
    done
    head -c 2 out/000000_disparity.pfm | grep -q "Pf" || fail "disparity.pfm is not a PFM"
    "$cli" params --yaml > cfg.yaml
    run_expect 0 "$cli" run --source sample:clip --config cfg.yaml --out out2 --frames 1
    expect_in "processed 1 frame " out.txt
    # The harder scenes and a real camera's effects: truth classes per frame, the spec in clip.json.
    run_expect 0 "$cli" sample --out street --scene street --realistic --noise 3 --frames 2 --width 160 --height 120
    expect_in "(street, 160x120" out.txt
    expect_in "real camera" out.txt
    [ -s street/classes/000001.png ] || fail "no classes/000001.png"
    expect_in '"scene": "street"' street/clip.json
    expect_in '"noise_sigma": 3.0' street/clip.json
    expect_in '"role":"structure"' street/ground_truth.jsonl
    run_expect 0 "$cli" run --source sample:street --out street_out
    expect_in "processed 2 frames" out.txt
    run_expect 2 "$cli" sample --out bad --scene desert
    run_expect 2 "$cli" sample --out bad --noise 80
    expect_in "--noise" out.txt
    [ ! -e bad ] || fail "a refused sample must write nothing" ;;
  run_bad_config)
    "$cli" sample --out clip --frames 1 --width 64 --height 48 >/dev/null
    printf 'schema_version: 1\nstereo:\n  num_disparitis: 64\n  algorithm: sgbm\nbm:\n  block_size: 8\n' > bad.yaml
    run_expect 1 "$cli" run --source sample:clip --config bad.yaml --out out
    expect_in "bad.yaml:3:3: unknown parameter 'stereo.num_disparitis' (did you mean 'stereo.num_disparities'?)" out.txt
    expect_in "bad.yaml:6:15: bm.block_size: 8 must be odd" out.txt
    [ ! -e out ] || fail "a rejected config must not produce output" ;;
  run_bad_set)
    run_expect 2 "$cli" run --source sample: --out out --set stereo.algoritm=bm
    expect_in "did you mean 'stereo.algorithm'" out.txt ;;
  run_bad_source)
    run_expect 1 "$cli" run --source pair:/nonexistent/l.png,/nonexistent/r.png --out out
    expect_in "/nonexistent/l.png: no such file" out.txt
    run_expect 1 "$cli" run --source v4l2:/dev/video_parallax_missing --out out
    expect_in "cannot open: no such device" out.txt
    run_expect 1 "$cli" run --source nonsense --out out
    expect_in "has no scheme" out.txt
    run_expect 2 "$cli" run --out out ;;
  info)
    "$cli" sample --out clip --frames 1 --width 64 --height 48 >/dev/null
    run_expect 0 "$cli" info --source sample:clip
    expect_in "view size 64x48" out.txt
    expect_in "baseline = 0.1200 m" out.txt
    expect_in "input already rectified" out.txt
    expect_in "1 frame, 10 frames/s" out.txt
    # An image pair has one frame and no rate ("1 frames, 0 frames/s" before).
    run_expect 0 "$cli" info --source pair:clip/left/000000.png,clip/right/000000.png
    expect_in "view size 64x48, 1 frame" out.txt
    ! grep -q "frames/s" out.txt || fail "an image pair has no frame rate" ;;
  devices)
    run_expect 0 "$cli" devices
    grep -qE "no V4L2 capture devices found|/dev/video" out.txt || fail "devices printed nothing useful" ;;
  calibrate)
    list="$shared/opencv_samples/stereo_calib_chessboard/stereo_calib.xml"
    [ -f "$list" ] || { echo "SKIP: $list not found (../shared/data absent)"; exit 77; }
    run_expect 0 "$cli" calibrate --list "$list" --board 9x6 --square 0.025 --out calib.yaml
    expect_in "pairs used: 13 of 13" out.txt
    rms=$(sed -n 's/^RMS reprojection error: stereo \([0-9.]*\) px.*/\1/p' out.txt)
    awk -v r="$rms" 'BEGIN { exit !(r > 0 && r < 1.0) }' || fail "RMS $rms not below 1 px"
    [ -s calib.yaml ] || fail "calibration not written"
    left=$(ls "$shared"/opencv_samples/stereo_calib_chessboard/left01.jpg)
    run_expect 0 "$cli" info --source "pair:$left,${left/left01/right01}" --calibration calib.yaml
    expect_in "rectified f = " out.txt ;;
  calibrate_bad)
    run_expect 1 "$cli" calibrate --left /nonexistent --right /nonexistent --out c.yaml
    expect_in "no such folder" out.txt
    run_expect 1 "$cli" calibrate --list /nonexistent.xml --out c.yaml
    expect_in "/nonexistent.xml: no such image list" out.txt ;;
  eval_pair)
    "$cli" sample --out clip --frames 1 --width 160 --height 120 >/dev/null
    run_expect 0 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt clip/disparity/000000.pfm \
      --matchers census,bm --set stereo.num_disparities=24 --json e.json
    expect_in "bad2 %" out.txt
    grep -qE "^pair +census +0\+24" out.txt || { cat out.txt; fail "no census row"; }
    grep -qE "^pair +bm +0\+24" out.txt || { cat out.txt; fail "no bm row"; }
    grep -q '"bad_2"' e.json || fail "JSON lacks bad_2"
    # --images: the error map agrees with the table (the sample's truth covers every pixel): green = within 2 px.
    run_expect 0 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt clip/disparity/000000.pfm \
      --matchers census --set stereo.num_disparities=24 --images imgs
    [ -s imgs/pair_census_disparity.png ] || fail "no disparity image"
    right=$(convert imgs/pair_census_error.png -fill white -opaque "rgb(0,160,0)" -fill black +opaque white -format "%[fx:100*mean]" info:)
    none=$(convert imgs/pair_census_error.png -fill white -opaque "rgb(0,64,255)" -fill black +opaque white -format "%[fx:100*mean]" info:)
    awk -v r="$right" -v n="$none" '/^pair +census/ {ok = (r + $6 > 99.9 && r + $6 < 100.1 && n - $8 > -0.1 && n - $8 < 0.1)} END {exit !ok}' out.txt \
      || { cat out.txt; fail "error map: $right % right, $none % none, unlike the table"; }
    touch notafolder
    run_expect 1 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt clip/disparity/000000.pfm --images notafolder
    expect_in "--images notafolder: cannot create the folder" out.txt
    # A report that cannot be written is refused before the work, not after it; nothing else is written.
    run_expect 1 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt clip/disparity/000000.pfm --json nodir/eval.json --images early
    expect_in "--json nodir/eval.json: the folder nodir does not exist" out.txt
    [ ! -e early ] || fail "a refused --json left the --images folder behind"
    run_expect 1 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt clip/disparity/000000.pfm --markdown clip
    expect_in "--markdown clip: is a folder" out.txt
    run_expect 2 "$cli" eval --left clip/left/000000.png --images unused
    [ ! -e unused ] || fail "a usage error left the --images folder behind"
    run_expect 1 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt clip/missing.pfm
    expect_in "clip/missing.pfm: no such ground-truth file" out.txt
    run_expect 2 "$cli" eval --left clip/left/000000.png
    expect_in "give --left, --right and --gt" out.txt
    # Issue 15, item 4: a mask of another size was read past its end (wrong numbers or a crash).
    convert -size 20x20 xc:white mask.png
    run_expect 1 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt clip/disparity/000000.pfm --mask mask.png
    expect_in "mask.png: mask is 20x20, the ground truth 160x120 (they must match)" out.txt
    # Item 8: NaN, 0 and negative scales are bad values; a PNG without a scale is not guessed.
    for scale in nan 0 -4 inf; do
      run_expect 2 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt clip/disparity/000000.pfm --scale $scale
      expect_in "must be a positive number" out.txt
    done
    convert clip/left/000000.png -colorspace gray gt.png
    run_expect 1 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt gt.png
    expect_in "gt.png: a PNG/PGM ground truth needs its scale" out.txt
    # Truth the search cannot reach, or a scale that makes it wider than the image, is warned about.
    run_expect 0 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt clip/disparity/000000.pfm \
      --matchers census --set stereo.num_disparities=4
    expect_in "the ground truth reaches 14 px, the search only 3" out.txt
    convert clip/left/000000.png -colorspace gray -depth 16 wide.png
    run_expect 0 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt wide.png --scale 1 --matchers census
    expect_in "more than the image is wide: is its scale right" out.txt
    # Item 6: reports are checked: an unwritable --json is an error naming it.
    run_expect 1 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt clip/disparity/000000.pfm --json /nonexistent/e.json
    expect_in "/nonexistent/e.json" out.txt
    grep -q "^wrote" out.txt && fail "claimed to write an unwritable report"
    true ;;
  eval_dataset)
    [ -d "$shared/middlebury2001" ] || { echo "SKIP: $shared/middlebury2001 not found (../shared/data absent)"; exit 77; }
    run_expect 0 "$cli" eval --dataset "$src/samples/datasets/shared.yaml" --matchers census --markdown q.md
    expect_in "mean middlebury" out.txt
    expect_in "| tsukuba | census |" q.md ;;
  eval_sim_classes)
    # A rendered clip's per-pixel classes as the truth of the class and sector scores, its folder given by --root.
    "$cli" sample --scene street --out clips/street --frames 16 >/dev/null
    printf 'root: nowhere\nscenes:\n  - {name: street2, group: sim, left: street/left/000002.png, right: street/right/000002.png,\n     gt: street/disparity/000002.pfm, num_disparities: 48, calibration: street/calibration.yaml, classes: street/classes/000002.png}\n' > sim.yaml
    run_expect 0 "$cli" eval --dataset sim.yaml --root clips --matchers census --json sim.json --images imgs
    expect_in "obstacle classes and sectors" out.txt
    expect_in '"ground_recall"' sim.json
    # The class map agrees with the scores: green (truth road classed road) over truth road is the ground recall.
    roadRight=$(convert imgs/street2_census_classes.png -fill white -opaque "rgb(0,160,0)" -fill black +opaque white -format "%[fx:mean*w*h]" info:)
    roadAll=$(convert imgs/street2_census_classes.png -fill white -opaque "rgb(0,160,0)" -opaque "rgb(255,200,0)" -opaque "rgb(0,64,255)" \
      -fill black +opaque white -format "%[fx:mean*w*h]" info:)
    python3 -c "import json, sys; r = json.load(open('sim.json'))[0]['derived_truth']['ground_recall']; sys.exit(abs($roadRight / $roadAll - r) > 1e-3)" \
      || fail "class map: $roadRight of $roadAll truth road pixels green, unlike the ground recall"
    run_expect 1 "$cli" eval --dataset sim.yaml --matchers census
    expect_in "nowhere/street/left/000002.png" out.txt
    cp clips/street/left/000002.png clips/street/classes/000002.png  # a colour image is not a class map
    run_expect 1 "$cli" eval --dataset sim.yaml --root clips --matchers census
    expect_in "classes/000002.png: truth classes must be an 8-bit grey image" out.txt ;;
  bench)
    run_expect 0 "$cli" bench --resolutions 96x64 --windows 5 --ranges 16 --matchers sad,census,bm,sgbm --runs 1 --csv b.csv --markdown b.md
    [ "$(head -1 b.csv)" = "matcher,width,height,window,num_disparities,threads,ms_median,fps,mpd_per_s" ] || fail "CSV header changed"
    [ "$(wc -l < b.csv)" -eq 5 ] || { cat b.csv; fail "expected 4 rows"; }
    expect_in "| bm | 96x64 | 5 | 16 |" b.md
    run_expect 2 "$cli" bench --resolutions 10 --csv b.csv
    expect_in "is not WIDTHxHEIGHT" out.txt
    run_expect 2 "$cli" bench --resolutions 96x64 --simd NOPE
    expect_in "target 'NOPE' is not available" out.txt
    # Issue 15, item 10: windows and ranges go through the registry; what cannot run is said, never dropped silently.
    for w in 2 4 1001; do
      run_expect 2 "$cli" bench --resolutions 96x64 --windows $w --ranges 16 --runs 1
      expect_in "--windows: sad.window: $w" out.txt
    done
    run_expect 2 "$cli" bench --resolutions 96x64 --windows 5 --ranges 300 --runs 1
    expect_in "--ranges: stereo.num_disparities" out.txt
    run_expect 2 "$cli" bench --resolutions 96x64 --windows 5 --ranges 64 --runs 1
    expect_in "skipped sad range 64 at 96x64 (not below half the width)" out.txt
    expect_in "no point of the grid can run" out.txt
    run_expect 0 "$cli" bench --resolutions 96x64 --windows 3,5 --ranges 16 --matchers sad,bm --runs 1 --markdown b2.md
    expect_in "skipped bm window 3 (outside bm.block_size's range)" out.txt
    expect_in "Not timed (the matcher does not take them): bm window 3" b2.md
    # Item 6: a report that cannot be written is an error, never "wrote" with nothing written.
    run_expect 1 "$cli" bench --resolutions 96x64 --windows 5 --ranges 16 --matchers sad --runs 1 --csv /nonexistent/dir/b.csv
    expect_in "/nonexistent/dir/b.csv" out.txt
    grep -q "^wrote" out.txt && fail "claimed to write an unwritable report"
    true ;;
  run_obstacles)
    "$cli" sample --out clip --frames 40 >/dev/null
    run_expect 0 "$cli" run --source sample:clip --out out --stats --save-images --frames 40 --set ground.enabled=true
    expect_in "latency" out.txt
    [ "$(wc -l < out/obstacles.jsonl)" -eq 40 ] || fail "obstacles.jsonl must have one line per frame"
    grep -q '"lookahead_m"' out/obstacles.jsonl || fail "no lookahead_m"
    # The clip ends about 2 m before its first obstacle: the last frames must report it.
    tail -1 out/obstacles.jsonl | grep -q '"center_m"' || { tail -1 out/obstacles.jsonl; fail "no obstacle in the last frame"; }
    grep -q '"road_profile":{"s0"' out/obstacles.jsonl || fail "no road profile found on the sample's ground"
    # Some of the ground the matcher left unmatched is matched again on the ground (ground.rematch).
    grep -q '"ground_rematch":{"accepted":[1-9][0-9]*,"tested":[1-9]' out/obstacles.jsonl || fail "no ground rematched on the sample"
    for f in 000039_threshold.png 000039_labels.png 000039_filtered_disparity.png 000039_depth_mm.png 000039_classes.png; do
      [ -s "out/$f" ] || fail "missing out/$f"
    done
    run_expect 0 "$cli" run --source sample:clip --out out2 --serial --frames 5
    expect_in "processed 5 frames" out.txt
    printf 'time_s,speed_mps\n0,fast\n' > bad.csv
    run_expect 1 "$cli" run --source sample:clip --out out3 --telemetry bad.csv
    expect_in "bad.csv:2: 'fast' is not a number" out.txt ;;
  run_regions)
    # The ground path's outputs on the sample with its tuned config: 16 regions, 72 sectors, a waypoint.
    "$cli" sample --out clip --frames 31 >/dev/null
    run_expect 0 "$cli" run --source sample:clip --out out --frames 31 --config "$src/samples/sample-flight.yaml"
    python3 - out/obstacles.jsonl clip/ground_truth.jsonl <<'PY' || fail "regions/sectors/waypoint are not as documented"
import json, sys
frames = [json.loads(line) for line in open(sys.argv[1])]
last = frames[-1]
assert len(last["regions"]) == 16, len(last["regions"])
assert all({"u1", "u2", "z_m", "trapezoid", "margin"} <= set(g) for g in last["regions"])
assert len(last["sectors_cm"]) == 72 and all(0 <= v <= 65535 for v in last["sectors_cm"])
assert last["sectors_cm"][36] == 65535, "behind the camera is unknown"
# The forward sector holds the obstacle ahead: between its bounding sphere's front and its centre (ground truth).
truth = [json.loads(line) for line in open(sys.argv[2])][-1]["obstacles"]
ahead = min((o for o in truth if abs(o["center_m"][0]) < 0.5), key=lambda o: o["center_m"][2])
z, r = ahead["center_m"][2], ahead["radius_m"]
assert 100 * (z - r) <= last["sectors_cm"][0] <= 100 * z, (last["sectors_cm"][0], z, r)
w = last["waypoint"]
assert w == "rotate" or (w["side"] in ("left", "right", "ahead") and abs(w["z_m"] - 20) < 1e-6), w
assert w != "rotate", "the sample has free space beside its obstacle"
PY
    ;;
  export_and_fly)
    "$cli" sample --out clip --frames 12 >/dev/null
    run_expect 0 "$cli" export --calibration clip/calibration.yaml --out bundle
    expect_in "bundle written to bundle" out.txt
    run_expect 0 "$cli" fly --bundle bundle --source sample:clip --frames 5 --json -
    [ "$(grep -c '"sectors_cm"' out.txt)" -eq 5 ] || fail "fly --json - must print one line per frame"
    # The bundle's calibration flies: a source without its own is not "nominal", and another one on the URI is refused.
    run_expect 0 "$cli" fly --bundle bundle --source "seq:clip/left,clip/right" --frames 2 --no-pace
    if grep -q "nominal" out.txt; then cat out.txt; fail "fly flies the bundle's calibration: no nominal warning"; fi
    printf '%%YAML:1.0\n---\nfocal_px: 200\nbaseline_m: 0.2\ncx: 159.5\ncy: 119.5\nimage_width: 320\nimage_height: 240\n' > other.yaml
    run_expect 1 "$cli" fly --bundle bundle --source "seq:clip/left,clip/right?calibration=other.yaml" --frames 2
    expect_in "its calibration other.yaml is not the bundle's calibration.yaml" out.txt
    # Refusals name the reason: an altered file, a bundle for another image size.
    echo "# edited" >> bundle/config.yaml
    run_expect 1 "$cli" fly --bundle bundle --source sample:clip
    expect_in "config.yaml does not match its checksum" out.txt
    printf '%%YAML:1.0\n---\nfocal_px: 300\nbaseline_m: 0.1\ncx: 100\ncy: 80\nimage_width: 200\nimage_height: 160\n' > small.yaml
    run_expect 0 "$cli" export --calibration small.yaml --out small
    run_expect 1 "$cli" fly --bundle small --source sample:clip
    expect_in "the source delivers 320x240" out.txt
    # A source that fails mid-stream (frame 6 of the left view is not an image): fly reports it, reopens with
    # back-off, keeps the process alive, and stops cleanly on SIGTERM.
    run_expect 0 "$cli" export --calibration clip/calibration.yaml --out bundle
    mkdir -p broken && cp -r clip/left clip/right broken/ && echo "not a png" > broken/left/000006.png
    "$cli" fly --bundle bundle --source "seq:broken/left,broken/right?calibration=clip/calibration.yaml" > fly.out 2> fly.err &
    pid=$!
    for _ in $(seq 200); do  # up to 20 s (sanitizer builds are slow): two reports of the failure and the reopening
      [ "$(grep -c 'reopening in' fly.err)" -ge 2 ] && break
      sleep 0.1
    done
    kill -0 "$pid" 2>/dev/null || { cat fly.err; fail "fly died on a failing source"; }
    kill -TERM "$pid"
    wait "$pid" || { cat fly.err; fail "fly must exit 0 after SIGTERM"; }
    [ "$(grep -c 'reopening in' fly.err)" -ge 2 ] || { cat fly.err; fail "fly must report the failure and reopen, with back-off"; }
    grep -q "stopped by signal" fly.err || fail "no clean stop message" ;;
  self_mask)
    # The vehicle's own parts in view: info reports the mask, run drops what sees it, export carries it into the
    # bundle's calibration.yaml for fly, and a polygon outside the image is refused by name (the bundle untouched).
    "$cli" sample --out clip --frames 4 >/dev/null
    printf 'self_mask_left:\n  - [0, 0, 320, 0, 320, 240, 0, 240]\n' > all.yaml
    printf 'self_mask_right:\n  - [0, 200, 320, 180, 320, 240, 0, 240]\n' > bottom.yaml
    run_expect 0 "$cli" info --source sample:clip --self-mask bottom.yaml
    expect_in "self mask bottom.yaml: left 0 polygon(s), 0.0 % of the raw view; right 1 polygon(s), 20.8 %; in the rectified views left 0.0 %, right 20.8 %" out.txt
    run_expect 2 "$cli" info --self-mask bottom.yaml
    expect_in "give --source too" out.txt
    run_expect 0 "$cli" run --source sample:clip --out plain
    grep -q '"bbox"' plain/obstacles.jsonl || fail "the sample clip must have obstacles without a mask"
    run_expect 0 "$cli" run --source sample:clip --self-mask all.yaml --out masked
    [ "$(grep -c '"bbox"' masked/obstacles.jsonl)" -eq 0 ] || fail "a left mask over the whole view must leave no obstacle"
    run_expect 0 "$cli" run --source "sample:clip?self_mask=all.yaml" --out uri_masked
    [ "$(grep -c '"bbox"' uri_masked/obstacles.jsonl)" -eq 0 ] || fail "?self_mask= must apply the mask as --self-mask does"
    run_expect 1 "$cli" run --source "seq:clip/left,clip/right?calibration=clip/calibration.yaml&self_mask=missing.yaml" --out none
    expect_in "missing.yaml" out.txt
    run_expect 0 "$cli" export --calibration clip/calibration.yaml --self-mask bottom.yaml --out bundle
    expect_in "self_mask_right" bundle/calibration.yaml
    run_expect 0 "$cli" fly --bundle bundle --source sample:clip --frames 2 --json -
    # fly flies the bundle's calibration: a mask on its source would be read and not used, so it is refused.
    run_expect 1 "$cli" fly --bundle bundle --source "sample:clip?self_mask=bottom.yaml" --frames 1
    expect_in "?self_mask= is not used by fly" out.txt
    # A mask over most of a view blinds the camera: run warns, export refuses it for the drone.
    run_expect 0 "$cli" run --source sample:clip --self-mask all.yaml --out warned --frames 1
    expect_in "self_mask_left covers 100 % of the view" out.txt
    run_expect 1 "$cli" export --calibration clip/calibration.yaml --self-mask all.yaml --out blind
    expect_in "self_mask_left covers 100 % of the view" out.txt
    [ ! -e blind ] || fail "a refused export must write nothing"
    printf 'self_mask_right:\n  - [0, 200, 330, 180, 320, 240]\n' > wide.yaml
    cp bundle/calibration.yaml before.yaml
    run_expect 1 "$cli" export --calibration clip/calibration.yaml --self-mask wide.yaml --out bundle
    expect_in "wide.yaml: self_mask_right polygon 1 has the point (330" out.txt
    cmp -s before.yaml bundle/calibration.yaml || fail "a refused export must leave the bundle as it was"
    printf 'self_mask_right:\n  - [0, 200, 320]\n' > odd.yaml
    run_expect 1 "$cli" run --source sample:clip --self-mask odd.yaml --out odd
    expect_in "odd.yaml: self_mask_right polygon 1: an odd count" out.txt ;;
  fly_pacing)
    # A recording flies at its frame times: 40 frames at 10 frames/s span 3.9 s from the first message to the
    # last (4 s of clip), +-5 %; --no-pace runs them flat out. Each line is stamped as it arrives.
    "$cli" sample --out clip --frames 40 >/dev/null
    run_expect 0 "$cli" export --calibration clip/calibration.yaml --out bundle
    stamp() { while IFS= read -r line; do [[ $line == '{"summary"'* ]] && echo "$line" > summary.json || date +%s%N; done; }
    "$cli" fly --bundle bundle --source sample:clip --json - 2> fly.err | stamp > paced.txt
    [ "$(wc -l < paced.txt)" -eq 40 ] || { cat fly.err; fail "fly must send 40 frames"; }
    span_ms=$(( ($(tail -1 paced.txt) - $(head -1 paced.txt)) / 1000000 ))
    # Judged at the release time scale only: under the sanitizers one frame takes about as long as the clip's frame
    # interval (the first several times that), so the stamps measure the processing, not the schedule.
    if [ "${PARALLAX_TIME_SCALE:-1}" = 1 ]; then
      [ "$span_ms" -ge 3705 ] && [ "$span_ms" -le 4095 ] || fail "40 frames at 10 frames/s took ${span_ms} ms (3900 ms +-5 %)"
    fi
    grep -q '"latency_ms":{"median":' summary.json || fail "no latency summary in the JSON"
    expect_in "latency capture -> MAVLink sent: median" fly.err
    expect_in "CP_DELAY" fly.err
    # --no-pace on a clip of 8 frames at 1 frame/s (7 s paced): flat out it takes a fraction of that, even under
    # the sanitizers (about 0.1 s a frame)
    "$cli" sample --out slow --frames 8 --fps 1 >/dev/null
    "$cli" fly --bundle bundle --source sample:slow --json - --no-pace 2> fly.err | stamp > flat.txt
    [ "$(wc -l < flat.txt)" -eq 8 ] || { cat fly.err; fail "fly --no-pace must send 8 frames"; }
    span_ms=$(( ($(tail -1 flat.txt) - $(head -1 flat.txt)) / 1000000 ))
    [ "$span_ms" -lt 3500 ] || fail "--no-pace must not wait for the frame times (7000 ms paced, took ${span_ms} ms)" ;;
  mavlink_listen)
    # What fly sent, read back by `mavlink listen`: from a .tlog (exact counts, the last sectors and 3D points as
    # fly's JSON says it sent them) and live on UDP while fly flies; bad input refused by name.
    "$cli" sample --out clip --frames 20 >/dev/null
    run_expect 0 "$cli" export --calibration clip/calibration.yaml --out bundle --set mavlink.obstacle_distance_3d=true
    "$cli" fly --bundle bundle --source sample:clip --no-pace --json - --record-mavlink fly.tlog > fly.jsonl 2> fly.err || { cat fly.err; fail "fly"; }
    run_expect 0 "$cli" mavlink listen --tlog fly.tlog --json
    python3 - out.txt fly.jsonl <<'PY' || fail "mavlink listen --tlog does not show what fly sent"
import json, sys
report = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
frames = [json.loads(l) for l in open(sys.argv[2]) if l.startswith('{"') and '"frame"' in l]
m = report["messages"]
assert m["OBSTACLE_DISTANCE"]["count"] == 20, m
assert m["OBSTACLE_DISTANCE_3D"]["count"] == sum(len(f["link"]["obstacles_3d"]) for f in frames), m
assert m["HEARTBEAT"]["count"] >= 1 and report["bad_crc"] == 0 and report["unknown"] == 0, report
last = frames[-1]["link"]
sent = [c if c == 65535 or c > report["max_distance_cm"] else max(c, 20) for c in last["sectors_cm"]]
assert report["sectors_cm"] == sent, (report["sectors_cm"], sent)
points = [p for p in last["obstacles_3d"] if not (p["id"] == 65535 and p["frd_m"] == [0, 0, 0])]  # all but the empty-scan marker
assert [p["id"] for p in report["obstacles_3d"]] == [p["id"] for p in points], (report["obstacles_3d"], points)
PY
    run_expect 0 "$cli" mavlink listen --tlog fly.tlog
    expect_in "OBSTACLE_DISTANCE " out.txt
    expect_in "0 bad CRC" out.txt
    expect_in "^" out.txt
    # live: listen on a port, fly to it
    port=$(( 20000 + RANDOM % 20000 ))
    "$cli" mavlink listen "udp:127.0.0.1:$port" --duration "$(( 4 * ${PARALLAX_TIME_SCALE:-1} ))" --json > live.txt 2> live.err &
    pid=$!
    sleep 0.5
    "$cli" fly --bundle bundle --source sample:clip --mavlink "udp:127.0.0.1:$port" --frames 15 2> fly.err || { cat fly.err; fail "fly to the listener"; }
    wait "$pid" || { cat live.err; fail "mavlink listen must exit 0 after --duration"; }
    python3 - live.txt <<'PY' || fail "mavlink listen on UDP did not see fly's messages"
import json, os, sys
report = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
m = report["messages"]
assert m["OBSTACLE_DISTANCE"]["count"] == 15 and report["bad_crc"] == 0, report
# the clip's 10 frames/s, paced (sanitizer builds process slower than that, and the replay slips: upper bound only)
slow = float(os.environ.get("PARALLAX_TIME_SCALE", "1")) > 1
assert (slow or m["OBSTACLE_DISTANCE"]["per_s"] >= 8) and m["OBSTACLE_DISTANCE"]["per_s"] <= 12, m
PY
    # bad input: neither or both sources, a malformed URI, a file that is not a tlog, a cut recording
    run_expect 2 "$cli" mavlink listen
    expect_in "give a link URI or --tlog FILE" out.txt
    run_expect 2 "$cli" mavlink listen udp:127.0.0.1:70000
    expect_in "is not a UDP port" out.txt
    echo "not a tlog" > junk.tlog
    run_expect 1 "$cli" mavlink listen --tlog junk.tlog
    expect_in "junk.tlog: byte 0: no MAVLink frame after the time stamp" out.txt
    head -c 100 fly.tlog > cut.tlog
    run_expect 1 "$cli" mavlink listen --tlog cut.tlog
    expect_in "the file ends inside a record" out.txt
    run_expect 1 "$cli" mavlink listen --tlog missing.tlog
    expect_in "missing.tlog: cannot read" out.txt ;;
  fly_two_cameras)
    # Two heads, mounted at 0 and 180 deg, fused into one OBSTACLE_DISTANCE: the front sectors from the first, the rear
    # ones from the second, the sides (seen by neither) unknown; the nearest reading wins where both see.
    "$cli" sample --out clip --frames 20 >/dev/null
    run_expect 0 "$cli" export --config "$src/samples/sample-flight.yaml" --calibration clip/calibration.yaml --out front
    run_expect 0 "$cli" export --config "$src/samples/sample-flight.yaml" --calibration clip/calibration.yaml --out rear --set sectors.mount_yaw_deg=180
    "$cli" fly --bundle front --source sample:clip --bundle rear --source sample:clip --json - --record-mavlink two.tlog > two.jsonl 2> fly.err ||
      { cat fly.err; fail "fly with two cameras"; }
    expect_in "head 1 (sample:clip): 20 frames" fly.err
    python3 - two.jsonl <<'PY' || fail "the two heads are not fused as documented"
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1]) if '"frame"' in l]
assert sorted(l["head"] for l in lines) == [0] * 20 + [1] * 20, [l["head"] for l in lines]
U = 65535
both = 0
for l in lines:
    own, fused = l["sectors_cm"], l["link"]["sectors_cm"]
    mine, other = (0, 36) if l["head"] == 0 else (36, 0)
    assert own[other] == U, (l["head"], l["frame"], own[other])  # each camera sees only its own side
    if own[mine] != U and own[mine] <= 2000:
        assert fused[mine] <= own[mine], (l["head"], l["frame"], fused[mine], own[mine])  # nearest wins, never farther
    assert fused[18] == U and fused[54] == U, (fused[18], fused[54])  # the sides: no camera sees them
    for s in range(72):  # free only where no camera sees an obstacle: never free beside a distance
        if own[s] <= 2000 and own[s] != U:
            assert fused[s] <= 2000, (s, own[s], fused[s])
    if fused[0] != U and fused[36] != U:
        both += 1
assert both >= 30, f"front and rear both reported in only {both} of 40 messages"
PY
    run_expect 0 "$cli" mavlink listen --tlog two.tlog --json
    python3 - out.txt <<'PY' || fail "mavlink listen: the fused message"
import json, sys
r = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
assert r["messages"]["OBSTACLE_DISTANCE"]["count"] == 40 and r["bad_crc"] == 0, r
assert r["sectors_cm"][0] != 65535 and r["sectors_cm"][36] != 65535 and r["sectors_cm"][18] == 65535, r["sectors_cm"]
PY
    run_expect 2 "$cli" fly --bundle front --source sample:clip --bundle rear
    expect_in "2 --bundle but 1 --source" out.txt
    run_expect 2 "$cli" fly --bundle front --source sample:clip --bundle rear --source sample:clip --record rec
    expect_in "--record keeps one camera's stream" out.txt
    [ ! -e rec ] || fail "a refused flight must leave no recording" ;;
  score)
    # parallax-cli score on a sim clip: with a look-ahead that holds the box (margin 4 m) every obstacle to find is
    # found, near where it is, and few sectors are missed; with sphere components too small to count nothing is found
    # and the score says so (recall 0, every obstacle never found); bad manifests are refused by name. (A sector miss
    # is built by hand in ObstacleScore.*: the truth's sectors take the same path, size filters included.)
    "$cli" sample --out clips/a --frames 20 >/dev/null
    printf 'clips:\n  - source: sample:clips/a\n    weight: 2\n  - source: sample:clips/a\n' > manifest.yaml
    run_expect 0 "$cli" score --clips manifest.yaml --config "$src/samples/sample-flight.yaml" --set threshold.margin_m=4 --json good.json --markdown good.md
    expect_in "| mean |" out.txt
    [ -s good.md ] || fail "--markdown wrote nothing"
    run_expect 0 "$cli" score --clips manifest.yaml --config "$src/samples/sample-flight.yaml" --set threshold.margin_m=4 \
      --set obstacle.min_area_px=1000000 --json blind.json
    run_expect 0 "$cli" score --clips manifest.yaml --config "$src/samples/sample-flight.yaml" --set threshold.margin_m=4 \
      --set refine.lr_check=-1 --json nolr.json
    python3 - good.json blind.json nolr.json <<'PY' || fail "scores are not as documented"
import json, sys
good, blind, nolr = (json.load(open(p)) for p in sys.argv[1:4])
# the matcher's own left-right check keeps what both views agree on; without it the score sees the disagreement
lr, lr_off = good["mean"]["unsupervised"]["left_right_consistency"], nolr["mean"]["unsupervised"]["left_right_consistency"]
assert 0.9 < lr <= 1.0 and lr_off < lr - 0.02, (lr, lr_off)
assert nolr["mean"]["unsupervised"]["density"] > good["mean"]["unsupervised"]["density"]
g, b = good["mean"], blind["mean"]
assert len(good["clips"]) == 2 and good["clips"][0]["weight"] == 2 and g["frames"] == 40, good
assert g["obstacles"]["to_find"] > 0 and g["obstacles"]["recall"] == 1.0, g["obstacles"]
assert g["obstacles"]["precision"] >= 0.9 and g["obstacles"]["centre_error_share"] < 0.05, g["obstacles"]
assert g["sectors"]["missed_share"] < 0.05 and g["unsupervised"]["density"] > 0.5, g
assert b["obstacles"]["recall"] == 0.0 and b["obstacles"]["never_found"] > 0, b["obstacles"]
assert b["sectors"] == g["sectors"], (b["sectors"], g["sectors"])  # the sphere path's filter does not touch the sectors
assert g["frames_per_second"] > 0 and g["match_ms"] > 0
PY
    printf 'clips: []\n' > empty.yaml
    run_expect 1 "$cli" score --clips empty.yaml
    expect_in "empty.yaml: expected a non-empty list" out.txt
    printf 'clips:\n  - source: sample:clips/a\n    wieght: 2\n' > typo.yaml
    run_expect 1 "$cli" score --clips typo.yaml
    expect_in "typo.yaml:3:5: clips[0]: unknown key \`wieght\` (did you mean \`weight\`?)" out.txt
    printf 'clips:\n  - source: sample:clips/a\n    ? [weight]\n    : 2\n' > nonscalar.yaml
    run_expect 1 "$cli" score --clips nonscalar.yaml
    expect_in "nonscalar.yaml:3:7: clips[0]: a key must be a name" out.txt
    printf 'clips:\n  - source: sample:clips/a\n    weight: -1\n' > weight.yaml
    run_expect 1 "$cli" score --clips weight.yaml
    expect_in "weight must be a positive number" out.txt
    printf 'clips:\n  - source: sample:clips/missing\n' > missing.yaml
    run_expect 1 "$cli" score --clips missing.yaml
    expect_in "missing" out.txt ;;
  tune)
    # tune on a tiny clip: trials.csv, a best.yaml that run accepts, the report and its plots; the same command again
    # evaluates nothing; bad spaces and objectives are refused.
    "$cli" sample --out clips/a --frames 6 >/dev/null
    printf 'clips:\n  - source: sample:clips/a\n' > manifest.yaml
    printf 'keys:\n  census.window: {min: 5, max: 9}\n  stereo.algorithm: [census, sad]\n' > space.yaml
    run_expect 0 "$cli" tune --clips manifest.yaml --space space.yaml --budget 3 --out t --set threshold.margin_m=4
    expect_in "tune: 4 trials (0 from an earlier run)" out.txt
    for f in best.yaml trials.csv report.md score_by_trial.png effect_census_window.png effect_stereo_algorithm.png; do
      [ -s "t/$f" ] || fail "tune must write $f"
    done
    [ "$(grep -c '^[0-9]' t/trials.csv)" -eq 4 ] || fail "trials.csv must hold the base and 3 trials"
    run_expect 0 "$cli" run --source sample:clips/a --config t/best.yaml --out run --frames 2
    run_expect 0 "$cli" tune --clips manifest.yaml --space space.yaml --budget 3 --out t --set threshold.margin_m=4
    expect_in "tune: 4 trials (4 from an earlier run)" out.txt
    run_expect 1 "$cli" tune --clips manifest.yaml --space space.yaml --budget 3 --out t --seed 2
    expect_in "holds a tune of another space, objective, seed" out.txt
    printf 'keys:\n  census.windw: {}\n' > typo.yaml
    run_expect 1 "$cli" tune --clips manifest.yaml --space typo.yaml --budget 3 --out t2
    expect_in "did you mean census.window?" out.txt
    run_expect 2 "$cli" tune --clips manifest.yaml --space space.yaml --budget 3 --out t2 --objective fastest
    expect_in "expected obstacles, sectors or unsupervised" out.txt ;;
  sweep)
    # sweep plan/task/status/merge on one machine: the plan's task count, a task by --index and by SLURM_ARRAY_TASK_ID
    # with several tasks per index, a finished task skipped, merge refusing while tasks are missing and naming them,
    # then the table, best.yaml (run accepts it) and report; mistakes refused with the reason.
    "$cli" sample --out clips/a --frames 4 >/dev/null
    printf 'clips:\n  - source: sample:clips/a\n' > manifest.yaml
    printf 'keys:\n  census.window: {min: 5, max: 7}\n  stereo.algorithm: [census, sad]\n' > space.yaml
    run_expect 0 "$cli" sweep plan --clips manifest.yaml --space space.yaml --grid --out plan
    expect_in ": 5 tasks (task 0 the base config, then a grid of 2 keys)" out.txt
    run_expect 0 "$cli" sweep plan --clips manifest.yaml --space space.yaml --grid --out plan   # the same plan again
    run_expect 1 "$cli" sweep plan --clips manifest.yaml --space space.yaml --samples 3 --out plan
    expect_in "holds another sweep plan" out.txt
    run_expect 2 "$cli" sweep plan --clips manifest.yaml --space space.yaml --out plan2
    expect_in "give exactly one of --grid and --samples N" out.txt
    run_expect 0 "$cli" sweep status plan --count
    [ "$(cat out.txt)" = "5" ] || fail "status --count must print the task count"
    run_expect 0 "$cli" sweep task plan --index 0
    expect_in "sweep task 0 of 5: objective" out.txt
    run_expect 0 "$cli" sweep task plan --index 0
    expect_in "sweep task 0 of 5: already done" out.txt
    SLURM_ARRAY_TASK_ID=1 run_expect 0 "$cli" sweep task plan --tasks-per-index 2   # tasks 2 and 3
    expect_in "sweep task 3 of 5" out.txt
    run_expect 1 "$cli" sweep merge plan
    expect_in "2 of 5 tasks have no result yet: 1, 4 (run them, or merge --partial)" out.txt
    [ ! -e plan/trials.csv ] || fail "a refused merge must write nothing"
    run_expect 0 "$cli" sweep status plan
    expect_in "5 tasks, 3 done, 2 to run (1, 4)" out.txt
    run_expect 0 "$cli" sweep merge plan --partial --out partial
    expect_in "sweep merge: 3 of 5 tasks" out.txt
    run_expect 0 "$cli" sweep task plan --index 1
    run_expect 0 "$cli" sweep task plan --index 4
    run_expect 1 "$cli" sweep task plan --index 5
    expect_in "task 5 does not exist (the plan has tasks 0..4)" out.txt
    run_expect 0 "$cli" sweep merge plan
    expect_in "sweep merge: 5 of 5 tasks" out.txt
    [ "$(grep -c '^[0-9]' plan/trials.csv)" -eq 5 ] || fail "trials.csv must hold 5 rows"
    for f in best.yaml report.md score_by_trial.png effect_census_window.png; do [ -s "plan/$f" ] || fail "merge must write $f"; done
    run_expect 0 "$cli" run --source sample:clips/a --config plan/best.yaml --out run --frames 1
    run_expect 1 "$cli" sweep task nowhere --index 0
    expect_in "nowhere: not a sweep plan (no plan.yaml" out.txt
    env -u SLURM_ARRAY_TASK_ID "$cli" sweep task plan > out.txt 2>&1 && fail "a task without an index must be refused"
    expect_in "give --index I (or run it as a Slurm array task" out.txt ;;
  run_broken_source)
    # A source that fails mid-stream: run reports the frame that failed and exits non-zero; what was
    # processed before it is written.
    "$cli" sample --out clip --frames 10 >/dev/null
    mkdir -p broken && cp -r clip/left clip/right broken/ && head -c 100 clip/left/000005.png > broken/left/000005.png
    run_expect 1 "$cli" run --source "seq:broken/left,broken/right?calibration=clip/calibration.yaml" --out out
    expect_in "000005.png" out.txt
    [ -s out/obstacles.jsonl ] || fail "frames before the failure must be written" ;;
  run_ground_truth)
    # The sample's obstacle positions against its ground truth, end to end through the CLI (census, filters, ground
    # classes, spheres) with the quick start's config and a look-ahead long enough to hold the whole box ahead
    # (threshold.margin_m = 4: 5.7 m). Judged (issue target: centre within 5 % of the distance, radius within 20 %)
    # where the box is seen whole: not cut by the image border, all of it inside the look-ahead, 20 px wide.
    "$cli" sample --out clip --frames 40 >/dev/null
    run_expect 0 "$cli" run --source sample:clip --out out --config "$src/samples/sample-flight.yaml" --set threshold.margin_m=4
    python3 - out/obstacles.jsonl clip/ground_truth.jsonl <<'PY' || fail "obstacle centres are off the ground truth"
import json, math, sys
found = [json.loads(l) for l in open(sys.argv[1])]
truth = [json.loads(l) for l in open(sys.argv[2])]
checked, worst_centre, worst_radius, spurious = 0, 0.0, 0.0, 0
for frame in found:
    for gt in truth[frame["frame"]]["obstacles"]:
        whole = gt["pixels"] > 0 and not gt["truncated"] and gt["bbox"][2] >= 20
        if not whole or gt["farthest_m"] >= frame["lookahead_m"]:
            continue
        assert frame["obstacles"], f"frame {frame['frame']}: obstacle {gt['id']} inside the look-ahead not detected"
        o = min(frame["obstacles"], key=lambda ob: math.dist(gt["center_m"], ob["center_m"]))
        # Smaller components are counted: the matcher's window spreads the box's disparity over the thin pole
        # standing behind its top edge (a blob at the box's depth).
        spurious += len(frame["obstacles"]) - 1
        distance = math.hypot(*gt["center_m"])
        centre = math.dist(gt["center_m"], o["center_m"]) / distance
        # The box's bounding sphere holds its corners; the visible faces span less of it (radius within 20 %).
        radius = (o["radius_m"] - gt["radius_m"]) / gt["radius_m"]
        worst_centre, worst_radius = max(worst_centre, centre), max(worst_radius, abs(radius))
        checked += 1
        assert centre <= 0.05, f"frame {frame['frame']}: centre {o['center_m']} vs {gt['center_m']} ({100 * centre:.1f} %)"
        assert abs(radius) <= 0.20, f"frame {frame['frame']}: radius {o['radius_m']:.3f} vs {gt['radius_m']:.3f} ({100 * radius:+.0f} %)"
assert checked >= 8, f"only {checked} frames with the box seen whole"
assert spurious <= 2, f"{spurious} spurious components"
print(f"{checked} frames, worst centre error {100 * worst_centre:.1f} % of the distance, worst radius error "
      f"{100 * worst_radius:.0f} %, {spurious} spurious components")
PY
    ;;
  record_and_replay)
    # A recording replays exactly: the same raw frames, frame times and sensor inputs give the same obstacles.
    "$cli" sample --out clip --frames 12 >/dev/null
    run_expect 0 "$cli" run --source sample:clip --out live --record rec
    expect_in "recorded 12 raw frames into rec" out.txt
    for f in clip.json frames.csv calibration.yaml config.yaml telemetry.csv range.csv left/000011.png right/000011.png; do
      [ -f "rec/$f" ] || fail "recording lacks $f"
    done
    [ "$(wc -l < rec/frames.csv)" -eq 13 ] || fail "frames.csv should have a header and 12 rows"
    # Lossless: every pixel of the recorded views equals the source's (ImageMagick counts the differing pixels).
    for v in left right; do
      diff_px=$(compare -metric AE "clip/$v/000005.png" "rec/$v/000005.png" null: 2>&1 || true)
      [ "$diff_px" = "0" ] || fail "recorded $v view differs from the source in $diff_px pixels"
    done
    run_expect 0 "$cli" run --source sample:rec --out replay
    cmp live/obstacles.jsonl replay/obstacles.jsonl || fail "the replay's obstacles differ from the live run's"
    # Recording into an existing clip is refused, naming the folder.
    run_expect 1 "$cli" run --source sample:clip --out again --record rec
    expect_in "rec: already holds a clip" out.txt
    ;;
  exit_codes)
    # Issue 15, item 12: 0 success, 1 runtime error, 2 bad arguments or values, in every subcommand.
    "$cli" sample --out clip --frames 2 --width 160 --height 120 >/dev/null
    run_expect 0 "$cli" export --calibration clip/calibration.yaml --out bundle
    for set in "stereo.num_disparities=abc" "stereo.num_disparities" "nosuch.key=1" "mavlink.min_distance_cm=5000"; do
      run_expect 2 "$cli" run --source sample:clip --out o --set "$set"
      run_expect 2 "$cli" export --out b2 --set "$set"
      run_expect 2 "$cli" eval --left clip/left/000000.png --right clip/right/000000.png --gt clip/disparity/000000.pfm --set "$set"
      run_expect 2 "$cli" bench --resolutions 96x64 --runs 1 --set "$set"
    done
    [ ! -e o ] && [ ! -e b2 ] || fail "a refused command must create nothing"
    run_expect 2 "$cli" bench --ranges 16,x
    run_expect 2 "$cli" bench --windows 5,
    run_expect 2 "$cli" calibrate --list x.xml --board 9 --out c.yaml
    run_expect 2 "$cli" calibrate --list x.xml --board 9x6x2 --out c.yaml
    run_expect 2 "$cli" calibrate --list x.xml --square -1 --out c.yaml
    run_expect 2 "$cli" calibrate --list x.xml --square nan --out c.yaml
    run_expect 2 "$cli" calibrate --out c.yaml
    for link in udp:127.0.0.1:70000 udp:127.0.0.1:0 udp:nohost serial:/dev/ttyS0:12345 tcp:1.2.3.4:5; do
      run_expect 2 "$cli" fly --bundle bundle --source sample:clip --mavlink "$link"
    done
    expect_in "unknown MAVLink link" out.txt
    run_expect 2 "$cli" fly --bundle bundle --source sample:clip --json udp:127.0.0.1:99999
    run_expect 2 "$cli" run --source sample:clip --out o --frames abc
    run_expect 2 "$cli" sample --out c2 --frames -5
    run_expect 2 "$cli" params --nosuchflag
    run_expect 2 "$cli" devices --nosuchflag
    # A mistyped option is named, before any "is required" for the option it was meant to be.
    run_expect 2 "$cli" run --sorce sample:clip --out o
    expect_in "run: unknown option '--sorce' (did you mean '--source'?)" out.txt
    [ ! -e o ] || fail "a mistyped option must not leave an output folder"
    # Runtime errors stay 1: a missing file, an unreadable bundle.
    run_expect 1 "$cli" fly --bundle nosuchbundle --source sample:clip
    run_expect 1 "$cli" run --source sample:clip --out o --config nosuch.yaml
    [ ! -e o ] || fail "a failed run must not leave a new output folder"
    # A clip cut short by a signal exits as the shell says a process the signal ended does (128 + its number), so a
    # script does not take its partial outputs for the whole clip; it exited 0. 40 frames paced at 10 frames/s.
    "$cli" sample --out long --frames 40 --width 160 --height 120 >/dev/null
    for sig in INT TERM; do
      rm -rf cut
      "$cli" run --source sample:long --out cut --pace >cut.out 2>cut.err &
      pid=$!
      for _ in $(seq 600); do [ -e cut/000000_left.png ] && break; sleep 0.05; done
      kill -"$sig" "$pid" || { cat cut.out cut.err; fail "the run ended before SIG$sig"; }
      set +e; wait "$pid"; got=$?; set -e
      want=$([ "$sig" = INT ] && echo 130 || echo 143)
      [ "$got" -eq "$want" ] || { cat cut.out cut.err; fail "a run stopped by SIG$sig exited $got, expected $want"; }
      expect_in "stopped by signal after" cut.err
      expect_in "are partial" cut.err
      lines=$(wc -l < cut/obstacles.jsonl)
      [ "$lines" -ge 1 ] && [ "$lines" -lt 40 ] || fail "the cut run wrote $lines of 40 frames' obstacles"
    done ;;
  export_safety)
    # Issue 15, item 1: export --out deleted what was at the path (a folder of the user's, a file, PATH.tmp).
    mkdir -p thesis out.tmp && echo "my work" > thesis/chapter1.tex && echo "mine" > out.tmp/keep.txt && echo "a file" > notes.txt
    run_expect 1 "$cli" export --out thesis
    expect_in "thesis: exists and is not a Parallax bundle" out.txt
    [ "$(cat thesis/chapter1.tex)" = "my work" ] || fail "export touched the user's folder"
    run_expect 1 "$cli" export --out notes.txt
    [ "$(cat notes.txt)" = "a file" ] || fail "export touched the user's file"
    run_expect 0 "$cli" export --out out/
    expect_in "warning: no --calibration given: the bundle carries the synthetic sample clip's calibration" out.txt
    run_expect 0 "$cli" export --out out
    [ "$(cat out.tmp/keep.txt)" = "mine" ] || fail "export deleted the sibling out.tmp"
    [ -f out/manifest.json ] || fail "no bundle written through the trailing slash"
    [ "$(ls -A | grep -c parallax-)" -eq 0 ] || { ls -A; fail "a temporary folder was left behind"; }
    # Item 2: a calibration with the views swapped (positive T_x) is refused everywhere; one with a warning
    # (a 3 m baseline) runs with the warning but is not exported for flight.
    "$cli" sample --out clip --frames 2 --width 160 --height 120 >/dev/null
    sed 's/data: \[ -\([0-9.]*\)/data: [ \1/' clip/calibration.yaml > swapped.yaml
    grep -q "^T:" swapped.yaml || fail "test setup: no T in the clip's calibration"
    run_expect 1 "$cli" export --calibration swapped.yaml --out b_swapped
    expect_in "the right camera must sit at +x of the left" out.txt
    run_expect 1 "$cli" run --source sample:clip --calibration swapped.yaml --out o_swapped
    [ ! -e b_swapped ] && [ ! -e o_swapped ] || fail "refused commands must create nothing"
    printf '%%YAML:1.0\n---\nfocal_px: 150\nbaseline_m: 3\ncx: 80\ncy: 60\nimage_width: 160\nimage_height: 120\n' > wide.yaml
    run_expect 0 "$cli" run --source sample:clip --calibration wide.yaml --out o_wide
    expect_in "warning: wide.yaml: baseline 3 m is unusual" out.txt
    run_expect 1 "$cli" export --calibration wide.yaml --out b_wide
    expect_in "a drone bundle takes only a calibration that passes without warnings" out.txt ;;
  fly_broken_gst)
    # Issue 15, item 3: fly on a gst: pipeline that never starts printed nothing, ignored SIGTERM and hung. An
    # unknown element is refused at once; a pipeline that parses but never delivers stops on SIGTERM within 1 s.
    "$cli" sample --out clip --frames 2 >/dev/null
    run_expect 0 "$cli" export --calibration clip/calibration.yaml --out bundle
    run_expect 1 timeout 10 "$cli" fly --bundle bundle --source gst:nosuchelement
    expect_in 'no element "nosuchelement"' out.txt
    run_expect 1 timeout 10 "$cli" info --source gst:nosuchelement
    "$cli" fly --bundle bundle --source "gst:tcpserversrc host=127.0.0.1 port=0 ! rawvideoparse width=640 height=240 format=gray8 ! appsink?timeout_s=60" \
      > fly.out 2> fly.err &
    pid=$!
    sleep 1.5
    kill -0 "$pid" 2>/dev/null || { cat fly.err; fail "fly ended before the signal"; }
    start=$(date +%s%N)
    kill -TERM "$pid"
    wait "$pid" || { cat fly.err; fail "fly must exit 0 after SIGTERM"; }
    took_ms=$(( ($(date +%s%N) - start) / 1000000 ))
    scale=${PARALLAX_TIME_SCALE:-1}
    [ "$took_ms" -le $(( 1000 * scale )) ] || fail "fly took $took_ms ms to stop after SIGTERM"
    grep -q "stopped by signal" fly.err || { cat fly.err; fail "no clean stop message"; } ;;
  run_output_folder)
    # A reused --out is cleaned of the earlier run's outputs it did not rewrite; a folder holding anything else
    # is refused untouched; a run that fails before its first frame leaves no new folder behind.
    "$cli" sample --out clip --frames 6 --width 160 --height 120 >/dev/null
    run_expect 0 "$cli" run --source sample:clip --out out
    [ -f out/000005_left.png ] || fail "setup: no frame 5"
    run_expect 0 "$cli" run --source sample:clip --out out --frames 3
    expect_in "removed 12 output file(s) of an earlier run" out.txt
    [ ! -e out/000005_left.png ] && [ -f out/000002_left.png ] || { ls out; fail "stale frames of the earlier run remain"; }
    [ "$(wc -l < out/obstacles.jsonl)" -eq 3 ] || fail "obstacles.jsonl must hold this run's 3 frames"
    echo "keep" > out/notes.txt
    run_expect 2 "$cli" run --source sample:clip --out out --frames 1
    expect_in "holds 'notes.txt', which parallax-cli run does not write" out.txt
    [ -f out/000002_left.png ] && [ "$(cat out/notes.txt)" = keep ] || fail "a refused run changed the folder"
    mkdir -p broken && cp -r clip/left clip/right broken/ && echo "not a png" > broken/right/000000.png
    run_expect 1 "$cli" run --source "seq:broken/left,broken/right?calibration=clip/calibration.yaml" --out fresh
    expect_in "broken/right/000000.png: cannot decode image" out.txt
    [ ! -e fresh ] || fail "a run that failed at its first frame left its new folder"
    rm out/notes.txt
    run_expect 1 "$cli" run --source "seq:broken/left,broken/right?calibration=clip/calibration.yaml" --out out
    [ "$(wc -l < out/obstacles.jsonl)" -eq 3 ] || fail "a run that failed at its first frame must leave the earlier run's outputs"
    # --frames 0 processes nothing and says so, rather than pointing at results it did not write.
    run_expect 0 "$cli" run --source sample:clip --out none --frames 0
    expect_in "no frame processed: nothing written to" out.txt
    [ ! -e none ] || fail "--frames 0 made a folder"
    run_expect 0 "$cli" run --source sample:clip --out out --frames 0
    [ "$(wc -l < out/obstacles.jsonl)" -eq 3 ] || fail "--frames 0 must leave the earlier run's outputs"
    # Item 9: an image smaller than the matching window is refused, not "every sector free".
    convert -size 3x3 xc:gray tiny.png
    run_expect 1 "$cli" run --source pair:tiny.png,tiny.png --out tiny
    expect_in "too small for the matcher" out.txt
    [ ! -e tiny ] || fail "no folder for a refused run" ;;
  hostile_inputs)
    # Found by trying the CLI as an attacker would (issue 15's "find them by the class"): each must fail at once
    # with a clear error, touch nothing of the user's, and never hang.
    "$cli" sample --out clip --frames 2 --width 160 --height 120 >/dev/null
    mkdir -p user && echo "mine" > user/notes.txt && echo "my calibration" > user/calibration.yaml
    run_expect 1 "$cli" sample --out user --frames 1 --width 32 --height 32
    expect_in "holds 'notes.txt', which a sample clip does not" out.txt
    [ "$(cat user/calibration.yaml)" = "my calibration" ] || fail "sample overwrote the user's calibration.yaml"
    run_expect 0 "$cli" sample --out clip --frames 1 --width 160 --height 120   # an earlier sample clip is replaced
    # Empty values never mean "off": a fly without its MAVLink link, an export with the sample's calibration.
    run_expect 2 "$cli" export --calibration "" --out e1
    expect_in "an empty value is not accepted" out.txt
    run_expect 2 "$cli" fly --bundle b --source sample:clip --mavlink ""
    run_expect 2 "$cli" sample --out ""
    # Devices, pipes and alias bombs where a small file is expected: refused at once, not read for ever.
    mkfifo fifo.yaml
    for f in /dev/zero fifo.yaml; do
      run_expect 1 timeout 10 "$cli" export --calibration "$f" --out e2
      expect_in "not a regular file" out.txt
      run_expect 1 timeout 10 "$cli" run --source sample:clip --out o --config "$f"
      run_expect 1 timeout 10 "$cli" run --source sample:clip --out o --telemetry "$f"
    done
    [ ! -e e1 ] && [ ! -e e2 ] && [ ! -e o ] || fail "refused commands must create nothing"
    python3 - > bomb.yaml <<'PY'
print("schema_version: 1")
print("a0: &a0 [x, x, x, x, x, x, x, x, x]")
for i in range(1, 10):
    print(f"a{i}: &a{i} [" + ", ".join([f"*a{i-1}"] * 9) + "]")
print("stereo: {algorithm: census}")
PY
    run_expect 1 timeout 10 "$cli" export --config bomb.yaml --out e3
    expect_in "expands to more than 100000 nodes" out.txt
    # Bundles fly refuses are not exported: no ground path, an image too small for the matcher, a disparity range
    # that sees nothing in front of the camera.
    run_expect 1 "$cli" export --calibration clip/calibration.yaml --out e4 --set ground.enabled=false
    expect_in "ground.enabled is false" out.txt
    run_expect 1 "$cli" export --calibration clip/calibration.yaml --out e4 --set stereo.min_disparity=128
    expect_in "too small for the matcher" out.txt
    # (stereo.min_range_m = 0: the default 1 m would raise the count until it sees from 1 m again.)
    run_expect 1 "$cli" export --calibration clip/calibration.yaml --out e4 --set stereo.min_disparity=-128 --set stereo.min_range_m=0
    expect_in "would search no disparity in front of the camera" out.txt
    run_expect 0 "$cli" export --calibration clip/calibration.yaml --out e5 --set stereo.min_disparity=-128
    rm -r e5
    run_expect 1 "$cli" export --calibration clip/calibration.yaml --out e4 --set stereo.num_disparities=1 --set stereo.min_range_m=0
    [ ! -e e4 ] || fail "refused exports must create nothing"
    # A flight that cannot start leaves no recording and no half-written .tlog behind.
    run_expect 0 "$cli" export --calibration clip/calibration.yaml --out b_ok
    run_expect 1 "$cli" fly --bundle b_ok --source sample:nope --record-mavlink new.tlog --record newrec
    [ ! -e new.tlog ] && [ ! -e newrec ] || fail "a failed fly left output behind"
    # Unmatched columns are unknown, not free: with the left border unmatched (bm) the leftmost sectors read 65535.
    run_expect 0 "$cli" export --calibration clip/calibration.yaml --out b_bm --set stereo.algorithm=bm
    run_expect 0 "$cli" fly --bundle b_bm --source sample:clip --frames 1 --json -
    python3 - out.txt <<'PY' || fail "unseen sectors must be unknown"
import json, sys
line = next(l for l in open(sys.argv[1]) if l.startswith("{"))
frame = json.loads(line)
unseen = [g for g in frame["regions"] if not g["seen"]]
assert unseen and unseen[0]["u1"] == 0, frame["regions"][:3]
assert frame["sectors_cm"][69] == 65535 or frame["sectors_cm"][70] == 65535, frame["sectors_cm"][60:]
PY
    ;;
  *) fail "unknown case $case_name" ;;
esac
echo "ok: $case_name"
