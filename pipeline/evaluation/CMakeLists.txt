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
  track_frame_errors.cpp)
target_include_directories(metroloc_evaluation PUBLIC ${PROJECT_SOURCE_DIR}/pipeline)
target_link_libraries(metroloc_evaluation PUBLIC Eigen3::Eigen)
