# Writing vehicle recordings as ROS1 bags (used by the simulator).
add_library(metroloc_recording_formats STATIC bag_writer.cpp)
target_include_directories(metroloc_recording_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metroloc_recording_formats PRIVATE metroloc::rosbag metroloc::opencv)
