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
