# Accurate: Parallax's semi-global matcher (8 paths), the densest and most accurate disparity, at several times the cost
# The defaults but stereo.algorithm sgm: the best bad-2 of Parallax's matchers on the shared scenes (docs/quality.md)
# and the densest disparity; its opening lets scattered holes pass (opening.min_valid_share 0.8), which on KITTI 000005
# keeps the road (ground recall 41 -> 72 %). It keeps the stricter left-right rule (sgm.lr_from_winners off): with the
# winners' rule and 8 paths the opening needs 0.9 for the real-camera sky, and EuRoC's floor gives 13 specks in 30
# frames, 0.8 m below itself. Its left-right check stays at 1 px (sgm.lr_check; the default 2 with this opening and
# the own-best rule loses a real-camera sphere among the sky's noise, its near surface 12 % farther than the object).
# Measured in docs/tuning.md ("Presets").
schema_version: 1
stereo:
  algorithm: sgm
sgm:
  paths: 8
  lr_from_winners: false
  lr_check: 1
opening:
  min_valid_share: 0.8
