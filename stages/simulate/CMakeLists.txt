# The scenario, the recording files and the scene adapter, as a library: the simulate stage and
# the tests that rebuild a run's scene from truth/scenario.yaml share it.
add_library(metroloc_simulate STATIC scenario.cpp recording_files.cpp scene_sensors.cpp)
target_include_directories(metroloc_simulate PUBLIC ${PROJECT_SOURCE_DIR}/stages ${PROJECT_SOURCE_DIR})
target_link_libraries(metroloc_simulate PUBLIC metroloc_stagekit metroloc_sim metroloc_sim_scene
  metroloc_recording_formats metroloc_trajectory_formats metroloc_ingest_formats)

add_executable(metroloc-simulate simulate_main.cpp)
target_link_libraries(metroloc-simulate PRIVATE metroloc_simulate)
