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
