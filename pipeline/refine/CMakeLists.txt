# The full-batch refinement: keyframes, landmarks and RTK fixes of a whole run in one Ceres
# problem. Ceres only in the solver's and the costs' translation units.
add_library(metroloc_refine STATIC
  deskew_correction.cpp
  landmark_association.cpp
  refine_costs.cpp
  marginal_covariance.cpp
  batch_refiner.cpp)
target_include_directories(metroloc_refine PUBLIC ${PROJECT_SOURCE_DIR}/pipeline)
target_link_libraries(metroloc_refine PUBLIC metroloc_odometry metroloc_lidar metroloc_imu Eigen3::Eigen PRIVATE Ceres::ceres TBB::tbb)
