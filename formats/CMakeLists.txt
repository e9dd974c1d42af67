# Readers and writers. Know nothing about estimation.
add_subdirectory(trajectory)
add_subdirectory(ros)
add_subdirectory(ingest)
add_subdirectory(recording)
add_subdirectory(las)
add_subdirectory(odometry)
add_subdirectory(draco)
add_subdirectory(vdb)
