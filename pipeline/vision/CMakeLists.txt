# The visual front end of MetroVIO: point tracking (good features to track, pyramidal KLT,
# fundamental-matrix RANSAC), line tracking (LSD, KLT along the segments) and LiDAR depth for the tracked points. OpenCV is used only here,
# and only in the .cpp files: the headers are Eigen and the standard library.
add_library(metroloc_vision STATIC point_tracker.cpp line_tracker.cpp lidar_depth.cpp)
target_include_directories(metroloc_vision PUBLIC ${PROJECT_SOURCE_DIR}/pipeline)
target_link_libraries(metroloc_vision PUBLIC Eigen3::Eigen PRIVATE metroloc::opencv)
