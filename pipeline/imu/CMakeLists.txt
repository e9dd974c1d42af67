# IMU preintegration (Forster et al. 2017) and its Ceres factor (imu_factor.h, header only).
add_library(metroloc_imu STATIC imu_preintegrator.cpp imu_propagator.cpp)
target_include_directories(metroloc_imu PUBLIC ${PROJECT_SOURCE_DIR}/pipeline)
target_link_libraries(metroloc_imu PUBLIC Eigen3::Eigen)
