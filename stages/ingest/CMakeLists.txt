# metroloc-ingest: ROS1 bags -> RUN/ingest/ (formats/ingest, formats/ros).
metroloc_stage(ingest ingest_main.cpp)
target_link_libraries(metroloc-ingest PRIVATE metroloc_ros_formats metroloc_ingest_formats)
