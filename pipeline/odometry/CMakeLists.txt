# The odometry: MetroLIO (sliding-window LiDAR-inertial odometry with rail, edge and plane
# features), MetroVIO (sliding-window visual-inertial odometry with LiDAR depth) and the IMU-centric
# fusion of the two (imu_centric_fuser.h). Ceres only in the translation units that build or evaluate costs.
add_library(metroloc_odometry STATIC
  frame_features.cpp
  feature_map.cpp
  imu_slice.cpp
  imu_rate_trajectory.cpp
  imu_step.cpp
  start_alignment.cpp
  marginalization.cpp
  odometry_costs.cpp
  imu_cost.cpp
  lio_estimator.cpp
  window_prior.cpp
  vio_costs.cpp
  vio_estimator.cpp
  dense_window_solver.cpp
  imu_centric_fuser.cpp
  standstill_detector.cpp)
target_include_directories(metroloc_odometry PUBLIC ${PROJECT_SOURCE_DIR}/pipeline)
target_link_libraries(metroloc_odometry PUBLIC metroloc_lidar metroloc_imu metroloc_vision Eigen3::Eigen PRIVATE Ceres::ceres metroloc::geographiclib)
