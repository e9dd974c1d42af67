# metroloc defaults: every key a stage understands, with its default value and its unit.
# This file is also the schema: a config file or --set may only set keys that exist here, with a
# value of the same kind (number, integer, boolean, string, list). See docs/RUN_FOLDER.md.
#
# Layers, later wins: this file < RUN/config.yaml < --config FILE ... < --set key.path=value ...
# Each stage reads its own section; a change in a section reruns that stage and what depends on it.

ingest:
  # Reject a recording whose stamps go backwards by more than this (clock jump), seconds.
  max_backward_jump_s: 0.001
  # Report a gap when consecutive messages of a sensor are further apart than this many periods.
  gap_factor: 3.0
  # Report a clock jump when, between consecutive messages, the header stamp steps by more than
  # this much more or less than the bag record time, seconds.
  clock_jump_s: 0.5
  # Warn when a sensor's measured rate differs from its rig rate_hz by more than this fraction.
  rate_tolerance: 0.1
  # Warn when header stamps and bag times differ by more than this on average (sensor clock), seconds.
  stamp_offset_warn_s: 1.0
  # Warn when a LiDAR point's time lies outside [-this, sweep_s + this] of its frame, seconds.
  point_time_tolerance_s: 0.01
  # Events (gaps, duplicates, saturated samples, ...) listed per kind and sensor in report.json.
  max_listed_events: 20

odometry:
  # lio | vio | fused (the paper's MetroLIO, MetroVIO and MetroLoc columns).
  mode: fused

refine:
  # Use the wheel odometer as a speed factor with an estimated scale.
  use_wheel_odometer: false
  # Outer rounds of landmark re-association and solving.
  outer_rounds: 3

export:
  # Voxel leaf of the exported map, metres.
  voxel_leaf_m: 0.02
  # Projected CRS: "utm" (zone chosen from the origin) or a Transverse Mercator definition.
  crs: "utm"
  # Formats to write.
  formats: [las, draco, vdb]

evaluate:
  # Completeness: share of the true surface within this distance of some map point, metres.
  completeness_radius_m: 0.05

report:
  # Title of the report page; empty: the run folder's name.
  title: ""
