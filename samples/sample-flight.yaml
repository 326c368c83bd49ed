# Tuned for the bundled synthetic flight (sample:): a camera 1.5 m above flat ground with a 0.12 m baseline,
# whose ground line rises only 0.08 px of disparity per row and whose horizon is mid-image.
# - ground.disparity_noise_px: the rendered pair matches with less noise than a real camera's; at 0.25 px the
#   band below an obstacle's foot that is grown into it stays within 2 rows (the defaults' 0.5 px: 3 rows, which
#   moves the box's centre 5.1 % of its distance at 5.5 m; 0.25 px: 4.8 %).
# - fuzzy: for ground.judge = fuzzy. The design's fuzzy defaults (a1_K = 8 px, a2_K = 2h/3) assume a steeper
#   ground line and call the far ground an obstacle here.
#   parallax sample: --config samples/sample-flight.yaml
#   parallax-cli run --source sample: --config samples/sample-flight.yaml --out out/sample
schema_version: 1
stereo:
  algorithm: census
ground:
  disparity_noise_px: 0.25
fuzzy:
  a1_max: 1.0
  a2_fraction: 1.0
