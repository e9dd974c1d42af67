# Experiment 3 of the paper: about 5.2 km with 4 stations, shield and box tunnels and a crossover;
# curves down to 300 m radius, gradients up to 3 %.
name: exp3-long-run
line:
  start_heading_deg: 10.0
  horizontal:
    - {type: straight, length_m: 500.0}
    - {type: clothoid, length_m: 70.0}
    - {type: arc, length_m: 400.0, radius_m: 800.0, direction: left, cant_m: 0.08}
    - {type: clothoid, length_m: 70.0}
    - {type: straight, length_m: 700.0}
    - {type: clothoid, length_m: 80.0}
    - {type: arc, length_m: 250.0, radius_m: 300.0, direction: right, cant_m: 0.12}
    - {type: clothoid, length_m: 80.0}
    - {type: straight, length_m: 900.0}
    - {type: clothoid, length_m: 60.0}
    - {type: arc, length_m: 500.0, radius_m: 1200.0, direction: left, cant_m: 0.05}
    - {type: clothoid, length_m: 60.0}
    - {type: straight, length_m: 600.0}
    - {type: clothoid, length_m: 70.0}
    - {type: arc, length_m: 300.0, radius_m: 450.0, direction: right, cant_m: 0.10}
    - {type: clothoid, length_m: 70.0}
    - {type: straight, length_m: 500.0}
  vertical:
    - {length_m: 100.0, grade: 0.0}
    - {length_m: 300.0, grade: -0.03}
    - {length_m: 700.0, grade: 0.003}
    - {length_m: 500.0, grade: 0.02}
    - {length_m: 900.0, grade: -0.012}
    - {length_m: 800.0, grade: 0.004}
    - {length_m: 600.0, grade: -0.025}
    - {length_m: 1300.0, grade: 0.002}
sections:
  - {kind: outdoor, length_m: 80.0}
  - {kind: shield_tunnel, length_m: 900.0}
  - {kind: station, length_m: 130.0}
  - {kind: shield_tunnel, length_m: 1100.0}
  - {kind: station, length_m: 130.0}
  - {kind: box_tunnel, length_m: 400.0}
  - {kind: shield_tunnel, length_m: 800.0}
  - {kind: station, length_m: 130.0}
  - {kind: crossover, length_m: 150.0}
  - {kind: shield_tunnel, length_m: 1200.0}
  - {kind: station, length_m: 130.0}
  - {kind: box_tunnel, length_m: 50.0}
vehicle:
  cruise_speed_kmh: 40.0
