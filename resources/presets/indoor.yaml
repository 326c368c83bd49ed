# Indoor: a room, walls within a few metres: sees from 0.5 m, judges the free path out to 8 m instead of 20 m
# For flying in a room (EuRoC V1_01): the nearest range 0.5 m (a drone indoors comes close to walls), and z_f =
# ground.farthest_m 8 m, about a room across. Measured in docs/tuning.md ("Presets").
schema_version: 1
stereo:
  min_range_m: 0.5
ground:
  farthest_m: 8.0
