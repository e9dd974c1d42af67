# Tests of the simulator's scene, ray casting, LiDAR and camera models.
add_executable(sim_scene_test
  scene_window_test.cpp
  lidar_model_test.cpp
  camera_model_test.cpp)
target_link_libraries(sim_scene_test PRIVATE metroloc_sim_scene TBB::tbb GTest::gtest_main)
gtest_discover_tests(sim_scene_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 600)
