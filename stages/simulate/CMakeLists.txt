add_executable(metroloc-simulate simulate_main.cpp scenario.cpp recording_files.cpp scene_sensors.cpp)
target_include_directories(metroloc-simulate PRIVATE ${PROJECT_SOURCE_DIR}/stages ${PROJECT_SOURCE_DIR})
target_link_libraries(metroloc-simulate PRIVATE metroloc_stagekit metroloc_sim metroloc_recording_formats
  metroloc_trajectory_formats metroloc_ingest_formats)
