# rig.yaml for a bag recorded by HesaiLidar_ROS_2.0 (hesai_ros_driver), ROS1 build (point_step 26, FLOAT64 unaligned).
# Written for ../shared/data/real/ouster-os1-128/hesai_ros_driver.bag (an Ouster OS-1-128 capture laid out
# as that driver publishes it; see its README.md). Format: docs/RIG.md.
#
# Frames: the cloud is in the Ouster sensor frame; the IMU axes are parallel to it, at
# imu_to_sensor_transform translation (6.253, -11.775, 7.645) mm. So T_imu_lidar = inverse of
# T_sensor_imu: identity rotation, translation -(0.006253, -0.011775, 0.007645) m.
# Clock: header stamps are the sensor's own clock (seconds since boot), on LiDAR and IMU alike,
# so stamp_source is header; bag record times are the host's (about 1.65e9 s later).
rig:
  name: os1-128 as hesai_ros_driver
  stamp_source: header
lidar:
  topic: /lidar_points
  T_imu_lidar: {translation_m: [-0.006253, 0.011775, -0.007645], rotation_xyzw: [0, 0, 0, 1]}
  fields: {x: x, y: y, z: z, intensity: intensity, time: timestamp}
  intensity_scale: 1.0
  time_encoding: absolute_s  # FLOAT64 'timestamp' at offset 18: absolute seconds
  sweep_s: 0.1                    # lidar_mode 1024x10
  rate_hz: 10
  min_range_m: 0.0                # keep every return (the capture has none under 1.26 m)
imu:
  topic: /lidar_imu
  accel_unit: g
  gyro_unit: deg/s  # the driver's raw units: g and deg/s
  rate_hz: 100                    # Ouster IMU packets at 100 Hz
