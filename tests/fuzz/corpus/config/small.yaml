schema_version: 1
stereo:
  algorithm: sad
  num_disparities: 128
sad:
  window: 9
regions:
  grids: 12
