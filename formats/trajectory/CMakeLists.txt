# Trajectory files: TUM, KITTI and EuRoC readers, a TUM writer. Errors are metroloc::InputError.
add_library(metroloc_trajectory_formats STATIC
  text_rows.cpp
  row_checks.cpp
  tum.cpp
  kitti.cpp
  euroc.cpp
  pose_trajectory.cpp)
target_include_directories(metroloc_trajectory_formats PUBLIC ${PROJECT_SOURCE_DIR})
# stagekit/errors.h (header only) for InputError.
target_include_directories(metroloc_trajectory_formats PRIVATE ${PROJECT_SOURCE_DIR}/stages)
target_link_libraries(metroloc_trajectory_formats PUBLIC Eigen3::Eigen)
