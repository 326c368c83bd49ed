# Accurate: Parallax's semi-global matcher (8 paths), the densest and most accurate disparity, at several times the cost
# The defaults but stereo.algorithm sgm: the best bad-2 of Parallax's matchers on the shared scenes (docs/quality.md)
# and the densest disparity. Measured in docs/tuning.md ("Presets").
schema_version: 1
stereo:
  algorithm: sgm
sgm:
  paths: 8
