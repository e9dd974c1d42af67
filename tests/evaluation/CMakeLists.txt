# Trajectory evaluation: units of pipeline/evaluation and formats/trajectory, and script tests of
# metroloc-evaluate against the real trajectories in ../shared/data/trajectories.
add_executable(evaluation_test
  umeyama_test.cpp
  association_test.cpp
  error_statistics_test.cpp
  rotation_angle_test.cpp
  absolute_pose_error_test.cpp
  relative_pose_error_test.cpp
  kitti_drift_test.cpp
  track_frame_errors_test.cpp
  uncertainty_consistency_test.cpp)
target_link_libraries(evaluation_test PRIVATE metroloc_evaluation GTest::gtest_main)
gtest_discover_tests(evaluation_test DISCOVERY_TIMEOUT 30)

add_executable(trajectory_formats_test trajectory_formats_test.cpp)
target_include_directories(trajectory_formats_test PRIVATE ${PROJECT_SOURCE_DIR}/stages)  # stagekit/errors.h
target_link_libraries(trajectory_formats_test PRIVATE metroloc_trajectory_formats GTest::gtest_main)
gtest_discover_tests(trajectory_formats_test DISCOVERY_TIMEOUT 30)

# metroloc-evaluate end to end, in Python's unittest with Debian's python3 (numpy, scipy, jsonschema).
# The shared data sit beside the source tree; a missing copy fails the tests.
foreach(t test_evaluate_real_trajectories test_evaluate_errors)
  add_test(NAME py.evaluation.${t}
    COMMAND /usr/bin/python3 -m unittest -v ${t}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(py.evaluation.${t} PROPERTIES
    ENVIRONMENT "METROLOC_BUILD=${CMAKE_BINARY_DIR};METROLOC_SOURCE=${CMAKE_SOURCE_DIR};METROLOC_SHARED=${CMAKE_SOURCE_DIR}/../shared;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 300)
endforeach()

# The run-folder evaluation's units, and the map against the simulator's scene.
add_executable(run_evaluation_test run_evaluation_test.cpp map_accuracy_test.cpp)
target_link_libraries(run_evaluation_test PRIVATE metroloc_run_evaluation metroloc::geographiclib GTest::gtest_main)
gtest_discover_tests(run_evaluation_test DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 300)
