# The export: pipeline/mapping (voxels, filters, tiles), the Draco and OpenVDB writers.
add_executable(mapping_test mapping_test.cpp)
target_link_libraries(mapping_test PRIVATE metroloc_mapping TBB::tbb GTest::gtest_main)
gtest_discover_tests(mapping_test DISCOVERY_TIMEOUT 30)

add_executable(camera_colour_test camera_colour_test.cpp)
target_link_libraries(camera_colour_test PRIVATE metroloc_mapping GTest::gtest_main)
gtest_discover_tests(camera_colour_test DISCOVERY_TIMEOUT 30)

add_executable(export_formats_test export_formats_test.cpp)
target_link_libraries(export_formats_test PRIVATE metroloc_draco_formats metroloc_vdb_formats metroloc::draco OpenVDB::openvdb GTest::gtest_main)
gtest_discover_tests(export_formats_test DISCOVERY_TIMEOUT 30)

# Reads the point data grid of an export .vdb with OpenVDB (for the CartConvert check of test_export.py).
add_executable(vdb_points_dump vdb_points_dump.cpp)
target_link_libraries(vdb_points_dump PRIVATE OpenVDB::openvdb)
set_target_properties(vdb_points_dump PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/bin)
