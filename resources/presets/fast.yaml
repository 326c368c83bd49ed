# Fast: the census matcher with smaller windows and no guided filter, for a slow CPU or a fast flight
# The defaults but: census 7x7 and a 7x7 Hamming window (fewer bits and sums per disparity), no guided filter.
# Measured in docs/tuning.md ("Presets"). Start here on a drone's ARM CPU, then add back what the scene needs.
schema_version: 1
stereo:
  algorithm: census
census:
  window: 7
shd:
  window: 7
guided:
  enabled: false
