# demo: about 300 m mixing an outdoor approach, a shield tunnel and a station; small enough for the
# demo and CI.
name: demo
line:
  start_heading_deg: 30.0
  horizontal:
    - {type: straight, length_m: 120.0}
    - {type: clothoid, length_m: 40.0}
    - {type: arc, length_m: 80.0, radius_m: 400.0, direction: left, cant_m: 0.08}
    - {type: clothoid, length_m: 40.0}
    - {type: straight, length_m: 40.0}
  vertical:
    - {length_m: 80.0, grade: 0.0}
    - {length_m: 140.0, grade: -0.025}
    - {length_m: 100.0, grade: 0.002}
sections:
  - {kind: outdoor, length_m: 65.0}
  - {kind: shield_tunnel, length_m: 95.0}
  - {kind: station, length_m: 120.0}
  - {kind: shield_tunnel, length_m: 30.0}
vehicle:
  station_dwell_s: 10.0
# A lighter recording than the sensors' defaults (about 0.5 GB instead of 1.6 GB), so that the demo
# runs in minutes: fewer LiDAR points per frame and a smaller image, the same noise and scene.
lidar:
  points_per_frame: 30000
camera:
  width: 640
  height: 360
