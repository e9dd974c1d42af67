# Experiment 2 of the paper: about 750 m of straight and curved shield tunnel at 35-45 km/h, where the
# only features are the repetitive lining, rails and fixtures.
name: exp2-structured-tunnel
line:
  start_heading_deg: -20.0
  horizontal:
    - {type: straight, length_m: 280.0}
    - {type: clothoid, length_m: 60.0}
    - {type: arc, length_m: 250.0, radius_m: 600.0, direction: right, cant_m: 0.10}
    - {type: clothoid, length_m: 60.0}
    - {type: straight, length_m: 170.0}
  vertical:
    - {length_m: 70.0, grade: 0.0}
    - {length_m: 200.0, grade: -0.028}
    - {length_m: 300.0, grade: 0.005}
    - {length_m: 250.0, grade: -0.01}
sections:
  - {kind: outdoor, length_m: 60.0}
  - {kind: shield_tunnel, length_m: 750.0}
vehicle:
  cruise_speed_kmh: 42.0
