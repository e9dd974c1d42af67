# Experiment 1 of the paper: about 420 m through a crossover and a station at low speed;
# feature-rich (several tracks, turnouts, guard rails, platform, columns) and lit.
name: exp1-crossover-station
line:
  start_heading_deg: 75.0
  horizontal:
    - {type: straight, length_m: 180.0}
    - {type: clothoid, length_m: 30.0}
    - {type: arc, length_m: 90.0, radius_m: 500.0, direction: right, cant_m: 0.05}
    - {type: clothoid, length_m: 30.0}
    - {type: straight, length_m: 150.0}
  vertical:
    - {length_m: 60.0, grade: 0.0}
    - {length_m: 120.0, grade: -0.02}
    - {length_m: 300.0, grade: 0.002}
sections:
  - {kind: outdoor, length_m: 60.0}
  - {kind: box_tunnel, length_m: 40.0}
  - {kind: crossover, length_m: 120.0}
  - {kind: station, length_m: 140.0}
  - {kind: box_tunnel, length_m: 60.0}
vehicle:
  cruise_speed_kmh: 20.0
scene:
  crossover_tracks: 3
  platform_side: both
