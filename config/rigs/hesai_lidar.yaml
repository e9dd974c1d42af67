# rig.yaml for a bag recorded by HesaiLidar_General_ROS (hesai_lidar), PointXYZIT; header stamp truncated to microseconds.
# Written for ../shared/data/real/ouster-os1-128/hesai_lidar.bag (an Ouster OS-1-128 capture laid out
# as that driver publishes it; see its README.md). Format: docs/RIG.md.
#
# Frames: the cloud is in the Ouster sensor frame; the IMU axes are parallel to it, at
# imu_to_sensor_transform translation (6.253, -11.775, 7.645) mm. So T_imu_lidar = inverse of
# T_sensor_imu: identity rotation, translation -(0.006253, -0.011775, 0.007645) m.
# Clock: header stamps are the sensor's own clock (seconds since boot), on LiDAR and IMU alike,
# so stamp_source is header; bag record times are the host's (about 1.65e9 s later).
rig:
  name: os1-128 as hesai_lidar
  stamp_source: header
lidar:
  topic: /hesai/pandar
  T_imu_lidar: {translation_m: [-0.006253, 0.011775, -0.007645], rotation_xyzw: [0, 0, 0, 1]}
  fields: {x: x, y: y, z: z, intensity: intensity, time: timestamp}
  intensity_scale: 1.0
  time_encoding: absolute_s  # FLOAT64 'timestamp': absolute seconds, the clock of header.stamp
  sweep_s: 0.1                    # lidar_mode 1024x10
  rate_hz: 10
  min_range_m: 0.0                # keep every return (the capture has none under 1.26 m)
imu:
  topic: /imu/data
  accel_unit: m/s2
  gyro_unit: rad/s  # a REP-145 IMU driver (hesai_lidar publishes none)
  rate_hz: 100                    # Ouster IMU packets at 100 Hz
