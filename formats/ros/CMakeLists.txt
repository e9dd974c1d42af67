# Reading ROS1 bags (rosbag_storage) into ROS-free decoded messages. ROS and boost headers stay in
# the .cpp files; the public headers here include none.
add_library(metroloc_ros_formats STATIC
  bag_file.cpp
  bag_reader.cpp
  compressed_image.cpp
  pointcloud.cpp)
target_include_directories(metroloc_ros_formats PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/stages)
target_link_libraries(metroloc_ros_formats PUBLIC metroloc_ingest_formats PRIVATE metroloc::rosbag)
