# Indoor: a room, walls within a few metres; the free path is judged out to 6 m instead of 20 m
# For flying in a room (EuRoC V1_01): z_f = ground.farthest_m 6 m, so walls beyond it do not block every
# direction, and the nearest range 0.5 m. Measured in docs/tuning.md ("Presets").
schema_version: 1
stereo:
  min_range_m: 0.5
ground:
  farthest_m: 6.0
