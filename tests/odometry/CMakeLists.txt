add_executable(odometry_test lidar_factors_test.cpp marginalization_test.cpp start_alignment_test.cpp earth_rate_test.cpp
  feature_records_test.cpp window_prior_test.cpp)
target_include_directories(odometry_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(odometry_test PRIVATE metroloc_odometry metroloc_odometry_formats metroloc_sim metroloc_imu Ceres::ceres metroloc::geographiclib GTest::gtest_main)
gtest_discover_tests(odometry_test DISCOVERY_TIMEOUT 30)
