# metroloc-odometry: RUN/ingest/ -> RUN/odometry/ (pipeline/odometry, pipeline/vision, formats/ingest,
# formats/odometry). OpenCV in tracked_image_stream.cpp (decodes and tracks the camera images on a
# thread of its own), vio_run.cpp and fused_run.cpp.
metroloc_stage(odometry odometry_main.cpp odometry_run.cpp segment_start.cpp vio_run.cpp fused_run.cpp
  tracked_image_stream.cpp)
target_include_directories(metroloc-odometry PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(metroloc-odometry PRIVATE metroloc_odometry metroloc_ingest_formats metroloc_odometry_formats
  metroloc_trajectory_formats metroloc_vision metroloc::opencv Threads::Threads)
