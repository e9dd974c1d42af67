add_executable(sim_test
  line_geometry_test.cpp
  motion_profile_test.cpp
  vehicle_trajectory_test.cpp
  imu_model_test.cpp)
target_link_libraries(sim_test PRIVATE metroloc_sim GTest::gtest_main)
target_include_directories(sim_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
gtest_discover_tests(sim_test DISCOVERY_TIMEOUT 30)
