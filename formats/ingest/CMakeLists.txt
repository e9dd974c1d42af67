# The ingest stage's compact on-disk form (writer, reader, stream checks) and rig.yaml.
# ROS-free: readers of RUN/ingest link only this.
add_library(metroloc_ingest_formats STATIC
  ../rig.cpp
  writer.cpp
  reader.cpp
  stream_check.cpp
  ingester.cpp)
target_include_directories(metroloc_ingest_formats PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/stages)
target_link_libraries(metroloc_ingest_formats PUBLIC nlohmann_json::nlohmann_json PRIVATE yaml-cpp)
