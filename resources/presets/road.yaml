# Road: a street camera that need not see nearer than 3 m (half the disparities, 2-3x faster on wide cameras)
# For a car-height or low-flying camera over a street (the Karlsruhe sequences): stereo.min_range_m 3 searches
# 128 disparities there instead of 256. Measured in docs/tuning.md ("Presets").
schema_version: 1
stereo:
  min_range_m: 3.0
