# Scenario defaults for metroloc-simulate: every key a scenario may set, with its default and unit.
# A preset (demo.yaml, exp1-..., exp2-..., exp3-...) or a scenario file is merged over this file, then
# each --set key.path=value; unknown keys and wrong types are errors naming the key.
# Sources of the defaults are listed in docs/SIMULATOR.md.

name: "custom"
# Shortens or lengthens every section and alignment element proportionally (1.0: as written);
# the outdoor approach keeps at least 60 m.
duration_scale: 1.0
# Geodetic origin of the local ENU frame (WGS 84, ellipsoidal height); the line starts near it.
origin: {lat_deg: 30.5285, lon_deg: 114.3571, h_m: 25.0}
# Unix time of the first message.
start_time_s: 1765584000.0

line:
  start_heading_deg: 30.0        # ENU yaw of the track at chainage 0 (0: east, 90: north)
  start_height_m: 0.0            # rail-head height at chainage 0, in the ENU frame
  min_curve_radius_m: 0.0        # > 0: every arc's radius is scaled so that the tightest has this radius
  vertical_curve_radius_m: 3000.0
  rail_spacing_m: 1.5            # between rail-head centres, turns cant (m) into an angle
  # Horizontal alignment, in order: straight | clothoid | arc (radius_m, direction left|right, cant_m).
  # If shorter than the sections, a straight continues it.
  horizontal:
    - {type: straight, length_m: 100.0, radius_m: 0.0, direction: left, cant_m: 0.0}
  # Gradient profile: stretches of constant grade (dz/ds), joined by vertical curves.
  vertical:
    - {length_m: 100.0, grade: 0.0}
  irregularity:                  # track geometry errors, 1-sigma
    lateral_m: 0.002
    vertical_m: 0.002
    cross_level_rad: 0.0005
    min_wavelength_m: 3.0
    max_wavelength_m: 70.0
    components: 8

# Sections along the line, in order from chainage 0: outdoor | shield_tunnel | box_tunnel | station |
# crossover. The vehicle stops in the middle of each station for vehicle.station_dwell_s.
sections:
  - {kind: outdoor, length_m: 60.0}

vehicle:
  cruise_speed_kmh: 40.0
  max_accel_mps2: 0.8
  max_decel_mps2: 0.8
  max_jerk_mps3: 0.6
  start_dwell_s: 10.0            # at rest at the start (outdoors, RTK fixed)
  station_dwell_s: 20.0
  end_dwell_s: 3.0
  start_chainage_m: 5.0
  imu_in_track_m: [0.0, 0.0, 1.2]   # IMU above the track centre line (track frame, metres)
  vibration:
    lateral_accel_mps2: 0.15     # RMS at the reference speed
    vertical_accel_mps2: 0.25
    roll_rate_rad_s: 0.008
    pitch_rate_rad_s: 0.004
    yaw_rate_rad_s: 0.002
    min_frequency_hz: 0.8
    max_frequency_hz: 12.0
    components: 6
    reference_speed_kmh: 40.0

scene:
  tunnel_inner_diameter_m: 5.4
  ring_width_m: 1.5
  platform_height_m: 1.05
  platform_side: left            # left | right | both
  lamp_spacing_m: 12.0
  crossover_tracks: 2
  seed_offset: 0                 # procedural details (bolt pockets, textures) use seed + this

imu:
  topic: /imu/data
  rate_hz: 200.0
  earth_rotation: true
  normal_gravity: true
  gyro:                          # STIM300: ARW 0.15 deg/sqrt(h), bias instability 0.5 deg/h
    noise_density: 4.363e-5      # rad/s/sqrt(Hz)
    bias_instability: 2.424e-6   # rad/s
    bias_correlation_s: 300.0
    bias_random_walk: 1.0e-7     # rad/s^2/sqrt(Hz)
    turn_on_bias: 4.848e-6       # rad/s
    scale_factor_ppm: 100.0
    range: 6.981                 # rad/s (400 deg/s)
  accel:                         # STIM300 10 g: VRW 0.07 m/s/sqrt(h), bias instability 0.05 mg
    noise_density: 1.167e-3      # m/s^2/sqrt(Hz)
    bias_instability: 4.903e-4   # m/s^2
    bias_correlation_s: 300.0
    bias_random_walk: 1.0e-5     # m/s^3/sqrt(Hz)
    turn_on_bias: 1.961e-3       # m/s^2
    scale_factor_ppm: 100.0
    range: 98.0665               # m/s^2 (10 g)

lidar:
  enabled: true
  topic: /lidar/points
  points_per_frame: 100000
  rate_hz: 10.0
  range_noise_m: 0.02
  fov_horizontal_deg: 65.0
  fov_vertical_deg: 40.0
  min_range_m: 0.5
  max_range_m: 150.0
  dropout_probability: 0.02
  # LiDAR pose in the IMU frame: ahead of and above the IMU, looking forward, pitched down a little.
  translation_m: [0.6, 0.0, 0.4]
  rpy_deg: [0.0, 8.0, 0.0]       # roll, pitch (positive: looking down), yaw

camera:
  enabled: true
  topic: /camera/image/compressed
  encoding: jpeg                 # jpeg (sensor_msgs/CompressedImage) | raw (sensor_msgs/Image mono8)
  jpeg_quality: 85
  rate_hz: 20.0
  width: 960
  height: 540
  horizontal_fov_deg: 90.0       # sets fx = fy; cx, cy at the image centre
  time_offset_s: 0.004           # t_imu = t_stamp + time_offset_s (a small unsynchronised offset)
  stop_s: -1.0                   # no images from this trajectory time (s) on: a camera that fails mid-run; < 0: never
  translation_m: [0.7, 0.0, 0.2]
  rpy_deg: [0.0, 3.0, 0.0]       # of the camera's forward axis; the optical frame is x right, y down, z forward
  headlight_translation_m: [0.9, 0.0, -0.3]

gnss:
  enabled: true
  topic: /gnss/fix
  rate_hz: 10.0
  horizontal_sigma_m: 0.02
  vertical_sigma_m: 0.04
  correlated_fraction: 0.5
  correlation_s: 20.0
  lever_arm_m: [0.0, 0.0, 1.5]

wheel:
  enabled: true
  topic: /wheel/speed
  rate_hz: 50.0
  scale_error: 0.004
  noise_mps: 0.01
  slip_decel_threshold_mps2: 0.5
  slip_fraction: 0.03
