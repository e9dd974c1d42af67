# The estimation and mapping core. Knows nothing about files or command lines.
add_subdirectory(sim)
add_subdirectory(evaluation)
add_subdirectory(sim/scene)
add_subdirectory(imu)
add_subdirectory(lidar)
add_subdirectory(odometry)
add_subdirectory(georef)
add_subdirectory(refine)
