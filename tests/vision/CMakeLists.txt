add_executable(vision_test point_tracker_test.cpp line_tracker_test.cpp lidar_depth_test.cpp)
target_link_libraries(vision_test PRIVATE metroloc_vision metroloc::opencv GTest::gtest_main)
gtest_discover_tests(vision_test DISCOVERY_TIMEOUT 30)
