include(GoogleTest)

# Unit tests of the stage kit.
add_executable(stagekit_test
  stagekit/config_test.cpp
  stagekit/stage_folder_test.cpp
  stagekit/progress_test.cpp
  stagekit/manifest_test.cpp)
target_link_libraries(stagekit_test PRIVATE metroloc_stagekit GTest::gtest_main)
target_compile_definitions(stagekit_test PRIVATE METROLOC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(stagekit_test DISCOVERY_TIMEOUT 30)

# Test double of every stage, for the run-folder, Makefile and CLI tests.
add_executable(fake_stage support/fake_stage.cpp)
target_link_libraries(fake_stage PRIVATE metroloc_stagekit)
set_target_properties(fake_stage PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)

# End-to-end check of a simulated, ingested run against its truth (used by test_simulate.py).
add_executable(sim_surface_check support/sim_surface_check.cpp)
target_link_libraries(sim_surface_check PRIVATE metroloc_simulate)
set_target_properties(sim_surface_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)

# One tiny real use of each design-card library, each in its own translation unit: proves the
# Debian packages are found, linked and work (SPARSE_NORMAL_CHOLESKY needs CHOLMOD, and so on).
add_executable(toolchain_test
  toolchain/ceres_test.cpp
  toolchain/pcl_test.cpp
  toolchain/opencv_test.cpp
  toolchain/openvdb_test.cpp
  toolchain/draco_test.cpp
  toolchain/geographiclib_test.cpp
  toolchain/tbb_test.cpp
  toolchain/rosbag_test.cpp)
target_link_libraries(toolchain_test PRIVATE
  Ceres::ceres metroloc::suitesparse metroloc::pcl metroloc::opencv OpenVDB::openvdb metroloc::draco
  metroloc::geographiclib TBB::tbb metroloc::rosbag Eigen3::Eigen GTest::gtest_main)
gtest_discover_tests(toolchain_test DISCOVERY_TIMEOUT 30)

# Script-level tests (Makefile reruns, killed stages, exit codes, schemas), in Python's unittest
# with Debian's python3 and python3-jsonschema.
set(METROLOC_PY /usr/bin/python3)
foreach(t test_stage_cli test_run_folder test_makefile test_schemas test_simulate test_evaluate_run test_refine test_nightly
    test_segments test_paper_tables)
  add_test(NAME py.${t}
    COMMAND ${METROLOC_PY} -m unittest -v ${t}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/scripts)
  set_tests_properties(py.${t} PROPERTIES
    ENVIRONMENT "METROLOC_BUILD=${CMAKE_BINARY_DIR};METROLOC_SOURCE=${CMAKE_SOURCE_DIR}"
    TIMEOUT 300)
endforeach()
# Three short runs through five stages: about 2 minutes on 2 cores, more on a loaded machine.
set_tests_properties(py.test_refine PROPERTIES TIMEOUT 600)
# The odometry's script tests in two parts that ctest runs side by side: LIO and VIO accuracy and
# the errors (about 4 minutes on a loaded machine), and the fused mode (about 3).
add_test(NAME py.test_odometry
  COMMAND ${METROLOC_PY} -m unittest -v -k test_lio -k test_vio -k test_errors test_odometry
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/scripts)
add_test(NAME py.test_odometry_fused
  COMMAND ${METROLOC_PY} -m unittest -v -k test_fused test_odometry
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/scripts)
set_tests_properties(py.test_odometry py.test_odometry_fused PROPERTIES
  ENVIRONMENT "METROLOC_BUILD=${CMAKE_BINARY_DIR};METROLOC_SOURCE=${CMAKE_SOURCE_DIR}"
  TIMEOUT 600)
# A Slurm cluster on 127.0.0.1 and six short runs through scripts/nightly.sh: 2 to 4 minutes on 2 cores;
# the 300 s limit is the issue's budget (its daemons die with it: PR_SET_PDEATHSIG).
add_subdirectory(sim)
add_subdirectory(evaluation)
add_subdirectory(ingest)
add_subdirectory(imu)
add_subdirectory(sim_scene)
add_subdirectory(lidar)
add_subdirectory(vision)
add_subdirectory(las)
add_subdirectory(georef)
add_subdirectory(odometry)

# A fixture export/ of known quality in a simulated run (used by test_evaluate_run.py).
add_executable(map_fixture support/map_fixture.cpp)
target_link_libraries(map_fixture PRIVATE metroloc_simulate metroloc_run_evaluation metroloc_georef metroloc_las_formats)
set_target_properties(map_fixture PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)

# Registration of single frames against a map built from the true poses (diagnosis, accuracy tests).
add_executable(lio_registration_probe support/lio_registration_probe.cpp)
target_link_libraries(lio_registration_probe PRIVATE metroloc_odometry metroloc_ingest_formats metroloc_trajectory_formats Ceres::ceres)
set_target_properties(lio_registration_probe PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
add_subdirectory(refine)
add_subdirectory(export)
# The export on a short simulated run, read back by independent readers (copc, draco3d, vdb_print, GeoConvert and CartConvert, gdalsrsinfo);
# the report on a short simulated run through every stage, opened in headless Chromium (Debian's chromium).
foreach(t test_export test_report)
  add_test(NAME py.${t} COMMAND ${METROLOC_PY} -m unittest -v ${t} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/scripts)
  set_tests_properties(py.${t} PROPERTIES ENVIRONMENT "METROLOC_BUILD=${CMAKE_BINARY_DIR};METROLOC_SOURCE=${CMAKE_SOURCE_DIR}" TIMEOUT 600)
endforeach()
