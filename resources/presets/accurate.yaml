# Accurate: Parallax's semi-global matcher (8 paths), the densest and most accurate disparity, at several times the cost
# The defaults but stereo.algorithm sgm: the best bad-2 of Parallax's matchers on the shared scenes (docs/quality.md)
# and the densest disparity; its opening lets scattered holes pass (opening.min_valid_share 0.9), which on KITTI 000005
# keeps the road (ground recall 60 -> 77 %; 0.8 kept more road but lost 4 spheres to the real camera's noisy sky).
# Measured in docs/tuning.md ("Presets") and docs/quality.md.
schema_version: 1
stereo:
  algorithm: sgm
sgm:
  paths: 8
opening:
  min_valid_share: 0.9
