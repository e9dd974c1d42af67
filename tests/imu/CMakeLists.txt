add_executable(imu_test imu_preintegrator_test.cpp imu_factor_test.cpp imu_propagator_test.cpp)
target_include_directories(imu_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(imu_test PRIVATE metroloc_imu metroloc_lidar metroloc_sim Ceres::ceres GTest::gtest_main)
gtest_discover_tests(imu_test DISCOVERY_TIMEOUT 30)
