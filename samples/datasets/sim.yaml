# Rendered clips with exact disparity and per-pixel truth classes, for `parallax-cli eval --dataset` (issue 14).
# The clips are not stored: generate them first, then point --root at their folder:
#   for s in field street room forest; do
#     parallax-cli sample --scene $s --out clips/$s
#     parallax-cli sample --scene $s --realistic --out clips/$s-real
#   done
#   parallax-cli eval --dataset samples/datasets/sim.yaml --root clips
# Each scene is frame 20 of the 40-frame clip (midway along the flight); the camera sees from 1 m (48 disparities).
root: clips
scenes:
  - {name: field, group: sim, left: field/left/000020.png, right: field/right/000020.png, gt: field/disparity/000020.pfm,
     num_disparities: 48, calibration: field/calibration.yaml, classes: field/classes/000020.png}
  - {name: field_real, group: sim, left: field-real/left/000020.png, right: field-real/right/000020.png,
     gt: field-real/disparity/000020.pfm, num_disparities: 48, calibration: field-real/calibration.yaml,
     classes: field-real/classes/000020.png}
  - {name: street, group: sim, left: street/left/000020.png, right: street/right/000020.png, gt: street/disparity/000020.pfm,
     num_disparities: 48, calibration: street/calibration.yaml, classes: street/classes/000020.png}
  - {name: street_real, group: sim, left: street-real/left/000020.png, right: street-real/right/000020.png,
     gt: street-real/disparity/000020.pfm, num_disparities: 48, calibration: street-real/calibration.yaml,
     classes: street-real/classes/000020.png}
  - {name: room, group: sim, left: room/left/000020.png, right: room/right/000020.png, gt: room/disparity/000020.pfm,
     num_disparities: 48, calibration: room/calibration.yaml, classes: room/classes/000020.png}
  - {name: room_real, group: sim, left: room-real/left/000020.png, right: room-real/right/000020.png,
     gt: room-real/disparity/000020.pfm, num_disparities: 48, calibration: room-real/calibration.yaml,
     classes: room-real/classes/000020.png}
  - {name: forest, group: sim, left: forest/left/000020.png, right: forest/right/000020.png, gt: forest/disparity/000020.pfm,
     num_disparities: 48, calibration: forest/calibration.yaml, classes: forest/classes/000020.png}
  - {name: forest_real, group: sim, left: forest-real/left/000020.png, right: forest-real/right/000020.png,
     gt: forest-real/disparity/000020.pfm, num_disparities: 48, calibration: forest-real/calibration.yaml,
     classes: forest-real/classes/000020.png}
