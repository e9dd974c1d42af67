# Tests of the ingest stage: rig.yaml, PointCloud2 decoding, the on-disk form, stream checks,
# bag file checks, and metroloc-ingest end to end on synthetic and real bags.
# The real bags are in ../shared beside the repository (in CI too); the tests fail if they are not.
set(METROLOC_REAL_DATA_DIR ${CMAKE_SOURCE_DIR}/../shared/data/real/ouster-os1-128)

add_executable(ingest_test
  sim_bag.cpp
  rig_test.cpp
  pointcloud_test.cpp
  store_test.cpp
  stream_check_test.cpp
  compressed_image_test.cpp
  bag_file_test.cpp
  ingest_stage_test.cpp
  real_bags_test.cpp)
target_link_libraries(ingest_test PRIVATE metroloc_ros_formats metroloc_ingest_formats metroloc::rosbag metroloc::opencv
  GTest::gtest_main)
target_compile_definitions(ingest_test PRIVATE
  METROLOC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  METROLOC_REAL_DATA_DIR="${METROLOC_REAL_DATA_DIR}"
  METROLOC_INGEST_BIN="$<TARGET_FILE:metroloc-ingest>")
add_dependencies(ingest_test metroloc-ingest)
gtest_discover_tests(ingest_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Writes a simulator-like recording for the script test below.
add_executable(make_sim_bag make_sim_bag.cpp sim_bag.cpp)
target_link_libraries(make_sim_bag PRIVATE metroloc::rosbag metroloc::opencv)
target_compile_definitions(make_sim_bag PRIVATE METROLOC_INGEST_BIN="$<TARGET_FILE:metroloc-ingest>")
set_target_properties(make_sim_bag PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)

# report.json, streams.json and manifest.json against their schemas (Debian's python3-jsonschema).
add_test(NAME py.test_ingest_schemas
  COMMAND /usr/bin/python3 -m unittest -v test_ingest_schemas
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(py.test_ingest_schemas PROPERTIES
  ENVIRONMENT "METROLOC_BUILD=${CMAKE_BINARY_DIR};METROLOC_SOURCE=${CMAKE_SOURCE_DIR}"
  TIMEOUT 300)

# A short simulated run through metroloc-simulate and metroloc-ingest.
add_test(NAME py.test_simulate_ingest
  COMMAND /usr/bin/python3 -m unittest -v test_simulate_ingest
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(py.test_simulate_ingest PROPERTIES
  ENVIRONMENT "METROLOC_BUILD=${CMAKE_BINARY_DIR};METROLOC_SOURCE=${CMAKE_SOURCE_DIR}"
  TIMEOUT 600)
