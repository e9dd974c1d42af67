# The simulator's scene (geometry built in chunks along the line), Embree ray casting, and the
# LiDAR and camera models. Embree and TBB stay private: no public header includes them.
add_library(metroloc_sim_scene STATIC
  surface.cpp
  scene_spec.cpp
  track_frames.cpp
  cross_sections.cpp
  mesh_builder.cpp
  build_track.cpp
  build_shield_tunnel.cpp
  build_box_tunnel.cpp
  build_station.cpp
  build_crossover.cpp
  build_outdoor.cpp
  build_fixtures.cpp
  build_headwall.cpp
  scene_chunk.cpp
  scene_window.cpp
  lidar_model.cpp
  surface_texture.cpp
  camera_model.cpp
  surface_sampling.cpp)
target_include_directories(metroloc_sim_scene PUBLIC ${PROJECT_SOURCE_DIR}/pipeline)
target_link_libraries(metroloc_sim_scene PUBLIC Eigen3::Eigen PRIVATE embree TBB::tbb)
# sqrt and friends need not set errno here: lets the shading loops vectorise (results unchanged).
target_compile_options(metroloc_sim_scene PRIVATE -fno-math-errno)
