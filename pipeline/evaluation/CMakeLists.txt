# Trajectory evaluation: association, Umeyama alignment, APE/RPE, KITTI drift, track-frame errors.
# Pure Eigen: no files, no command line.
add_library(metroloc_evaluation STATIC
  association.cpp
  umeyama.cpp
  trajectory_alignment.cpp
  error_statistics.cpp
  rotation_angle.cpp
  absolute_pose_error.cpp
  relative_pose_error.cpp
  kitti_drift.cpp
  track_frame_errors.cpp
  uncertainty_consistency.cpp)
target_include_directories(metroloc_evaluation PUBLIC ${PROJECT_SOURCE_DIR}/pipeline)
target_link_libraries(metroloc_evaluation PUBLIC Eigen3::Eigen)

# Run-folder evaluation against a simulated run's truth: ENU conversion between geodetic origins
# (GeographicLib), chainage, trajectory against truth, map against the scene's true surfaces
# (Embree through the simulator's scene, TBB), rail extraction against the truth labels.
add_library(metroloc_run_evaluation STATIC enu_conversion.cpp track_chainage.cpp pose_interpolation.cpp chainage_series.cpp truth_comparison.cpp point_voxel_index.cpp map_accuracy.cpp rail_extraction_scores.cpp degeneracy_stretches.cpp)
target_link_libraries(metroloc_run_evaluation PUBLIC metroloc_evaluation metroloc_sim_scene PRIVATE metroloc::geographiclib TBB::tbb)
